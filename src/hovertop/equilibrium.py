"""Hovering equilibrium on the axis: the mass that hovers at a height and the heights at which
a mass hovers (the paper's Eq. 8, mu H' = m g), and vertical stability (Eq. 11, H'' < 0).

Dimensionless: g = R = 1, heights in R, masses in m0 = mu H0/(g R), moments in mu.
The top's moment is antiparallel to the field (so the lift is -mu d|H|/dz); with the paper's
sign convention (H < 0 above the loop) this is mu H'.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from hovertop._validation import FloatArray, require_positive, require_real
from hovertop.errors import InvalidParameterError, NoEquilibriumError
from hovertop.fields.base import AxisymmetricSource
from hovertop.scan import grid_roots, refine_root, sign_changes

__all__ = [
    "Equilibria",
    "LiftMaximum",
    "equilibrium_heights",
    "equilibrium_mass",
    "lift",
    "maximum_lift",
    "scanned_roots",
    "vertical_stability_height",
]

#: Heights scanned for brackets of roots, units of R (beyond 20 R the lift of any finite base
#: is negligible; below 1e-3 R the top would touch the base).
DEFAULT_HEIGHT_RANGE = (1e-3, 20.0)


def heights_of(
    source: object, height_range: tuple[float, float] | None = None
) -> tuple[float, float]:
    """The heights to search (units of R): ``height_range``, else the source's own
    ``height_range`` attribute (a measured profile is known only where it was measured), else
    :data:`DEFAULT_HEIGHT_RANGE`."""
    if height_range is not None:
        return height_range
    own = getattr(source, "height_range", None)
    return tuple(own) if own is not None else DEFAULT_HEIGHT_RANGE


_SCAN_POINTS = 4001


def lift(source: AxisymmetricSource, heights: ArrayLike, moment: float = 1.0) -> FloatArray:
    """Magnetic lift on a top whose moment is antiparallel to the field, units of m0 g.

    Parameters
    ----------
    source : AxisymmetricSource
        The base.
    heights : array_like, shape (n,)
        Heights on the axis, units of R.
    moment : float
        Moment of the top, units of mu.

    Returns
    -------
    ndarray, shape (n,)
        ``-mu d|H|/dz = -mu sign(H) H'`` (equal to mu H' in the paper's convention, Eq. 8).
    """
    H, dH = source.axial_derivatives(heights, 1)
    return -moment * np.sign(H) * dH


def _vertical_curvature(source: AxisymmetricSource, heights: ArrayLike) -> FloatArray:
    """``d^2|H|/dz^2 = sign(H) H''`` on the axis: > 0 means vertically stable (Eq. 11)."""
    H, _, d2H = source.axial_derivatives(heights, 2)
    return np.sign(H) * d2H


def equilibrium_mass(source: AxisymmetricSource, height: float, moment: float = 1.0) -> float:
    """Mass that hovers at ``height`` on the axis: m g = mu H' (Eq. 8), units of m0.

    Raises
    ------
    NoEquilibriumError
        If the field pushes the top down at that height (no positive mass balances it).
    """
    h = require_positive("height", height, "R")
    mu = require_positive("moment", moment, "mu")
    mass = float(lift(source, [h], mu)[0])
    if mass <= 0.0:
        raise NoEquilibriumError(
            f"no mass hovers at height {h:g} R: the magnetic force there is {mass:.4g} m0 g "
            "(downward or zero). Choose a height where the field magnitude decreases upward."
        )
    return mass


@dataclass(frozen=True, slots=True)
class LiftMaximum:
    """Largest upward magnetic force on the axis and where it acts (units m0 g and R)."""

    lift: float
    height: float


def maximum_lift(
    source: AxisymmetricSource,
    moment: float = 1.0,
    height_range: tuple[float, float] | None = None,
) -> LiftMaximum:
    """Maximum of the lift over heights (the heaviest top that can hover), units of m0 g.

    Where the axial field changes sign along the axis (a ring magnet's field reverses over
    its hole) only the heights above the last zero are searched: the trap of a hovering top.
    """
    heights = np.linspace(*heights_of(source, height_range), _SCAN_POINTS)
    H = source.axial_derivatives(heights, 0)[0]
    zeros = sign_changes(H)
    if zeros.size:  # the field reverses (e.g. over a ring's hole): keep the far-field side,
        heights = heights[zeros[-1] + 1 :]  # where a hovering top's moment can follow it
    values = lift(source, heights, moment)
    i = int(np.argmax(values))
    lo = heights[max(i - 1, 0)]
    hi = heights[min(i + 1, heights.size - 1)]
    curvature = _vertical_curvature(source, [lo, hi])
    if curvature[0] * curvature[1] < 0:  # the maximum of the lift is where d^2|H|/dz^2 = 0
        h_star = refine_root(
            lambda h: float(_vertical_curvature(source, [h])[0]), lo, hi, xtol=1e-14
        )
    else:
        h_star = float(heights[i])
    return LiftMaximum(lift=float(lift(source, [h_star], moment)[0]), height=float(h_star))


def vertical_stability_height(
    source: AxisymmetricSource, height_range: tuple[float, float] | None = None
) -> float:
    """Lowest height above which the vertical mode is stable, units of R.

    The vertical mode (Eq. 11) is stable where H'' < 0 in the paper's convention; for the
    current loop this holds above h_min = R/2 (Sec. 3).
    """
    height_range = heights_of(source, height_range)
    heights = np.linspace(*height_range, _SCAN_POINTS)
    curvature = _vertical_curvature(source, heights)
    if curvature[0] > 0:  # stable from the lowest height searched up (e.g. a tall magnet)
        return float(heights[0])
    change = sign_changes(curvature, direction=1)
    if change.size == 0:
        raise NoEquilibriumError(
            "the field has no height range with d2|H|/dz2 > 0 on the axis (H'' < 0 in the "
            f"paper's convention) between {height_range[0]:g} and {height_range[1]:g} R: no "
            "height is vertically stable (Eq. 11)."
        )
    i = int(change[0])
    return refine_root(
        lambda h: float(_vertical_curvature(source, [h])[0]),
        float(heights[i]),
        float(heights[i + 1]),
        xtol=1e-15,
    )


@dataclass(frozen=True, slots=True)
class Equilibria:
    """Heights (units of R) at which a mass hovers on the axis, lowest first.

    ``vertically_stable[i]`` says whether H'' < 0 there (Eq. 11).
    """

    mass: float
    heights: tuple[float, ...]
    vertically_stable: tuple[bool, ...]

    @property
    def stable_heights(self) -> tuple[float, ...]:
        """The vertically stable equilibrium heights."""
        return tuple(h for h, s in zip(self.heights, self.vertically_stable, strict=True) if s)


def scanned_roots(
    residual: Callable[[FloatArray], FloatArray],
    grid: FloatArray,
    xtol: float,
    *,
    values: FloatArray | None = None,
    jumps: FloatArray | None = None,
) -> list[float]:
    """Roots of ``residual`` (vectorised over heights) bracketed on ``grid``, refined together.

    Every sign change between neighbouring grid points gives one root (a grid point where
    the residual is exactly zero counts once): :func:`hovertop.scan.grid_roots`, every
    bracket refined at once (vectorised Illinois, one ``residual`` call per step, each root
    within ``xtol``). Used for the force balance Eq. (8) of the point dipole and of the
    finite magnet.

    Parameters
    ----------
    residual : callable
        Vectorised over heights (R).
    grid : ndarray, shape (n,)
        Increasing heights, R.
    xtol : float
        Absolute tolerance of each root, R.
    values : ndarray, shape (n,), optional
        ``residual(grid)``, where the caller has it already.
    jumps : ndarray of bool, shape (n - 1,), optional
        Cells where the residual jumps through zero rather than passing it (the lift where
        the axial field changes sign): no root is looked for there.
    """
    cells = None
    if jumps is not None:
        skip = np.asarray(jumps, dtype=bool)
        cells = lambda i: i[~skip[i]]  # noqa: E731
    roots = grid_roots(residual, grid, xtol=xtol, values=values, cells=cells, vectorised=True)
    return [float(h) for h in roots]


def equilibrium_heights(
    source: AxisymmetricSource,
    mass: float,
    moment: float = 1.0,
    height_range: tuple[float, float] | None = None,
) -> Equilibria:
    """All heights in ``height_range`` at which mu H'(h) = m g (Eq. 8).

    Parameters
    ----------
    source : AxisymmetricSource
        The base.
    mass : float
        Mass of the top, units of m0.
    moment : float
        Moment of the top, units of mu.
    height_range : (float, float)
        Heights searched, units of R.

    Raises
    ------
    NoEquilibriumError
        If no height balances the weight; the message gives the maximum lift and the remedy.
    """
    m = require_positive("mass", mass, "m0")
    mu = require_positive("moment", moment, "mu")
    height_range = heights_of(source, height_range)
    lo, hi = (require_real("height_range", v, "R") for v in height_range)
    if not 0 < lo < hi:
        raise InvalidParameterError(
            f"height_range must satisfy 0 < low < high (units of R); got {height_range!r}."
        )
    heights = np.linspace(lo, hi, _SCAN_POINTS)
    H, dH = source.axial_derivatives(heights, 1)
    sign = np.sign(H)
    # A sign change of the lift can also be a jump: where the axial field passes through zero,
    # |H| has a kink and -mu d|H|/dz flips sign without passing m. Such points are no
    # equilibria (and the moment could not follow a vanishing field anyway): their cells are
    # not refined, and a root that does not balance the weight is dropped.
    roots = scanned_roots(
        lambda h: lift(source, h, mu) - m,
        heights,
        xtol=1e-14,
        values=-mu * sign * dH - m,  # lift(source, heights, mu) - m
        jumps=sign[:-1] != sign[1:],
    )
    if roots:
        miss = np.abs(lift(source, roots, mu) - m)
        roots = [h for h, e in zip(roots, miss, strict=True) if e <= 1e-9 * max(1.0, m)]
    if not roots:
        best = maximum_lift(source, mu, (lo, hi))
        if best.lift <= 0.0:
            raise NoEquilibriumError(
                f"no equilibrium height for mass {m:.4g} m0: the base gives no upward force on "
                "the axis at any height searched (a field of zero or of the wrong sense)."
            )
        raise NoEquilibriumError(
            f"no equilibrium height for mass {m:.4g} m0: the maximum magnetic lift is "
            f"{best.lift:.4g} m0 g at h = {best.height:.4g} R. Reduce the mass by at least "
            f"{100 * (1 - best.lift / m):.3g} % (for example by removing washers), or strengthen "
            f"the base field by {100 * (m / best.lift - 1):.3g} %."
        )
    stable = tuple(bool(c > 0) for c in _vertical_curvature(source, roots))
    return Equilibria(mass=m, heights=tuple(roots), vertically_stable=stable)
