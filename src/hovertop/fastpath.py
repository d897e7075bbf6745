"""Fast compiled flights of the hovering top: a symplectic splitting of Eqs. (3)-(6) in numba.

The model is the one of :mod:`hovertop.dynamics` (same 13-dimensional state, same units:
g = R = 1, masses in m0, moments of inertia in m0 R^2, time in sqrt(R/g)); only the way it is
integrated differs. The Hamiltonian is split as

.. math::
    \\mathcal H = \\underbrace{\\tfrac12 m v^2 + T_{rot}(L, n)}_{A:\\ \\text{drift}}
    \\; + \\; \\underbrace{-\\mu\\, n \\cdot H(r) - m\\, g_{vec} \\cdot r}_{B:\\ \\text{kick}},
    \\qquad T_{rot} = \\frac{L^2 - (L \\cdot n)^2}{2 I_1} + \\frac{(L \\cdot n - s)^2}{2 I_3}.

Both parts have exact flows:

- **kick** (B, for a time ``h``): r and the orientation are fixed, so the force
  ``F = mu grad(n.H) + m g_vec`` (Eq. 3) and the torque ``tau = mu n x H`` (Eq. 4) are constant:
  ``v += h F / m``, ``L += h tau``;
- **drift** (A): ``r += h v`` and the *exact* free rotation of a symmetric top. With L fixed in
  space, ``R(t) = exp(t [L]x / I1) R0 exp(t c [e3]x)`` with ``c = (1/I3 - 1/I1)(L.n) - s/I3``
  (s the intrinsic angular momentum, 0 for the paper's top): the quaternion is multiplied on
  the left by the rotation of angle ``|L| h / I1`` about ``L/|L|`` and on the right by the
  rotation of angle ``c h`` about the body axis e3 (:func:`hovertop.model.free_flight`).

A composition of these exact flows is a symplectic (Poisson) map, so the energy error stays
bounded, O(h^p), over long flights instead of drifting. Both flows also commute with rotations
about the vertical when the base is not tilted, so ``J_z = m (r x v)_z + L_z`` is conserved to
rounding. The fast nutation (rate ``|L|/I1``, about 24 sqrt(g/R) for the paper's top) is part
of the exact drift, so the step is limited by the slower precession and orbital motion only.

The splitting has the Runge-Kutta-Nystrom structure: T is quadratic in (v, L) and V depends on
(r, orientation) only, so the triple bracket {V, {V, {V, T}}} vanishes, and the optimised RKN
compositions of Blanes & Moan (2002) apply at their full order. The schemes are data (see
:data:`SCHEMES`): Strang (order 2), Yoshida's triple jump (order 4), Blanes-Moan SRKN_6^b
(order 4, the default) and SRKN_11^b (order 6).

The field comes from the compiled field tables of :mod:`hovertop.compiled_fields` (loops,
coils, cylinder and ring magnets, dipoles and dipole rings, on-axis profiles, superpositions;
see :func:`~hovertop.compiled_fields.field_table`); tilted and non-axisymmetric sources need
the reference path (``method="reference"`` of ``hovertop.simulate``), which integrates
:func:`hovertop.dynamics.rhs`.

References
----------
S. Gov, S. Shtrikman and H. Thomas, "On the Dynamical Stability of the Hovering Magnetic Top"
(Sec. 2, Eqs. 3-6, are the model; bibliographic details as in the project README).

S. Blanes and P. C. Moan, "Practical symplectic partitioned Runge-Kutta and Runge-Kutta-Nystrom
methods", J. Comput. Appl. Math. 142, 313-330 (2002), doi:10.1016/S0377-0427(01)00492-7
(Table 3: SRKN_6^b and SRKN_11^b).

H. Yoshida, "Construction of higher order symplectic integrators", Phys. Lett. A 150, 262-268
(1990), doi:10.1016/0375-9601(90)90092-3 (the triple jump).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar, cast

import numba
import numpy as np
import numpy.typing as npt
from numba import prange
from numpy.typing import ArrayLike

from hovertop import compiled_model as cm
from hovertop._validation import FloatArray, require_finite_array, require_positive
from hovertop.compiled_fields import (
    _ellipke,  # noqa: F401  (old private names, kept for the tests and benchmarks)
    _unit_loop_elliptic,  # noqa: F401
    _unit_loop_series,  # noqa: F401
    compiled_field,
    field_gradient,
    field_many,
    field_table,
    loop_table,
)
from hovertop.coupling import nodes_of
from hovertop.dynamics import (
    COMPLETED,
    ESCAPED,
    FELL,
    FLIPPED,
    SPUN_DOWN,
    STATE_SIZE,
    STATUS_NAMES,
    FlightLimits,
    System,
    absolute_drift,
    model_params,
    relative_drift,
    relative_drift_of,
)
from hovertop.errors import InvalidParameterError

__all__ = [
    "DEFAULT_MAX_SAMPLES",
    "DEFAULT_SCHEMES",
    "SCHEMES",
    "BatchFlights",
    "FastFlight",
    "SplittingScheme",
    "compiled_energy",
    "compiled_field",
    "default_step",
    "fly",
    "fly_batch",
    "loop_table",
]

_F = TypeVar("_F", bound=Callable[..., Any])
IntArray = npt.NDArray[np.int64]

#: Size of numba's thread pool (NUMBA_NUM_THREADS; the number of cores unless set).
_MAX_THREADS = int(numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]


def _jit(**options: Any) -> Callable[[_F], _F]:
    """``numba.njit`` (numpy error model) with the decorated function's signature kept for mypy."""
    # numpy's error model: a division by zero gives inf/nan instead of a check and a raise
    # on every division (the kernels guard their divisions; ~4 % faster per step, measured)
    options.setdefault("error_model", "numpy")
    return cast(Callable[[_F], _F], numba.njit(**options))


# --------------------------------------------------------------------------------------------
# Field kernel: the compiled field tables of hovertop.compiled_fields (old private names kept)
# --------------------------------------------------------------------------------------------

_field_gradient = field_gradient
_field_many = field_many


# --------------------------------------------------------------------------------------------
# The model in compiled form: parameters, force/torque, energy, status
# --------------------------------------------------------------------------------------------
# params: hovertop.model.PARAMS (mass, moment, I1, I3, g_x, g_y, g_z, translational, tilt,
# spin, spin_exponent, intrinsic); nodes (N, 3), weights (N,): the coupling
# (hovertop.coupling); limits = (floor, ceiling, escape_radius, flip_cos, up, min_spin, I3,
# intrinsic); the status codes are those of
# hovertop.dynamics (0 completed .. 4 spun down). The equations are hovertop.model's, compiled
# in hovertop.compiled_model; this module adds the field of the loops and the integrator.

_COMPLETED, _FELL, _FLIPPED, _ESCAPED, _SPUN_DOWN = COMPLETED, FELL, FLIPPED, ESCAPED, SPUN_DOWN
_model_axis = cm.axis
_model_points = cm.coupling_points
_model_force_torque = cm.force_torque
_model_dipole_force_torque = cm.dipole_force_torque
_model_energy = cm.energy
_model_jz = cm.jz
_model_damping_flow = cm.damping_flow
_model_spin_about_axis = cm.spin_about_axis
_model_drift_about_L = cm.drift_about_L


@_jit(cache=True, inline="always")
def _fields_at(
    loops: FloatArray,
    nodes: FloatArray,
    y: FloatArray,
    pts: FloatArray,
    H: FloatArray,
    G: FloatArray,
) -> None:
    """Field and gradient of the loops at the coupling's nodes (N, 3) for state y (unit q)."""
    nx, ny, nz = _model_axis(y[6], y[7], y[8], y[9])
    _model_points(nodes, y[0], y[1], y[2], nx, ny, nz, pts)
    for q in range(nodes.shape[0]):
        _field_gradient(loops, pts[q, 0], pts[q, 1], pts[q, 2], H[q], G[q])


@_jit(cache=True, inline="always")
def _is_point_dipole(nodes: FloatArray, weights: FloatArray) -> bool:
    """Whether the coupling is the paper's point dipole: one node at the centre, weight 1."""
    return (
        nodes.shape[0] == 1
        and nodes[0, 0] == 0.0
        and nodes[0, 1] == 0.0
        and nodes[0, 2] == 0.0
        and weights[0] == 1.0
    )


@_jit(cache=True, inline="always")
def _force_torque(
    loops: FloatArray,
    params: FloatArray,
    nodes: FloatArray,
    weights: FloatArray,
    y: FloatArray,
    pts: FloatArray,
    H: FloatArray,
    G: FloatArray,
    ft: FloatArray,
) -> None:
    """Force (Eq. 3, with gravity) into ft[0:3] and torque (Eq. 4) into ft[3:6] (hovertop.model).

    The point dipole (one node at the centre, weight 1: the default coupling) takes
    :func:`hovertop.model.dipole_force_torque`, the same numbers without the node arrays.
    """
    nx, ny, nz = _model_axis(y[6], y[7], y[8], y[9])
    if _is_point_dipole(nodes, weights):
        h0 = H[0]
        g0 = G[0]
        _field_gradient(loops, y[0], y[1], y[2], h0, g0)
        _model_dipole_force_torque(params, nx, ny, nz, h0, g0, ft)
        return
    _fields_at(loops, nodes, y, pts, H, G)
    _model_force_torque(params, nodes, weights, nx, ny, nz, H, G, ft)


@_jit(cache=True)
def _energy(
    loops: FloatArray,
    params: FloatArray,
    nodes: FloatArray,
    weights: FloatArray,
    y: FloatArray,
    pts: FloatArray,
    H: FloatArray,
    G: FloatArray,
) -> float:
    """Total energy (:func:`hovertop.model.energy`), units of m0 g R."""
    qn = math.sqrt(y[6] ** 2 + y[7] ** 2 + y[8] ** 2 + y[9] ** 2)
    nx, ny, nz = _model_axis(y[6] / qn, y[7] / qn, y[8] / qn, y[9] / qn)
    _model_points(nodes, y[0], y[1], y[2], nx, ny, nz, pts)
    for q in range(nodes.shape[0]):
        _field_gradient(loops, pts[q, 0], pts[q, 1], pts[q, 2], H[q], G[q])
    return _model_energy(params, weights, y, H)


@_jit(cache=True)
def _jz(params: FloatArray, y: FloatArray) -> float:
    """J_z = m (r x v)_z + L_z (vertical_angular_momentum)."""
    return _model_jz(params, y)


@_jit(cache=True)
def _classify(limits: FloatArray, y: FloatArray) -> int:
    """FlightLimits.classify, compiled: flipped, spun down, fell, escaped, else completed."""
    qn2 = y[6] ** 2 + y[7] ** 2 + y[8] ** 2 + y[9] ** 2
    n_z = 1.0 - 2.0 * (y[7] ** 2 + y[8] ** 2) / qn2
    if n_z * limits[4] < limits[3]:
        return _FLIPPED
    if limits[5] > 0.0:
        nx = 2.0 * (y[7] * y[9] + y[6] * y[8]) / qn2
        ny = 2.0 * (y[8] * y[9] - y[6] * y[7]) / qn2
        if abs(y[10] * nx + y[11] * ny + y[12] * n_z - limits[7]) / limits[6] < limits[5]:
            return _SPUN_DOWN
    if y[2] < limits[0]:
        return _FELL
    if math.hypot(y[0], y[1]) > limits[2] or y[2] > limits[1]:
        return _ESCAPED
    return _COMPLETED


# --------------------------------------------------------------------------------------------
# The two exact flows and their composition
# --------------------------------------------------------------------------------------------


@_jit(cache=True, inline="always")
def _kick(params: FloatArray, y: FloatArray, ft: FloatArray, h: float) -> None:
    """Exact flow of the potential for a time h: v += h F/m, L += h tau (r, q fixed)."""
    inv_m = 1.0 / params[0]
    for j in range(3):
        y[3 + j] += h * ft[j] * inv_m
        y[10 + j] += h * ft[3 + j]


# The free flow's two factors (hovertop.model.spin_about_axis and drift_about_L), called as
# they are compiled, without a wrapper: an inline="always" layer with array arguments is not
# free (a wrapper of 6 array arguments cost ~150 ns per stage, measured; the likely cause is
# numba's reference counting of them: the step's code has 20 reference increments without
# the wrappers, 30 with), so the step calls the model's functions directly. L.n is conserved
# by both flows (the kick's torque is normal to n; the drift turns n about a fixed L), so the
# right factors (rotations about the body axis) of all the drifts of a step combine into one,
# applied once per step by _step.
_spin_about_axis = _model_spin_about_axis
_drift_about_L = _model_drift_about_L
#: The exact free flight for a time h (hovertop.model.free_flight, with the intrinsic s).
_drift = cm.free_flight


@_jit(cache=True)
def _step(
    loops: FloatArray,
    params: FloatArray,
    nodes: FloatArray,
    weights: FloatArray,
    y: FloatArray,
    h: float,
    kick: FloatArray,
    drift: FloatArray,
    pts: FloatArray,
    H: FloatArray,
    G: FloatArray,
    ft: FloatArray,
    damped: bool,
    point: bool,
) -> None:
    """One step: D(h/2) [B(b_0 h) A(a_0 h) B(b_1 h) ... A(a_(s-1) h) B(b_s h)] D(h/2).

    D is the exact flow of the friction terms (:func:`hovertop.model.damping_flow`), applied
    only when ``damped`` (so the conservative step is the composition alone). ``ft`` holds the
    force and torque at the current configuration on entry and on exit (the last kick's force
    is the next step's first: one field evaluation per drift; D moves neither r nor the
    orientation, so it keeps ``ft`` valid). The drifts' rotations about the body axis commute
    with everything else in the composition and their angles share L.n (conserved by kicks and
    drifts; D acts outside the composition), so they are applied together, once
    (:func:`_spin_about_axis`). The quaternion is renormalised at the end of every step.

    ``point`` (:func:`_is_point_dipole`, decided once per flight by the caller) takes the point
    dipole's force without the node arrays: the same arithmetic as :func:`_force_torque`'s,
    so the same trajectory to the bit, and about 1.5x faster per step (measured, with the
    wrappers gone: see the comment above; the point dipole needs none of the node arrays).
    """
    if damped:
        _model_damping_flow(params, y, 0.5 * h)
    s = drift.shape[0]
    _spin_about_axis(params, y, h)  # the right factors of all s drifts (they sum to h)
    if point:  # the point dipole: the field into H[0], G[0], viewed once per step
        h0 = H[0]
        g0 = G[0]
        for i in range(s):
            _kick(params, y, ft, float(kick[i]) * h)
            _drift_about_L(params, y, float(drift[i]) * h)
            _field_gradient(loops, y[0], y[1], y[2], h0, g0)
            nx, ny, nz = _model_axis(y[6], y[7], y[8], y[9])
            _model_dipole_force_torque(params, nx, ny, nz, h0, g0, ft)
    else:  # _force_torque's general branch, its calls written out (one inlined layer less)
        for i in range(s):
            _kick(params, y, ft, float(kick[i]) * h)
            _drift_about_L(params, y, float(drift[i]) * h)
            nx, ny, nz = _model_axis(y[6], y[7], y[8], y[9])
            _model_points(nodes, y[0], y[1], y[2], nx, ny, nz, pts)
            for q in range(nodes.shape[0]):
                _field_gradient(loops, pts[q, 0], pts[q, 1], pts[q, 2], H[q], G[q])
            _model_force_torque(params, nodes, weights, nx, ny, nz, H, G, ft)
    _kick(params, y, ft, float(kick[s]) * h)
    qn = math.sqrt(y[6] ** 2 + y[7] ** 2 + y[8] ** 2 + y[9] ** 2)
    for j in range(6, 10):
        y[j] /= qn
    if damped:
        _model_damping_flow(params, y, 0.5 * h)


@_jit(cache=True)
def _is_damped(params: FloatArray) -> bool:
    return params[7] != 0.0 or params[8] != 0.0 or params[9] != 0.0


@_jit(cache=True)
def _fly_kernel(
    loops: FloatArray,
    params: FloatArray,
    nodes: FloatArray,
    weights: FloatArray,
    limits: FloatArray,
    y0: FloatArray,
    n_steps: int,
    h: float,
    t_end: float,
    kick: FloatArray,
    drift: FloatArray,
    stride: int,
    out_t: FloatArray,
    out_y: FloatArray,
    out_e: FloatArray,
    out_jz: FloatArray,
) -> tuple[int, int, int]:
    """Integrate one flight, sampling every ``stride`` steps; returns (status, steps, samples).

    Steps have size ``h`` except the last, which ends at ``t_end`` (size in (0, h]).
    """
    N = nodes.shape[0]
    pts = np.empty((N, 3))
    H = np.empty((N, 3))
    G = np.empty((N, 3, 3))
    ft = np.empty(6)
    damped = _is_damped(params)
    point = _is_point_dipole(nodes, weights)
    y = y0.copy()
    _force_torque(loops, params, nodes, weights, y, pts, H, G, ft)
    out_t[0] = 0.0
    out_y[0] = y
    out_e[0] = _energy(loops, params, nodes, weights, y, pts, H, G)
    out_jz[0] = _jz(params, y)
    k = 1
    status = _classify(limits, y)
    step = 0
    while status == _COMPLETED and step < n_steps:
        if step + 1 < n_steps:
            _step(loops, params, nodes, weights, y, h, kick, drift, pts, H, G, ft, damped, point)
        else:
            hl = t_end - step * h
            _step(loops, params, nodes, weights, y, hl, kick, drift, pts, H, G, ft, damped, point)
        step += 1
        status = _classify(limits, y)
        if step % stride == 0 or status != _COMPLETED or step == n_steps:
            out_t[k] = t_end if step == n_steps else step * h
            out_y[k] = y
            out_e[k] = _energy(loops, params, nodes, weights, y, pts, H, G)
            out_jz[k] = _jz(params, y)  # ft is untouched: still the next kick's force
            k += 1
    return status, step, k


@_jit(cache=True)
def _advance(
    loops: FloatArray,
    params: FloatArray,
    nodes: FloatArray,
    weights: FloatArray,
    limits: FloatArray,
    y: FloatArray,
    n_steps: int,
    h: float,
    kick: FloatArray,
    drift: FloatArray,
    e0: float,
) -> tuple[int, int, float, float]:
    """Integrate ``y`` in place until an event or ``n_steps``.

    Returns (status, steps, max |E - e0|, max |J_z - J_z(0)|) over every step. After a
    step the field buffer H holds the field at the step's configuration (its last kick, the
    renormalisation and the friction move neither r nor the axis), so the energy costs no
    field evaluation.
    """
    N = nodes.shape[0]
    pts = np.empty((N, 3))
    H = np.empty((N, 3))
    G = np.empty((N, 3, 3))
    ft = np.empty(6)
    damped = _is_damped(params)
    point = _is_point_dipole(nodes, weights)
    jz0 = _jz(params, y)
    de = 0.0
    djz = 0.0
    _force_torque(loops, params, nodes, weights, y, pts, H, G, ft)
    status = _classify(limits, y)
    step = 0
    while status == _COMPLETED and step < n_steps:
        _step(loops, params, nodes, weights, y, h, kick, drift, pts, H, G, ft, damped, point)
        step += 1
        status = _classify(limits, y)
        de = max(de, abs(_model_energy(params, weights, y, H) - e0))
        djz = max(djz, abs(_jz(params, y) - jz0))
    return status, step, de, djz


@_jit(cache=True, parallel=True)
def _batch_kernel(
    loops: FloatArray,
    params: FloatArray,
    nodes: FloatArray,
    weights: FloatArray,
    limits: FloatArray,
    y0s: FloatArray,
    n_steps: int,
    h: float,
    kick: FloatArray,
    drift: FloatArray,
    status: IntArray,
    steps: IntArray,
    y_final: FloatArray,
    e0: FloatArray,
    de: FloatArray,
    jz0: FloatArray,
    djz: FloatArray,
) -> None:
    """Many flights at once, one per ``prange`` iteration (numba's thread pool).

    Writes each flight's status, steps, final state, E(0), max |E - E(0)|, J_z(0) and
    max |J_z - J_z(0)| over its steps.
    """
    for i in prange(y0s.shape[0]):
        N = nodes.shape[0]
        pts = np.empty((N, 3))
        H = np.empty((N, 3))
        G = np.empty((N, 3, 3))
        y = y0s[i].copy()
        e0[i] = _energy(loops, params, nodes, weights, y, pts, H, G)
        jz0[i] = _jz(params, y)
        st, n, de_i, djz_i = _advance(
            loops, params, nodes, weights, limits, y, n_steps, h, kick, drift, e0[i]
        )
        status[i] = st
        steps[i] = n
        de[i] = de_i
        djz[i] = djz_i
        y_final[i] = y


# --------------------------------------------------------------------------------------------
# Schemes (solvers as data)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class SplittingScheme:
    """A symmetric composition of the kick (B) and drift (A) flows.

    One step of size h is ``B(b_0 h) A(a_0 h) B(b_1 h) ... A(a_(s-1) h) B(b_s h)``; it costs
    ``s`` field evaluations (the last kick reuses the force of the next step's first).

    Attributes
    ----------
    name : str
        Registry key in :data:`SCHEMES`.
    order : int
        Order p of the method: the global error is O(h^p).
    kick : tuple of float, length s + 1
        Kick coefficients b_i (they sum to 1).
    drift : tuple of float, length s
        Drift coefficients a_i (they sum to 1).
    reference : str
        Where the coefficients come from.
    """

    name: str
    order: int
    kick: tuple[float, ...]
    drift: tuple[float, ...]
    reference: str

    def __post_init__(self) -> None:
        if len(self.kick) != len(self.drift) + 1:
            raise InvalidParameterError(
                f"kick must have one coefficient more than drift; got {len(self.kick)} and "
                f"{len(self.drift)}."
            )
        for label, coeffs in (("kick", self.kick), ("drift", self.drift)):
            if abs(math.fsum(coeffs) - 1.0) > 1e-13:
                raise InvalidParameterError(
                    f"{label} coefficients must sum to 1; got sum {math.fsum(coeffs)!r}."
                )

    @property
    def evaluations(self) -> int:
        """Field evaluations per step (the number of drifts)."""
        return len(self.drift)


def _symmetric(
    half_kick: list[float], half_drift: list[float], middle: float, middle_is_kick: bool
) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Mirror a half sequence of coefficients around its middle one."""
    if middle_is_kick:
        return tuple([*half_kick, middle, *half_kick[::-1]]), tuple(half_drift + half_drift[::-1])
    return tuple(half_kick + half_kick[::-1]), tuple([*half_drift, middle, *half_drift[::-1]])


def _strang() -> SplittingScheme:
    return SplittingScheme(
        "strang", 2, (0.5, 0.5), (1.0,), "Strang splitting, kick-drift-kick (leapfrog)"
    )


def _yoshida4() -> SplittingScheme:
    # triple jump S(g1 h) S(g0 h) S(g1 h) of Strang, g1 = 1/(2 - 2^(1/3)), g0 = 1 - 2 g1
    g1 = 1.0 / (2.0 - 2.0 ** (1.0 / 3.0))
    g0 = 1.0 - 2.0 * g1
    kick = (0.5 * g1, 0.5 * (g1 + g0), 0.5 * (g0 + g1), 0.5 * g1)
    return SplittingScheme("yoshida4", 4, kick, (g1, g0, g1), "Yoshida (1990), triple jump")


def _blanes_moan4() -> SplittingScheme:
    b1, b2, b3 = 0.0829844064174052, 0.396309801498368, -0.0390563049223486
    a1, a2 = 0.245298957184271, 0.604872665711080
    kick, drift = _symmetric(
        [b1, b2, b3], [a1, a2, 0.5 - (a1 + a2)], 1.0 - 2.0 * (b1 + b2 + b3), middle_is_kick=True
    )
    return SplittingScheme(
        "blanes-moan4", 4, kick, drift, "Blanes & Moan (2002), Table 3, SRKN_6^b"
    )


def _blanes_moan6() -> SplittingScheme:
    b = [
        0.0414649985182624,
        0.198128671918067,
        -0.0400061921041533,
        0.0752539843015807,
        -0.0115113874206879,
    ]
    a = [
        0.123229775946271,
        0.290553797799558,
        -0.127049212625417,
        -0.246331761062075,
        0.357208872795928,
    ]
    b6 = 0.5 - math.fsum(b)
    kick = tuple([*b, b6, b6, *b[::-1]])
    drift = tuple([*a, 1.0 - 2.0 * math.fsum(a), *a[::-1]])
    return SplittingScheme(
        "blanes-moan6", 6, kick, drift, "Blanes & Moan (2002), Table 3, SRKN_11^b"
    )


#: The available schemes by name.
SCHEMES: dict[str, SplittingScheme] = {
    s.name: s for s in (_strang(), _yoshida4(), _blanes_moan4(), _blanes_moan6())
}
#: The scheme used for each ``order`` when no ``scheme`` is named. Blanes-Moan rather than
#: Yoshida for order 4: at equal work (6 against 3 field evaluations per step, so Yoshida at
#: half the step) its position error on the paper's top (spin 12, dt = 0.025) is about 1000x
#: smaller and its energy error about 300x smaller (measured; see benchmarks/README.md).
DEFAULT_SCHEMES: dict[int, str] = {2: "strang", 4: "blanes-moan4", 6: "blanes-moan6"}

#: The limits of a flight given none (FlightLimits is frozen: one instance serves every call).
_DEFAULT_LIMITS = FlightLimits()

#: Samples kept by :func:`fly` when ``sample_dt`` is not given (every step up to this many).
DEFAULT_MAX_SAMPLES = 100_000

#: Default step as a fraction of the shortest time scale of the flight (see
#: :func:`default_step`), per order.
_STEP_FRACTION = {2: 0.1, 4: 1.0, 6: 1.5}


# --------------------------------------------------------------------------------------------
# Public API
# --------------------------------------------------------------------------------------------


def _params(system: System) -> FloatArray:
    top = system.top
    if top.I1 <= 0.0:  # System already refuses these; kept for objects built around it
        raise InvalidParameterError(f"I1 must be > 0 (units of m0 R^2); got {top.I1!r}.")
    return model_params(system)


def _scratch(nodes: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Work arrays (points, H, G) for the coupling's N nodes."""
    N = nodes.shape[0]
    return np.empty((N, 3)), np.empty((N, 3)), np.empty((N, 3, 3))


def compiled_energy(system: System, y: ArrayLike) -> FloatArray:
    """Total energy of states, compiled (same formula as :func:`hovertop.dynamics.energy`).

    Parameters
    ----------
    system : System
        Compilable source (see :func:`~hovertop.compiled_fields.field_table`) and top.
    y : array_like, shape (13,) or (k, 13)
        States.

    Returns
    -------
    ndarray, shape (k,)
        Energy, units of m0 g R (shape (1,) for a single state).
    """
    states = _states("y", y)
    if not isinstance(system, System):
        raise InvalidParameterError(f"system must be a hovertop.dynamics.System; got {system!r}.")
    loops = field_table(system.source)
    params = _params(system)
    nodes, weights = nodes_of(system.coupling)
    pts, H, G = _scratch(nodes)
    return np.array([_energy(loops, params, nodes, weights, s, pts, H, G) for s in states])


def default_step(system: System, y0: ArrayLike, order: int = 4) -> float:
    """Default step for ``order``: a fraction of the fastest time scale of the flight.

    Parameters
    ----------
    system : System
    y0 : array_like, shape (13,)
        Initial state (its angular momentum and position set the rates).
    order : int
        2, 4 or 6.

    Returns
    -------
    float
        Step, units of sqrt(R/g).

    Notes
    -----
    The rates considered, at the initial state, are the nutation ``|L| / I1``, the libration of
    the axis in the field ``sqrt(mu |H| / I1)``, the slow precession ``mu |H| / |L|``, the
    oscillation of the centre ``sqrt(mu |grad H| / m)`` and gravity (1). The step is
    ``fraction / max(rates)`` with the fraction 0.1, 1.0 and 1.5 for orders 2, 4 and 6.

    The nutation is solved exactly by the drift, but it still sets the error through the
    kicks: the error of the splitting grows quickly once ``|L| dt / I1`` exceeds ~1 and the
    composition becomes unstable near ``|L| dt / I1 ~ 2 pi``. For the paper's disk top at
    spin 12 (nutation 24 sqrt(g/R)) the order-4 default is dt = 1/24 ~ 0.042; the position error
    is then ~1e-8 R after a few time units and the relative energy error ~1e-12 (measured over
    5000 time units, see benchmarks/README.md).
    """
    order_ = _require_order(order)
    state = _states("y0", y0)
    if state.shape[0] != 1:
        raise InvalidParameterError(f"y0 must have shape (13,); got shape {np.shape(y0)}.")
    return _default_step(field_table(system.source), _params(system), state, order_)


def _default_step(loops: FloatArray, params: FloatArray, states: FloatArray, order: int) -> float:
    """The smallest default step over the states (k, 13), for a field table and params."""
    return float(_STEP_FRACTION[order] / _fastest_rate(loops, params, states))


@_jit(cache=True)
def _fastest_rate(loops: FloatArray, params: FloatArray, states: FloatArray) -> float:
    """The largest of :func:`default_step`'s rates over the states (k, 13), sqrt(g/R).

    Compiled because :func:`fly` asks for it on every call: as numpy on a few 3-vectors it
    cost a third of a short flight's fixed overhead (measured).
    """
    mass = params[0]
    mu = params[1]
    I1 = params[2]
    H = np.empty(3)
    G = np.empty((3, 3))
    fastest = 1.0  # gravity: the time unit sqrt(R/g)
    for k in range(states.shape[0]):
        y = states[k]
        _field_gradient(loops, y[0], y[1], y[2], H, G)
        L = math.sqrt(y[10] * y[10] + y[11] * y[11] + y[12] * y[12])
        h_norm = math.sqrt(H[0] * H[0] + H[1] * H[1] + H[2] * H[2])
        g2 = 0.0
        for i in range(3):
            for j in range(3):
                g2 += G[i, j] * G[i, j]
        precession = mu * h_norm / L if L > 0.0 else 0.0
        fastest = max(
            fastest,
            L / I1,  # nutation
            math.sqrt(mu * h_norm / I1),  # libration of the axis (no spin)
            precession,  # slow precession
            math.sqrt(mu * math.sqrt(g2) / mass),  # oscillation of the centre
        )
    return fastest


@dataclass(frozen=True, slots=True)
class FastFlight:
    """One flight from :func:`fly`: samples, how it ended, and its conservation figures.

    Attributes
    ----------
    t : ndarray, shape (k,)
        Sample times, units of sqrt(R/g) (0 first, ``t_final`` last).
    y : ndarray, shape (k, 13)
        States at ``t`` (layout of :mod:`hovertop.dynamics`).
    energy : ndarray, shape (k,)
        Total energy at ``t``, units of m0 g R.
    jz : ndarray, shape (k,)
        Vertical angular momentum J_z = m (r x v)_z + L_z at ``t``, units of m0 sqrt(g R^3).
    status : int
        COMPLETED (0: reached ``t_end``), FELL (1), FLIPPED (2), ESCAPED (3) or SPUN_DOWN
        (4: the spin fell below ``FlightLimits.min_spin``).
    t_final : float
        Time the flight ended (``t_end``, or the first step at which a limit was crossed).
    steps : int
        Steps taken.
    dt : float
        Step used, units of sqrt(R/g) (the last step may be shorter, see :func:`fly`).
    order : int
        Order of the scheme.
    scheme : str
        Name of the scheme in :data:`SCHEMES`.
    """

    t: FloatArray
    y: FloatArray
    energy: FloatArray
    jz: FloatArray
    status: int
    t_final: float
    steps: int
    dt: float
    order: int
    scheme: str

    @property
    def status_name(self) -> str:
        """ "completed", "fell", "flipped", "escaped" or "spun_down"."""
        return STATUS_NAMES[self.status]

    @property
    def energy_drift(self) -> float:
        """Relative: max |E(t) - E(0)| / |E(0)| over the samples (:func:`relative_drift`)."""
        return relative_drift(self.energy)

    @property
    def jz_drift(self) -> float:
        """Relative: max |J_z(t) - J_z(0)| / |J_z(0)| over the samples (:func:`relative_drift`)."""
        return relative_drift(self.jz)

    @property
    def jz_drift_absolute(self) -> float:
        """max |J_z(t) - J_z(0)| over the samples, units of m0 sqrt(g R^3)."""
        return absolute_drift(self.jz)


@dataclass(frozen=True, slots=True)
class BatchFlights:
    """Many flights from :func:`fly_batch` (final states only).

    Attributes
    ----------
    status : ndarray of int, shape (k,)
        Status code of each flight (see :data:`hovertop.dynamics.STATUS_NAMES`).
    t_final : ndarray, shape (k,)
        Time each flight ended, units of sqrt(R/g).
    y_final : ndarray, shape (k, 13)
        Final states.
    energy_drift : ndarray, shape (k,)
        Relative: max |E(t) - E(0)| / |E(0)| over every step of each flight
        (:func:`~hovertop.dynamics.relative_drift`, as :attr:`FastFlight.energy_drift`; equal
        to it when :func:`fly` keeps every step).
    jz_drift : ndarray, shape (k,)
        Relative: max |J_z(t) - J_z(0)| / |J_z(0)| over every step (as
        :attr:`FastFlight.jz_drift`).
    jz_drift_absolute : ndarray, shape (k,)
        max |J_z(t) - J_z(0)| over every step, units of m0 sqrt(g R^3) (as
        :attr:`FastFlight.jz_drift_absolute`).
    steps : ndarray of int, shape (k,)
        Steps taken by each flight.
    dt : float
        Step used, units of sqrt(R/g).
    order : int
    scheme : str
    threads : int
        numba threads used.
    """

    status: IntArray
    t_final: FloatArray
    y_final: FloatArray
    energy_drift: FloatArray
    jz_drift: FloatArray
    jz_drift_absolute: FloatArray
    steps: IntArray
    dt: float
    order: int
    scheme: str
    threads: int

    @property
    def status_names(self) -> list[str]:
        """Status name of each flight."""
        return [STATUS_NAMES[int(s)] for s in self.status]

    def counts(self) -> dict[str, int]:
        """How many flights ended with each status, by name."""
        return {name: int(np.sum(self.status == code)) for code, name in STATUS_NAMES.items()}


def _states(name: str, y: ArrayLike) -> FloatArray:
    """States as a finite (k, 13) float array with unit quaternions."""
    array = require_finite_array(name, y)
    if array.ndim == 1:
        array = array[np.newaxis, :]
    if array.ndim != 2 or array.shape[1] != STATE_SIZE:
        raise InvalidParameterError(
            f"{name} must have shape ({STATE_SIZE},) or (k, {STATE_SIZE}) (state vectors: r, v, "
            f"quaternion, L); got shape {np.shape(y)}."
        )
    norms = np.linalg.norm(array[:, 6:10], axis=1)
    if np.any(norms == 0.0):
        raise InvalidParameterError(
            f"{name} must have a non-zero quaternion (entries 6:10); got {array[norms == 0][0]!r}."
        )
    out = np.array(array, dtype=np.float64, order="C")
    out[:, 6:10] /= norms[:, np.newaxis]
    return out


def _require_order(order: object) -> int:
    if isinstance(order, bool) or not isinstance(order, int | np.integer) or order not in (2, 4, 6):
        raise InvalidParameterError(f"order must be one of 2, 4, 6; got {order!r}.")
    return int(order)


def _resolve_scheme(order: int | None, scheme: str | None) -> SplittingScheme:
    if scheme is None:
        return SCHEMES[DEFAULT_SCHEMES[_require_order(4 if order is None else order)]]
    if scheme not in SCHEMES:
        raise InvalidParameterError(f"scheme must be one of {sorted(SCHEMES)}; got {scheme!r}.")
    chosen = SCHEMES[scheme]
    if order is not None and _require_order(order) != chosen.order:
        raise InvalidParameterError(
            f"order must match scheme {scheme!r} (order {chosen.order}); got {order!r}. Leave "
            "order out when naming a scheme."
        )
    return chosen


def _setup(
    system: System,
    t_end: float,
    dt: float | None,
    order: int | None,
    scheme: str | None,
    limits: FlightLimits,
    states: FloatArray,
) -> tuple[
    FloatArray,
    FloatArray,
    FloatArray,
    SplittingScheme,
    float,
    float,
    FloatArray,
    FloatArray,
    FloatArray,
    FloatArray,
]:
    """Checked inputs: loops, params, limits, scheme, t_end, step, kick, drift, nodes, weights."""
    if not isinstance(system, System):
        raise InvalidParameterError(f"system must be a hovertop.dynamics.System; got {system!r}.")
    if not isinstance(limits, FlightLimits):
        raise InvalidParameterError(
            f"limits must be a hovertop.dynamics.FlightLimits; got {limits!r}."
        )
    limits.require_matches(system)
    loops = field_table(system.source)
    params = _params(system)
    t_end_ = require_positive("t_end", t_end, "sqrt(R/g)")
    chosen = _resolve_scheme(order, scheme)
    step = (
        _default_step(loops, params, states, chosen.order)
        if dt is None
        else require_positive("dt", dt, "sqrt(R/g)")
    )
    limit_array = np.array(
        [
            limits.floor,
            limits.ceiling,
            limits.escape_radius,
            limits.flip_cos,
            limits.up,
            limits.min_spin,
            limits.I3,
            limits.intrinsic,
        ]
    )
    nodes, weights = nodes_of(system.coupling)
    return (
        loops,
        params,
        limit_array,
        chosen,
        t_end_,
        step,
        np.array(chosen.kick),
        np.array(chosen.drift),
        nodes,
        weights,
    )


def _whole_steps(interval: float, step: float) -> int:
    """Steps of size <= ``step`` that fill ``interval`` (rounding noise ignored)."""
    return max(1, math.ceil(interval / step * (1.0 - 1e-12)))


def fly(
    system: System,
    y0: ArrayLike,
    t_end: float,
    *,
    dt: float | None = None,
    order: int | None = None,
    scheme: str | None = None,
    sample_dt: float | None = None,
    max_samples: int = DEFAULT_MAX_SAMPLES,
    limits: FlightLimits | None = None,
) -> FastFlight:
    """Fly the top from ``y0`` for ``t_end`` with the compiled symplectic splitting.

    Parameters
    ----------
    system : System
        Compilable source (see :func:`~hovertop.compiled_fields.field_table`: loops, coils,
        cylinders and rings, dipoles, on-axis profiles, superpositions), top and tilt.
    y0 : array_like, shape (13,)
        Initial state (layout of :mod:`hovertop.dynamics`; the quaternion is normalised).
    t_end : float
        Duration, units of sqrt(R/g) (> 0).
    dt : float, optional
        Largest step, units of sqrt(R/g) (> 0). Default :func:`default_step` for the scheme's
        order. It is reduced so that a whole number of steps fills ``t_end`` or, when
        ``sample_dt`` is given, ``sample_dt`` (then the last step is shortened to end at
        ``t_end``); :attr:`FastFlight.dt` is the step used.
    order : {2, 4, 6}, optional
        Order of the scheme (default 4); selects :data:`DEFAULT_SCHEMES` ``[order]``.
    scheme : str, optional
        A scheme of :data:`SCHEMES` by name, instead of ``order``.
    sample_dt : float, optional
        Interval between kept samples, units of sqrt(R/g) (> 0): samples at exact multiples
        of it, and at the end. Default: every step, but at most ``max_samples`` samples after
        t = 0 (every ``ceil(steps / max_samples)``-th step).
    max_samples : int
        Cap on the samples kept when ``sample_dt`` is not given (>= 1).
    limits : FlightLimits, optional
        Where the flight ends early (default ``FlightLimits()``), checked after every step.

    Returns
    -------
    FastFlight
        Samples at 0, every sample interval and at the end (``t_final``), the status, and the
        energy and J_z at every sample.

    Raises
    ------
    InvalidParameterError
        For bad inputs; its subclass NotCompilableError for a source with no compiled form
        (tilted, not axisymmetric: use the reference path).

    Notes
    -----
    The first call compiles the kernels (several seconds; cached on disk afterwards). The
    global error is O(dt^order); the energy error stays bounded (no secular drift) and J_z is
    conserved to rounding when the base is not tilted.

    Examples
    --------
    >>> from hovertop import CurrentLoop, Top, equilibrium_mass
    >>> from hovertop.dynamics import System, initial_state
    >>> loop = CurrentLoop()
    >>> top = Top.disk(mass=equilibrium_mass(loop, 0.55), radius=0.25)
    >>> flight = fly(System(loop, top), initial_state(top, [0.01, 0, 0.55], spin=12.0), 10.0)
    >>> flight.status_name, flight.energy_drift < 1e-8
    ('completed', True)
    """
    state = _states("y0", y0)
    if state.shape[0] != 1:
        raise InvalidParameterError(f"y0 must have shape (13,); got shape {np.shape(y0)}.")
    limits_ = _DEFAULT_LIMITS if limits is None else limits
    loops, params, lim, chosen, t_total, step, kick, drift, nodes, weights = _setup(
        system, t_end, dt, order, scheme, limits_, state
    )
    if sample_dt is None:
        if isinstance(max_samples, bool) or not isinstance(max_samples, int) or max_samples < 1:
            raise InvalidParameterError(
                f"max_samples must be an integer >= 1; got {max_samples!r}."
            )
        n_steps = _whole_steps(t_total, step)
        h = t_total / n_steps
        stride = max(1, math.ceil(n_steps / max_samples))
    else:
        interval = require_positive("sample_dt", sample_dt, "sqrt(R/g)")
        stride = _whole_steps(interval, step)
        h = interval / stride
        n_steps = _whole_steps(t_total, h)
    capacity = n_steps // stride + 2
    out_t = np.empty(capacity)
    out_y = np.empty((capacity, STATE_SIZE))
    out_e = np.empty(capacity)
    out_jz = np.empty(capacity)
    status, steps, k = _fly_kernel(
        loops,
        params,
        nodes,
        weights,
        lim,
        state[0],
        n_steps,
        h,
        t_total,
        kick,
        drift,
        stride,
        out_t,
        out_y,
        out_e,
        out_jz,
    )
    return FastFlight(
        t=out_t[:k].copy(),
        y=out_y[:k].copy(),
        energy=out_e[:k].copy(),
        jz=out_jz[:k].copy(),
        status=int(status),
        t_final=float(out_t[k - 1]),
        steps=int(steps),
        dt=h,
        order=chosen.order,
        scheme=chosen.name,
    )


def fly_batch(
    system: System,
    y0s: ArrayLike,
    t_end: float,
    *,
    dt: float | None = None,
    order: int | None = None,
    scheme: str | None = None,
    limits: FlightLimits | None = None,
    threads: int | None = None,
) -> BatchFlights:
    """Fly many launches of the same top at once, in parallel over numba's threads.

    Parameters
    ----------
    system : System
        As for :func:`fly`.
    y0s : array_like, shape (k, 13)
        Initial states, one per flight.
    t_end : float
        Duration of every flight, units of sqrt(R/g) (> 0).
    dt : float, optional
        Largest common step, units of sqrt(R/g), reduced so that a whole number of steps
        fills ``t_end``. Default: the smallest :func:`default_step` of the initial states.
    order, scheme : optional
        As for :func:`fly`.
    limits : FlightLimits, optional
        As for :func:`fly`.
    threads : int, optional
        numba threads for this call (1 .. ``NUMBA_NUM_THREADS``); default the
        current ``numba.get_num_threads()`` (all cores unless lowered with
        ``numba.set_num_threads`` or the ``NUMBA_NUM_THREADS`` environment variable).

    Returns
    -------
    BatchFlights
        Final state, status, end time and the energy and J_z drifts of each flight (the
        definitions of :class:`FastFlight`, over every step).

    Notes
    -----
    Each flight is integrated exactly as :func:`fly` would (same step and scheme), so the final
    states agree with individual flights to rounding. Flights are handed to the threads in
    small chunks, so flights that end early do not leave a thread idle.
    """
    states = _states("y0s", y0s)
    limits_ = _DEFAULT_LIMITS if limits is None else limits
    loops, params, lim, chosen, t_total, step, kick, drift, nodes, weights = _setup(
        system, t_end, dt, order, scheme, limits_, states
    )
    n_steps = _whole_steps(t_total, step)
    h = t_total / n_steps
    n_threads = numba.get_num_threads() if threads is None else threads
    if (
        isinstance(n_threads, bool)
        or not isinstance(n_threads, int)
        or not 1 <= n_threads <= _MAX_THREADS
    ):
        raise InvalidParameterError(
            f"threads must be an integer in [1, {_MAX_THREADS}]; got {threads!r}."
        )
    k = states.shape[0]
    status = np.empty(k, dtype=np.int64)
    steps = np.empty(k, dtype=np.int64)
    y_final = np.empty((k, STATE_SIZE))
    e0 = np.empty(k)
    de = np.empty(k)
    jz0 = np.empty(k)
    djz = np.empty(k)
    previous = numba.get_num_threads()
    numba.set_num_threads(n_threads)
    try:
        with numba.parallel_chunksize(max(1, min(16, k // (8 * n_threads)))):
            _batch_kernel(
                loops,
                params,
                nodes,
                weights,
                lim,
                states,
                n_steps,
                h,
                kick,
                drift,
                status,
                steps,
                y_final,
                e0,
                de,
                jz0,
                djz,
            )
    finally:
        numba.set_num_threads(previous)
    return BatchFlights(
        status=status,
        t_final=np.asarray(steps * h, dtype=np.float64),
        y_final=y_final,
        energy_drift=relative_drift_of(de, e0),
        jz_drift=relative_drift_of(djz, jz0),
        jz_drift_absolute=djz,
        steps=steps,
        dt=h,
        order=chosen.order,
        scheme=chosen.name,
        threads=n_threads,
    )
