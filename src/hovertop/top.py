"""The symmetric magnetised top: mass, moment and principal moments of inertia (Sec. 2.1).

All quantities are dimensionless: lengths in units of R, masses in units of m0 = mu H0/(g R),
magnetic moment in units of mu (so the paper's top has ``moment = 1``), moments of inertia in
units of m0 R^2.
"""

from __future__ import annotations

from dataclasses import dataclass

from hovertop._validation import require_nonnegative, require_positive

__all__ = ["Top"]


@dataclass(frozen=True, slots=True, kw_only=True)
class Top:
    """Symmetric top with its magnetic moment along the symmetry axis.

    Parameters
    ----------
    mass : float
        Mass, units of m0 = mu H0/(g R).
    I1 : float
        Transverse (secondary) moment of inertia, units of m0 R^2. ``I1 = 0`` is the
        classical-spin limit of Simon et al. (allowed).
    I3 : float
        Moment of inertia about the symmetry axis, units of m0 R^2 (> 0).
    moment : float
        Magnetic moment, units of mu (the paper's unit, so 1 by default).
    """

    mass: float
    I1: float
    I3: float
    moment: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "mass", require_positive("mass", self.mass, "m0"))
        object.__setattr__(self, "I1", require_nonnegative("I1", self.I1, "m0 R^2"))
        object.__setattr__(self, "I3", require_positive("I3", self.I3, "m0 R^2"))
        object.__setattr__(self, "moment", require_positive("moment", self.moment, "mu"))

    @property
    def anisotropy(self) -> float:
        """I3/I1 (2 for a thin disk, > 1 disk-like, < 1 cigar-like); inf when I1 = 0."""
        return self.I3 / self.I1 if self.I1 > 0 else float("inf")

    @classmethod
    def disk(cls, *, mass: float, radius: float, moment: float = 1.0) -> Top:
        """Thin disk of radius ``a`` (the paper's top): I3 = m a^2/2, I1 = m a^2/4 (Sec. 3)."""
        m = require_positive("mass", mass, "m0")
        a = require_positive("radius", radius, "R")
        return cls(mass=m, I1=m * a * a / 4.0, I3=m * a * a / 2.0, moment=moment)

    @classmethod
    def ring(cls, *, mass: float, radius: float, moment: float = 1.0) -> Top:
        """Thin ring of radius ``a``: I3 = m a^2, I1 = m a^2/2."""
        m = require_positive("mass", mass, "m0")
        a = require_positive("radius", radius, "R")
        return cls(mass=m, I1=m * a * a / 2.0, I3=m * a * a, moment=moment)

    @classmethod
    def cylinder(cls, *, mass: float, radius: float, length: float, moment: float = 1.0) -> Top:
        """Solid cylinder of radius ``a`` and length ``L`` along the axis.

        I3 = m a^2/2 and I1 = m (a^2/4 + L^2/12): disk-like (I3/I1 > 1) for L < sqrt(3) a,
        cigar-like (I3/I1 < 1) for longer cylinders.
        """
        m = require_positive("mass", mass, "m0")
        a = require_positive("radius", radius, "R")
        length_ = require_positive("length", length, "R")
        return cls(
            mass=m, I1=m * (a * a / 4.0 + length_**2 / 12.0), I3=m * a * a / 2.0, moment=moment
        )

    @classmethod
    def classical_spin(cls, *, mass: float, I3: float, moment: float = 1.0) -> Top:
        """The I1 -> 0 limit (the classical spin of Simon et al.)."""
        return cls(mass=mass, I1=0.0, I3=I3, moment=moment)

    def with_mass(self, mass: float) -> Top:
        """The same shape (I1/m and I3/m kept) with another mass (units of m0)."""
        m = require_positive("mass", mass, "m0")
        ratio = m / self.mass
        return Top(mass=m, I1=self.I1 * ratio, I3=self.I3 * ratio, moment=self.moment)
