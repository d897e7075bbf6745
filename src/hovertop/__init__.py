"""hovertop: physics of the hovering magnetic top (the Levitron).

Reference implementation of Gov, Shtrikman & Thomas, "On the Dynamical Stability of the Hovering
Magnetic Top". The physics core is dimensionless (g = R = 1): lengths in R, frequencies in
sqrt(g/R), masses in m0 = mu H0/(g R), fields in H0. SI conversions live in
:mod:`hovertop.units`.
"""

from hovertop.equilibrium import equilibrium_heights, equilibrium_mass, maximum_lift
from hovertop.errors import (
    ForceBalanceWarning,
    HovertopError,
    HovertopWarning,
    InvalidParameterError,
    NoEquilibriumError,
    VerticallyUnstableError,
)
from hovertop.fields import AxialField, CurrentLoop, PointDipole
from hovertop.stability import (
    Modes,
    Window,
    boundary_branches,
    homogeneous_minimum_spin,
    mode_frequencies,
    secular_coefficients,
    spin_of_frequency,
    spin_windows,
)
from hovertop.top import Top

__version__ = "0.1.0"

__all__ = [
    "AxialField",
    "CurrentLoop",
    "ForceBalanceWarning",
    "HovertopError",
    "HovertopWarning",
    "InvalidParameterError",
    "Modes",
    "NoEquilibriumError",
    "PointDipole",
    "Top",
    "VerticallyUnstableError",
    "Window",
    "__version__",
    "boundary_branches",
    "equilibrium_heights",
    "equilibrium_mass",
    "homogeneous_minimum_spin",
    "maximum_lift",
    "mode_frequencies",
    "secular_coefficients",
    "spin_of_frequency",
    "spin_windows",
]
