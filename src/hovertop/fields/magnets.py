"""Real bases: magnetised cylinders, disks and rings, plates, dipole rings, coils.

Each base exists as one source of the paper-units family (:class:`MagnetizedCylinder`,
:class:`MagnetizedCuboid`, :class:`DipoleCircle`; a coil is a
:class:`~hovertop.fields.loop.CurrentLoop`): lengths in R, polarisation and fields in H0 = B0,
with ``field``, ``gradient`` (closed form), ``field_and_gradient`` and the on-axis derivatives
``axial_derivatives`` to any order (closed form). The kernels and these classes are the only
implementation.

Users describe a base by its **SI spec** (:class:`CylinderMagnet`, :class:`CuboidMagnet`,
:class:`DipoleRing`, :class:`CircularCoil`): dimensions in metres, polarisation J = mu0 M in
tesla (for a permanent magnet, its remanence B_r), current in amperes, on the z axis.
``spec.in_paper_units(scales)`` converts it into the family (every number through
:class:`hovertop.units.Scales`); its ``field_si`` (B in T at points in m), ``gradient_si``
(T/m), ``field_and_gradient_si`` and ``axial_derivatives_si`` (T/m^k) are the shared SI edge of
:mod:`hovertop.fields.edge`, that source evaluated in :data:`hovertop.units.SI_UNITS`.
:class:`MagpylibSource` wraps a magpylib object (SI only; :class:`InPaperUnits` converts it).

B, not H, is returned everywhere, inside the magnets too; outside them B = mu0 H, and the
energy of the top is -mu . B with mu in A m^2.

The kernels (the module-level functions) work in a canonical frame, in dimensionless variables: the
magnet is centred on the origin with its axis along z, lengths are in units of its radius (a
cylinder) or in any common unit (a cuboid), and the field is in units of J.

Accuracy (measured in ``tests/test_magnets.py``): fields agree with magpylib 6.3 to <= 4e-13
relative within 1.5 source sizes, inside the magnets too; on-axis derivatives of orders 0..12
agree with Cauchy's integral formula to ~1e-14 of their natural scale; closed-form gradients
agree with Richardson differences of the field to the differences' own accuracy (<= 5e-10
relative, set by the field's rounding divided by the step, see ``_numdiff``) and are exactly
symmetric and traceless. Far away
the closed forms subtract nearly equal face and corner terms and lose digits like
eps (r/size)^3 (about 1e-10 at 100 sizes), as magpylib's do. Points on a magnet's edges or
lateral surface, or on a coil's wire, give non-finite values.
"""

from __future__ import annotations

import importlib
import math
from dataclasses import dataclass
from types import ModuleType
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.constants import mu_0
from scipy.special import ellipe, ellipk

from hovertop._validation import (
    FloatArray,
    require_nonnegative,
    require_points,
    require_positive,
    require_real,
)
from hovertop.errors import HovertopError, InvalidParameterError
from hovertop.fields import _numdiff
from hovertop.fields.base import (
    AxialKernelMethods,
    CylindricalField,
    cartesian_field,
    cartesian_gradient,
)
from hovertop.fields.base import near_axis_field as _near_axis_field
from hovertop.fields.dipole import dipole_sum
from hovertop.fields.edge import InPaperUnits, _SIAxialMethods
from hovertop.fields.loop import CurrentLoop, coil_cylindrical_field, loop_axial_derivatives
from hovertop.units import Quantity, Scales

__all__ = [
    "MU_0",
    "CircularCoil",
    "CuboidMagnet",
    "CylinderMagnet",
    "DipoleCircle",
    "DipoleRing",
    "MagnetizedCuboid",
    "MagnetizedCylinder",
    "MagpylibSource",
    "coil_cylindrical_field",
    "cuboid_axial_derivatives",
    "cuboid_field_and_gradient",
    "cylinder_axial_derivatives",
    "cylinder_cylindrical_field",
    "inverse_power_derivatives",
]

#: Vacuum permeability mu0, T m/A (scipy.constants.mu_0).
MU_0: float = mu_0

# Near the axis the cylinder kernel sums the on-axis series (near_axis_field) instead of the
# elliptic forms, which lose digits like eps/m^2 there (m = 4 rho/p -> 0, K and E nearly
# cancel). With d the distance from the axis point to the magnet's lateral surface, the switch
# is at rho = _SERIES_RADIUS_NEAR d (series through order _SERIES_ORDER_NEAR, truncation
# 0.05^14 ~ 6e-19) while the point is within _SERIES_FAR_DISTANCE radii of a face, and at
# rho = _SERIES_RADIUS d (order _SERIES_ORDER, truncation 0.15^22 ~ 1e-18) further out, where
# m would otherwise become small: the elliptic forms keep m >~ 0.04, an error <~ 2e-13
# relative, within 10 radii (measured at the switch: <= 2e-12 at 10 radii above the magnet).
_SERIES_RADIUS_NEAR = 0.05
_SERIES_ORDER_NEAR = 13
_SERIES_FAR_DISTANCE = 4.0
_SERIES_RADIUS = 0.15
_SERIES_ORDER = 21

# Bulirsch's cel iteration stops when the arithmetic-geometric means agree to this relative
# tolerance; the convergence is quadratic, so the result is then correct to ~tol^2 < eps.
_CEL_TOL = 1e-9
_CEL_MAX_ITER = 60


def _magpylib() -> ModuleType:
    """magpylib, imported on first use (it is needed only by ``to_magpylib``)."""
    try:
        return importlib.import_module("magpylib")
    except ModuleNotFoundError as exc:
        raise HovertopError(
            "to_magpylib needs magpylib, which hovertop does not install by itself: "
            "pip install magpylib (or pip install '.[test]')."
        ) from exc


def _require_count(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise InvalidParameterError(f"{name} must be an integer >= 1; got {value!r}.")
    return int(value)


def _require_below(name: str, value: float, bound_name: str, bound: float, unit: str) -> None:
    if value >= bound:
        raise InvalidParameterError(
            f"{name} must be < {bound_name} = {bound:g} (units of {unit}): the hole must lie "
            f"inside the magnet; got {value!r}."
        )


# --------------------------------------------------------------------------------------------
# On-axis kernels: derivatives of (u^2 + c^2)^(-alpha) by a three-term recursion
# --------------------------------------------------------------------------------------------


def inverse_power_derivatives(u: FloatArray, c: float, alpha: float, order: int) -> FloatArray:
    """``d^k/du^k (u^2 + c^2)^(-alpha)`` for ``k = 0..order`` (any length unit).

    Parameters
    ----------
    u : ndarray, shape (n,)
        Abscissae.
    c : float
        Offset (> 0), same unit as ``u``.
    alpha : float
        Exponent (> 0).
    order : int
        Highest derivative.

    Returns
    -------
    ndarray, shape (order + 1, n)

    Notes
    -----
    Differentiating ``(u^2 + c^2) f' + 2 alpha u f = 0`` n times gives

    .. math:: (u^2 + c^2) f^{(n+1)} = -(2n + 2\\alpha) u f^{(n)} - n (n - 1 + 2\\alpha) f^{(n-1)}.

    For alpha = 1/2 this is the Legendre recursion, ``f^(k) = (-1)^k k! P_k(u/r) / r^(k+1)``
    with ``r^2 = u^2 + c^2``; for alpha = 3/2 it is the loop's (:func:`loop_axial_derivatives`).
    These are the Gegenbauer recursions, stable in the forward direction (the tests check
    orders up to 12 against Cauchy's integral formula to ~1e-13).
    """
    u = np.asarray(u, dtype=np.float64)
    s = u * u + c * c
    out = np.empty((order + 1, u.size))
    out[0] = s**-alpha
    previous = np.zeros_like(u)
    for n in range(order):
        out[n + 1] = -((2 * n + 2 * alpha) * u * out[n] + n * (n - 1 + 2 * alpha) * previous) / s
        previous = out[n]
    return out


def cylinder_axial_derivatives(z: ArrayLike, half_height: float, order: int = 2) -> FloatArray:
    """On-axis B_z of a unit cylinder magnet and its z-derivatives.

    Parameters
    ----------
    z : array_like, shape (n,)
        Height above the magnet's centre, units of its radius.
    half_height : float
        Half the thickness, units of the radius (> 0).
    order : int
        Highest derivative.

    Returns
    -------
    ndarray, shape (order + 1, n)
        ``d^k B_z/dz^k`` in units of J / radius^k, inside the magnet too (B, not H).

    Notes
    -----
    With ``f(u) = u / sqrt(1 + u^2)`` and ``u_b = z + h``, ``u_t = z - h`` the distances to
    the bottom and top faces,

    .. math:: B_z = \\frac{J}{2}\\left[f(u_b) - f(u_t)\\right], \\qquad
        B_z^{(n)} = \\frac{J}{2}\\left[L^{(n-1)}(u_b) - L^{(n-1)}(u_t)\\right],

    where ``L(u) = f'(u) = (1 + u^2)^(-3/2)`` is the on-axis profile of the unit loop (a
    cylinder is a stack of loops: ``dB_z/dz`` is the difference of the loop fields of its two
    rims). ``k = 0`` is evaluated as ``2 h (u_b + u_t) / (s_b s_t (u_b s_t + u_t s_b))``
    (``s = sqrt(1 + u^2)``) outside the magnet, which avoids the subtraction of nearly equal
    terms far away.
    """
    zz = np.atleast_1d(np.asarray(z, dtype=np.float64)).ravel()
    h = float(half_height)
    ub, ut = zz + h, zz - h
    sb, st = np.sqrt(1.0 + ub * ub), np.sqrt(1.0 + ut * ut)
    out = np.empty((order + 1, zz.size))
    outside = ub * ut > 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        stable = 2.0 * h * (ub + ut) / (sb * st * (ub * st + ut * sb))
    out[0] = 0.5 * np.where(outside, stable, ub / sb - ut / st)
    if order >= 1:
        out[1:] = 0.5 * (
            loop_axial_derivatives(ub, order - 1) - loop_axial_derivatives(ut, order - 1)
        )
    return out


def cuboid_axial_derivatives(
    z: ArrayLike, half_sides: tuple[float, float, float], order: int = 2
) -> FloatArray:
    """On-axis B_z of a z-magnetised cuboid (unit J) and its z-derivatives.

    Parameters
    ----------
    z : array_like, shape (n,)
        Height above the cuboid's centre (any length unit).
    half_sides : (float, float, float)
        Half side lengths ``(a, b, c)`` along x, y, z, same unit.
    order : int
        Highest derivative.

    Returns
    -------
    ndarray, shape (order + 1, n)
        ``d^k B_z/dz^k`` in units of J / length^k (B, also inside).

    Notes
    -----
    From the two charged faces (Yang 1990; Camacho 2013), with ``u_t = z - c``,
    ``u_b = z + c`` and ``theta(u) = atan2(a b, u sqrt(a^2 + b^2 + u^2))``,

    .. math:: B_z = \\frac{J}{\\pi}\\left[\\theta(u_t) - \\theta(u_b)\\right]

    (atan2 makes theta continuous through u = 0, so this is B inside the magnet as well). Its
    derivative is ``theta'(u) = -a b [1/(u^2 + a^2) + 1/(u^2 + b^2)] / sqrt(u^2 + a^2 + b^2)``,
    and the higher ones follow by Leibniz's rule from :func:`inverse_power_derivatives`.
    """
    zz = np.atleast_1d(np.asarray(z, dtype=np.float64)).ravel()
    a, b, c = (float(v) for v in half_sides)
    diag2 = a * a + b * b
    out = np.empty((order + 1, zz.size))
    ut, ub = zz - c, zz + c
    theta_t = np.arctan2(a * b, ut * np.sqrt(diag2 + ut * ut))
    theta_b = np.arctan2(a * b, ub * np.sqrt(diag2 + ub * ub))
    out[0] = (theta_t - theta_b) / np.pi
    if order >= 1:
        out[1:] = (
            _theta_derivatives(ut, a, b, order) - _theta_derivatives(ub, a, b, order)
        ) / np.pi
    return out


def _theta_derivatives(u: FloatArray, a: float, b: float, order: int) -> FloatArray:
    """``theta^(n)(u)`` for ``n = 1..order`` (see :func:`cuboid_axial_derivatives`)."""
    m = order - 1
    inv_a = inverse_power_derivatives(u, a, 1.0, m)
    inv_b = inverse_power_derivatives(u, b, 1.0, m)
    inv_r = inverse_power_derivatives(u, math.hypot(a, b), 0.5, m)
    out = np.zeros((order, u.size))
    for n in range(m + 1):  # theta^(n+1) = -ab d^n/du^n [(A_a + A_b) D]
        for k in range(n + 1):
            out[n] += math.comb(n, k) * (inv_a[k] + inv_b[k]) * inv_r[n - k]
    return -a * b * out


# --------------------------------------------------------------------------------------------
# Off-axis kernel of the cylinder: elliptic integrals (Derby & Olbert 2010) + on-axis series
# --------------------------------------------------------------------------------------------


def _cel(kc: FloatArray, p: FloatArray, c: FloatArray, s: FloatArray) -> FloatArray:
    """Bulirsch's general complete elliptic integral, vectorised (kc > 0, p >= 0).

    .. math:: \\mathrm{cel}(k_c, p, c, s) = \\int_0^{\\pi/2}
        \\frac{c\\cos^2\\varphi + s\\sin^2\\varphi}
        {(\\cos^2\\varphi + p\\sin^2\\varphi)\\sqrt{\\cos^2\\varphi + k_c^2\\sin^2\\varphi}}
        \\,d\\varphi

    Written by hand because scipy has no complete integral of the third kind; its Carlson
    ``elliprj`` gives the same through ``cel = c R_F(0, kc^2, 1) + (s - p c) R_J(0, kc^2, 1,
    p)/3`` (DLMF 19.25), but costs about four times as much as this iteration here.
    Algorithm: R. Bulirsch, Numer. Math. 13, 305 (1969), doi:10.1007/BF02165405.
    """
    kc = np.abs(kc)
    positive = p > 0.0
    pp = np.sqrt(np.where(positive, p, 1.0))
    ss = np.where(positive, s / pp, s)
    cc = np.array(c, dtype=np.float64, copy=True)
    if not np.all(positive):
        neg = ~positive
        f = kc[neg] ** 2
        q = (1.0 - f) * (s[neg] - c[neg] * p[neg])
        g = 1.0 - p[neg]
        f = f - p[neg]
        p_neg = np.sqrt(f / g)
        c_neg = (c[neg] - s[neg]) / g
        pp[neg] = p_neg
        cc[neg] = c_neg
        ss[neg] = -q / (g * g * p_neg) + c_neg * p_neg
    em = np.ones_like(kc)
    qc = kc.copy()
    kk = kc.copy()
    for _ in range(_CEL_MAX_ITER):
        g = kk / pp
        cc, ss = cc + ss / pp, 2.0 * (ss + cc * g)
        pp = pp + g
        g = em
        em = em + qc
        if np.all(np.abs(g - qc) <= g * _CEL_TOL):
            break
        qc = 2.0 * np.sqrt(kk)
        kk = qc * em
    return (0.5 * np.pi) * (ss + cc * em) / (em * (em + pp))


def cylinder_cylindrical_field(
    rho: FloatArray, z: FloatArray, half_height: float, with_gradient: bool = True
) -> CylindricalField:
    """Field (and first derivatives) of a unit cylinder magnet at (rho, z).

    Parameters
    ----------
    rho, z : ndarray, shape (n,)
        Cylindrical coordinates relative to the magnet's centre, units of its radius.
    half_height : float
        Half the thickness, units of the radius.
    with_gradient : bool
        If False the derivative arrays are left as zeros (field only, faster).

    Returns
    -------
    CylindricalField
        B in units of J, derivatives in J per radius (``H_*`` names are the base module's;
        here they hold B, inside the magnet too).

    Notes
    -----
    The magnet is the solenoid sheet of current density M on its lateral surface, a stack of
    loops. Following Derby & Olbert, Am. J. Phys. 78, 229 (2010), doi:10.1119/1.3256157,
    with ``zeta_b = z + h``, ``zeta_t = z - h``, ``p = (1 + rho)^2 + zeta^2``,
    ``q = (1 - rho)^2 + zeta^2``, ``m = 4 rho / p``, ``k_c = sqrt(q/p)`` and
    ``gamma = (1 - rho)/(1 + rho)``,

    .. math::
        B_\\rho = \\frac{1}{\\pi}\\sum_\\pm \\pm\\frac{(m - 2) K(m) + 2 E(m)}{m\\sqrt{p}},\\qquad
        B_z = \\frac{1}{\\pi (1 + \\rho)}\\sum_\\pm \\pm
            \\frac{\\zeta\\,\\mathrm{cel}(k_c, \\gamma^2, 1, \\gamma)}{\\sqrt{p}},

    (+ for the bottom face, - for the top; ``(m - 2) K + 2 E = m cel(k_c, 1, 1, -1)``). The
    gradient needs no third-kind integral: ``dB/dz`` is the difference of the fields of the
    two rim loops (``dB_z/dz = [L_z(zeta_b) - L_z(zeta_t)]/2``, the same for B_rho), and
    ``dB_z/drho = dB_rho/dz`` (curl B = 0), ``dB_rho/drho = -dB_z/dz - B_rho/rho``
    (div B = 0). Near the axis (``rho < 0.05 d`` within 4 radii of the faces, ``rho < 0.15 d``
    further out; d the distance from the axis point to the lateral surface) the on-axis series
    of :func:`cylinder_axial_derivatives` (through order 13, or 21) is used instead.
    """
    rho = np.asarray(rho, dtype=np.float64)
    z = np.asarray(z, dtype=np.float64)
    h = float(half_height)
    beyond = np.maximum(np.abs(z) - h, 0.0)
    d = np.sqrt(1.0 + beyond * beyond)
    near = rho < _SERIES_RADIUS_NEAR * d
    far = (beyond > _SERIES_FAR_DISTANCE) & (rho < _SERIES_RADIUS * d) & ~near
    names = ("H_rho", "H_z", "dH_rho_drho", "dH_rho_dz", "dH_z_drho", "dH_z_dz", "H_rho_over_rho")
    fields = {name: np.zeros(rho.size) for name in names}
    for mask, order in ((near, _SERIES_ORDER_NEAR), (far, _SERIES_ORDER)):
        if np.any(mask):
            series = _near_axis_field(rho[mask], cylinder_axial_derivatives(z[mask], h, order))
            for name, array in fields.items():
                array[mask] = getattr(series, name)
    elliptic = ~(near | far)
    if np.any(elliptic):
        for name, values in _cylinder_elliptic(
            rho[elliptic], z[elliptic], h, with_gradient
        ).items():
            fields[name][elliptic] = values
    return CylindricalField(**fields)


def _cylinder_elliptic(
    rho: FloatArray, z: FloatArray, h: float, with_gradient: bool
) -> dict[str, FloatArray]:
    """Elliptic-integral field of the unit cylinder (off the axis); see the caller's notes."""
    one_p = 1.0 + rho
    one_m = 1.0 - rho
    gamma = one_m / one_p
    gamma2 = gamma * gamma
    ones = np.ones_like(rho)
    B_rho = np.zeros_like(rho)
    B_z = np.zeros_like(rho)
    dBz_dz = np.zeros_like(rho)
    dBrho_dz = np.zeros_like(rho)
    rho2 = rho * rho
    with np.errstate(divide="ignore", invalid="ignore"):
        for zeta, sign in ((z + h, 1.0), (z - h, -1.0)):
            zeta2 = zeta * zeta
            p = one_p * one_p + zeta2
            q = one_m * one_m + zeta2
            m = 4.0 * rho / p
            K = ellipk(m)
            E = ellipe(m)
            sqrt_p = np.sqrt(p)
            B_rho += sign * ((m - 2.0) * K + 2.0 * E) / (m * sqrt_p)
            B_z += sign * zeta * _cel(np.sqrt(q / p), gamma2, ones, gamma) / sqrt_p
            if with_gradient:
                # fields of the unit loop at this rim (loop.py's elliptic forms, centre field 1)
                dBz_dz += sign * (K + (1.0 - rho2 - zeta2) * E / q) / sqrt_p
                dBrho_dz += sign * zeta * (-K + (1.0 + rho2 + zeta2) * E / q) / (rho * sqrt_p)
        B_rho /= np.pi
        B_z /= np.pi * one_p
        B_rho_over_rho = B_rho / rho
        dBz_dz /= 2.0 * np.pi
        dBrho_dz /= 2.0 * np.pi
    zeros = np.zeros_like(rho)
    return {
        "H_rho": B_rho,
        "H_z": B_z,
        "dH_rho_drho": -dBz_dz - B_rho_over_rho if with_gradient else zeros,
        "dH_rho_dz": dBrho_dz,
        "dH_z_drho": dBrho_dz,
        "dH_z_dz": dBz_dz,
        "H_rho_over_rho": B_rho_over_rho,
    }


# --------------------------------------------------------------------------------------------
# Off-axis kernel of the cuboid: charged faces in closed form (Yang 1990; Camacho 2013)
# --------------------------------------------------------------------------------------------


def _log_pair(
    v_hi: FloatArray, v_lo: FloatArray, r_hi: FloatArray, r_lo: FloatArray, s2: FloatArray
) -> FloatArray:
    """``ln(v_hi + r_hi) - ln(v_lo + r_lo)`` with ``r^2 = v^2 + s2``, without cancellation.

    ``v + r`` loses digits when v < 0 and |v| >> s; then ``v + r = s2 / (r - v)`` is used.
    """
    direct = np.log((v_hi + r_hi) / (v_lo + r_lo))  # both v >= 0
    negative = np.log((r_lo - v_lo) / (r_hi - v_hi))  # both v <= 0
    mixed = np.log((v_hi + r_hi) * (r_lo - v_lo) / s2)  # v_hi > 0 > v_lo (singular on edges)
    return np.where(v_lo >= 0.0, direct, np.where(v_hi <= 0.0, negative, mixed))


def _dlog_pair(
    w: FloatArray,
    v_hi: FloatArray,
    v_lo: FloatArray,
    r_hi: FloatArray,
    r_lo: FloatArray,
    s2: FloatArray,
) -> FloatArray:
    """``d/dw [ln(v_hi + r_hi) - ln(v_lo + r_lo)]`` where ``s2 = w^2 + (other)^2``."""
    direct = w * (1.0 / (r_hi * (v_hi + r_hi)) - 1.0 / (r_lo * (v_lo + r_lo)))
    negative = w * (1.0 / (r_lo * (r_lo - v_lo)) - 1.0 / (r_hi * (r_hi - v_hi)))
    mixed = w * (1.0 / (r_hi * (v_hi + r_hi)) - 2.0 / s2 + 1.0 / (r_lo * (r_lo - v_lo)))
    return np.where(v_lo >= 0.0, direct, np.where(v_hi <= 0.0, negative, mixed))


def cuboid_field_and_gradient(
    points: FloatArray, half_sides: tuple[float, float, float], with_gradient: bool = True
) -> tuple[FloatArray, FloatArray]:
    """B and ``dB_i/dx_j`` of a cuboid centred on the origin, magnetised along z (unit J).

    Parameters
    ----------
    points : ndarray, shape (n, 3)
        Observer positions relative to the centre (any length unit).
    half_sides : (float, float, float)
        Half side lengths (a, b, c) along x, y, z, same unit.
    with_gradient : bool
        If False the gradient is returned as zeros (field only, faster).

    Returns
    -------
    B : ndarray, shape (n, 3)
        Units of J (B, also inside the magnet).
    G : ndarray, shape (n, 3, 3)
        ``G[k, i, j] = dB_i/dx_j``, units of J per length unit.

    Notes
    -----
    The magnet's field is that of the surface charges +-M on its top and bottom faces
    (B = mu0 H outside, B = mu0 (H + M) inside). For a face at height ``z_f`` with charge
    sign ``sigma``, ``X in {x + a, x - a}``, ``Y in {y + b, y - b}``, ``Z = z - z_f`` and
    ``R = sqrt(X^2 + Y^2 + Z^2)``, the double difference ``[[F]]`` over the four corners
    (signs ``s_X s_Y``, + for ``x + a``) gives

    .. math::
        B_x = -\\frac{\\sigma J}{4\\pi}[[\\ln(Y + R)]],\\quad
        B_y = -\\frac{\\sigma J}{4\\pi}[[\\ln(X + R)]],\\quad
        B_z = \\frac{\\sigma J}{4\\pi}[[\\operatorname{atan2}(XY, ZR)]].

    atan2 (rather than atan) adds exactly J inside the magnet, so B_z is B there too. The
    gradient is the derivative of the same terms: ``dB_x/dx = -[[X/(R (Y + R))]]``,
    ``dB_x/dy = -[[1/R]]``, ``dB_x/dz = -[[Z/(R (Y + R))]]`` and likewise for B_y; the rest
    follows from symmetry (curl B = 0) and ``tr G = 0``. ``ln(Y + R)`` and ``1/(Y + R)`` are
    evaluated as ``ln(s^2) - ln(R - Y)`` where ``Y < 0`` (``s^2 = X^2 + Z^2``), with the
    ``ln(s^2)`` of the two corners cancelled exactly, so points on the extensions of the edges
    stay accurate (magpylib reflects the observer into one octant for the same purpose).
    """
    pts = np.asarray(points, dtype=np.float64)
    a, b, c = (float(v) for v in half_sides)
    x, y, z = pts[:, 0], pts[:, 1], pts[:, 2]
    X = (x + a, x - a)
    Y = (y + b, y - b)
    sgn = (1.0, -1.0)
    n = pts.shape[0]
    B = np.zeros((n, 3))
    G = np.zeros((n, 3, 3))
    with np.errstate(divide="ignore", invalid="ignore"):
        for z_face, sigma in ((c, 1.0), (-c, -1.0)):
            Z = z - z_face
            Z2 = Z * Z
            X2 = (X[0] * X[0], X[1] * X[1])
            Y2 = (Y[0] * Y[0], Y[1] * Y[1])
            R = [[np.sqrt(X2[i] + Y2[j] + Z2) for j in range(2)] for i in range(2)]
            bz = np.zeros(n)
            for i in range(2):
                for j in range(2):
                    bz += sgn[i] * sgn[j] * np.arctan2(X[i] * Y[j], Z * R[i][j])
            bx = np.zeros(n)
            by = np.zeros(n)
            for i in range(2):  # pairs over Y at fixed X[i]
                bx -= sgn[i] * _log_pair(Y[0], Y[1], R[i][0], R[i][1], X2[i] + Z2)
            for j in range(2):  # pairs over X at fixed Y[j]
                by -= sgn[j] * _log_pair(X[0], X[1], R[0][j], R[1][j], Y2[j] + Z2)
            B[:, 0] += sigma * bx
            B[:, 1] += sigma * by
            B[:, 2] += sigma * bz
            if not with_gradient:
                continue
            gxx = np.zeros(n)
            gxz = np.zeros(n)
            gyy = np.zeros(n)
            gyz = np.zeros(n)
            gxy = np.zeros(n)
            for i in range(2):
                s2 = X2[i] + Z2
                gxx -= sgn[i] * _dlog_pair(X[i], Y[0], Y[1], R[i][0], R[i][1], s2)
                gxz -= sgn[i] * _dlog_pair(Z, Y[0], Y[1], R[i][0], R[i][1], s2)
            for j in range(2):
                s2 = Y2[j] + Z2
                gyy -= sgn[j] * _dlog_pair(Y[j], X[0], X[1], R[0][j], R[1][j], s2)
                gyz -= sgn[j] * _dlog_pair(Z, X[0], X[1], R[0][j], R[1][j], s2)
            for i in range(2):
                for j in range(2):
                    gxy -= sgn[i] * sgn[j] / R[i][j]
            G[:, 0, 0] += sigma * gxx
            G[:, 1, 1] += sigma * gyy
            G[:, 0, 1] += sigma * gxy
            G[:, 0, 2] += sigma * gxz
            G[:, 1, 2] += sigma * gyz
    B /= 4.0 * np.pi
    G /= 4.0 * np.pi
    G[:, 1, 0] = G[:, 0, 1]
    G[:, 2, 0] = G[:, 0, 2]
    G[:, 2, 1] = G[:, 1, 2]
    G[:, 2, 2] = -(G[:, 0, 0] + G[:, 1, 1])
    return B, G


# --------------------------------------------------------------------------------------------
# Shared helpers of the axisymmetric kernels
# --------------------------------------------------------------------------------------------


def _combine(terms: list[tuple[CylindricalField, float, float]]) -> CylindricalField:
    """Linear combination of cylindrical fields: sum of (field * f_scale, derivatives * g_scale)."""
    names = ("H_rho", "H_z")
    dnames = ("dH_rho_drho", "dH_rho_dz", "dH_z_drho", "dH_z_dz", "H_rho_over_rho")
    values: dict[str, FloatArray] = {}
    for name in names:
        values[name] = sum(
            (getattr(t, name) * f for t, f, _ in terms[1:]),
            getattr(terms[0][0], name) * terms[0][1],
        )
    for name in dnames:
        values[name] = sum(
            (getattr(t, name) * g for t, _, g in terms[1:]),
            getattr(terms[0][0], name) * terms[0][2],
        )
    return CylindricalField(**values)


def _axisymmetric_outputs(
    pts: FloatArray, cyl: CylindricalField, want_field: bool, want_gradient: bool
) -> tuple[FloatArray, FloatArray]:
    empty = np.empty((0,))
    B = cartesian_field(pts, cyl) if want_field else empty
    G = cartesian_gradient(pts, cyl) if want_gradient else empty
    return B, G


# --------------------------------------------------------------------------------------------
# Sources in the paper's units (the one family): lengths in R, fields in H0 = B0
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, kw_only=True)
class MagnetizedCylinder(AxialKernelMethods):
    """Uniformly, axially magnetised cylinder, disk or ring on the z axis, in the paper's units.

    Parameters
    ----------
    radius : float
        Outer radius a, units of R (> 0).
    thickness : float
        Thickness along z, units of R (> 0).
    polarization : float
        Polarisation J = mu0 M along +z, units of H0 (negative: magnetised down, the paper's
        sign convention above the base).
    inner_radius : float
        Radius of a central hole through the whole thickness, units of R (0 <= b < a).
    z_center : float
        Height of the magnet's centre, units of R.

    Notes
    -----
    The paper-units source of :class:`CylinderMagnet` (``in_paper_units``). A ring is the outer
    cylinder minus the inner one. Kernels: :func:`cylinder_cylindrical_field` off the axis,
    :func:`cylinder_axial_derivatives` on it. The field is B/B0 everywhere, inside the magnet
    too; outside it is the paper's H in units of H0.
    """

    radius: float
    thickness: float
    polarization: float
    inner_radius: float = 0.0
    z_center: float = 0.0

    def __post_init__(self) -> None:
        a = require_positive("radius", self.radius, "R")
        object.__setattr__(self, "radius", a)
        object.__setattr__(self, "thickness", require_positive("thickness", self.thickness, "R"))
        object.__setattr__(
            self, "polarization", require_real("polarization", self.polarization, "H0")
        )
        b = require_nonnegative("inner_radius", self.inner_radius, "R")
        _require_below("inner_radius", b, "radius", a, "R")
        object.__setattr__(self, "inner_radius", b)
        object.__setattr__(self, "z_center", require_real("z_center", self.z_center, "R"))

    def _radii(self) -> list[tuple[float, float]]:
        """(radius, sign) of the cylinders whose sum this is."""
        radii = [(self.radius, 1.0)]
        if self.inner_radius > 0.0:
            radii.append((self.inner_radius, -1.0))
        return radii

    def _evaluate(
        self, pts: FloatArray, want_field: bool, want_gradient: bool
    ) -> tuple[FloatArray, FloatArray]:
        rho = np.hypot(pts[:, 0], pts[:, 1])
        z = pts[:, 2] - self.z_center
        J = self.polarization
        terms = []
        for radius, sign in self._radii():
            unit = cylinder_cylindrical_field(
                rho / radius, z / radius, 0.5 * self.thickness / radius, want_gradient
            )
            terms.append((unit, sign * J, sign * J / radius))
        return _axisymmetric_outputs(pts, _combine(terms), want_field, want_gradient)

    def _axial(self, z: FloatArray, order: int) -> FloatArray:
        u = z - self.z_center
        out = np.zeros((order + 1, u.size))
        k = np.arange(order + 1)
        for radius, sign in self._radii():
            unit = cylinder_axial_derivatives(u / radius, 0.5 * self.thickness / radius, order)
            out += unit * (sign * self.polarization / radius**k)[:, np.newaxis]
        return out


@dataclass(frozen=True, slots=True, kw_only=True)
class MagnetizedCuboid(AxialKernelMethods):
    """Plate (cuboid) magnetised along z on the z axis, optional hole, in the paper's units.

    Parameters
    ----------
    length, width, thickness : float
        Sides along x, y, z, units of R (> 0).
    polarization : float
        Polarisation J along +z, units of H0.
    z_center : float
        Height of the plate's centre, units of R.
    hole_radius : float
        Radius of a central circular hole, units of R (0: none).
    hole_length, hole_width : float
        Sides of a central rectangular hole, units of R (both 0: none). At most one hole.

    Notes
    -----
    The paper-units source of :class:`CuboidMagnet` (see its notes: the plate is not
    axisymmetric; ``axial_derivatives`` are exact on the axis and describe its azimuthal
    average). Kernels: :func:`cuboid_field_and_gradient`, :func:`cuboid_axial_derivatives`.
    """

    length: float
    width: float
    thickness: float
    polarization: float
    z_center: float = 0.0
    hole_radius: float = 0.0
    hole_length: float = 0.0
    hole_width: float = 0.0

    def __post_init__(self) -> None:
        for name in ("length", "width", "thickness"):
            object.__setattr__(self, name, require_positive(name, getattr(self, name), "R"))
        object.__setattr__(
            self, "polarization", require_real("polarization", self.polarization, "H0")
        )
        object.__setattr__(self, "z_center", require_real("z_center", self.z_center, "R"))
        for name in ("hole_radius", "hole_length", "hole_width"):
            object.__setattr__(self, name, require_nonnegative(name, getattr(self, name), "R"))
        _require_below(
            "hole_radius",
            self.hole_radius,
            "min(length, width)/2",
            0.5 * min(self.length, self.width),
            "R",
        )
        _require_below("hole_length", self.hole_length, "length", self.length, "R")
        _require_below("hole_width", self.hole_width, "width", self.width, "R")
        if (self.hole_length > 0.0) != (self.hole_width > 0.0) or (
            self.hole_radius > 0.0 and self.hole_length > 0.0
        ):
            raise InvalidParameterError(
                "a plate has at most one hole: hole_radius, or hole_length and hole_width "
                f"both > 0 (units of R); got {self.hole_radius!r}, {self.hole_length!r} and "
                f"{self.hole_width!r}."
            )

    @property
    def _half(self) -> tuple[float, float, float]:
        return (0.5 * self.length, 0.5 * self.width, 0.5 * self.thickness)

    @property
    def _hole_half(self) -> tuple[float, float, float]:
        return (0.5 * self.hole_length, 0.5 * self.hole_width, 0.5 * self.thickness)

    def _hole_cylinder(self) -> MagnetizedCylinder | None:
        if self.hole_radius == 0.0:
            return None
        return MagnetizedCylinder(
            radius=self.hole_radius,
            thickness=self.thickness,
            polarization=-self.polarization,
            z_center=self.z_center,
        )

    def _evaluate(
        self, pts: FloatArray, want_field: bool, want_gradient: bool
    ) -> tuple[FloatArray, FloatArray]:
        local = pts - np.array([0.0, 0.0, self.z_center])
        J = self.polarization
        B, G = cuboid_field_and_gradient(local, self._half, want_gradient)
        if self.hole_length > 0.0:
            b, g = cuboid_field_and_gradient(local, self._hole_half, want_gradient)
            B, G = B - b, G - g
        B, G = B * J, G * J
        cylinder = self._hole_cylinder()
        if cylinder is not None:
            b, g = cylinder._evaluate(pts, True, want_gradient)
            B = B + b
            if want_gradient:
                G = G + g
        return B, G

    def _axial(self, z: FloatArray, order: int) -> FloatArray:
        u = z - self.z_center
        out = cuboid_axial_derivatives(u, self._half, order)
        if self.hole_length > 0.0:
            out = out - cuboid_axial_derivatives(u, self._hole_half, order)
        out = out * self.polarization
        cylinder = self._hole_cylinder()
        if cylinder is not None:
            out = out + cylinder._axial(z, order)
        return out


@dataclass(frozen=True, slots=True, kw_only=True)
class DipoleCircle(AxialKernelMethods):
    """N vertical point dipoles evenly spaced on a horizontal circle, in the paper's units.

    Parameters
    ----------
    count : int
        Number of dipoles N (>= 1).
    radius : float
        Radius of the circle, units of R (> 0).
    moment : float
        Moment of each dipole along +z, units of H0 R^3 (as :class:`PointDipole`).
    z0 : float
        Height of the circle's plane, units of R.
    phase_rad : float
        Azimuth of the first dipole, rad.

    Notes
    -----
    The paper-units source of :class:`DipoleRing` (see its notes). Kernel:
    :func:`~hovertop.fields.dipole.dipole_sum`; on the axis
    ``H_z = N m/(4 pi) d^2/du^2 (u^2 + a^2)^(-1/2)``, ``u = z - z0``.
    """

    count: int
    radius: float
    moment: float
    z0: float = 0.0
    phase_rad: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "count", _require_count("count", self.count))
        object.__setattr__(self, "radius", require_positive("radius", self.radius, "R"))
        object.__setattr__(self, "moment", require_real("moment", self.moment, "H0 R^3"))
        object.__setattr__(self, "z0", require_real("z0", self.z0, "R"))
        object.__setattr__(self, "phase_rad", require_real("phase_rad", self.phase_rad, "rad"))

    @property
    def positions(self) -> FloatArray:
        """Dipole positions, shape (N, 3), units of R."""
        phi = self.phase_rad + 2.0 * np.pi * np.arange(self.count) / self.count
        a = self.radius
        return np.stack([a * np.cos(phi), a * np.sin(phi), np.full(self.count, self.z0)], axis=-1)

    def _evaluate(
        self, pts: FloatArray, want_field: bool, want_gradient: bool
    ) -> tuple[FloatArray, FloatArray]:
        return dipole_sum(pts, self.positions, self.moment, want_field, want_gradient)

    def _axial(self, z: FloatArray, order: int) -> FloatArray:
        D = inverse_power_derivatives(z - self.z0, self.radius, 0.5, order + 2)
        return self.count * self.moment / (4.0 * np.pi) * D[2:]


# --------------------------------------------------------------------------------------------
# SI specs (metres, tesla): each converts into the family above at the edge
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, kw_only=True)
class CylinderMagnet(_SIAxialMethods):
    """Uniformly, axially magnetised cylinder, disk or ring magnet on the z axis.

    Parameters
    ----------
    radius_m : float
        Outer radius a, m (> 0).
    thickness_m : float
        Thickness t along z, m (> 0). A thin disk is ``t << a``.
    polarization_T : float
        Polarisation J = mu0 M along +z, T (for a permanent magnet its remanence B_r; negative
        for a magnet pointing down, as the paper's base: then B_z < 0 above it).
    inner_radius_m : float
        Radius b of a central hole through the whole thickness, m (0 <= b < a); a ring magnet.
    z_center_m : float
        Height of the magnet's geometric centre, m (the top face is at ``z_top_m``).

    Notes
    -----
    A ring is the outer cylinder minus the inner one, both with polarisation J. The kernel
    is :func:`cylinder_cylindrical_field` (closed form off the axis, series near it) and
    :func:`cylinder_axial_derivatives` on the axis, which is B_z(z) =
    (J/2)[(z - z_bot)/sqrt((z - z_bot)^2 + a^2) - (z - z_top)/sqrt((z - z_top)^2 + a^2)]
    minus the same with b. In the thin limit the disk is a current loop of current M t at its
    rim (the paper's "alternatively"); far away it is a dipole of moment J V / mu0.

    Examples
    --------
    >>> import numpy as np
    >>> ring = CylinderMagnet(radius_m=0.05, thickness_m=0.02, polarization_T=-0.38,
    ...                       inner_radius_m=0.02, z_center_m=-0.01)
    >>> with np.printoptions(precision=4):
    ...     print(ring.axial_derivatives_si([0.03], 2)[:, 0])  # B (T), B' (T/m), B'' (T/m^2)
    [-1.8275e-02 -8.2348e-02  6.3965e+01]
    """

    radius_m: float
    thickness_m: float
    polarization_T: float
    inner_radius_m: float = 0.0
    z_center_m: float = 0.0

    def __post_init__(self) -> None:
        a = require_positive("radius_m", self.radius_m, "m")
        object.__setattr__(self, "radius_m", a)
        object.__setattr__(
            self, "thickness_m", require_positive("thickness_m", self.thickness_m, "m")
        )
        object.__setattr__(
            self, "polarization_T", require_real("polarization_T", self.polarization_T, "T")
        )
        b = require_nonnegative("inner_radius_m", self.inner_radius_m, "m")
        _require_below("inner_radius_m", b, "radius_m", a, "m")
        object.__setattr__(self, "inner_radius_m", b)
        object.__setattr__(self, "z_center_m", require_real("z_center_m", self.z_center_m, "m"))

    @property
    def z_top_m(self) -> float:
        """Height of the top face, m."""
        return self.z_center_m + 0.5 * self.thickness_m

    @property
    def z_bottom_m(self) -> float:
        """Height of the bottom face, m."""
        return self.z_center_m - 0.5 * self.thickness_m

    @property
    def magnetization_A_per_m(self) -> float:
        """M = J / mu0, A/m."""
        return self.polarization_T / MU_0

    @property
    def volume_m3(self) -> float:
        """pi (a^2 - b^2) t, m^3."""
        return math.pi * (self.radius_m**2 - self.inner_radius_m**2) * self.thickness_m

    @property
    def dipole_moment_Am2(self) -> float:
        """Moment along z, M V = J V / mu0, A m^2 (the far field's dipole)."""
        return self.polarization_T * self.volume_m3 / MU_0

    @property
    def size_m(self) -> float:
        """Largest dimension, m (sets finite-difference steps)."""
        return max(2.0 * self.radius_m, self.thickness_m)

    def _to_paper(self, scales: Scales) -> MagnetizedCylinder:
        L = Quantity.LENGTH
        return MagnetizedCylinder(
            radius=scales.from_si(L, self.radius_m),
            thickness=scales.from_si(L, self.thickness_m),
            polarization=scales.from_si(Quantity.FIELD, self.polarization_T),
            inner_radius=scales.from_si(L, self.inner_radius_m),
            z_center=scales.from_si(L, self.z_center_m),
        )

    def to_magpylib(self) -> Any:
        """The same magnet as a magpylib object (Cylinder, or CylinderSegment for a ring)."""
        magpy = _magpylib()

        polarization = (0.0, 0.0, self.polarization_T)
        position = (0.0, 0.0, self.z_center_m)
        if self.inner_radius_m == 0.0:
            return magpy.magnet.Cylinder(
                dimension=(2.0 * self.radius_m, self.thickness_m),
                polarization=polarization,
                position=position,
            )
        return magpy.magnet.CylinderSegment(
            dimension=(self.inner_radius_m, self.radius_m, self.thickness_m, 0.0, 360.0),
            polarization=polarization,
            position=position,
        )


@dataclass(frozen=True, slots=True, kw_only=True)
class CuboidMagnet(_SIAxialMethods):
    """Rectangular plate (cuboid) magnetised along z, centred on the z axis; optional hole.

    Parameters
    ----------
    length_m, width_m : float
        Side lengths along x and y, m (> 0). The Levitron's base is a square plate.
    thickness_m : float
        Thickness along z, m (> 0).
    polarization_T : float
        Polarisation J along +z, T (negative: magnetised down).
    z_center_m : float
        Height of the plate's centre, m.
    hole_radius_m : float
        Radius of a central circular hole through the plate, m (0: none; < half the shorter
        side).
    hole_length_m, hole_width_m : float
        Sides of a central rectangular hole, m (both 0: none; both > 0 and smaller than the
        plate's sides). A plate has at most one hole.

    Notes
    -----
    The plate has no axial symmetry. Its ``axial_derivatives_si`` are the exact on-axis
    derivatives of B_z; they equal those of the plate's *axisymmetric part*, the azimuthal
    average ``<B>(rho, z) = (1/2pi) \\oint B dphi`` (in cylindrical components), which is a
    source-free axisymmetric field with the same B_z on the axis. The near-axis series and
    every on-axis analysis built on it (Eq. 2, the adiabatic and secular analyses) therefore
    describe ``<B>``. The rest of the field is made of harmonics ``cos(m phi)`` with m a
    multiple of 4 for a square plate and of 2 for a rectangle: the m = 2 part, ``B ~ (x, -y)``
    near the axis, makes ``dB_x/dx != dB_y/dy`` on the axis of a rectangle (an anisotropic
    lateral stiffness the axisymmetric analysis misses), whereas m = 4 only enters at third
    order in the distance from the axis, beyond what the linearisation uses. The full answer
    comes from ``gradient_si`` (exact) in the numerical linearisation.
    """

    length_m: float
    width_m: float
    thickness_m: float
    polarization_T: float
    z_center_m: float = 0.0
    hole_radius_m: float = 0.0
    hole_length_m: float = 0.0
    hole_width_m: float = 0.0

    def __post_init__(self) -> None:
        L = require_positive("length_m", self.length_m, "m")
        W = require_positive("width_m", self.width_m, "m")
        object.__setattr__(self, "length_m", L)
        object.__setattr__(self, "width_m", W)
        object.__setattr__(
            self, "thickness_m", require_positive("thickness_m", self.thickness_m, "m")
        )
        object.__setattr__(
            self, "polarization_T", require_real("polarization_T", self.polarization_T, "T")
        )
        object.__setattr__(self, "z_center_m", require_real("z_center_m", self.z_center_m, "m"))
        r = require_nonnegative("hole_radius_m", self.hole_radius_m, "m")
        _require_below("hole_radius_m", r, "min(length_m, width_m)/2", 0.5 * min(L, W), "m")
        hl = require_nonnegative("hole_length_m", self.hole_length_m, "m")
        hw = require_nonnegative("hole_width_m", self.hole_width_m, "m")
        if (hl > 0.0) != (hw > 0.0):
            raise InvalidParameterError(
                "hole_length_m and hole_width_m must both be > 0 (a rectangular hole) or both "
                f"be 0 (none); got {hl!r} and {hw!r}."
            )
        _require_below("hole_length_m", hl, "length_m", L, "m")
        _require_below("hole_width_m", hw, "width_m", W, "m")
        if r > 0.0 and hl > 0.0:
            raise InvalidParameterError(
                "hole_radius_m must be 0 when a rectangular hole (hole_length_m, hole_width_m) "
                f"is given: a plate has at most one hole; got {r!r}."
            )
        object.__setattr__(self, "hole_radius_m", r)
        object.__setattr__(self, "hole_length_m", hl)
        object.__setattr__(self, "hole_width_m", hw)

    @property
    def z_top_m(self) -> float:
        """Height of the top face, m."""
        return self.z_center_m + 0.5 * self.thickness_m

    @property
    def volume_m3(self) -> float:
        """Volume without the hole, m^3."""
        area = self.length_m * self.width_m
        area -= math.pi * self.hole_radius_m**2 + self.hole_length_m * self.hole_width_m
        return area * self.thickness_m

    @property
    def dipole_moment_Am2(self) -> float:
        """Moment along z, J V / mu0, A m^2."""
        return self.polarization_T * self.volume_m3 / MU_0

    @property
    def size_m(self) -> float:
        """Largest dimension, m."""
        return max(self.length_m, self.width_m, self.thickness_m)

    def _to_paper(self, scales: Scales) -> MagnetizedCuboid:
        L = Quantity.LENGTH
        return MagnetizedCuboid(
            length=scales.from_si(L, self.length_m),
            width=scales.from_si(L, self.width_m),
            thickness=scales.from_si(L, self.thickness_m),
            polarization=scales.from_si(Quantity.FIELD, self.polarization_T),
            z_center=scales.from_si(L, self.z_center_m),
            hole_radius=scales.from_si(L, self.hole_radius_m),
            hole_length=scales.from_si(L, self.hole_length_m),
            hole_width=scales.from_si(L, self.hole_width_m),
        )

    def to_magpylib(self) -> Any:
        """The same plate as a magpylib Cuboid (a Collection with the hole, if any)."""
        magpy = _magpylib()

        position = (0.0, 0.0, self.z_center_m)
        plate = magpy.magnet.Cuboid(
            dimension=(self.length_m, self.width_m, self.thickness_m),
            polarization=(0.0, 0.0, self.polarization_T),
            position=position,
        )
        if self.hole_radius_m > 0.0:
            hole = magpy.magnet.Cylinder(
                dimension=(2.0 * self.hole_radius_m, self.thickness_m),
                polarization=(0.0, 0.0, -self.polarization_T),
                position=position,
            )
            return magpy.Collection(plate, hole)
        if self.hole_length_m > 0.0:
            hole = magpy.magnet.Cuboid(
                dimension=(self.hole_length_m, self.hole_width_m, self.thickness_m),
                polarization=(0.0, 0.0, -self.polarization_T),
                position=position,
            )
            return magpy.Collection(plate, hole)
        return plate


@dataclass(frozen=True, slots=True, kw_only=True)
class DipoleRing(_SIAxialMethods):
    """N vertical point dipoles evenly spaced on a horizontal circle (Gans, Jones & Washizu).

    Parameters
    ----------
    count : int
        Number of dipoles N (>= 1).
    radius_m : float
        Radius of the circle, m (> 0).
    moment_Am2 : float
        Moment of each dipole along +z, A m^2.
    z_m : float
        Height of the circle's plane, m.
    phase_rad : float
        Azimuth of the first dipole, rad; the others follow at steps of 2 pi / N.

    Notes
    -----
    The field is the sum of dipole fields, ``B = mu0/(4 pi) [3 (m.r) r / r^5 - m / r^3]``,
    and the gradient is its closed-form derivative. On the axis every dipole contributes the
    same, so the ring and its continuous limit (total moment N m spread uniformly on the
    circle) have the same

    .. math:: B_z(z) = \\frac{\\mu_0 N m}{4\\pi}\\,\\frac{2u^2 - a^2}{(u^2 + a^2)^{5/2}},
        \\qquad u = z - z_m,

    which is ``mu0 N m/(4 pi) d^2/du^2 (u^2 + a^2)^(-1/2)``; ``axial_derivatives_si`` gives its
    derivatives by the Legendre recursion. Off the axis the ring differs from its continuous
    limit by harmonics ``cos(k N phi)``, of order (rho/a)^N: for N >= 4 the linearisation about
    the axis equals that of the continuous ring, for N <= 3 it does not (use ``gradient_si``).

    References
    ----------
    R. F. Gans, T. B. Jones and M. Washizu, "Dynamics of the Levitron", J. Phys. D: Appl.
    Phys. 31, 671 (1998), as cited by the project issue for this base model; the citation
    (title, DOI) and the paper's own base geometry are not yet checked against the source.
    """

    count: int
    radius_m: float
    moment_Am2: float
    z_m: float = 0.0
    phase_rad: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "count", _require_count("count", self.count))
        object.__setattr__(self, "radius_m", require_positive("radius_m", self.radius_m, "m"))
        object.__setattr__(self, "moment_Am2", require_real("moment_Am2", self.moment_Am2, "A m^2"))
        object.__setattr__(self, "z_m", require_real("z_m", self.z_m, "m"))
        object.__setattr__(self, "phase_rad", require_real("phase_rad", self.phase_rad, "rad"))

    @property
    def positions_m(self) -> FloatArray:
        """Dipole positions, shape (N, 3), m."""
        phi = self.phase_rad + 2.0 * np.pi * np.arange(self.count) / self.count
        a = self.radius_m
        return np.stack([a * np.cos(phi), a * np.sin(phi), np.full(self.count, self.z_m)], axis=-1)

    @property
    def dipole_moment_Am2(self) -> float:
        """Total moment N m along z, A m^2."""
        return self.count * self.moment_Am2

    @property
    def size_m(self) -> float:
        """Diameter of the ring, m."""
        return 2.0 * self.radius_m

    def _to_paper(self, scales: Scales) -> DipoleCircle:
        L = Quantity.LENGTH
        return DipoleCircle(
            count=self.count,
            radius=scales.from_si(L, self.radius_m),
            moment=scales.from_si(Quantity.SOURCE_DIPOLE, MU_0 * self.moment_Am2),
            z0=scales.from_si(L, self.z_m),
            phase_rad=self.phase_rad,
        )

    def to_magpylib(self) -> Any:
        """The same ring as a magpylib Collection of ``misc.Dipole`` objects."""
        magpy = _magpylib()

        return magpy.Collection(
            *(
                magpy.misc.Dipole(moment=(0.0, 0.0, self.moment_Am2), position=tuple(p))
                for p in self.positions_m
            )
        )


@dataclass(frozen=True, slots=True, kw_only=True)
class CircularCoil(_SIAxialMethods):
    """Horizontal circular coil (the paper's current loop) in SI units.

    Parameters
    ----------
    radius_m : float
        Radius a, m (> 0).
    current_A : float
        Current, A (non-zero; positive: counter-clockwise seen from +z, field along +z at the
        centre).
    turns : int
        Number of turns N (>= 1), all at the same radius and height.
    z_m : float
        Height of the coil's plane, m.

    Notes
    -----
    Its source in the paper's units is the paper's loop (:class:`CurrentLoop`, Eq. 18 on the
    axis, kernel :func:`coil_cylindrical_field`) with radius a/R, centre field
    ``B(0) = mu0 N I / (2 a)`` over B0 and plane z_m/R. With
    ``Scales(length_m=a, field_T=|B(0)|, ...)`` this is ``CurrentLoop(radius=1,
    center_field=sign(I))``.
    """

    radius_m: float
    current_A: float
    turns: int = 1
    z_m: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "radius_m", require_positive("radius_m", self.radius_m, "m"))
        current = require_real("current_A", self.current_A, "A")
        if current == 0.0:
            raise InvalidParameterError(
                "current_A must be non-zero (units of A): a coil without current has no field; "
                "got 0.0."
            )
        object.__setattr__(self, "current_A", current)
        object.__setattr__(self, "turns", _require_count("turns", self.turns))
        object.__setattr__(self, "z_m", require_real("z_m", self.z_m, "m"))

    @property
    def center_field_T(self) -> float:
        """B_z at the coil's centre, mu0 N I / (2 a), T."""
        return MU_0 * self.turns * self.current_A / (2.0 * self.radius_m)

    @property
    def dipole_moment_Am2(self) -> float:
        """N I pi a^2, A m^2."""
        return self.turns * self.current_A * math.pi * self.radius_m**2

    @property
    def size_m(self) -> float:
        """Diameter, m."""
        return 2.0 * self.radius_m

    def _to_paper(self, scales: Scales) -> CurrentLoop:
        L = Quantity.LENGTH
        return CurrentLoop(
            radius=scales.from_si(L, self.radius_m),
            center_field=scales.from_si(Quantity.FIELD, self.center_field_T),
            z0=scales.from_si(L, self.z_m),
        )

    def to_magpylib(self) -> Any:
        """The same coil as a magpylib ``current.Circle`` (current N I)."""
        magpy = _magpylib()

        return magpy.current.Circle(
            diameter=2.0 * self.radius_m,
            current=self.turns * self.current_A,
            position=(0.0, 0.0, self.z_m),
        )


@dataclass(frozen=True, slots=True, eq=False)
class MagpylibSource:
    """Any magpylib source (or Collection) as an SI source; gradient by finite differences.

    Parameters
    ----------
    source : magpylib source object
        Anything with ``getB(observers)`` (metres in, tesla out): a magnet of any shape, a
        current, a Collection. It is held by reference: don't move it afterwards.
    size_m : float
        The source's characteristic size, m (> 0); the finite-difference step is
        ``1e-3 size_m``.

    Notes
    -----
    magpylib gives no gradients, so ``gradient_si`` uses Richardson-extrapolated central
    differences (:mod:`hovertop.fields._numdiff`, 3 levels, 18 field calls): about
    1e-10 |B|/size_m at distances above 0.1 ``size_m`` from the source (measured 4e-11
    relative against the closed-form cylinder), limited by the rounding of magpylib's field
    divided by the step; closer in, the truncation error grows like (h/d)^6. Use the
    closed-form classes where one fits.
    """

    source: Any
    size_m: float

    def __post_init__(self) -> None:
        if not callable(getattr(self.source, "getB", None)):
            raise InvalidParameterError(
                f"source must be a magpylib source with getB; got {type(self.source).__name__}."
            )
        object.__setattr__(self, "size_m", require_positive("size_m", self.size_m, "m"))

    def _field(self, pts: FloatArray) -> FloatArray:
        return np.asarray(self.source.getB(pts), dtype=np.float64).reshape(pts.shape[0], 3)

    def field_si(self, points_m: ArrayLike) -> FloatArray:
        """B (shape (n, 3), T) at ``points_m`` (shape (n, 3), m): magpylib's ``getB``."""
        return self._field(require_points("points_m", points_m, "m"))

    def gradient_si(self, points_m: ArrayLike) -> FloatArray:
        """``dB_i/dx_j`` (shape (n, 3, 3), T/m) by Richardson differences of ``getB``."""
        pts = require_points("points_m", points_m, "m")
        return _numdiff.gradient(self._field, pts, _numdiff.DEFAULT_RELATIVE_STEP * self.size_m)

    def field_and_gradient_si(self, points_m: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """``field_si`` and ``gradient_si`` together."""
        pts = require_points("points_m", points_m, "m")
        return self.field_si(pts), self.gradient_si(pts)

    def in_paper_units(self, scales: Scales) -> InPaperUnits:
        """This source in the paper's units of ``scales`` (its :class:`InPaperUnits` view:
        magpylib computes in SI only, so points and fields are converted at each call)."""
        return InPaperUnits(self, scales)
