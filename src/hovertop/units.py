"""The one place where SI and the paper's dimensionless units meet.

The physics core uses g = R = 1 (Gov, Shtrikman & Thomas, Sec. 3): lengths in R, times in
sqrt(R/g), frequencies in omega0 = sqrt(g/R), fields in H0 (here a flux density B0 in tesla, so
that mu B0 is an energy in joules with mu in A m^2), masses in m0 = mu B0/(g R) and moments of
inertia in m0 R^2. A :class:`Scales` object holds R, B0, mu and g and converts with a table of
factors; nothing else in hovertop multiplies by g or R.

Field sources follow the same rule: a real magnet is an SI spec (metres, tesla) whose
``in_paper_units(scales)`` builds the one family of sources in the paper's units, with every
length, field and source moment converted here (``from_si``); its own SI methods evaluate that
source in :data:`SI_UNITS` (R = 1 m, B0 = 1 T, where every factor is exactly 1) and convert the
result back with ``to_si`` and :meth:`Scales.axial_derivatives_to_si`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import overload

import numpy as np
from scipy import constants

from hovertop._validation import FloatArray, require_positive

#: Standard gravity g_n, m/s^2 (scipy.constants.g).
STANDARD_GRAVITY: float = constants.g

__all__ = [
    "SI_UNITS",
    "STANDARD_GRAVITY",
    "Quantity",
    "Scales",
    "rad_per_s_to_rpm",
    "rpm_to_rad_per_s",
]


class Quantity(Enum):
    """Kinds of quantity that :class:`Scales` converts, with their SI unit."""

    LENGTH = "m"
    TIME = "s"
    FREQUENCY = "rad/s"
    MASS = "kg"
    INERTIA = "kg m^2"
    MOMENT = "A m^2"
    FIELD = "T"
    FIELD_GRADIENT = "T/m"
    FIELD_CURVATURE = "T/m^2"
    FORCE = "N"
    ENERGY = "J"
    TORQUE = "N m"
    ANGULAR_MOMENTUM = "kg m^2/s"
    RATE = "1/s"
    #: a velocity: one paper unit is R omega0 = sqrt(g R) (length R per time unit sqrt(R/g)).
    SPEED = "m/s"
    #: mu0 m of a field source's dipole moment m (a base, not the top): one paper unit is
    #: B0 R^3 (the paper's dipole field is m (3 cos^2 - 1) / (4 pi r^3) in H0 = B0).
    SOURCE_DIPOLE = "T m^3"


@dataclass(frozen=True, slots=True, kw_only=True)
class Scales:
    """Unit system of the paper: g = R = 1, masses in m0 = mu B0/(g R).

    Parameters
    ----------
    length_m : float
        R, the length unit (the loop radius for the paper's base), metres.
    field_T : float
        B0, the field unit, tesla (|B| at the centre of the paper's loop).
    moment_Am2 : float
        mu, the top's magnetic moment, A m^2 (the moment unit).
    gravity_m_s2 : float
        g, m/s^2 (standard gravity by default).
    """

    length_m: float
    field_T: float
    moment_Am2: float
    gravity_m_s2: float = STANDARD_GRAVITY

    def __post_init__(self) -> None:
        require_positive("length_m", self.length_m, "m")
        require_positive("field_T", self.field_T, "T")
        require_positive("moment_Am2", self.moment_Am2, "A m^2")
        require_positive("gravity_m_s2", self.gravity_m_s2, "m/s^2")

    @property
    def omega0(self) -> float:
        """sqrt(g/R), the frequency unit, rad/s."""
        return math.sqrt(self.gravity_m_s2 / self.length_m)

    @property
    def mass_kg(self) -> float:
        """m0 = mu B0 / (g R), the mass unit, kg."""
        return self.moment_Am2 * self.field_T / (self.gravity_m_s2 * self.length_m)

    def factor(self, kind: Quantity) -> float:
        """SI value of one dimensionless unit of ``kind``."""
        R, B0, mu = self.length_m, self.field_T, self.moment_Am2
        m0, w0 = self.mass_kg, self.omega0
        table = {
            Quantity.LENGTH: R,
            Quantity.TIME: 1.0 / w0,
            Quantity.FREQUENCY: w0,
            Quantity.MASS: m0,
            Quantity.INERTIA: m0 * R * R,
            Quantity.MOMENT: mu,
            Quantity.FIELD: B0,
            Quantity.FIELD_GRADIENT: B0 / R,
            Quantity.FIELD_CURVATURE: B0 / (R * R),
            Quantity.FORCE: m0 * self.gravity_m_s2,
            Quantity.ENERGY: m0 * self.gravity_m_s2 * R,
            Quantity.TORQUE: m0 * self.gravity_m_s2 * R,
            Quantity.ANGULAR_MOMENTUM: m0 * R * R * w0,
            Quantity.RATE: w0,
            Quantity.SPEED: R * w0,
            Quantity.SOURCE_DIPOLE: B0 * R**3,
        }
        return table[kind]

    def spin_down_factor(self, exponent: float) -> float:
        """SI value (N m s^p) of one paper unit of k in the torque T = k |Omega|^p.

        The torque unit is m0 g R and the rate unit omega0, so one unit of k is
        m0 g R / omega0^p (``exponent`` = p > 0, e.g. 3/2 for the laminar boundary layer).
        """
        p = require_positive("exponent", exponent, "1")
        return self.factor(Quantity.TORQUE) / self.omega0**p

    @classmethod
    def from_mass_unit(cls, length_m: float, mass_unit_kg: float) -> Scales:
        """Scales with R = ``length_m`` (m) and m0 = ``mass_unit_kg`` (kg), g standard.

        Only the product mu B0 = m0 g R enters m0; this picks mu = 1 A m^2 and
        B0 = m0 g R / (1 A m^2) tesla (for a flight in the paper's units whose SI size is
        known only through R and the top's mass).
        """
        R = require_positive("length_m", length_m, "m")
        m0 = require_positive("mass_unit_kg", mass_unit_kg, "kg")
        return cls(length_m=R, field_T=m0 * STANDARD_GRAVITY * R, moment_Am2=1.0)

    @overload
    def to_si(self, kind: Quantity, value: float) -> float: ...
    @overload
    def to_si(self, kind: Quantity, value: FloatArray) -> FloatArray: ...
    def to_si(self, kind: Quantity, value: float | FloatArray) -> float | FloatArray:
        """Dimensionless ``value`` of ``kind`` in SI (unit ``kind.value``); a float or an array."""
        return value * self.factor(kind)

    @overload
    def from_si(self, kind: Quantity, value: float) -> float: ...
    @overload
    def from_si(self, kind: Quantity, value: FloatArray) -> FloatArray: ...
    def from_si(self, kind: Quantity, value: float | FloatArray) -> float | FloatArray:
        """SI ``value`` (unit ``kind.value``) of ``kind`` in the paper's units; float or array."""
        return value / self.factor(kind)

    def axial_derivatives_to_si(self, derivatives: FloatArray) -> FloatArray:
        """On-axis ``d^k H_z/dz^k`` (rows k = 0..K, units of H0/R^k) in T/m^k."""
        k = np.arange(derivatives.shape[0])
        unit = self.factor(Quantity.FIELD) / self.factor(Quantity.LENGTH) ** k
        return np.asarray(derivatives * unit[:, np.newaxis], dtype=np.float64)

    def axial_derivatives_from_si(self, derivatives: FloatArray) -> FloatArray:
        """On-axis ``d^k B_z/dz^k`` (rows k = 0..K, T/m^k) in units of H0/R^k."""
        k = np.arange(derivatives.shape[0])
        unit = self.factor(Quantity.FIELD) / self.factor(Quantity.LENGTH) ** k
        return np.asarray(derivatives / unit[:, np.newaxis], dtype=np.float64)


@overload
def rad_per_s_to_rpm(omega: float) -> float: ...
@overload
def rad_per_s_to_rpm(omega: FloatArray) -> FloatArray: ...
def rad_per_s_to_rpm(omega: float | FloatArray) -> float | FloatArray:
    """Angular speed in rad/s (a number or an array) to revolutions per minute."""
    return omega * 60.0 / (2.0 * math.pi)


def rpm_to_rad_per_s(rpm: float) -> float:
    """Revolutions per minute to rad/s."""
    return rpm * 2.0 * math.pi / 60.0


#: The SI unit system as a :class:`Scales`: R = 1 m, B0 = 1 T, mu = 1 A m^2 (every field-source
#: factor is exactly 1.0, so a paper-units source built in it computes SI values bit for bit).
SI_UNITS = Scales(length_m=1.0, field_T=1.0, moment_Am2=1.0)
