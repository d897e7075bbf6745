"""Point dipole: the far-field limit of every bounded source, used as an independent check."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from hovertop._validation import (
    FloatArray,
    require_finite_array,
    require_points,
    require_real,
)
from hovertop.errors import InvalidParameterError
from hovertop.fields.base import AxialField

__all__ = ["PointDipole"]


@dataclass(frozen=True, slots=True)
class PointDipole:
    """Magnetic point dipole at the origin pointing along z.

    Parameters
    ----------
    moment : float
        Dipole moment along +z, units of H0 R^3 (the H-field is ``(3 (m.r) r / r^2 - m) /
        (4 pi r^3)``).
    """

    moment: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "moment", require_real("moment", self.moment, "H0 R^3"))

    def field(self, points: ArrayLike) -> FloatArray:
        """Field at ``points`` (shape (n, 3), units of R); shape (n, 3), units of H0."""
        pts = require_points("points", points, "R")
        r2 = np.einsum("ij,ij->i", pts, pts)
        r = np.sqrt(r2)
        m_dot_r = self.moment * pts[:, 2]
        out = 3.0 * m_dot_r[:, None] * pts / r2[:, None]
        out[:, 2] -= self.moment
        return out / (4.0 * np.pi * r[:, None] ** 3)

    def gradient(self, points: ArrayLike) -> FloatArray:
        """Gradient ``dH_i/dx_j`` at ``points``; shape (n, 3, 3), units of H0/R."""
        pts = require_points("points", points, "R")
        r2 = np.einsum("ij,ij->i", pts, pts)
        mvec = np.array([0.0, 0.0, self.moment])
        m_dot_r = pts @ mvec
        eye = np.eye(3)
        # d/dx_j [3 (m.r) x_i / r^5 - m_i / r^3] / (4 pi)
        term = (
            3.0
            * (mvec[None, None, :] * pts[:, :, None] + m_dot_r[:, None, None] * eye)
            / r2[:, None, None] ** 2.5
            - 15.0
            * m_dot_r[:, None, None]
            * pts[:, :, None]
            * pts[:, None, :]
            / r2[:, None, None] ** 3.5
            + 3.0 * mvec[:, None][None] * pts[:, None, :] / r2[:, None, None] ** 2.5
        )
        return term / (4.0 * np.pi)

    def axial_derivatives(self, heights: ArrayLike, order: int = 2) -> FloatArray:
        """On-axis ``d^k H_z/dz^k``, k = 0..order, of ``H_z = m / (2 pi z^3)``.

        Returns shape (order + 1, n), units of H0/R^k.
        """
        z = require_finite_array("heights", heights, "R").ravel()
        if isinstance(order, bool) or not isinstance(order, int) or order < 0:
            raise InvalidParameterError(f"order must be an integer >= 0; got {order!r}.")
        if np.any(z == 0.0):
            raise InvalidParameterError(
                "heights must be non-zero (units of R): the dipole field is singular at the "
                "dipole; got 0.0."
            )
        out = np.empty((order + 1, z.size))
        coefficient = self.moment / (2.0 * np.pi)
        power = -3.0
        for k in range(order + 1):
            out[k] = coefficient * z**power
            coefficient *= power
            power -= 1.0
        return out

    def axial_field(self, height: float) -> AxialField:
        """H, H', H'' on the axis at ``height`` (units of R)."""
        H, dH, d2H = self.axial_derivatives([height], 2)[:, 0]
        return AxialField(H=float(H), dH=float(dH), d2H=float(d2H))
