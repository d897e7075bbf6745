"""The equations of motion of the hovering top, written once (the paper's Eqs. 3-6 plus friction).

Every integrator and the linearisation use these functions: the scipy reference path
(:func:`hovertop.dynamics.rhs` calls them as plain Python), the compiled splitting
(:mod:`hovertop.fastpath` compiles them with numba through :mod:`hovertop.compiled_model`) and
the numerical linearisation (:mod:`hovertop.linearize`, through the compiled batch helpers). A
term added here reaches all three.

They are plain functions on float arrays and scalars, with loops and ``math`` only (no numpy
calls, no allocation, no numba import), so that numba compiles them unchanged and plain Python
runs them too. Units: g = R = 1, masses in m0, moments of inertia in m0 R^2, times in
sqrt(R/g), fields in H0 (see :mod:`hovertop.dynamics`).

Parameters travel as one float array ``params`` (layout :data:`PARAMS`):

====== ====================================================================================
index  content
====== ====================================================================================
0      mass m (m0)
1      moment mu (mu)
2, 3   I1, I3 (m0 R^2)
4:7    gravity g_vec in base axes (g)
7      c_t/m, translational drag rate (omega0 = sqrt(g/R))
8      tilt drag / I1, rate (omega0)
9      k of the spin-down torque k |Omega_3|^p (m0 g R / omega0^p)
10     p, the exponent of the spin-down law
11     s, the intrinsic (electronic) angular momentum along the moment (m0 R^2 sqrt(g/R),
       signed; 0 for the paper's top; see below and :mod:`hovertop.intrinsic`)
====== ====================================================================================

The coupling of the top to the field (:mod:`hovertop.coupling`) is a set of ``nodes`` in the
body frame (axis along +z, relative to the centre of mass, units of R) with ``weights`` that
sum to 1: node q carries the moment ``weights[q] mu n``. The point dipole of the paper is one
node at the origin; a dipole offset by d along the axis is one node at (0, 0, d); the finite
magnet is its quadrature. The body frame is carried to space by the shortest rotation taking
e3 to the axis n (the magnet is axisymmetric, so its azimuth does not matter), hence the
potential depends on (r, n) only.

Equations (in the variables r, v, n, L):

.. math::
    \\dot r = v, \\quad m \\dot v = F_{mag} + m g_{vec} - m c_t v, \\quad
    \\dot n = \\omega \\times n, \\quad \\dot L = \\tau_{mag} - \\beta L_\\perp
    - k |\\Omega_3|^p \\operatorname{sign}(\\Omega_3)\\, n,

with ``F_mag = mu sum_q w_q grad(n . H)(r_q)`` (Eq. 3), ``tau_mag = mu sum_q w_q [n x H(r_q) +
(r_q - r) x grad(n . H)(r_q)]`` (Eq. 4 and the lever arm), ``omega = L_perp/I1 + Omega_3 n``
(Eq. 5 for a symmetric top), ``L_perp = L - (L . n) n`` (so the tilt torque is
``-I1 beta omega_perp``) and the mechanical spin ``Omega_3 = (L . n - s) / I3``. Energy
``E = m v^2/2 + T_rot - mu sum_q w_q n . H(r_q) - m g_vec . r`` with
``T_rot = |L_perp|^2/(2 I1) + (L . n - s)^2/(2 I3)``; friction dissipates
``dE/dt = -m c_t v^2 - I1 beta omega_perp^2 - k |Omega_3|^(p+1)`` (<= 0).

Intrinsic angular momentum (GST Sec. 4, issue 12). L is the *total* angular momentum: the
body's, ``I1 omega_perp + I3 Omega_3 n``, plus ``s n`` carried by the electrons of the rigidly
magnetised top (s = mu/gamma, paper units m0 R^2 sqrt(g/R), signed along the moment). The
top is then a gyrostat: the Hamiltonian is ``T_rot`` above, ``omega = dT_rot/dL``, and
``dL/dt = tau`` unchanged (the force and torque do not involve L), so ``ell = L . n`` is
still conserved by the torque-free part and the linear theory holds with ``I3 Omega_s -> ell =
I3 Omega_s + s`` (:mod:`hovertop.intrinsic`). The free rotor (:func:`free_flight`) keeps n's
precession about L at the rate ``|L|/I1``; the body turns about n relative to it at
:func:`axial_rate`, which gains ``-s/I3``. Friction acts on the mechanical rotation
(``omega_perp`` and ``Omega_3``). s enters only through :func:`axial_rate`, :func:`energy`,
:func:`mechanical_spin` and the friction terms that call it, so ``s = 0`` gives the paper's
equations bit for bit.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from hovertop._validation import FloatArray

__all__ = [
    "PARAMS",
    "angular_velocity",
    "axial_rate",
    "axis",
    "coupling_points",
    "damping_flow",
    "derivative",
    "dipole_force_torque",
    "dissipation",
    "drift_about_L",
    "energy",
    "force_torque",
    "free_flight",
    "friction",
    "jz",
    "mechanical_spin",
    "node_lever",
    "physical_derivative",
    "spin_about_axis",
    "spin_decay",
]

#: Names of the entries of ``params``, in order.
PARAMS = (
    "mass",
    "moment",
    "I1",
    "I3",
    "g_x",
    "g_y",
    "g_z",
    "translational",
    "tilt",
    "spin",
    "spin_exponent",
    "intrinsic",
)
#: Number of entries of ``params``.
N_PARAMS = len(PARAMS)


def axis(w: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    """Symmetry axis n = R(q) e3 of the unit quaternion (w, x, y, z)."""
    return (2.0 * (x * z + w * y), 2.0 * (y * z - w * x), 1.0 - 2.0 * (x * x + y * y))


def node_lever(
    nx: float, ny: float, nz: float, bx: float, by: float, bz: float
) -> tuple[float, float, float]:
    """r_q - r: the body-frame node b carried to space by the shortest rotation e3 -> n.

    Rodrigues' formula about e3 x n (the same rotation as
    :func:`hovertop.finite_magnet.force_torque`); a half turn about x when n = -e3. ``n`` is a
    unit vector.
    """
    if nz <= -1.0 + 1e-12:
        return (bx, -by, -bz)
    vx, vy = -ny, nx  # e3 x n
    f = 1.0 / (1.0 + nz)
    return (
        (1.0 - f * vy * vy) * bx + f * vx * vy * by + vy * bz,
        f * vx * vy * bx + (1.0 - f * vx * vx) * by - vx * bz,
        -vy * bx + vx * by + nz * bz,
    )


def coupling_points(
    nodes: FloatArray,
    r0: float,
    r1: float,
    r2: float,
    nx: float,
    ny: float,
    nz: float,
    out: FloatArray,
) -> None:
    """Where the field is needed: the nodes (N, 3) of the coupling in space, into out (N, 3)."""
    for q in range(nodes.shape[0]):
        lx, ly, lz = node_lever(nx, ny, nz, nodes[q, 0], nodes[q, 1], nodes[q, 2])
        out[q, 0] = r0 + lx
        out[q, 1] = r1 + ly
        out[q, 2] = r2 + lz


def force_torque(
    params: FloatArray,
    nodes: FloatArray,
    weights: FloatArray,
    nx: float,
    ny: float,
    nz: float,
    H: FloatArray,
    G: FloatArray,
    ft: FloatArray,
) -> None:
    """Magnetic force + gravity (Eq. 3) into ft[0:3], torque about the centre (Eq. 4) into ft[3:6].

    H (N, 3) and G (N, 3, 3) (``G[q, i, j] = dH_i/dx_j``) are the field and gradient at the
    :func:`coupling_points`. For one node at the centre (the point dipole) this is exactly
    ``F_j = mu n_i dH_i/dx_j + m g_j`` and ``tau = mu n x H``.
    """
    p = params
    f0 = f1 = f2 = 0.0
    t0 = t1 = t2 = 0.0
    for q in range(nodes.shape[0]):
        w = weights[q]
        # grad(n . H) at the node: dF_j = w n_i dH_i/dx_j
        d0 = w * (nx * G[q, 0, 0] + ny * G[q, 1, 0] + nz * G[q, 2, 0])
        d1 = w * (nx * G[q, 0, 1] + ny * G[q, 1, 1] + nz * G[q, 2, 1])
        d2 = w * (nx * G[q, 0, 2] + ny * G[q, 1, 2] + nz * G[q, 2, 2])
        f0 += d0
        f1 += d1
        f2 += d2
        lx, ly, lz = node_lever(nx, ny, nz, nodes[q, 0], nodes[q, 1], nodes[q, 2])
        # w n x H + lever x dF
        t0 += w * (ny * H[q, 2] - nz * H[q, 1]) + (ly * d2 - lz * d1)
        t1 += w * (nz * H[q, 0] - nx * H[q, 2]) + (lz * d0 - lx * d2)
        t2 += w * (nx * H[q, 1] - ny * H[q, 0]) + (lx * d1 - ly * d0)
    mu = p[1]
    mass = p[0]
    ft[0] = mu * f0 + mass * p[4]
    ft[1] = mu * f1 + mass * p[5]
    ft[2] = mu * f2 + mass * p[6]
    ft[3] = mu * t0
    ft[4] = mu * t1
    ft[5] = mu * t2


def dipole_force_torque(
    params: FloatArray,
    nx: float,
    ny: float,
    nz: float,
    H: FloatArray,
    G: FloatArray,
    ft: FloatArray,
) -> None:
    """:func:`force_torque` of the point dipole (one node at the centre, weight 1), the paper's
    coupling: ``F_j = mu n_i dH_i/dx_j + m g_j`` (Eq. 3) into ft[0:3], ``tau = mu n x H``
    (Eq. 4) into ft[3:6]; H (3,) and G (3, 3) at the centre of mass.

    The same sums in the same order as :func:`force_torque` with that node (whose lever is
    zero), so the two agree to the last bit; the integrator takes this one for the point
    dipole because it needs no node arrays (a fifth to a third of the fast path's time per
    step, measured).
    """
    p = params
    mu = p[1]
    mass = p[0]
    ft[0] = mu * (nx * G[0, 0] + ny * G[1, 0] + nz * G[2, 0]) + mass * p[4]
    ft[1] = mu * (nx * G[0, 1] + ny * G[1, 1] + nz * G[2, 1]) + mass * p[5]
    ft[2] = mu * (nx * G[0, 2] + ny * G[1, 2] + nz * G[2, 2]) + mass * p[6]
    ft[3] = mu * (ny * H[2] - nz * H[1])
    ft[4] = mu * (nz * H[0] - nx * H[2])
    ft[5] = mu * (nx * H[1] - ny * H[0])


def axial_rate(params: FloatArray, L_n: float) -> float:
    """c = (1/I3 - 1/I1) L_n - s/I3, sqrt(g/R): omega = L/I1 + c n (L_n = L . n, m0 R^2 sqrt(g/R)).

    With ``L_perp = L - L_n n`` this is ``omega = L_perp/I1 + Omega_3 n`` and
    ``Omega_3 = (L_n - s)/I3``; ``c`` is also the rate at which the free body turns about its
    axis relative to the frame precessing about L at ``|L|/I1`` (:func:`free_flight`). The
    intrinsic angular momentum s (params[11]) adds ``-s/I3``.
    """
    I1 = params[2]
    I3 = params[3]
    return (1.0 / I3 - 1.0 / I1) * L_n - params[11] / I3


def mechanical_spin(params: FloatArray, L_n: float) -> float:
    """Omega_3 = (L . n - s)/I3, sqrt(g/R): the body's own spin (the intrinsic s removed)."""
    return (L_n - params[11]) / params[3]


def angular_velocity(
    params: FloatArray, Lx: float, Ly: float, Lz: float, nx: float, ny: float, nz: float
) -> tuple[float, float, float]:
    """omega = L/I1 + (1/I3 - 1/I1)(L . n) n - (s/I3) n = L_perp/I1 + (L . n - s)/I3 n.

    The symmetric top's Euler equations in space axes (with the intrinsic angular momentum s
    carried along n, see :func:`axial_rate`).
    """
    I1 = params[2]
    c = axial_rate(params, Lx * nx + Ly * ny + Lz * nz)
    return (Lx / I1 + c * nx, Ly / I1 + c * ny, Lz / I1 + c * nz)


def friction(
    params: FloatArray,
    vx: float,
    vy: float,
    vz: float,
    Lx: float,
    Ly: float,
    Lz: float,
    nx: float,
    ny: float,
    nz: float,
    out: FloatArray,
) -> None:
    """Friction force -m c_t v into out[0:3] and torque into out[3:6] (see :mod:`hovertop.damping`).

    The torque is ``-I1 beta omega_perp - k |Omega_3|^p sign(Omega_3) n`` with
    ``I1 omega_perp = L_perp = L - (L . n) n`` and ``Omega_3 = (L . n - s) / I3``
    (:func:`mechanical_spin`).
    """
    mass = params[0]
    c = params[7]
    beta = params[8]
    k = params[9]
    out[0] = -mass * c * vx
    out[1] = -mass * c * vy
    out[2] = -mass * c * vz
    L3 = Lx * nx + Ly * ny + Lz * nz
    spin = mechanical_spin(params, L3)
    s = 0.0
    if k != 0.0 and spin != 0.0:
        s = k * abs(spin) ** params[10]
        if spin < 0.0:
            s = -s
    out[3] = -beta * (Lx - L3 * nx) - s * nx
    out[4] = -beta * (Ly - L3 * ny) - s * ny
    out[5] = -beta * (Lz - L3 * nz) - s * nz


def dissipation(params: FloatArray, y: FloatArray) -> float:
    """dE/dt from friction at state y (13,): -m c_t v^2 - I1 beta omega_perp^2 - k |Omega_3|^(p+1).

    Omega_3 = (L . n - s)/I3 (:func:`mechanical_spin`). Units of m0 g R / sqrt(R/g); <= 0.
    """
    p = params
    qn = math.sqrt(y[6] ** 2 + y[7] ** 2 + y[8] ** 2 + y[9] ** 2)
    nx, ny, nz = axis(y[6] / qn, y[7] / qn, y[8] / qn, y[9] / qn)
    Lx, Ly, Lz = y[10], y[11], y[12]
    L3 = Lx * nx + Ly * ny + Lz * nz
    L_perp2 = Lx * Lx + Ly * Ly + Lz * Lz - L3 * L3
    v2 = y[3] ** 2 + y[4] ** 2 + y[5] ** 2
    spin = abs(mechanical_spin(p, L3))
    return -(p[0] * p[7] * v2 + p[8] * L_perp2 / p[2] + p[9] * spin ** (p[10] + 1.0))


def physical_derivative(
    params: FloatArray,
    nodes: FloatArray,
    weights: FloatArray,
    r: FloatArray,
    v: FloatArray,
    n: FloatArray,
    L: FloatArray,
    H: FloatArray,
    G: FloatArray,
    work: FloatArray,
    out: FloatArray,
) -> None:
    """(dr/dt, dv/dt, dn/dt, dL/dt) into out (12,), in the variables (r, v, n, L).

    ``n`` is a unit vector; H, G at the :func:`coupling_points` of (r, n); ``work`` is scratch
    of size >= 12.
    """
    nx, ny, nz = n[0], n[1], n[2]
    force_torque(params, nodes, weights, nx, ny, nz, H, G, work)
    ox, oy, oz = angular_velocity(params, L[0], L[1], L[2], nx, ny, nz)
    friction(params, v[0], v[1], v[2], L[0], L[1], L[2], nx, ny, nz, work[6:12])
    inv_m = 1.0 / params[0]
    for j in range(3):
        out[j] = v[j]
        out[3 + j] = (work[j] + work[6 + j]) * inv_m
        out[9 + j] = work[3 + j] + work[9 + j]
    out[6] = oy * nz - oz * ny  # omega x n
    out[7] = oz * nx - ox * nz
    out[8] = ox * ny - oy * nx


def derivative(
    params: FloatArray,
    nodes: FloatArray,
    weights: FloatArray,
    y: FloatArray,
    H: FloatArray,
    G: FloatArray,
    out: FloatArray,
) -> None:
    """Time derivative of the state (13,) into out (13,): Eqs. 5 and 6 with friction.

    The quaternion is normalised first; dq/dt = (0, omega) (x) q / 2. H, G at the
    :func:`coupling_points` of the state.
    """
    qn = math.sqrt(y[6] ** 2 + y[7] ** 2 + y[8] ** 2 + y[9] ** 2)
    w, qx, qy, qz = y[6] / qn, y[7] / qn, y[8] / qn, y[9] / qn
    nx, ny, nz = axis(w, qx, qy, qz)
    Lx, Ly, Lz = y[10], y[11], y[12]
    ft = out[7:13]  # scratch until overwritten below
    force_torque(params, nodes, weights, nx, ny, nz, H, G, ft)
    f0, f1, f2, t0, t1, t2 = ft[0], ft[1], ft[2], ft[3], ft[4], ft[5]
    friction(params, y[3], y[4], y[5], Lx, Ly, Lz, nx, ny, nz, ft)
    f0 += ft[0]
    f1 += ft[1]
    f2 += ft[2]
    t0 += ft[3]
    t1 += ft[4]
    t2 += ft[5]
    ox, oy, oz = angular_velocity(params, Lx, Ly, Lz, nx, ny, nz)
    inv_m = 1.0 / params[0]
    out[0] = y[3]
    out[1] = y[4]
    out[2] = y[5]
    out[3] = f0 * inv_m
    out[4] = f1 * inv_m
    out[5] = f2 * inv_m
    out[6] = 0.5 * (-ox * qx - oy * qy - oz * qz)  # (0, omega) (x) q / 2
    out[7] = 0.5 * (ox * w + oy * qz - oz * qy)
    out[8] = 0.5 * (-ox * qz + oy * w + oz * qx)
    out[9] = 0.5 * (ox * qy - oy * qx + oz * w)
    out[10] = t0
    out[11] = t1
    out[12] = t2


def energy(params: FloatArray, weights: FloatArray, y: FloatArray, H: FloatArray) -> float:
    """Total energy m v^2/2 + T_rot - mu sum_q w_q n . H(r_q) - m g_vec . r, units of m0 g R.

    ``T_rot = |L_perp|^2/(2 I1) + (L . n - s)^2/(2 I3)`` (the gyrostat's, s = params[11]).
    H (N, 3) at the :func:`coupling_points`; the quaternion is normalised first.
    """
    p = params
    mass, mu, I1, I3 = p[0], p[1], p[2], p[3]
    qn = math.sqrt(y[6] ** 2 + y[7] ** 2 + y[8] ** 2 + y[9] ** 2)
    nx, ny, nz = axis(y[6] / qn, y[7] / qn, y[8] / qn, y[9] / qn)
    L_n = y[10] * nx + y[11] * ny + y[12] * nz
    L2 = y[10] ** 2 + y[11] ** 2 + y[12] ** 2
    L_m = L_n - p[11]  # I3 Omega_3: the body's share of L . n
    rotational = 0.5 * (L2 - L_n * L_n) / I1 + 0.5 * L_m * L_m / I3
    nH = 0.0
    for q in range(weights.shape[0]):
        nH += weights[q] * (nx * H[q, 0] + ny * H[q, 1] + nz * H[q, 2])
    potential = -mu * nH - mass * (p[4] * y[0] + p[5] * y[1] + p[6] * y[2])
    kinetic = 0.5 * mass * (y[3] ** 2 + y[4] ** 2 + y[5] ** 2)
    return kinetic + rotational + potential


def jz(params: FloatArray, y: FloatArray) -> float:
    """J_z = m (r x v)_z + L_z about the base axis (conserved when untilted and undamped)."""
    return params[0] * (y[0] * y[4] - y[1] * y[3]) + y[12]


def spin_decay(L3: float, k: float, p: float, I3: float, h: float) -> float:
    """L3 after a time h of dL3/dt = -k |L3/I3|^p sign(L3) alone (the exact solution).

    With Omega = |L3|/I3: dOmega/dt = -(k/I3) Omega^p, so Omega^(1-p) grows linearly by
    (p - 1)(k/I3) h (p != 1; for p < 1 it reaches 0 in finite time and stays there), and
    Omega decays as exp(-k h / I3) for p = 1.
    """
    if k == 0.0 or L3 == 0.0:
        return L3
    omega = abs(L3) / I3
    rate = k / I3
    if p == 1.0:
        omega = omega * math.exp(-rate * h)
    else:
        s = omega ** (1.0 - p) + (p - 1.0) * rate * h
        omega = 0.0 if s <= 0.0 else s ** (1.0 / (1.0 - p))
    return I3 * omega if L3 > 0.0 else -I3 * omega


def damping_flow(params: FloatArray, y: FloatArray, h: float) -> None:
    """Exact flow of the friction terms alone for a time h (r and the orientation fixed), in place.

    v -> v exp(-c_t h); L_perp -> L_perp exp(-beta h); the body's share L3 - s of L3 = L . n
    by :func:`spin_decay` (the intrinsic s is untouched by friction).
    """
    c = params[7]
    beta = params[8]
    k = params[9]
    if c != 0.0:
        e = math.exp(-c * h)
        y[3] *= e
        y[4] *= e
        y[5] *= e
    if beta == 0.0 and k == 0.0:
        return
    qn = math.sqrt(y[6] ** 2 + y[7] ** 2 + y[8] ** 2 + y[9] ** 2)
    nx, ny, nz = axis(y[6] / qn, y[7] / qn, y[8] / qn, y[9] / qn)
    L3 = y[10] * nx + y[11] * ny + y[12] * nz
    px, py, pz = y[10] - L3 * nx, y[11] - L3 * ny, y[12] - L3 * nz
    if beta != 0.0:
        e = math.exp(-beta * h)
        px, py, pz = px * e, py * e, pz * e
    L3 = spin_decay(L3 - params[11], k, params[10], params[3], h) + params[11]
    y[10] = L3 * nx + px
    y[11] = L3 * ny + py
    y[12] = L3 * nz + pz


def spin_about_axis(params: FloatArray, y: FloatArray, h: float) -> None:
    """Right factor of the free flight, in place: q <- q q_3(h), the rotation about the body
    axis e3 by ``c h`` with ``c`` = :func:`axial_rate` (the intrinsic s adds ``-s h / I3``).

    It leaves n = R(q) e3 unchanged; L . n is conserved by the free flight and by the kicks
    (their torque is normal to n), so a splitting step may apply the right factors of all its
    drifts at once (:func:`hovertop.fastpath._step`). The quaternion is taken as unit.
    """
    nx, ny, nz = axis(y[6], y[7], y[8], y[9])
    L_n = y[10] * nx + y[11] * ny + y[12] * nz
    half_phi = 0.5 * axial_rate(params, L_n) * h
    cb = math.cos(half_phi)
    sb = math.sin(half_phi)
    w, qx, qy, qz = y[6], y[7], y[8], y[9]
    # q (x) (cb, 0, 0, sb)
    y[6] = w * cb - qz * sb
    y[7] = qx * cb + qy * sb
    y[8] = qy * cb - qx * sb
    y[9] = qz * cb + w * sb


def drift_about_L(params: FloatArray, y: FloatArray, h: float) -> None:
    """Left factor of the free flight and the translation, in place: r += h v;
    q <- q_L(h) q, the rotation of angle ``|L| h / I1`` about ``L/|L|`` (n precesses about L,
    whatever s)."""
    I1 = params[2]
    y[0] += h * y[3]
    y[1] += h * y[4]
    y[2] += h * y[5]
    Lx, Ly, Lz = y[10], y[11], y[12]
    w1, x1, y1, z1 = y[6], y[7], y[8], y[9]
    L_norm = math.sqrt(Lx * Lx + Ly * Ly + Lz * Lz)
    half_theta = 0.5 * L_norm * h / I1
    ca = math.cos(half_theta)
    k = math.sin(half_theta) / L_norm if L_norm > 0.0 else 0.0
    ax, ay, az = k * Lx, k * Ly, k * Lz
    # (ca, a) (x) (w1, v1) = (ca w1 - a.v1, ca v1 + w1 a + a x v1)
    y[6] = ca * w1 - (ax * x1 + ay * y1 + az * z1)
    y[7] = ca * x1 + w1 * ax + (ay * z1 - az * y1)
    y[8] = ca * y1 + w1 * ay + (az * x1 - ax * z1)
    y[9] = ca * z1 + w1 * az + (ax * y1 - ay * x1)


def free_flight(params: FloatArray, y: FloatArray, h: float) -> None:
    """Exact free flight for a time h, in place: r += h v; q <- q_L(h) q q_3(h).

    The torque-free symmetric top (gyrostat): L is fixed in space and
    ``R(t) = exp(t [L]x / I1) R0 exp(t c [e3]x)`` with ``c`` = :func:`axial_rate` (L . n is
    constant): the quaternion is multiplied on the left by the rotation of angle ``|L| h / I1``
    about ``L/|L|`` (n precesses about L, whatever s; :func:`drift_about_L`) and on the right
    by the rotation of angle ``c h`` about the body axis e3 (the intrinsic s adds
    ``-s h / I3``; :func:`spin_about_axis`). Proof: with ``omega = L/I1 + c n`` the first
    factor turns every body vector at ``L/I1`` and the second at ``c`` about n, and n itself is
    fixed by the second. The quaternion y[6:10] is taken as unit.
    """
    spin_about_axis(params, y, h)
    drift_about_L(params, y, h)
