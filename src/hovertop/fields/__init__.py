"""Field sources: one family in the paper's units, and SI specs that convert into it.

**The family** (positions in R, fields in H0 = B0; ``field``, ``gradient``,
``field_and_gradient``, and for axisymmetric ones ``axial_derivatives``, ``axial_field``):
:class:`CurrentLoop` (the paper's base, and every coil), :class:`PointDipole`,
:class:`MagnetizedCylinder` (disks, cylinders, rings), :class:`MagnetizedCuboid`,
:class:`DipoleCircle`, :class:`OnAxisProfile`, and their :class:`Superposition` and
:class:`Tilted`. The physics core (statics, linearisation, flights, compiled tables) takes these.

**SI specs** (metres, tesla; ``field_si``, ``gradient_si``, ``field_and_gradient_si``,
``axial_derivatives_si``, ``size_m``): :class:`CylinderMagnet`, :class:`CuboidMagnet`,
:class:`DipoleRing`, :class:`CircularCoil`, :class:`AxialProfile` (from an on-axis profile or
a fitted Hall-probe table), and :class:`Superposition`/:class:`Tilted` of them. Each one's
``in_paper_units(scales)`` is its source of the family, every number converted by
:class:`hovertop.units.Scales`; its SI methods are that source evaluated in
:data:`hovertop.units.SI_UNITS` (:mod:`hovertop.fields.edge`). :class:`MagpylibSource` (and any
source known only through ``field_si``) is seen in the paper's units by :class:`InPaperUnits`.
"""

from hovertop.fields.base import (
    AxialField,
    AxisymmetricSource,
    CylindricalField,
    FieldSource,
    near_axis_field,
)
from hovertop.fields.composite import Superposition, Tilted
from hovertop.fields.dipole import PointDipole
from hovertop.fields.edge import (
    InPaperUnits,
    SIAxisymmetricSource,
    SIFieldSource,
    to_paper_units,
)
from hovertop.fields.loop import CurrentLoop
from hovertop.fields.magnets import (
    MU_0,
    CircularCoil,
    CuboidMagnet,
    CylinderMagnet,
    DipoleCircle,
    DipoleRing,
    MagnetizedCuboid,
    MagnetizedCylinder,
    MagpylibSource,
)
from hovertop.fields.profile import (
    AxialEstimate,
    AxialProfile,
    OnAxisProfile,
    ProfileFit,
    fit_axial_profile,
)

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
    "DipoleCircle",
    "DipoleRing",
    "FieldSource",
    "InPaperUnits",
    "MagnetizedCuboid",
    "MagnetizedCylinder",
    "MagpylibSource",
    "OnAxisProfile",
    "PointDipole",
    "ProfileFit",
    "SIAxisymmetricSource",
    "SIFieldSource",
    "Superposition",
    "Tilted",
    "fit_axial_profile",
    "near_axis_field",
    "to_paper_units",
]
