"""The stability region over heights and masses (Figs. 4 and 5), critical heights, windows.

A top of fixed shape (I1/m, I3/m and moment kept) hovers at each height h with the mass that
the lift holds there (Eq. 8). Sweeping h maps the spin windows into a region of the
(Omega_s, h) plane (Fig. 4), bounded by three branches of extrema of Omega_s(omega), and, via
m(h), into the (Omega_s, m) plane (Fig. 5). Units: g = R = 1; heights in R, spins in
sqrt(g/R), masses in m0 = mu H0/(g R).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from hovertop._validation import FloatArray, require_finite_array, require_positive
from hovertop.equilibrium import heights_of, lift, vertical_stability_height
from hovertop.errors import InvalidParameterError
from hovertop.fields.base import AxisymmetricSource
from hovertop.scan import bisect_edge, grid_roots, indicator_intervals
from hovertop.stability import (
    BoundaryBranches,
    Window,
    branches_from_kernel,
    coefficients_from_arrays,
    spin_window_kernel,
)
from hovertop.top import Top

__all__ = [
    "CriticalHeights",
    "FixedInertia",
    "MassWindow",
    "StabilityRegion",
    "critical_heights",
    "height_windows",
    "mass_window",
    "stability_region",
]

#: Heights above h_min searched for the top of the stability region, units of R. The region
#: of the paper's loop ends at 0.658 R; 3 R leaves room for other bases and tops.
_SEARCH_SPAN = 3.0
_SEARCH_POINTS = 6001
_BISECTIONS = 60  # halves a 5e-4 R grid cell down to below 1e-15 R


@dataclass(frozen=True, slots=True)
class StabilityRegion:
    """Spin windows and boundary branches along a list of heights (Fig. 4).

    Attributes
    ----------
    heights : ndarray, shape (n,)
        Hover heights, units of R.
    masses : ndarray, shape (n,)
        Mass that hovers at each height (Eq. 8), units of m0 (NaN where there is no lift).
    windows : ndarray, shape (n, 2, 2)
        Up to two stable spin intervals per height, NaN-padded, units of sqrt(g/R).
    branches : BoundaryBranches
        Omega_min1, Omega_min2 and Omega_max at each height, units of sqrt(g/R).
    """

    heights: FloatArray
    masses: FloatArray
    windows: FloatArray
    branches: BoundaryBranches

    @property
    def stable(self) -> FloatArray:
        """Whether any spin is stable at each height (bool array)."""
        return ~np.isnan(self.windows[:, 0, 0])


@dataclass(frozen=True, slots=True)
class FixedInertia:
    """A top whose I1 and I3 stay as given while its mass changes (units of m0 R^2).

    Models tuning washers placed at the axis, which add mass but almost no inertia; a plain
    :class:`~hovertop.top.Top` passed to this module keeps its shape instead (I/m fixed).
    """

    top: Top


def _shape(top: Top | FixedInertia) -> tuple[float, float, float]:
    if isinstance(top, FixedInertia):
        return top.top.I1 / top.top.mass, top.top.I3 / top.top.mass, top.top.moment
    return top.I1 / top.mass, top.I3 / top.mass, top.moment


def _inertia(top: Top | FixedInertia, m: FloatArray) -> tuple[FloatArray, FloatArray]:
    """(I1, I3) of ``top`` when its mass is ``m`` (units of m0 R^2)."""
    if isinstance(top, FixedInertia):
        return np.full_like(m, top.top.I1), np.full_like(m, top.top.I3)
    i1, i3, _ = _shape(top)
    return i1 * m, i3 * m


def stability_region(
    source: AxisymmetricSource, top: Top | FixedInertia, heights: ArrayLike
) -> StabilityRegion:
    """Spin windows of a top of fixed shape at each of ``heights`` (vectorised).

    Parameters
    ----------
    source : AxisymmetricSource
        The base.
    top : Top
        Gives the shape: I1/m, I3/m and the moment; the mass at each height comes from Eq. (8).
    heights : array_like, shape (n,)
        Heights on the axis, units of R.
    """
    h = require_finite_array("heights", heights, "R").ravel()
    i1, _, mu = _shape(top)
    H, dH, d2H = source.axial_derivatives(h, 2)
    s = np.where(H > 0, -1.0, 1.0)  # paper convention H < 0 (flip field and top together)
    H, dH, d2H = s * H, s * dH, s * d2H
    mass = mu * dH  # Eq. (8), g = 1
    has_lift = mass > 0
    m = np.where(has_lift, mass, np.nan)
    m_safe = np.where(has_lift, m, 1.0)
    I1, I3 = _inertia(top, m_safe)
    c = coefficients_from_arrays(m_safe, mu, I1, I3, H, dH, d2H)
    result = spin_window_kernel(c)
    windows = np.where(has_lift[:, None, None], result.windows, np.nan)
    branches = branches_from_kernel(result, np.full(h.shape, i1 > 0))
    return StabilityRegion(heights=h, masses=m, windows=windows, branches=branches)


def _search_top(source: object, h_min: float) -> float:
    """Top of the heights searched above h_min: 3 R, or the source's own range if shorter."""
    return min(h_min + _SEARCH_SPAN, heights_of(source)[1])


def _first_root(
    fn: Callable[[FloatArray], FloatArray], grid: FloatArray, *, xtol: float = 1e-15
) -> float | None:
    """Smallest root of ``fn`` bracketed by a sign change on ``grid`` (NaNs skipped)."""
    roots = grid_roots(fn, grid, xtol=xtol, cells=lambda i: i[:1])
    return float(roots[0]) if roots.size else None


#: Multisection of a boundary: points per round and rounds (32^-11 of a 5e-4 R cell is below
#: the rounding of a height, as the 60 bisections are; one vectorised call per round).
_SECTIONS = 32
_SECTION_ROUNDS = 11


@dataclass(frozen=True, slots=True)
class CriticalHeights:
    """The heights that shape the stability region (Sec. 3, Fig. 4), units of R.

    - ``h_min``: lowest height with vertical stability (H'' = 0; 0.5 R for the loop);
    - ``h_c1``: the adiabatic lateral limit, where the new minimum Omega_min2 appears
      (H'^2/2 = H H''; sqrt(2/5) R for the loop);
    - ``h_c2``: where Omega_min2 overtakes Omega_min1 and becomes the lower spin bound;
    - ``h_c3``: the top of the stability region, where Omega_min2 meets Omega_max.

    ``None`` where the branch involved does not exist (e.g. h_c2 for I1 = 0).
    """

    h_min: float
    h_c1: float | None
    h_c2: float | None
    h_c3: float | None


def critical_heights(source: AxisymmetricSource, top: Top | FixedInertia) -> CriticalHeights:
    """h_min, h_c1, h_c2, h_c3 for a top of the given shape above ``source`` (Fig. 4).

    Each is a root of a smooth function (brentq, xtol 1e-15) or, for h_c3, the boundary of
    the set of heights with a window (bisection to 1e-15 R), so all are good to ~1e-12 R.
    """
    h_min = vertical_stability_height(source)
    grid = np.linspace(h_min, _search_top(source, h_min), _SEARCH_POINTS)[1:]
    region = stability_region(source, top, grid)

    def boundary_of(mask: FloatArray, test: Callable[[float], bool], first: bool) -> float | None:
        """Refined edge of the first (or last) run of ``mask`` on the grid."""
        idx = np.nonzero(mask)[0]
        if idx.size == 0:
            return None
        if first:
            i = int(idx[0])
            return (
                None if i == 0 else bisect_edge(test, grid[i], grid[i - 1], max_rounds=_BISECTIONS)
            )
        i = int(idx[-1])
        return (
            None
            if i + 1 == grid.size
            else bisect_edge(test, grid[i], grid[i + 1], max_rounds=_BISECTIONS)
        )

    # h_c1: where the branch Omega_min2 first exists (equal to the adiabatic lateral limit,
    # which hovertop.adiabatic finds independently from the curvature of E_eff)
    h_c1 = boundary_of(
        ~np.isnan(region.branches.min2),
        lambda h: bool(~np.isnan(stability_region(source, top, [h]).branches.min2[0])),
        first=True,
    )
    h_c3 = boundary_of(
        region.stable, lambda h: bool(stability_region(source, top, [h]).stable[0]), first=False
    )

    def min2_minus_min1(h: FloatArray) -> FloatArray:
        b = stability_region(source, top, h).branches
        return b.min2 - b.min1

    h_c2 = _first_root(min2_minus_min1, grid)
    return CriticalHeights(h_min=h_min, h_c1=h_c1, h_c2=h_c2, h_c3=h_c3)


def height_windows(source: AxisymmetricSource, top: Top | FixedInertia) -> tuple[Window, ...]:
    """Intervals of height at which some spin is stable (units of R); the paper's 0.5..0.658.

    Edges are refined by bisection on "a window exists" to ~1e-15 R.
    """
    h_min = vertical_stability_height(source)
    grid = np.linspace(h_min, _search_top(source, h_min), _SEARCH_POINTS)
    stable = stability_region(source, top, grid).stable
    stable[0] = stable[1]  # H'' = 0 exactly at h_min (marginal): a window there starts at h_min

    def exists(h: FloatArray) -> np.ndarray:
        return stability_region(source, top, h).stable

    edges = indicator_intervals(
        exists, grid, flags=stable, sections=_SECTIONS, max_rounds=_SECTION_ROUNDS
    )
    return tuple(Window(float(a), float(b), quantity="height", unit="R") for a, b in edges)


@dataclass(frozen=True, slots=True)
class MassWindow:
    """Masses that hover stably at some spin (Fig. 5, Eq. 19), units of m0.

    ``tolerance_percent`` is the paper's 100 (m_max - m_min)/m_max (Eq. 19).
    """

    lower: float
    upper: float

    @property
    def tolerance_percent(self) -> float:
        """Mass tolerance 100 (m_max - m_min) / m_max, percent (Eq. 19)."""
        return 100.0 * (self.upper - self.lower) / self.upper


def mass_window(source: AxisymmetricSource, top: Top | FixedInertia) -> MassWindow:
    """Range of masses with a stable hover (the paper's 0.803 m0 <= m <= 0.859 m0).

    The masses are m(h) = mu H'(h)/g (Eq. 8) over the heights of :func:`height_windows`.
    """
    windows = height_windows(source, top)
    if not windows:
        raise InvalidParameterError(
            "this top has no stable hover at any height above this base, so it has no mass window."
        )
    _, _, mu = _shape(top)
    masses: list[float] = []
    for w in windows:
        samples = np.linspace(w.lower, w.upper, 2001)
        masses.extend(lift(source, samples, mu).tolist())
    return MassWindow(lower=float(min(masses)), upper=float(max(masses)))


def mass_at_height(source: AxisymmetricSource, height: float, moment: float = 1.0) -> float:
    """m(h) = mu H'(h)/g (Eq. 8), units of m0: the mass hovering at ``height`` (R)."""
    return float(lift(source, [require_positive("height", height, "R")], moment)[0])
