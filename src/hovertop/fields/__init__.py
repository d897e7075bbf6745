"""Field sources.

Dimensionless sources (positions in R, fields in H0): :class:`CurrentLoop`,
:class:`PointDipole`. SI sources (metres, tesla; ``field_si``, ``gradient_si``,
``axial_derivatives_si``, and ``in_paper_units(scales)`` for the physics core):
:class:`CylinderMagnet` (disks, cylinders, rings), :class:`CuboidMagnet`, :class:`DipoleRing`,
:class:`CircularCoil`, :class:`MagpylibSource`, :class:`AxialProfile` (from an on-axis
profile or a fitted Hall-probe table). :class:`Superposition` and :class:`Tilted` combine
either family.
"""

from hovertop.fields.base import (
    AxialField,
    AxisymmetricSource,
    CylindricalField,
    FieldSource,
    near_axis_field,
)
from hovertop.fields.composite import (
    InPaperUnits,
    SIAxisymmetricSource,
    SIFieldSource,
    Superposition,
    Tilted,
)
from hovertop.fields.dipole import PointDipole
from hovertop.fields.loop import CurrentLoop
from hovertop.fields.magnets import (
    MU_0,
    CircularCoil,
    CuboidMagnet,
    CylinderMagnet,
    DipoleRing,
    MagpylibSource,
)
from hovertop.fields.profile import AxialEstimate, AxialProfile, ProfileFit, fit_axial_profile

__all__ = [
    "MU_0",
    "AxialEstimate",
    "AxialField",
    "AxialProfile",
    "AxisymmetricSource",
    "CircularCoil",
    "CuboidMagnet",
    "CurrentLoop",
    "CylinderMagnet",
    "CylindricalField",
    "DipoleRing",
    "FieldSource",
    "InPaperUnits",
    "MagpylibSource",
    "PointDipole",
    "ProfileFit",
    "SIAxisymmetricSource",
    "SIFieldSource",
    "Superposition",
    "Tilted",
    "fit_axial_profile",
    "near_axis_field",
]
