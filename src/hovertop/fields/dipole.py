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

__all__ = ["PointDipole", "dipole_sum"]

_ORIGIN = np.zeros((1, 3))


def dipole_sum(
    pts: FloatArray, positions: FloatArray, moment: float, want_field: bool, want_gradient: bool
) -> tuple[FloatArray, FloatArray]:
    """Field and gradient of equal vertical point dipoles (the kernel of every dipole source).

    Parameters
    ----------
    pts : ndarray, shape (n, 3)
        Observer points (any length unit L).
    positions : ndarray, shape (N, 3)
        The dipoles' positions, L.
    moment : float
        Each dipole's moment along +z, in field units times L^3 (H0 R^3 in the paper's units).
    want_field, want_gradient : bool
        Which outputs to compute (the other is returned as zeros).

    Returns
    -------
    H : ndarray, shape (n, 3)
        ``sum (3 (m.r) r / r^5 - m / r^3) / (4 pi)``, field units.
    G : ndarray, shape (n, 3, 3)
        ``G[k, i, j] = dH_i/dx_j`` (closed form), field units per L.
    """
    k = moment / (4.0 * np.pi)
    n = pts.shape[0]
    H = np.zeros((n, 3))
    G = np.zeros((n, 3, 3))
    eye = np.eye(3)
    ez = np.array([0.0, 0.0, 1.0])
    with np.errstate(divide="ignore", invalid="ignore"):
        for position in positions:
            r = pts - position
            r2 = np.einsum("ij,ij->i", r, r)
            inv_r2 = 1.0 / r2
            inv_r3 = inv_r2 / np.sqrt(r2)
            mr = r[:, 2]  # (m . r) / m for m along z
            if want_field:
                H += (3.0 * (mr * inv_r2)[:, None] * r - ez) * inv_r3[:, None]
            if want_gradient:
                # d/dx_j [3 (m.r) r_i / r^5 - m_i / r^3]
                inv_r5 = inv_r3 * inv_r2
                G += (
                    3.0
                    * inv_r5[:, None, None]
                    * (
                        ez[None, :, None] * r[:, None, :]
                        + r[:, :, None] * ez[None, None, :]
                        + mr[:, None, None] * eye
                        - 5.0 * (mr * inv_r2)[:, None, None] * r[:, :, None] * r[:, None, :]
                    )
                )
    return H * k, G * k


@dataclass(frozen=True, slots=True)
class PointDipole:
    """Magnetic point dipole at the origin pointing along z.

    Parameters
    ----------
    moment : float
        Dipole moment along +z, units of H0 R^3 (the H-field is ``(3 (m.r) r / r^2 - m) /
        (4 pi r^3)``; an SI dipole m in A m^2 is ``mu0 m / (B0 R^3)``, units.Quantity
        ``SOURCE_DIPOLE``).

    Notes
    -----
    The kernel is :func:`dipole_sum` (shared with ``DipoleCircle``).
    """

    moment: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "moment", require_real("moment", self.moment, "H0 R^3"))

    def field(self, points: ArrayLike) -> FloatArray:
        """Field at ``points`` (shape (n, 3), units of R); shape (n, 3), units of H0."""
        pts = require_points("points", points, "R")
        return dipole_sum(pts, _ORIGIN, self.moment, True, False)[0]

    def gradient(self, points: ArrayLike) -> FloatArray:
        """Gradient ``dH_i/dx_j`` at ``points``; shape (n, 3, 3), units of H0/R."""
        pts = require_points("points", points, "R")
        return dipole_sum(pts, _ORIGIN, self.moment, False, True)[1]

    def field_and_gradient(self, points: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Field (n, 3) and gradient (n, 3, 3) from one pass of the kernel."""
        pts = require_points("points", points, "R")
        return dipole_sum(pts, _ORIGIN, self.moment, True, True)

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
