"""The circular current loop of the paper's Sec. 3, on and off its axis.

The kernel works in the loop's own frame: the loop lies in the plane z = 0, centred on the
origin, with radius 1; points are scaled by the loop radius and the field by its value at the
centre. On the axis the field and all its derivatives are closed forms (Eq. 18 and a recursion);
off the axis the field and gradient use the complete elliptic integrals K(m), E(m) of
``scipy.special`` (parameter m = k^2), and, close to the axis where the elliptic forms lose
digits to cancellation, the on-axis series of :func:`~hovertop.fields.base.near_axis_field`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike
from scipy.special import ellipe, ellipk

from hovertop._validation import (
    FloatArray,
    require_finite_array,
    require_points,
    require_positive,
    require_real,
)
from hovertop.errors import InvalidParameterError
from hovertop.fields.base import (
    AxialField,
    CylindricalField,
    cartesian_field,
    cartesian_gradient,
    near_axis_field,
)

__all__ = [
    "CurrentLoop",
    "coil_cylindrical_field",
    "loop_axial_derivatives",
    "loop_cylindrical_field",
]

# Points with rho < _SERIES_RADIUS * sqrt(1 + z^2) use the on-axis series (through rho^31).
# Its terms shrink like (rho / sqrt(1 + z^2))^2k, so the truncation error there is below
# 0.25^32 ~ 1e-19 relative. The elliptic forms lose digits where m = 4 rho / p is small
# (K and E nearly cancel): about eps/m^2, which this switch keeps below ~1e-12 within 100 R.
_SERIES_RADIUS = 0.25
_SERIES_ORDER = 31


def loop_axial_derivatives(z: ArrayLike, order: int = 2) -> FloatArray:
    """On-axis field of a unit loop and its z-derivatives, in units of the centre field.

    Parameters
    ----------
    z : array_like, shape (n,)
        Height above the loop plane, units of the loop radius.
    order : int
        Highest derivative returned (>= 0).

    Returns
    -------
    ndarray, shape (order + 1, n)
        ``f^(k)(z)`` for ``f(z) = (1 + z^2)^(-3/2)``, ``k = 0..order``.

    Notes
    -----
    ``k = 0, 1, 2`` reproduce the paper's Eq. (18) (with H = -H0 f). Higher orders come from
    the recursion obtained by differentiating ``(1 + z^2) f' + 3 z f = 0`` n times:

    .. math:: (1 + z^2) f^{(n+1)} = -(2n + 3) z f^{(n)} - n (n + 2) f^{(n-1)}.
    """
    zz = np.atleast_1d(np.asarray(z, dtype=np.float64))
    one_plus = 1.0 + zz * zz
    out = np.empty((order + 1, zz.size))
    out[0] = one_plus**-1.5
    previous = np.zeros_like(zz)
    for n in range(order):
        out[n + 1] = -((2 * n + 3) * zz * out[n] + n * (n + 2) * previous) / one_plus
        previous = out[n]
    return out


def loop_cylindrical_field(rho: FloatArray, z: FloatArray) -> CylindricalField:
    """Field and first derivatives of a unit loop (radius 1, centre field +1) at (rho, z).

    Parameters
    ----------
    rho, z : ndarray, shape (n,)
        Cylindrical coordinates in units of the loop radius (rho >= 0).

    Returns
    -------
    CylindricalField
        Components in units of the centre field and its derivatives per loop radius. Points on
        the wire itself (rho = 1, z = 0) give infinities.

    Notes
    -----
    With p = (1 + rho)^2 + z^2, q = (1 - rho)^2 + z^2, m = 4 rho / p and r^2 = rho^2 + z^2,
    the field of a loop with current I = 2 (centre field 1) is the classical

    .. math::
        H_z = \\frac{1}{\\pi\\sqrt{p}}\\left[K(m) + \\frac{1 - r^2}{q} E(m)\\right], \\quad
        H_\\rho = \\frac{z}{\\pi\\rho\\sqrt{p}}\\left[-K(m) + \\frac{1 + r^2}{q} E(m)\\right],

    and the derivatives follow by the chain rule with dK/dm = (E - (1 - m) K)/(2 m (1 - m)),
    dE/dm = (E - K)/(2 m). Near the axis the on-axis series is used instead (see module notes).
    Relative accuracy (measured against magpylib and a Biot-Savart sum): ~1e-14 within 10 loop
    radii, ~1e-12 at 100 and ~1e-10 at 500, degrading like (r/R)^2 further out.
    """
    rho = np.asarray(rho, dtype=np.float64)
    z = np.asarray(z, dtype=np.float64)
    n = rho.size
    series = rho < _SERIES_RADIUS * np.sqrt(1.0 + z * z)
    fields = {
        name: np.empty(n)
        for name in (
            "H_rho",
            "H_z",
            "dH_rho_drho",
            "dH_rho_dz",
            "dH_z_drho",
            "dH_z_dz",
            "H_rho_over_rho",
        )
    }
    if np.any(series):
        # terms shrink like x^2k with x = rho/sqrt(1+z^2): take enough for x^(2K) < 1e-17
        x_max = float(np.max(rho[series] / np.sqrt(1.0 + z[series] ** 2)))
        k_terms = _SERIES_ORDER // 2 + 1
        if x_max > 0.0:
            k_terms = min(k_terms, max(3, math.ceil(-17.0 / (2.0 * math.log10(x_max))) + 1))
        order = 2 * k_terms - 1
        near = near_axis_field(rho[series], loop_axial_derivatives(z[series], order))
        for name, array in fields.items():
            array[series] = getattr(near, name)
    far = ~series
    if np.any(far):
        for name, values in _elliptic_field(rho[far], z[far]).items():
            fields[name][far] = values
    return CylindricalField(**fields)


def _elliptic_field(rho: FloatArray, z: FloatArray) -> dict[str, FloatArray]:
    """Elliptic-integral field and chain-rule derivatives of the unit loop (off the axis)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        r2 = rho * rho + z * z
        p = (1.0 + rho) ** 2 + z * z
        q = (1.0 - rho) ** 2 + z * z
        m = 4.0 * rho / p
        K = ellipk(m)
        E = ellipe(m)
        dK = (E - (1.0 - m) * K) / (2.0 * m * (1.0 - m))
        dE = (E - K) / (2.0 * m)
        sqrt_p = np.sqrt(p)
        # partial derivatives of p, q, m and r^2 with respect to rho and z
        p_rho, p_z = 2.0 * (1.0 + rho), 2.0 * z
        q_rho, q_z = -2.0 * (1.0 - rho), 2.0 * z
        m_rho, m_z = 4.0 * (1.0 - rho * rho + z * z) / p**2, -8.0 * rho * z / p**2
        r2_rho, r2_z = 2.0 * rho, 2.0 * z

        # H_z = [K + (1 - r^2) E / q] / (pi sqrt(p)) = S / (pi sqrt(p))
        S = K + (1.0 - r2) * E / q

        def dS(m_x: FloatArray, q_x: FloatArray, r2_x: FloatArray) -> FloatArray:
            return dK * m_x - r2_x * E / q + (1.0 - r2) * (dE * m_x / q - E * q_x / q**2)

        S_rho = dS(m_rho, q_rho, r2_rho)
        S_z = dS(m_z, q_z, r2_z)
        H_z = S / (np.pi * sqrt_p)
        dHz_drho = (S_rho - 0.5 * S * p_rho / p) / (np.pi * sqrt_p)
        dHz_dz = (S_z - 0.5 * S * p_z / p) / (np.pi * sqrt_p)

        # H_rho = z T / (pi rho sqrt(p)), T = -K + (1 + r^2) E / q
        T = -K + (1.0 + r2) * E / q

        def dT(m_x: FloatArray, q_x: FloatArray, r2_x: FloatArray) -> FloatArray:
            return -dK * m_x + r2_x * E / q + (1.0 + r2) * (dE * m_x / q - E * q_x / q**2)

        T_rho = dT(m_rho, q_rho, r2_rho)
        T_z = dT(m_z, q_z, r2_z)
        H_rho_over_rho = z * T / (np.pi * rho * rho * sqrt_p)
        H_rho = H_rho_over_rho * rho
        dHrho_drho = z * (T_rho / rho - T / rho**2 - 0.5 * T * p_rho / (rho * p)) / (np.pi * sqrt_p)
        dHrho_dz = (T / rho + z * T_z / rho - 0.5 * z * T * p_z / (rho * p)) / (np.pi * sqrt_p)
    return {
        "H_rho": H_rho,
        "H_z": H_z,
        "dH_rho_drho": dHrho_drho,
        "dH_rho_dz": dHrho_dz,
        "dH_z_drho": dHz_drho,
        "dH_z_dz": dHz_dz,
        "H_rho_over_rho": H_rho_over_rho,
    }


# --------------------------------------------------------------------------------------------
# Off-axis kernel of the coil: loop.py's elliptic forms with a tighter series switch
# --------------------------------------------------------------------------------------------

# loop.py switches to the on-axis series at rho = 0.25 sqrt(1 + z^2) (through order 31), which
# covers most of the hover region and costs most of the time there. The elliptic forms lose
# about eps (1 + z^2) / (16 c^2) relative at rho = c sqrt(1 + z^2) (K and E cancel to second
# order in m ~ 4c/sqrt(1 + z^2)), measured <= 1e-13 for c = 0.05 and |z| <= 4 R, so there
# the switch is at c = 0.05 with the series through order 13 (truncation 0.05^14 ~ 6e-19);
# beyond |z| = 4 R loop.py's own switch keeps the elliptic error at ~eps (1 + z^2).
_COIL_NEAR_RADIUS = 0.05
_COIL_NEAR_ORDER = 13
_COIL_NEAR_HEIGHT = 4.0
_COIL_FAR_RADIUS = 0.25
_COIL_FAR_ORDER = 31


def coil_cylindrical_field(rho: FloatArray, z: FloatArray) -> CylindricalField:
    """Field and first derivatives of the unit loop (radius 1, centre field 1) at (rho, z).

    The same field as :func:`loop_cylindrical_field` (the paper's loop, Eq. 18 on the axis),
    with the series/elliptic switch moved closer to the axis within 4 radii of the loop's
    plane (see the constants above): about 4x faster in the hover region at the same
    accuracy, ~1e-13 relative within 10 radii. This is the kernel of :class:`CurrentLoop`
    (and so of every coil); :func:`loop_cylindrical_field` is its reference.
    """
    rho = np.asarray(rho, dtype=np.float64)
    z = np.asarray(z, dtype=np.float64)
    scale = np.sqrt(1.0 + z * z)
    near = rho < _COIL_NEAR_RADIUS * scale
    far = (np.abs(z) > _COIL_NEAR_HEIGHT) & (rho < _COIL_FAR_RADIUS * scale) & ~near
    names = ("H_rho", "H_z", "dH_rho_drho", "dH_rho_dz", "dH_z_drho", "dH_z_dz", "H_rho_over_rho")
    fields = {name: np.empty(rho.size) for name in names}
    for mask, order in ((near, _COIL_NEAR_ORDER), (far, _COIL_FAR_ORDER)):
        if np.any(mask):
            series = near_axis_field(rho[mask], loop_axial_derivatives(z[mask], order))
            for name, array in fields.items():
                array[mask] = getattr(series, name)
    elliptic = ~(near | far)
    if np.any(elliptic):
        for name, values in _elliptic_field(rho[elliptic], z[elliptic]).items():
            fields[name][elliptic] = values
    return CylindricalField(**fields)


@dataclass(frozen=True, slots=True)
class CurrentLoop:
    """Horizontal circular current loop (the paper's base, Sec. 3), centred on the z axis.

    Parameters
    ----------
    radius : float
        Loop radius, units of R (the paper's R = 1).
    center_field : float
        Axial field at the loop's centre, units of H0. The paper's loop has the field pointing
        down, ``center_field = -1`` (then H < 0 and H' > 0 above the loop, Eq. 18).
    z0 : float
        Height of the loop's plane, units of R (the paper's loop: 0). A coil of N turns is a
        loop of N times the centre field (``CircularCoil.in_paper_units``).

    Notes
    -----
    A vertically, uniformly magnetised thin disk of radius R has the same field outside its
    volume (the paper's "alternatively"), so this also models a thin magnetised base. The
    kernel is :func:`coil_cylindrical_field` (elliptic integrals, the on-axis series near the
    axis).
    """

    radius: float = 1.0
    center_field: float = -1.0
    z0: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius", require_positive("radius", self.radius, "R"))
        center = require_real("center_field", self.center_field, "H0")
        if center == 0.0:
            raise InvalidParameterError("center_field must be non-zero (units of H0); got 0.0.")
        object.__setattr__(self, "center_field", center)
        object.__setattr__(self, "z0", require_real("z0", self.z0, "R"))

    def axial_derivatives(self, heights: ArrayLike, order: int = 2) -> FloatArray:
        """On-axis ``d^k H_z/dz^k`` for ``k = 0..order`` (Eq. 18 for k <= 2).

        Parameters
        ----------
        heights : array_like, shape (n,)
            Heights, units of R (above the loop's plane when ``z0 = 0``).
        order : int
            Highest derivative (>= 0).

        Returns
        -------
        ndarray, shape (order + 1, n)
            Units of H0/R^k.
        """
        z = require_finite_array("heights", heights, "R")
        if isinstance(order, bool) or not isinstance(order, int | np.integer) or order < 0:
            raise InvalidParameterError(f"order must be an integer >= 0; got {order!r}.")
        u = (z.ravel() - self.z0) / self.radius
        derivs = loop_axial_derivatives(u, int(order))
        scale = self.center_field / self.radius ** np.arange(int(order) + 1)
        return derivs * scale[:, np.newaxis]

    def axial_field(self, height: float) -> AxialField:
        """H, H', H'' on the axis at ``height`` (units of R), as in the paper's Eq. (18)."""
        H, dH, d2H = self.axial_derivatives([require_real("height", height, "R")], 2)[:, 0]
        return AxialField(H=float(H), dH=float(dH), d2H=float(d2H))

    def _cylindrical(self, points: FloatArray) -> CylindricalField:
        a = self.radius
        unit = coil_cylindrical_field(
            np.hypot(points[:, 0], points[:, 1]) / a, (points[:, 2] - self.z0) / a
        )
        field_scale = self.center_field
        grad_scale = self.center_field / a
        return CylindricalField(
            H_rho=unit.H_rho * field_scale,
            H_z=unit.H_z * field_scale,
            dH_rho_drho=unit.dH_rho_drho * grad_scale,
            dH_rho_dz=unit.dH_rho_dz * grad_scale,
            dH_z_drho=unit.dH_z_drho * grad_scale,
            dH_z_dz=unit.dH_z_dz * grad_scale,
            H_rho_over_rho=unit.H_rho_over_rho * grad_scale,
        )

    def field(self, points: ArrayLike) -> FloatArray:
        """Field at Cartesian ``points`` (shape (n, 3), units of R); shape (n, 3), units of H0."""
        pts = require_points("points", points, "R")
        return cartesian_field(pts, self._cylindrical(pts))

    def gradient(self, points: ArrayLike) -> FloatArray:
        """Gradient ``dH_i/dx_j`` at ``points`` (n, 3); shape (n, 3, 3), units of H0/R."""
        pts = require_points("points", points, "R")
        return cartesian_gradient(pts, self._cylindrical(pts))

    def field_and_gradient(self, points: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Field (n, 3) and gradient (n, 3, 3) together, sharing one evaluation."""
        pts = require_points("points", points, "R")
        cyl = self._cylindrical(pts)
        return cartesian_field(pts, cyl), cartesian_gradient(pts, cyl)

    @property
    def dipole_moment(self) -> float:
        """Magnetic moment of the loop, m = I pi a^2 = 2 pi a^3 H(0), units of H0 R^3.

        The far field is that of this dipole (used as a limit test).
        """
        return 2.0 * np.pi * self.radius**3 * self.center_field
