"""Field sources (units: positions in R, fields in H0; see :mod:`hovertop.fields.base`)."""

from hovertop.fields.base import (
    AxialField,
    AxisymmetricSource,
    CylindricalField,
    FieldSource,
    near_axis_field,
)
from hovertop.fields.dipole import PointDipole
from hovertop.fields.loop import CurrentLoop

__all__ = [
    "AxialField",
    "AxisymmetricSource",
    "CurrentLoop",
    "CylindricalField",
    "FieldSource",
    "PointDipole",
    "near_axis_field",
]
