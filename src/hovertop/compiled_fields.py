"""Compiled field sources as data: a float table of primitives and one numba kernel for it.

A field source is turned into a table (:func:`field_table`), one row per primitive, and the
compiled kernel :func:`field_gradient` sums the primitives' fields and gradients at a point.
The table is plain data, apart from any integrator: the fast flights of
:mod:`hovertop.fastpath`, the statics and the linearisation (:mod:`hovertop.linearize`) and
anyone else can evaluate it. Everything is in the paper's units (lengths in R, fields in H0,
gradients in H0/R), and the table is read from the one family of paper-units sources
(:mod:`hovertop.fields`): an SI spec is converted at the edge first
(``spec.in_paper_units(scales)``, every factor from :mod:`hovertop.units`); nothing here
converts units.

Primitives (column ``KIND`` of a row):

- ``LOOP``: a horizontal current loop, :class:`CurrentLoop` (the paper's base, Eq. 18; a
  ``CircularCoil`` in paper units);
- ``CYLINDER``: a uniformly, axially magnetised cylinder, :class:`MagnetizedCylinder` (closed
  form of Derby & Olbert off the axis, the on-axis series near it; a ``CylinderMagnet``); a
  ring magnet is the outer cylinder minus the inner;
- ``DIPOLE``: a point dipole along z at any position (a :class:`PointDipole`, or each dipole
  of a :class:`DipoleCircle`, a ``DipoleRing`` in paper units, which is therefore exact, not
  its axisymmetric limit);
- ``PROFILE``: any axisymmetric base through its on-axis profile: a Chebyshev expansion of
  H_z(z) on an interval with the near-axis series through a stated order
  (:class:`OnAxisProfile`, an ``AxialProfile`` in paper units, e.g. a fitted Hall-probe table;
  or :func:`profile_row` of any source with ``axial_derivatives``).

Superpositions are several rows. Tilted and non-axisymmetric sources (a cuboid plate, a
magpylib object) have no table: :func:`field_table` raises :class:`NotCompilableError`,
whose message names the reference path, and :func:`compiled_source` returns them unchanged.

Row layout (``ROW_WIDTH`` columns at least, zero padded):

======  ======================================================================================
column  meaning
======  ======================================================================================
0       kind code (``LOOP``, ``CYLINDER``, ``DIPOLE``, ``PROFILE``)
1       strength: loop centre field (H0); cylinder polarisation J/B0 (H0); dipole moment
        ``m / (4 pi)`` (H0 R^3); profile: unused (1)
2, 3    x0, y0 of the primitive's axis (dipole position), R
4       z0: loop plane, cylinder centre, dipole height, profile interval centre, R
5       a: loop or cylinder radius; profile: half width of the interval, R
6       cylinder: half thickness (R); profile: series order N (highest on-axis derivative of
        the near-axis series of H_z; the gradient uses N + 1)
7       profile: number n of Chebyshev coefficients per derivative
8..     profile: n coefficients of d^k H_z/dz^k in x = (z - z0)/a for k = 0..N + 1, already
        divided by a^k (so each block evaluates to H0/R^k)
======  ======================================================================================

References
----------
S. Gov, S. Shtrikman and H. Thomas, "On the Dynamical Stability of the Hovering Magnetic Top"
(Eq. 2, the near-axis expansion; Eq. 18, the loop).

J. Derby and S. Olbert, "Cylindrical magnets and ideal solenoids", Am. J. Phys. 78, 229
(2010), doi:10.1119/1.3256157 (the cylinder).

R. Bulirsch, "Numerical calculation of elliptic integrals and elliptic functions. III",
Numer. Math. 13, 305 (1969), doi:10.1007/BF02165405 (cel).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from dataclasses import field as dc_field
from typing import Any, TypeVar, cast

import numba
import numpy as np
import numpy.polynomial.chebyshev as cheb
from numpy.typing import ArrayLike

from hovertop._validation import FloatArray, require_points, require_positive, require_real
from hovertop.errors import InvalidParameterError
from hovertop.fields.base import AxialField
from hovertop.fields.composite import Superposition
from hovertop.fields.dipole import PointDipole
from hovertop.fields.edge import InPaperUnits
from hovertop.fields.loop import CurrentLoop
from hovertop.fields.magnets import DipoleCircle, MagnetizedCylinder
from hovertop.fields.profile import AxialProfile, OnAxisProfile

__all__ = [
    "CYLINDER",
    "DIPOLE",
    "LOOP",
    "PROFILE",
    "ROW_WIDTH",
    "CompiledSource",
    "NotCompilableError",
    "axial_many",
    "compiled_field",
    "compiled_source",
    "field_gradient",
    "field_many",
    "field_table",
    "is_compilable",
    "lift_many",
    "loop_table",
    "profile_row",
]

_F = TypeVar("_F", bound=Callable[..., Any])


def _jit(**options: Any) -> Callable[[_F], _F]:
    """``numba.njit`` with the signature of the decorated function kept for the type checker."""
    return cast(Callable[[_F], _F], numba.njit(**options))


class NotCompilableError(InvalidParameterError):
    """The source has no compiled form (tilted or not axisymmetric): use the reference path."""


#: Kind codes (column 0 of a table row).
LOOP = 0
CYLINDER = 1
DIPOLE = 2
PROFILE = 3
#: Columns of a row before the profile coefficients.
ROW_WIDTH = 8

# --------------------------------------------------------------------------------------------
# Unit current loop (radius 1, centre field 1): series near the axis, elliptic integrals off it
# --------------------------------------------------------------------------------------------

#: Same switch as :mod:`hovertop.fields.loop`: points with rho < 0.25 sqrt(1 + z^2) (loop units)
#: use the on-axis series, the rest the elliptic integrals. Keeping the same regions makes the
#: two implementations evaluate the same formulas, so they agree to rounding (~1e-14), and the
#: series there needs at most ~17 terms (its terms shrink like (rho^2 / (1 + z^2))^k <= 0.0625^k).
_SERIES_RADIUS = 0.25
_SERIES_RADIUS2 = _SERIES_RADIUS**2
#: The series is summed until (rho^2 / (1 + z^2))^k < _SERIES_TOL (relative truncation error).
_SERIES_TOL = 1e-20
_SERIES_MAX_TERMS = 40
#: Relative convergence test of the arithmetic-geometric mean.
_AGM_TOL = 1e-16


@_jit(cache=True)
def _ellipke(m: float) -> tuple[float, float]:
    """Complete elliptic integrals K(m), E(m) (parameter m = k^2, 0 <= m < 1) by the AGM.

    numba cannot call ``scipy.special.ellipk``/``ellipe`` from compiled code, hence this hand
    written version: K = pi / (2 AGM(1, sqrt(1 - m))) and E = K (1 - sum_n 2^(n-1) c_n^2) with
    c_0^2 = m, c_(n+1) = (a_n - b_n)/2 (Abramowitz & Stegun 17.6). It converges quadratically
    (5-6 iterations for m <= 0.999) and agrees with scipy to a few ulp away from m -> 1.
    """
    a = 1.0
    b = math.sqrt(1.0 - m)
    c2_sum = 0.5 * m  # 2^(-1) c_0^2
    power = 0.5
    for _ in range(60):
        c = 0.5 * (a - b)
        a_next = 0.5 * (a + b)
        b = math.sqrt(a * b)
        a = a_next
        power *= 2.0
        c2_sum += power * c * c
        if abs(c) <= _AGM_TOL * a:
            break
    K = math.pi / (2.0 * a)
    return K, K * (1.0 - c2_sum)


def _series_coefficients(n: int) -> tuple[FloatArray, FloatArray]:
    """(-1)^k / (k!)^2 and (-1)^(k+1) / (k! (k+1)!) for k < n (near_axis_field's c_even, c_odd)."""
    k_fact = np.array([float(math.factorial(k)) for k in range(n + 1)])
    signs = (-1.0) ** np.arange(n)
    return signs / k_fact[:n] ** 2, -signs / (k_fact[:n] * k_fact[1 : n + 1])


_C_EVEN, _C_ODD = _series_coefficients(_SERIES_MAX_TERMS)


@_jit(cache=True)
def _unit_loop_series(rho: float, z: float) -> tuple[float, float, float, float, float, float]:
    """Near-axis series of a unit loop (radius 1, centre field 1): see ``near_axis_field``.

    Returns (H_z, H_rho/rho, dH_rho/drho, dH_rho/dz, dH_z/drho, dH_z/dz). The on-axis
    derivatives f^(n) of f = (1 + z^2)^(-3/2) come from the recursion
    (1 + z^2) f^(n+1) = -(2n + 3) z f^(n) - n (n + 2) f^(n-1) (loop_axial_derivatives).
    The k-th terms are of relative size (rho^2 / (1 + z^2))^k; summation stops once that is
    below _SERIES_TOL.
    """
    inv_u = 1.0 / (1.0 + z * z)
    s2 = rho * rho * inv_u
    half = 0.5 * rho
    d0 = inv_u * math.sqrt(inv_u)  # f^(2k)
    d1 = -3.0 * z * d0 * inv_u  # f^(2k+1)
    H_z = 0.0
    dHz_dz = 0.0
    dHz_drho = 0.0
    Hrho_over_rho = 0.0
    dHrho_drho = 0.0
    dHrho_dz = 0.0
    p2k = 1.0  # half^(2k)
    p2km1 = 0.0  # half^(2k-1)
    t = 1.0  # s2^k
    for k in range(_SERIES_MAX_TERMS):
        n = 2 * k + 1
        d2 = -((2 * n + 3) * z * d1 + n * (n + 2) * d0) * inv_u  # f^(2k+2)
        even = _C_EVEN[k] * p2k
        odd = _C_ODD[k] * p2k
        H_z += even * d0
        dHz_dz += even * d1
        dHz_drho += _C_EVEN[k] * k * p2km1 * d0  # zero for k = 0
        Hrho_over_rho += 0.5 * odd * d1
        dHrho_drho += 0.5 * (2 * k + 1) * odd * d1
        dHrho_dz += odd * half * d2
        t *= s2
        if k >= 1 and t < _SERIES_TOL:
            break
        n2 = 2 * k + 2
        d1, d0 = -((2 * n2 + 3) * z * d2 + n2 * (n2 + 2) * d1) * inv_u, d2  # f^(2k+3), f^(2k+2)
        p2km1 = p2k * half
        p2k *= half * half
    return H_z, Hrho_over_rho, dHrho_drho, dHrho_dz, dHz_drho, dHz_dz


@_jit(cache=True)
def _unit_loop_elliptic(rho: float, z: float) -> tuple[float, float, float, float, float, float]:
    """Elliptic-integral field of a unit loop off the axis (same formulas as ``loop.py``)."""
    r2 = rho * rho + z * z
    p = (1.0 + rho) ** 2 + z * z
    q = (1.0 - rho) ** 2 + z * z
    m = 4.0 * rho / p
    K, E = _ellipke(m)
    dK = (E - (1.0 - m) * K) / (2.0 * m * (1.0 - m))
    dE = (E - K) / (2.0 * m)
    sqrt_p = math.sqrt(p)
    p_rho = 2.0 * (1.0 + rho)
    p_z = 2.0 * z
    q_rho = -2.0 * (1.0 - rho)
    q_z = 2.0 * z
    m_rho = 4.0 * (1.0 - rho * rho + z * z) / (p * p)
    m_z = -8.0 * rho * z / (p * p)
    r2_rho = 2.0 * rho
    r2_z = 2.0 * z
    pi_sqrt_p = math.pi * sqrt_p
    # H_z = S / (pi sqrt(p)), S = K + (1 - r^2) E / q
    S = K + (1.0 - r2) * E / q
    S_rho = dK * m_rho - r2_rho * E / q + (1.0 - r2) * (dE * m_rho / q - E * q_rho / (q * q))
    S_z = dK * m_z - r2_z * E / q + (1.0 - r2) * (dE * m_z / q - E * q_z / (q * q))
    H_z = S / pi_sqrt_p
    dHz_drho = (S_rho - 0.5 * S * p_rho / p) / pi_sqrt_p
    dHz_dz = (S_z - 0.5 * S * p_z / p) / pi_sqrt_p
    # H_rho = z T / (pi rho sqrt(p)), T = -K + (1 + r^2) E / q
    T = -K + (1.0 + r2) * E / q
    T_rho = -dK * m_rho + r2_rho * E / q + (1.0 + r2) * (dE * m_rho / q - E * q_rho / (q * q))
    T_z = -dK * m_z + r2_z * E / q + (1.0 + r2) * (dE * m_z / q - E * q_z / (q * q))
    Hrho_over_rho = z * T / (pi_sqrt_p * rho * rho)
    dHrho_drho = z * (T_rho / rho - T / (rho * rho) - 0.5 * T * p_rho / (rho * p)) / pi_sqrt_p
    dHrho_dz = (T / rho + z * T_z / rho - 0.5 * z * T * p_z / (rho * p)) / pi_sqrt_p
    return H_z, Hrho_over_rho, dHrho_drho, dHrho_dz, dHz_drho, dHz_dz


@_jit(cache=True, inline="always")
def _unit_loop(rho: float, z: float) -> tuple[float, float, float, float, float, float]:
    if rho * rho < _SERIES_RADIUS2 * (1.0 + z * z):
        return _unit_loop_series(rho, z)
    return _unit_loop_elliptic(rho, z)


# --------------------------------------------------------------------------------------------
# Unit cylinder magnet (radius 1, polarisation 1): compiled twin of cylinder_cylindrical_field
# --------------------------------------------------------------------------------------------

# The same switches as hovertop.fields.magnets (see there): series through order 13 for
# rho < 0.05 d within 4 radii of a face, through order 21 for rho < 0.15 d further out.
_CYL_NEAR_RADIUS = 0.05
_CYL_NEAR_ORDER = 13
_CYL_FAR_DISTANCE = 4.0
_CYL_FAR_RADIUS = 0.15
_CYL_FAR_ORDER = 21
_CEL_TOL = 1e-9
_CEL_MAX_ITER = 60


@_jit(cache=True)
def _cel(kc: float, p: float, c: float, s: float) -> float:
    """Bulirsch's general complete elliptic integral cel(kc, p, c, s), scalar (kc > 0).

    The iteration of :func:`hovertop.fields.magnets._cel`, one value at a time.
    """
    kc = abs(kc)
    if p > 0.0:
        pp = math.sqrt(p)
        ss = s / pp
        cc = c
    else:
        f = kc * kc
        q = (1.0 - f) * (s - c * p)
        g = 1.0 - p
        f = f - p
        pp = math.sqrt(f / g)
        cc = (c - s) / g
        ss = -q / (g * g * pp) + cc * pp
    em = 1.0
    qc = kc
    kk = kc
    for _ in range(_CEL_MAX_ITER):
        g = kk / pp
        cc, ss = cc + ss / pp, 2.0 * (ss + cc * g)
        pp = pp + g
        g = em
        em = em + qc
        if abs(g - qc) <= g * _CEL_TOL:
            break
        qc = 2.0 * math.sqrt(kk)
        kk = qc * em
    return 0.5 * math.pi * (ss + cc * em) / (em * (em + pp))


@_jit(cache=True)
def _cylinder_series(
    rho: float, z: float, h: float, order: int
) -> tuple[float, float, float, float, float, float]:
    """Near-axis series of the unit cylinder from its on-axis derivatives through ``order``.

    The sums of ``near_axis_field`` over the same terms, with the on-axis derivatives of
    ``cylinder_axial_derivatives`` generated in order (B_z^(n) = [L^(n-1)(u_b) -
    L^(n-1)(u_t)]/2, L the unit loop's profile and its recursion), so nothing is stored.
    """
    ub = z + h
    ut = z - h
    sb = math.sqrt(1.0 + ub * ub)
    st = math.sqrt(1.0 + ut * ut)
    if ub * ut > 0.0:
        cur = 0.5 * (2.0 * h * (ub + ut) / (sb * st * (ub * st + ut * sb)))
    else:
        cur = 0.5 * (ub / sb - ut / st)
    ob = 1.0 + ub * ub
    ot = 1.0 + ut * ut
    fb = 1.0 / (ob * math.sqrt(ob))  # L^(n)(u_b)
    ft = 1.0 / (ot * math.sqrt(ot))
    pb = 0.0  # L^(n-1)
    pt = 0.0
    n = 0
    n_terms = order + 1
    half = 0.5 * rho
    H_z = 0.0
    dHz_dz = 0.0
    dHz_drho = 0.0
    b = 0.0
    a = 0.0
    hrz = 0.0
    p2k = 1.0
    p2km1 = 0.0
    for k in range(n_terms // 2):
        odd = 0.5 * (fb - ft)  # B_z^(2k+1)
        nb = -((2 * n + 3) * ub * fb + n * (n + 2) * pb) / ob
        nt = -((2 * n + 3) * ut * ft + n * (n + 2) * pt) / ot
        pb, fb, pt, ft = fb, nb, ft, nt
        n += 1
        even_next = 0.5 * (fb - ft)  # B_z^(2k+2)
        nb = -((2 * n + 3) * ub * fb + n * (n + 2) * pb) / ob
        nt = -((2 * n + 3) * ut * ft + n * (n + 2) * pt) / ot
        pb, fb, pt, ft = fb, nb, ft, nt
        n += 1
        ce = _C_EVEN[k]
        co = _C_ODD[k]
        H_z += ce * p2k * cur
        dHz_dz += ce * p2k * odd
        if k >= 1:
            dHz_drho += ce * k * p2km1 * cur
        b += 0.5 * co * p2k * odd
        a += 0.5 * co * (2 * k + 1) * p2k * odd
        if 2 * k + 2 < n_terms:
            hrz += co * p2k * half * even_next
        cur = even_next
        p2km1 = p2k * half
        p2k *= half * half
    return H_z, b, a, hrz, dHz_drho, dHz_dz


@_jit(cache=True)
def _unit_cylinder_elliptic(
    rho: float, z: float, h: float
) -> tuple[float, float, float, float, float, float]:
    """Closed form off the axis (Derby & Olbert); see ``_cylinder_elliptic`` in magnets.py."""
    one_p = 1.0 + rho
    one_m = 1.0 - rho
    gamma = one_m / one_p
    gamma2 = gamma * gamma
    rho2 = rho * rho
    B_rho = 0.0
    B_z = 0.0
    dBz_dz = 0.0
    dBrho_dz = 0.0
    for face in range(2):
        if face == 0:
            zeta = z + h
            sign = 1.0
        else:
            zeta = z - h
            sign = -1.0
        zeta2 = zeta * zeta
        p = one_p * one_p + zeta2
        q = one_m * one_m + zeta2
        m = 4.0 * rho / p
        K, E = _ellipke(m)
        sqrt_p = math.sqrt(p)
        B_rho += sign * ((m - 2.0) * K + 2.0 * E) / (m * sqrt_p)
        B_z += sign * zeta * _cel(math.sqrt(q / p), gamma2, 1.0, gamma) / sqrt_p
        dBz_dz += sign * (K + (1.0 - rho2 - zeta2) * E / q) / sqrt_p
        dBrho_dz += sign * zeta * (-K + (1.0 + rho2 + zeta2) * E / q) / (rho * sqrt_p)
    B_rho /= math.pi
    B_z /= math.pi * one_p
    b = B_rho / rho
    dBz_dz /= 2.0 * math.pi
    dBrho_dz /= 2.0 * math.pi
    return B_z, b, -dBz_dz - b, dBrho_dz, dBrho_dz, dBz_dz


@_jit(cache=True)
def _unit_cylinder(
    rho: float, z: float, h: float
) -> tuple[float, float, float, float, float, float]:
    """(B_z, B_rho/rho, dB_rho/drho, dB_rho/dz, dB_z/drho, dB_z/dz) of the unit cylinder."""
    beyond = max(abs(z) - h, 0.0)
    dist = math.sqrt(1.0 + beyond * beyond)
    if rho < _CYL_NEAR_RADIUS * dist:
        return _cylinder_series(rho, z, h, _CYL_NEAR_ORDER)
    if beyond > _CYL_FAR_DISTANCE and rho < _CYL_FAR_RADIUS * dist:
        return _cylinder_series(rho, z, h, _CYL_FAR_ORDER)
    return _unit_cylinder_elliptic(rho, z, h)


# --------------------------------------------------------------------------------------------
# On-axis profile: Chebyshev blocks of the derivatives, then the near-axis series
# --------------------------------------------------------------------------------------------


@_jit(cache=True, inline="always")
def _chebyshev_block(row: FloatArray, k: int, x: float) -> float:
    """Clenshaw sum of the k-th coefficient block of a PROFILE row at x."""
    n = int(row[7])
    base = ROW_WIDTH + k * n
    b1 = 0.0
    b2 = 0.0
    for j in range(n - 1, 0, -1):
        b1, b2 = 2.0 * x * b1 - b2 + row[base + j], b1
    return x * b1 - b2 + row[base]


@_jit(cache=True)
def _profile(
    row: FloatArray, rho: float, z: float
) -> tuple[float, float, float, float, float, float]:
    """Near-axis field of a PROFILE row at (rho, z) (NaN outside the row's interval).

    The sums of ``near_axis_field`` with the on-axis derivatives d^k H_z/dz^k,
    k = 0..series_order + 1, from the row's Chebyshev blocks.
    """
    x = (z - row[4]) / row[5]
    if not (-1.0 - 1e-12 <= x <= 1.0 + 1e-12):
        nan = math.nan
        return nan, nan, nan, nan, nan, nan
    n_terms = int(row[6]) + 2
    half = 0.5 * rho
    H_z = 0.0
    dHz_dz = 0.0
    dHz_drho = 0.0
    b = 0.0
    a = 0.0
    hrz = 0.0
    p2k = 1.0
    p2km1 = 0.0
    cur = _chebyshev_block(row, 0, x)
    for k in range(n_terms // 2):
        odd = _chebyshev_block(row, 2 * k + 1, x)
        even_next = _chebyshev_block(row, 2 * k + 2, x) if 2 * k + 2 < n_terms else 0.0
        ce = _C_EVEN[k]
        co = _C_ODD[k]
        H_z += ce * p2k * cur
        dHz_dz += ce * p2k * odd
        if k >= 1:
            dHz_drho += ce * k * p2km1 * cur
        b += 0.5 * co * p2k * odd
        a += 0.5 * co * (2 * k + 1) * p2k * odd
        hrz += co * p2k * half * even_next
        cur = even_next
        p2km1 = p2k * half
        p2k *= half * half
    return H_z, b, a, hrz, dHz_drho, dHz_dz


# --------------------------------------------------------------------------------------------
# The kernel: sum over the rows
# --------------------------------------------------------------------------------------------


@_jit(cache=True)
def field_gradient(
    table: FloatArray, x: float, y: float, z: float, H: FloatArray, G: FloatArray
) -> None:
    """Field H (3,) and gradient G[i, j] = dH_i/dx_j (3, 3) of a table's rows at (x, y, z).

    ``table`` is a :func:`field_table` (paper units). Writes into ``H`` (units of H0) and
    ``G`` (units of H0/R); G is symmetric (curl H = 0 outside the sources).
    """
    # rows on the z axis (every axisymmetric source built here): cylindrical sums, one
    # conversion to Cartesian at the end (as the loop kernel always did); dipoles and
    # primitives on their own axes add Cartesian parts (ex_*); H and G are written once
    rho0 = math.sqrt(x * x + y * y)
    if rho0 > 0.0:
        c0 = x / rho0
        s0 = y / rho0
    else:
        c0 = 1.0
        s0 = 0.0
    Hz = 0.0
    H_rho = 0.0
    b = 0.0  # H_rho / rho
    a = 0.0  # dH_rho / drho
    hrz = 0.0  # dH_rho / dz
    hzr = 0.0  # dH_z / drho
    hzz = 0.0  # dH_z / dz
    ex_h0 = 0.0
    ex_h1 = 0.0
    ex_h2 = 0.0
    ex_00 = 0.0
    ex_01 = 0.0
    ex_11 = 0.0
    ex_02 = 0.0
    ex_12 = 0.0
    ex_20 = 0.0
    ex_21 = 0.0
    ex_22 = 0.0
    for r in range(table.shape[0]):
        kind = int(table[r, 0])
        f = table[r, 1]
        dx = x - table[r, 2]
        dy = y - table[r, 3]
        dz = z - table[r, 4]
        if kind == DIPOLE:
            # H = f (3 (e_z.r) r / r^5 - e_z / r^3), f = m / (4 pi)
            r2 = dx * dx + dy * dy + dz * dz
            inv_r2 = 1.0 / r2
            inv_r3 = inv_r2 / math.sqrt(r2)
            k3 = 3.0 * dz * inv_r2
            ex_h0 += f * k3 * dx * inv_r3
            ex_h1 += f * k3 * dy * inv_r3
            ex_h2 += f * (k3 * dz - 1.0) * inv_r3
            w = 3.0 * f * inv_r3 * inv_r2
            five = 5.0 * dz * inv_r2
            # G_ij = w (e_z,i r_j + r_i e_z,j + dz delta_ij - 5 dz r_i r_j / r^2)
            ex_00 += w * (dz - five * dx * dx)
            ex_01 += w * (-five * dx * dy)
            ex_11 += w * (dz - five * dy * dy)
            ex_02 += w * (dx - five * dx * dz)
            ex_12 += w * (dy - five * dy * dz)
            ex_20 += w * (dx - five * dz * dx)
            ex_21 += w * (dy - five * dz * dy)
            ex_22 += w * (3.0 * dz - five * dz * dz)
            continue
        on_axis = table[r, 2] == 0.0 and table[r, 3] == 0.0
        rho = rho0 if on_axis else math.sqrt(dx * dx + dy * dy)
        if kind == LOOP:
            radius = table[r, 5]
            u = _unit_loop(rho / radius, dz / radius)
            g = f / radius
            rho_u = rho / radius
        elif kind == CYLINDER:
            radius = table[r, 5]
            u = _unit_cylinder(rho / radius, dz / radius, table[r, 6] / radius)
            g = f / radius
            rho_u = rho / radius
        else:  # PROFILE: derivatives already in H0/R^k
            u = _profile(table[r], rho, z)
            f = 1.0
            g = 1.0
            rho_u = rho
        if on_axis:
            Hz += f * u[0]
            H_rho += f * u[1] * rho_u
            b += g * u[1]
            a += g * u[2]
            hrz += g * u[3]
            hzr += g * u[4]
            hzz += g * u[5]
        else:  # an axisymmetric primitive on its own vertical axis
            if rho > 0.0:
                c = dx / rho
                s = dy / rho
            else:
                c = 1.0
                s = 0.0
            hr = f * u[1] * rho_u
            bb = g * u[1]
            aa = g * u[2]
            ex_h0 += hr * c
            ex_h1 += hr * s
            ex_h2 += f * u[0]
            ex_00 += aa * c * c + bb * s * s
            ex_01 += (aa - bb) * c * s
            ex_11 += aa * s * s + bb * c * c
            ex_02 += g * u[3] * c
            ex_12 += g * u[3] * s
            ex_20 += g * u[4] * c
            ex_21 += g * u[4] * s
            ex_22 += g * u[5]
    H[0] = H_rho * c0 + ex_h0
    H[1] = H_rho * s0 + ex_h1
    H[2] = Hz + ex_h2
    G[0, 0] = a * c0 * c0 + b * s0 * s0 + ex_00
    G[0, 1] = (a - b) * c0 * s0 + ex_01
    G[1, 0] = G[0, 1]
    G[1, 1] = a * s0 * s0 + b * c0 * c0 + ex_11
    G[0, 2] = hrz * c0 + ex_02
    G[1, 2] = hrz * s0 + ex_12
    G[2, 0] = hzr * c0 + ex_20
    G[2, 1] = hzr * s0 + ex_21
    G[2, 2] = hzz + ex_22


@_jit(cache=True)
def field_many(table: FloatArray, points: FloatArray, H: FloatArray, G: FloatArray) -> None:
    """:func:`field_gradient` at every row of ``points`` (n, 3) into H (n, 3) and G (n, 3, 3)."""
    for i in range(points.shape[0]):
        field_gradient(table, points[i, 0], points[i, 1], points[i, 2], H[i], G[i])


@_jit(cache=True)
def lift_many(
    table: FloatArray, moment: float, pts: FloatArray, u: FloatArray, H: FloatArray
) -> None:
    """Lift u = moment grad|H| (x and z parts) and H at the points (x, 0, z) of pts (k, 2).

    The statics of a top aligned antiparallel to the field (:mod:`hovertop.linearize`):
    writes u (k, 2), units of m0 g for ``moment`` in mu, and H (k, 3), units of H0.
    """
    G = np.empty((3, 3))
    for i in range(pts.shape[0]):
        field_gradient(table, pts[i, 0], 0.0, pts[i, 1], H[i], G)
        norm = math.sqrt(H[i, 0] ** 2 + H[i, 1] ** 2 + H[i, 2] ** 2)
        scale = moment / norm
        u[i, 0] = scale * (H[i, 0] * G[0, 0] + H[i, 1] * G[1, 0] + H[i, 2] * G[2, 0])
        u[i, 1] = scale * (H[i, 0] * G[0, 2] + H[i, 1] * G[1, 2] + H[i, 2] * G[2, 2])


@_jit(cache=True)
def _inverse_power_derivatives(
    u: float, c2: float, alpha: float, order: int, d: FloatArray
) -> None:
    """d[k] = d^k/du^k (u^2 + c2)^(-alpha), k = 0..order (inverse_power_derivatives)."""
    s = u * u + c2
    d[0] = s**-alpha
    previous = 0.0
    for n in range(order):
        d[n + 1] = -((2 * n + 2 * alpha) * u * d[n] + n * (n - 1 + 2 * alpha) * previous) / s
        previous = d[n]


@_jit(cache=True)
def axial_many(table: FloatArray, heights: FloatArray, order: int, out: FloatArray) -> None:
    """On-axis d^k H_z/dz^k (k = 0..order) of a table at ``heights`` into out (order + 1, n).

    The formulas of the numpy sources: the loop's recursion (Eq. 18), the cylinder's
    difference of rim loops, the dipole's Legendre recursion (``DipoleRing``) and the
    profile's Chebyshev blocks (which hold derivatives through series_order + 1 only: the
    caller checks). Units H0/R^k.
    """
    n = heights.shape[0]
    d = np.empty(order + 3)
    for i in range(order + 1):
        for j in range(n):
            out[i, j] = 0.0
    for r in range(table.shape[0]):
        kind = int(table[r, 0])
        f = table[r, 1]
        for j in range(n):
            dz = heights[j] - table[r, 4]
            if kind == LOOP:
                a = table[r, 5]
                _inverse_power_derivatives(dz / a, 1.0, 1.5, order, d)
                scale = f
                for k in range(order + 1):
                    out[k, j] += scale * d[k]
                    scale /= a
            elif kind == CYLINDER:
                a = table[r, 5]
                h = table[r, 6] / a
                u = dz / a
                ub = u + h
                ut = u - h
                sb = math.sqrt(1.0 + ub * ub)
                st = math.sqrt(1.0 + ut * ut)
                if ub * ut > 0.0:
                    out[0, j] += f * 0.5 * (2.0 * h * (ub + ut) / (sb * st * (ub * st + ut * sb)))
                else:
                    out[0, j] += f * 0.5 * (ub / sb - ut / st)
                if order >= 1:
                    _inverse_power_derivatives(ub, 1.0, 1.5, order - 1, d)
                    scale = f / a
                    for k in range(1, order + 1):
                        out[k, j] += 0.5 * scale * d[k - 1]
                        scale /= a
                    _inverse_power_derivatives(ut, 1.0, 1.5, order - 1, d)
                    scale = f / a
                    for k in range(1, order + 1):
                        out[k, j] -= 0.5 * scale * d[k - 1]
                        scale /= a
            elif kind == DIPOLE:
                c2 = table[r, 2] ** 2 + table[r, 3] ** 2
                _inverse_power_derivatives(dz, c2, 0.5, order + 2, d)
                for k in range(order + 1):
                    out[k, j] += f * d[k + 2]
            else:  # PROFILE
                x = (heights[j] - table[r, 4]) / table[r, 5]
                inside = -1.0 - 1e-12 <= x <= 1.0 + 1e-12
                for k in range(order + 1):
                    out[k, j] += _chebyshev_block(table[r], k, x) if inside else math.nan


# --------------------------------------------------------------------------------------------
# Tables from sources
# --------------------------------------------------------------------------------------------

_NOT_LOOPS = (
    "the fast path supports current loops only: a CurrentLoop, or a superposition of coaxial "
    "loops (a `sources` sequence of CurrentLoops, such as hovertop.fields.composite."
    "Superposition, or a `loops` sequence of objects with `radius`, `center_field` and "
    'optionally `z0`); got {got}. Use method="reference" (scipy on hovertop.dynamics.rhs) '
    "for other sources."
)

_NOT_COMPILABLE = (
    "{got} has no compiled form (compiled, in the paper's units: CurrentLoop, "
    "MagnetizedCylinder and rings, PointDipole, DipoleCircle, OnAxisProfile, loops given by "
    "radius/center_field/z0, and superpositions of these, i.e. CircularCoil, CylinderMagnet, "
    "DipoleRing and AxialProfile converted by in_paper_units(scales); tilted or "
    'non-axisymmetric sources are not). Use method="reference" (scipy on '
    "hovertop.dynamics.rhs), which evaluates the source itself."
)


def _row(kind: int, strength: float, z0: float, a: float, h: float = 0.0) -> FloatArray:
    row = np.zeros(ROW_WIDTH)
    row[0] = kind
    row[1] = strength
    row[4] = z0
    row[5] = a
    row[6] = h
    return row


def _cylinder_rows(source: MagnetizedCylinder) -> list[FloatArray]:
    h = 0.5 * source.thickness
    return [
        _row(CYLINDER, sign * source.polarization, source.z_center, radius, h)
        for radius, sign in source._radii()
    ]


def _circle_rows(source: DipoleCircle) -> list[FloatArray]:
    strength = source.moment / (4.0 * math.pi)
    rows = []
    for x, y, z in source.positions.tolist():
        row = _row(DIPOLE, strength, z, 0.0)
        row[2] = x
        row[3] = y
        rows.append(row)
    return rows


def _profile_from_coefficients(
    coeffs: FloatArray, center: float, half_width: float, series_order: int
) -> FloatArray:
    """A PROFILE row: Chebyshev blocks of d^k H_z/dz^k, k = 0..series_order + 1 (H0/R^k)."""
    n = coeffs.size
    n_terms = series_order + 2
    row = np.zeros(ROW_WIDTH + n_terms * n)
    row[0] = PROFILE
    row[1] = 1.0
    row[4] = center
    row[5] = half_width
    row[6] = series_order
    row[7] = n
    for k in range(n_terms):
        ck = cheb.chebder(coeffs, k) if k < n else np.zeros(1)
        start = ROW_WIDTH + k * n
        row[start : start + ck.size] = ck / half_width**k
    return row


def profile_row(
    source: object, z_min: float, z_max: float, *, series_order: int = 5, tol: float = 1e-14
) -> FloatArray:
    """A PROFILE row for any axisymmetric paper-units source with ``axial_derivatives``.

    Parameters
    ----------
    source : AxisymmetricSource
        Anything with ``axial_derivatives(heights, order)`` (units of R and H0).
    z_min, z_max : float
        Interval of heights on the axis, R (z_min < z_max); the row is NaN outside it.
    series_order : int
        Highest on-axis derivative of the near-axis series (the gradient uses one more).
    tol : float
        Relative size of the dropped Chebyshev coefficients.

    Returns
    -------
    ndarray, shape (ROW_WIDTH + (series_order + 2) n,)

    Notes
    -----
    The on-axis H_z is interpolated in Chebyshev polynomials (:meth:`AxialProfile.from_function`,
    degree doubled until the coefficients fall below ``tol``), so the on-axis derivatives are
    accurate to about ``tol`` times N^(2k) near the ends of the interval and much better
    inside it. Off the axis the near-axis series is truncated after ``series_order``: its
    error is about (rho / ell)^(series_order + 1) relative, ell the distance from the point
    to the nearest source, so the row is valid for rho << ell (the hover region); use a
    closed-form row where one exists.
    """
    lo = float(z_min)
    hi = float(z_max)
    if not (math.isfinite(lo) and math.isfinite(hi) and hi > lo):
        raise InvalidParameterError(
            f"z_max must be > z_min (units of R), both finite; got {z_min!r} and {z_max!r}."
        )

    def on_axis(z: FloatArray) -> FloatArray:
        return np.asarray(source.axial_derivatives(z, 0)[0], dtype=np.float64)  # type: ignore[attr-defined]

    prof = AxialProfile.from_function(on_axis, lo, hi, tol=tol, series_order=series_order)
    return _profile_from_coefficients(
        np.asarray(prof.coefficients), 0.5 * (lo + hi), 0.5 * (hi - lo), series_order
    )


def _describe(source: object) -> str:
    text = repr(source)
    return type(source).__name__ if len(text) > 200 else text


def _paper_rows(source: object) -> list[FloatArray]:
    if isinstance(source, CompiledSource):
        return list(source.table)
    if isinstance(source, CurrentLoop):
        return [_row(LOOP, source.center_field, source.z0, source.radius)]
    if isinstance(source, PointDipole):
        return [_row(DIPOLE, source.moment / (4.0 * math.pi), 0.0, 0.0)]
    if isinstance(source, MagnetizedCylinder):
        return _cylinder_rows(source)
    if isinstance(source, DipoleCircle):
        return _circle_rows(source)
    if isinstance(source, OnAxisProfile):
        center = 0.5 * (source.z_min + source.z_max)
        half_width = 0.5 * (source.z_max - source.z_min)
        coeffs = np.asarray(source.coefficients)
        return [_profile_from_coefficients(coeffs, center, half_width, source.series_order)]
    if isinstance(source, InPaperUnits) and source.paper is not None:
        return _paper_rows(source.paper)
    if isinstance(source, Superposition):
        if source._si:  # an SI spec: it has no paper-units table until converted
            raise NotCompilableError(_NOT_COMPILABLE.format(got=_describe(source)))
        return [r for member in source.sources for r in _paper_rows(member)]
    if hasattr(source, "sources"):
        return [r for member in source.sources for r in _paper_rows(member)]
    if hasattr(source, "loops"):
        return [_row(LOOP, c, z0, a) for a, z0, c in (_loop_row(item) for item in source.loops)]
    raise NotCompilableError(_NOT_COMPILABLE.format(got=_describe(source)))


def field_table(source: object) -> FloatArray:
    """The compiled form of a paper-units source: one row per primitive (see the module).

    Parameters
    ----------
    source : field source
        A paper-units :class:`CurrentLoop`, :class:`PointDipole`, :class:`MagnetizedCylinder`
        (or ring), :class:`DipoleCircle` or :class:`OnAxisProfile` (what
        ``spec.in_paper_units(scales)`` gives for a ``CircularCoil``, ``CylinderMagnet``,
        ``DipoleRing``, ``AxialProfile``), an :class:`InPaperUnits` view of one, a
        :class:`Superposition` of these, an object with a ``loops`` sequence (``radius``,
        ``center_field``, optional ``z0``; see :func:`loop_table`), or a
        :class:`CompiledSource`.

    Returns
    -------
    ndarray, shape (k, w)
        C-contiguous float table (lengths R, fields H0).

    Raises
    ------
    NotCompilableError
        For a tilted or non-axisymmetric source (a cuboid plate, a magpylib object, a
        :class:`Tilted` source): the message names the reference path.
    """
    rows = _paper_rows(source)
    if not rows:
        raise InvalidParameterError(
            f"the source must contain at least one primitive; got none in {source!r}."
        )
    width = max(r.size for r in rows)
    table = np.zeros((len(rows), width))
    for i, r in enumerate(rows):
        table[i, : r.size] = r
    return np.ascontiguousarray(table)


def is_compilable(source: object) -> bool:
    """Whether :func:`field_table` accepts ``source``."""
    try:
        field_table(source)
    except NotCompilableError:
        return False
    return True


def loop_table(source: object) -> FloatArray:
    """Parameters of the coaxial current loops that make up ``source`` (legacy form).

    Parameters
    ----------
    source : CurrentLoop or superposition of loops
        One of

        - a :class:`~hovertop.fields.loop.CurrentLoop` (its plane is z = 0);
        - an object with a ``sources`` sequence whose members are themselves accepted here
          (for example :class:`hovertop.fields.composite.Superposition` of CurrentLoops);
        - an object with a ``loops`` sequence of ``CurrentLoop`` instances or of any objects
          with ``radius`` (R) and ``center_field`` (H0) attributes and optionally ``z0``, the
          height of the loop's plane (R, default 0).

        All loops share the z axis. :func:`field_table` takes every compiled kind.

    Returns
    -------
    ndarray, shape (k, 3)
        One row (radius, z0, center_field) per loop.

    Raises
    ------
    InvalidParameterError
        If the source is not made of current loops (the message points to the reference path).
    """
    rows: list[tuple[float, float, float]] = []
    _collect_loops(source, rows)
    if not rows:
        raise InvalidParameterError(
            f"the source must contain at least one current loop; got none in {source!r}."
        )
    return np.array(rows, dtype=np.float64)


def _collect_loops(source: object, rows: list[tuple[float, float, float]]) -> None:
    if isinstance(source, CurrentLoop):
        rows.append((source.radius, source.z0, source.center_field))
    elif hasattr(source, "sources"):
        for member in source.sources:
            _collect_loops(member, rows)
    elif hasattr(source, "loops"):
        for item in source.loops:
            rows.append(_loop_row(item))
    else:
        raise InvalidParameterError(_NOT_LOOPS.format(got=repr(source)))


def _loop_row(item: object) -> tuple[float, float, float]:
    """(radius, z0, center_field) of one element of a ``loops`` sequence."""
    if isinstance(item, CurrentLoop):
        return item.radius, item.z0, item.center_field
    try:
        radius = require_positive("radius", getattr(item, "radius"), "R")  # noqa: B009
        center = float(getattr(item, "center_field"))  # noqa: B009
        z0 = float(getattr(item, "z0", 0.0))
    except (AttributeError, TypeError) as exc:
        raise InvalidParameterError(_NOT_LOOPS.format(got=repr(item))) from exc
    if not (math.isfinite(center) and math.isfinite(z0)) or center == 0.0:
        raise InvalidParameterError(
            "a loop's center_field must be finite and non-zero (H0) and its z0 finite (R); "
            f"got center_field {center!r} and z0 {z0!r}."
        )
    return radius, z0, center


def _evaluate(table: FloatArray, pts: FloatArray) -> tuple[FloatArray, FloatArray]:
    H = np.empty((pts.shape[0], 3))
    G = np.empty((pts.shape[0], 3, 3))
    field_many(table, np.ascontiguousarray(pts, dtype=np.float64), H, G)
    return H, G


def compiled_field(source: object, points: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Field and gradient of a compilable source from the compiled kernel.

    Parameters
    ----------
    source : field source
        See :func:`field_table`.
    points : array_like, shape (n, 3) or (3,)
        Cartesian points, units of R.

    Returns
    -------
    H : ndarray, shape (n, 3)
        Field, units of H0.
    G : ndarray, shape (n, 3, 3)
        Gradient ``G[k, i, j] = dH_i/dx_j``, units of H0/R.

    Notes
    -----
    Loops: the formulas and regions of :class:`~hovertop.fields.loop.CurrentLoop` (on-axis
    series for rho < 0.25 sqrt(1 + z^2) in loop units, elliptic integrals by the AGM
    elsewhere), ~1e-14 relative. Cylinders: those of :class:`CylinderMagnet`. Profiles: NaN
    outside their interval (the reference source refuses such heights).
    """
    table = field_table(source)
    pts = require_points("points", points, "R")
    return _evaluate(table, pts)


# --------------------------------------------------------------------------------------------
# A source object backed by the table (for code that calls field/gradient point by point)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class CompiledSource:
    """A compilable source whose ``field``/``gradient`` run the compiled kernel.

    Every other attribute (``axial_derivatives``, ``axial_field``, ``height_range``, ...) is
    the wrapped source's, so the wrapper can stand in for it anywhere in the physics core.

    Parameters
    ----------
    source : field source
        The reference source (paper units).
    table : ndarray
        Its :func:`field_table`.
    """

    source: Any
    table: FloatArray
    _z_range: tuple[float, float] | None = dc_field(init=False, repr=False)
    _max_order: int = dc_field(init=False, repr=False)

    def __post_init__(self) -> None:
        table = np.ascontiguousarray(self.table, dtype=np.float64)
        object.__setattr__(self, "table", table)
        rows = table[table[:, 0] == PROFILE]
        z_range = None
        if rows.size:
            z_range = (
                float(np.max(rows[:, 4] - rows[:, 5])),
                float(np.min(rows[:, 4] + rows[:, 5])),
            )
        object.__setattr__(self, "_z_range", z_range)
        # on-axis derivatives: a profile holds series_order + 1; a source with no
        # axial_derivatives of its own (a dipole ring is not axisymmetric) gets none
        max_order = int(np.min(rows[:, 6])) + 1 if rows.size else 64
        if not callable(getattr(self.source, "axial_derivatives", None)):
            max_order = -1
        object.__setattr__(self, "_max_order", max_order)

    def __getattr__(self, name: str) -> Any:
        if name.startswith("__") or name in ("source", "table", "_z_range"):
            raise AttributeError(name)
        return getattr(object.__getattribute__(self, "source"), name)

    def _points(self, points: ArrayLike) -> FloatArray:
        pts = require_points("points", points, "R")
        if self._z_range is not None:
            lo, hi = self._z_range
            if np.any((pts[:, 2] < lo) | (pts[:, 2] > hi)):
                self.source.field(pts)  # the reference says which height is outside, and why
        return pts

    def field(self, points: ArrayLike) -> FloatArray:
        """Field at ``points`` (shape (n, 3), units of R); shape (n, 3), units of H0."""
        return _evaluate(self.table, self._points(points))[0]

    def gradient(self, points: ArrayLike) -> FloatArray:
        """Gradient ``dH_i/dx_j`` at ``points``; shape (n, 3, 3), units of H0/R."""
        return _evaluate(self.table, self._points(points))[1]

    def field_and_gradient(self, points: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """``field`` and ``gradient`` from one pass of the kernel."""
        return _evaluate(self.table, self._points(points))

    def axial_derivatives(self, heights: ArrayLike, order: int = 2) -> FloatArray:
        """On-axis ``d^k H_z/dz^k``, k = 0..order; shape (order + 1, n), units of H0/R^k.

        Compiled; the wrapped source answers where the table cannot (a profile asked for
        more derivatives than it holds, heights outside a profile's interval, bad input).
        """
        z = np.atleast_1d(np.asarray(heights, dtype=np.float64)).ravel()
        if (
            not isinstance(order, int)
            or isinstance(order, bool)
            or order < 0
            or order > self._max_order
            or not np.all(np.isfinite(z))
            or (
                self._z_range is not None
                and np.any((z < self._z_range[0]) | (z > self._z_range[1]))
            )
        ):
            return np.asarray(self.source.axial_derivatives(heights, order), dtype=np.float64)
        out = np.empty((order + 1, z.size))
        axial_many(self.table, np.ascontiguousarray(z), order, out)
        return out

    def axial_field(self, height: float) -> AxialField:
        """H, H', H'' on the axis at ``height`` (units of R): the paper's Eq. (2) inputs."""
        h = require_real("height", height, "R")
        H, dH, d2H = self.axial_derivatives([h], 2)[:, 0]
        return AxialField(H=float(H), dH=float(dH), d2H=float(d2H))


def compiled_source(source: Any) -> Any:
    """``source`` with compiled ``field``/``gradient`` where it has a table, else unchanged.

    Tilted and non-axisymmetric sources come back as they are (their own numpy methods, the
    reference path); callers need not check.
    """
    if isinstance(source, CompiledSource):
        return source
    key = id(source)
    cached = _CACHE.get(key)
    if cached is not None and cached[0] is source:
        return cached[1]
    try:
        out: Any = CompiledSource(source, field_table(source))
    except NotCompilableError:
        out = source
    params = getattr(type(source), "__dataclass_params__", None)
    if params is not None and params.frozen:  # immutable: its table cannot go stale
        if len(_CACHE) >= _CACHE_SIZE:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = (source, out)
    return out


#: compiled_source's memo of frozen sources, by identity (the source is kept alive with it).
_CACHE: dict[int, tuple[Any, Any]] = {}
_CACHE_SIZE = 64
