"""Friction on the hovering top in the paper's units: the terms every model shares.

GST (Sec. 4) remark that with friction the hover is always unstable, even with translational
viscosity only. This module holds the *coefficients* of the friction terms, as a small frozen
value that travels with a :class:`~hovertop.dynamics.System`; the forces and torques they give
are written once, in the equations of motion. Where the coefficients come from (air density,
viscosity, the rotating-disk boundary layer) is :mod:`hovertop.air`, in SI, converted here
through :class:`~hovertop.units.Scales` only.

Units: times in sqrt(R/g), so rates in omega0 = sqrt(g/R); torques in m0 g R; angular
momenta in m0 R^2 omega0.
"""

from __future__ import annotations

from dataclasses import dataclass

from hovertop._validation import require_nonnegative, require_positive

__all__ = ["NO_DAMPING", "Damping"]


@dataclass(frozen=True, slots=True, kw_only=True)
class Damping:
    """Coefficients of the friction on the top, in the paper's units.

    The terms (written once, in the equations of motion) are

    - translational drag, a force ``F = -m * translational * v``;
    - tilt drag on the transverse angular velocity, a torque
      ``T = -I1 * tilt * omega_perp`` (omega_perp = omega - (omega . n) n);
    - spin-down about the axis, a torque
      ``T = -spin * |Omega_3|**spin_exponent * sign(Omega_3) * n``
      (Omega_3 = omega . n, the spin rate about the figure axis).

    Parameters
    ----------
    translational : float
        c_t / m, rate of the translational drag, units of omega0 = sqrt(g/R) (>= 0).
    tilt : float
        Tilt drag divided by I1, units of omega0 (>= 0).
    spin : float
        k of the spin-down torque k |Omega_3|^p, units of m0 g R / omega0^p (>= 0).
    spin_exponent : float
        p, 3/2 for the laminar rotating-disk boundary layer (von Karman), 1 for Stokes drag,
        about 1.8 for a turbulent boundary layer (> 0).
    """

    translational: float = 0.0
    tilt: float = 0.0
    spin: float = 0.0
    spin_exponent: float = 1.5

    def __post_init__(self) -> None:
        units = {"translational": "omega0", "tilt": "omega0", "spin": "m0 g R / omega0^p"}
        for name, unit in units.items():
            object.__setattr__(self, name, require_nonnegative(name, getattr(self, name), unit))
        object.__setattr__(
            self, "spin_exponent", require_positive("spin_exponent", self.spin_exponent, "1")
        )

    @property
    def is_zero(self) -> bool:
        """True when every friction term vanishes (the paper's conservative model)."""
        return self.translational == 0.0 and self.tilt == 0.0 and self.spin == 0.0


#: The paper's conservative model: no friction at all.
NO_DAMPING = Damping()
