"""The adiabatic approximation: the top as a point particle with energy m g z + mu |H| (Eq. 1).

When the spin is fast enough that the moment follows the local field direction, the top sees
the effective potential ``E_eff = m g z + mu |H(r)|`` (Sec. 1.2). It traps the top where this
has a minimum: vertically where H'' < 0 and laterally where H'^2/2 - H H'' > 0, which for the
loop means h < sqrt(2/5) R. Units: g = R = 1, masses in m0, energies in m0 g R.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from hovertop._validation import FloatArray, require_points
from hovertop.equilibrium import heights_of, vertical_stability_height
from hovertop.errors import NoEquilibriumError
from hovertop.fields.base import AxialField, AxisymmetricSource, FieldSource
from hovertop.scan import refine_root, sign_changes
from hovertop.top import Top

__all__ = [
    "AdiabaticStiffness",
    "adiabatic_frequencies",
    "adiabatic_stiffness",
    "effective_energy",
    "lateral_stability_limit",
]


def effective_energy(source: FieldSource, top: Top, points: ArrayLike) -> FloatArray:
    """E_eff = m g z + mu |H| at ``points`` (Eq. 1), units of m0 g R.

    Parameters
    ----------
    source : FieldSource
    top : Top
    points : array_like, shape (n, 3)
        Positions of the top's centre, units of R.
    """
    pts = require_points("points", points, "R")
    H = source.field(pts)
    return top.mass * pts[:, 2] + top.moment * np.linalg.norm(H, axis=1)


@dataclass(frozen=True, slots=True)
class AdiabaticStiffness:
    """Curvatures of E_eff on the axis, units of m0 g / R.

    ``vertical`` = d^2E/dz^2 = -mu H'' and ``lateral`` = d^2E/drho^2 = mu (H'^2 - 2 H H'')/(4|H|)
    (paper sign convention, H < 0). Positive means restoring.
    """

    vertical: float
    lateral: float


def adiabatic_stiffness(top: Top, field: AxialField) -> AdiabaticStiffness:
    """Curvatures of E_eff = m g z + mu |H| on the axis from H, H', H'' (Eqs. 1 and 2).

    Notes
    -----
    With Eq. (2), ``|H| = |H_z| + H_rho^2 / (2 |H_z|) + ...`` and ``H_rho = -rho H'/2``,
    ``H_z = H - H'' rho^2 / 4``; for H < 0 this gives
    ``|H| = -H - H' z - H'' z^2/2 + (H''/4 + H'^2/(8|H|)) rho^2`` near the point.
    """
    s = -1.0 if field.H > 0 else 1.0
    H, dH, d2H = s * field.H, s * field.dH, s * field.d2H
    mu = top.moment
    return AdiabaticStiffness(
        vertical=-mu * d2H, lateral=mu * (dH * dH - 2.0 * H * d2H) / (4.0 * abs(H))
    )


def adiabatic_frequencies(top: Top, field: AxialField) -> tuple[float, float]:
    """(vertical, lateral) oscillation frequencies in the adiabatic trap, units of sqrt(g/R).

    sqrt(k/m) for each stiffness of :func:`adiabatic_stiffness`; NaN where the stiffness is
    negative (no trap in that direction).
    """
    k = adiabatic_stiffness(top, field)
    with np.errstate(invalid="ignore"):
        return (
            float(np.sqrt(k.vertical / top.mass)) if k.vertical >= 0 else float("nan"),
            float(np.sqrt(k.lateral / top.mass)) if k.lateral >= 0 else float("nan"),
        )


def lateral_stability_limit(
    source: AxisymmetricSource, height_range: tuple[float, float] | None = None
) -> float:
    """Height above h_min where the adiabatic lateral stiffness vanishes, units of R.

    Root of H'^2/2 - H H'' = 0 (the constant term of Eq. 16): sqrt(2/5) R for the current loop
    (the paper's h_c1). Above it the adiabatic approximation predicts no hovering.
    """
    height_range = heights_of(source, height_range)
    h_min = vertical_stability_height(source, height_range)

    def lateral(h: ArrayLike) -> FloatArray:
        H, dH, d2H = source.axial_derivatives(h, 2)
        return 0.5 * dH * dH - H * d2H  # invariant under flipping the sign of the field

    heights = np.linspace(h_min, height_range[1], 4001)[1:]
    values = lateral(heights)
    change = sign_changes(values, direction=-1)
    if change.size == 0:
        raise NoEquilibriumError(
            "the adiabatic lateral stiffness does not change sign above h_min "
            f"= {h_min:.6g} R within the heights searched."
        )
    i = int(change[0])
    return refine_root(
        lambda h: float(lateral([h])[0]), float(heights[i]), float(heights[i + 1]), xtol=1e-15
    )
