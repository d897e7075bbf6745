"""The strong baseline of ``bench_simulate.py``: a numba-compiled right-hand side for scipy.

What a competent user would write to fly the top with scipy's DOP853 without paying numpy's
per-call overhead: the 13-dimensional state of :mod:`hovertop.dynamics` (r, v, unit quaternion
q = (w, x, y, z), angular momentum L in space axes) and the same equations (Eqs. 3-6 of the
paper),

    m dv/dt = mu grad(n . H) + m g_vec,   dL/dt = mu n x H,   dq/dt = (0, omega) (x) q / 2,
    omega = L / I1 + (1/I3 - 1/I1) (L . n) n,

compiled with ``numba.njit``, with a compiled field of its own (written here, independent of
hovertop's kernels): the near-axis expansion of an axisymmetric field from its on-axis profile
H_z(0, 0, z) = sum_j f_j(z),

    H_z(rho, z)   = sum_k (-1)^k / (k!)^2 (rho/2)^(2k) D^(2k)(z),
    H_rho(rho, z) = sum_k (-1)^(k+1) / (k! (k+1)!) (rho/2)^(2k+1) D^(2k+1)(z),

with D^(n) = sum_j f_j^(n), summed until the terms fall below 1e-17 of the sum. Two kinds of
profile term cover the loop, the coil and cylinder/ring magnets, each with all its derivatives
from a three-term recursion in s = (z - z0)/a:

- kind 0, a current loop of radius a in the plane z0: f = c (1 + s^2)^(-3/2);
- kind 1, the edge of a uniformly magnetised cylinder of radius a at the face z0:
  f = c s (1 + s^2)^(-1/2). A cylinder is +J/2 at its bottom face and -J/2 at its top face
  (B_z(z) = J/2 [(z - z_bot)/sqrt(...) - (z - z_top)/sqrt(...)]); a ring is the outer cylinder
  minus the inner one.

For ``g(s) = (1 + s^2)^(-nu)``: (1 + s^2) g^(n+1) = -(2n + 2 nu) s g^(n) - n (n - 1 + 2 nu)
g^(n-1) (differentiate (1 + s^2) g' = -2 nu s g n times); ``f^(n)(z) = c a^(-n) F^(n)(s)``.

The series converges for rho below the distance to the nearest singularity of the profile
(about the smallest sqrt(a^2 + (z - z0)^2)); :func:`field_error` checks the kernel against the
source's own (reference) field at the flight's points.

Units are the paper's: g = R = 1, lengths in R, fields in H0, masses in m0.
"""

from __future__ import annotations

import math
from typing import Any

import numba
import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

#: Relative size of a series term at which the summation stops.
_SERIES_TOL = 1e-17
_MAX_K = 40
_LOOP, _EDGE = 0.0, 1.0


def axial_terms(source: Any) -> FloatArray | None:
    """On-axis profile terms (k, 4) = (kind, z0, a, c) of ``source``; None if not covered.

    Covered: hovertop's current loops and superpositions of them (through
    :func:`hovertop.fastpath.loop_table`; a ``CircularCoil`` in the paper's units is a
    ``CurrentLoop``), and an axially magnetised ``MagnetizedCylinder`` (disk or ring, a
    ``CylinderMagnet`` in the paper's units), also through
    :class:`hovertop.fields.edge.InPaperUnits`.
    """
    from hovertop.errors import InvalidParameterError
    from hovertop.fastpath import loop_table
    from hovertop.fields import InPaperUnits, MagnetizedCylinder

    if isinstance(source, InPaperUnits) and source.paper is not None:
        source = source.paper
    try:
        loops = loop_table(source)
    except InvalidParameterError:
        loops = None
    if loops is not None:
        return np.array([[_LOOP, z0, a, c] for a, z0, c in loops.tolist()])
    if isinstance(source, MagnetizedCylinder):
        half_J = 0.5 * source.polarization
        rows = []
        bottom = source.z_center - 0.5 * source.thickness
        top = source.z_center + 0.5 * source.thickness
        for radius, sign in source._radii():
            rows.append([_EDGE, bottom, radius, sign * half_J])
            rows.append([_EDGE, top, radius, -sign * half_J])
        return np.array(rows)
    return None


@numba.njit(cache=True)
def _field_gradient(
    terms: FloatArray, x: float, y: float, z: float, H: FloatArray, G: FloatArray
) -> None:
    """H (3,) and G[i, j] = dH_i/dx_j (3, 3) at (x, y, z) from the near-axis expansion."""
    nt = terms.shape[0]
    s = np.empty(nt)
    inv = np.empty(nt)
    gm = np.empty(nt)  # g^(n-1)
    g = np.empty(nt)  # g^(n)
    scale = np.empty(nt)  # c a^(-n)
    for j in range(nt):
        a = terms[j, 2]
        s[j] = (z - terms[j, 1]) / a
        inv[j] = 1.0 / (1.0 + s[j] * s[j])
        gm[j] = 0.0
        if terms[j, 0] == 0.0:
            g[j] = inv[j] * math.sqrt(inv[j])
        else:
            g[j] = math.sqrt(inv[j])
        scale[j] = terms[j, 3]
    # D[n] for n = 0 .. 2K + 2, filled two orders at a time
    D = np.zeros(2 * _MAX_K + 4)
    n_done = -1

    rho2 = x * x + y * y
    rho = math.sqrt(rho2)
    half = 0.5 * rho
    Hz = 0.0
    dHz_dz = 0.0
    dHz_drho = 0.0
    b = 0.0  # H_rho / rho
    a_ = 0.0  # dH_rho / drho
    hrz = 0.0  # dH_rho / dz
    p2k = 1.0  # half^(2k)
    p2km1 = 0.0  # half^(2k-1)
    fact_k = 1.0  # k!
    for k in range(_MAX_K):
        while n_done < 2 * k + 2:  # next order n = n_done + 1
            n = n_done + 1
            total = 0.0
            for j in range(nt):
                value = g[j] if terms[j, 0] == 0.0 else s[j] * g[j] + n * gm[j]
                total += scale[j] * value
                # advance g to order n + 1 and the scale to a^-(n+1)
                if terms[j, 0] == 0.0:
                    nxt = -((2 * n + 3) * s[j] * g[j] + n * (n + 2) * gm[j]) * inv[j]
                else:
                    nxt = -((2 * n + 1) * s[j] * g[j] + n * n * gm[j]) * inv[j]
                gm[j] = g[j]
                g[j] = nxt
                scale[j] /= terms[j, 2]
            D[n] = total
            n_done = n
        c_even = (-1.0) ** k / (fact_k * fact_k)
        c_odd = -((-1.0) ** k) / (fact_k * fact_k * (k + 1))
        te = c_even * p2k * D[2 * k]
        to = c_odd * p2k * D[2 * k + 1]
        Hz += te
        dHz_dz += c_even * p2k * D[2 * k + 1]
        dHz_drho += c_even * k * p2km1 * D[2 * k]
        b += 0.5 * to
        a_ += 0.5 * (2 * k + 1) * to
        hrz += c_odd * p2k * half * D[2 * k + 2]
        if k >= 1 and abs(te) <= _SERIES_TOL * abs(Hz) and abs(to) <= _SERIES_TOL * abs(dHz_dz):
            break
        p2km1 = p2k * half
        p2k *= half * half
        fact_k *= k + 1
    if rho > 0.0:
        c = x / rho
        sn = y / rho
    else:
        c = 1.0
        sn = 0.0
    H[0] = b * x
    H[1] = b * y
    H[2] = Hz
    G[0, 0] = a_ * c * c + b * sn * sn
    G[0, 1] = (a_ - b) * c * sn
    G[1, 0] = G[0, 1]
    G[1, 1] = a_ * sn * sn + b * c * c
    G[0, 2] = hrz * c
    G[1, 2] = hrz * sn
    G[2, 0] = dHz_drho * c
    G[2, 1] = dHz_drho * sn
    G[2, 2] = dHz_dz


@numba.njit(cache=True)
def rhs(t: float, y: FloatArray, terms: FloatArray, params: FloatArray) -> FloatArray:
    """dy/dt (13,) of the state y (Eqs. 3-6); params = (m, mu, I1, I3, g_x, g_y, g_z)."""
    m, mu, I1, I3 = params[0], params[1], params[2], params[3]
    qn = math.sqrt(y[6] * y[6] + y[7] * y[7] + y[8] * y[8] + y[9] * y[9])
    w, qx, qy, qz = y[6] / qn, y[7] / qn, y[8] / qn, y[9] / qn
    nx = 2.0 * (qx * qz + w * qy)
    ny = 2.0 * (qy * qz - w * qx)
    nz = 1.0 - 2.0 * (qx * qx + qy * qy)
    H = np.empty(3)
    G = np.empty((3, 3))
    _field_gradient(terms, y[0], y[1], y[2], H, G)
    out = np.empty(13)
    out[0] = y[3]
    out[1] = y[4]
    out[2] = y[5]
    for j in range(3):  # F_j = mu n_i dH_i/dx_j + m g_j
        out[3 + j] = (mu * (nx * G[0, j] + ny * G[1, j] + nz * G[2, j])) / m + params[4 + j]
    L_n = y[10] * nx + y[11] * ny + y[12] * nz
    k = (1.0 / I3 - 1.0 / I1) * L_n
    ox = y[10] / I1 + k * nx
    oy = y[11] / I1 + k * ny
    oz = y[12] / I1 + k * nz
    out[6] = 0.5 * (-ox * qx - oy * qy - oz * qz)
    out[7] = 0.5 * (ox * w + oy * qz - oz * qy)
    out[8] = 0.5 * (-ox * qz + oy * w + oz * qx)
    out[9] = 0.5 * (ox * qy - oy * qx + oz * w)
    out[10] = mu * (ny * H[2] - nz * H[1])
    out[11] = mu * (nz * H[0] - nx * H[2])
    out[12] = mu * (nx * H[1] - ny * H[0])
    return out


@numba.njit(cache=True)
def energies(Y: FloatArray, terms: FloatArray, params: FloatArray) -> FloatArray:
    """Total energy of each state (rows of Y), units of m0 g R (hovertop.dynamics.energy)."""
    m, mu, I1, I3 = params[0], params[1], params[2], params[3]
    out = np.empty(Y.shape[0])
    H = np.empty(3)
    G = np.empty((3, 3))
    for i in range(Y.shape[0]):
        y = Y[i]
        qn = math.sqrt(y[6] * y[6] + y[7] * y[7] + y[8] * y[8] + y[9] * y[9])
        w, qx, qy, qz = y[6] / qn, y[7] / qn, y[8] / qn, y[9] / qn
        nx = 2.0 * (qx * qz + w * qy)
        ny = 2.0 * (qy * qz - w * qx)
        nz = 1.0 - 2.0 * (qx * qx + qy * qy)
        L_n = y[10] * nx + y[11] * ny + y[12] * nz
        L2 = y[10] * y[10] + y[11] * y[11] + y[12] * y[12]
        _field_gradient(terms, y[0], y[1], y[2], H, G)
        potential = -mu * (nx * H[0] + ny * H[1] + nz * H[2]) - m * (
            params[4] * y[0] + params[5] * y[1] + params[6] * y[2]
        )
        kinetic = 0.5 * m * (y[3] * y[3] + y[4] * y[4] + y[5] * y[5])
        out[i] = kinetic + 0.5 * (L2 - L_n * L_n) / I1 + 0.5 * L_n * L_n / I3 + potential
    return out


@numba.njit(cache=True)
def _field_many(terms: FloatArray, points: FloatArray, H: FloatArray, G: FloatArray) -> None:
    for i in range(points.shape[0]):
        _field_gradient(terms, points[i, 0], points[i, 1], points[i, 2], H[i], G[i])


def field_gradient(terms: FloatArray, points: FloatArray) -> tuple[FloatArray, FloatArray]:
    """This module's field (n, 3) and gradient (n, 3, 3) at points (n, 3)."""
    pts = np.ascontiguousarray(points, dtype=np.float64)
    H = np.empty((pts.shape[0], 3))
    G = np.empty((pts.shape[0], 3, 3))
    _field_many(terms, pts, H, G)
    return H, G


def field_error(source: Any, terms: FloatArray, points: FloatArray) -> float:
    """max relative difference of this kernel's H and grad H from the source's own, at points.

    Relative to max |H| and max |grad H| over the points: the check that the baseline
    integrates the same equations as the fast path.
    """
    from hovertop.dynamics import field_and_gradient

    H, G = field_gradient(terms, points)
    H_ref, G_ref = field_and_gradient(source, np.asarray(points, dtype=np.float64))
    eh = float(np.max(np.abs(H - H_ref)) / np.max(np.abs(H_ref)))
    eg = float(np.max(np.abs(G - G_ref)) / np.max(np.abs(G_ref)))
    return max(eh, eg)


def params_of(system: Any) -> FloatArray:
    """(m, mu, I1, I3, g_x, g_y, g_z) of a hovertop.dynamics.System."""
    top = system.top
    g = system.gravity
    return np.array([top.mass, top.moment, top.I1, top.I3, g[0], g[1], g[2]], dtype=np.float64)
