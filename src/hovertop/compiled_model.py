"""The equations of motion of :mod:`hovertop.model`, compiled by numba (the model is not copied).

Each public function of :mod:`hovertop.model` is compiled from its own code object: a clone
of the function whose globals see the compiled siblings (so ``model.derivative`` calling
``model.axis`` compiles into a call of the compiled ``axis``). The source of the equations
stays the one plain-Python module; numba is imported here and in the other compiled modules
only. The compiled functions are inlined into the integrator's kernels
(:mod:`hovertop.fastpath`).

Besides the model itself, batch helpers serve the linearisation: :func:`points_many`
(where the field is needed for k states), :func:`physical_derivatives_many`, and the reduced
coordinates of :mod:`hovertop.linearize` about k equilibria (:func:`reduced_poses`, the states
and field points of perturbations q, and :func:`reduced_rates`, their dq/dt).

numba's on-disk cache of a kernel that inlines these functions checks only the kernel's own
source file, not ``model.py``; so at import, cached kernels of the modules that inline the
model (:data:`_INLINING`) that are older than ``model.py`` are deleted and recompile.
"""

from __future__ import annotations

import math
import os
import types
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar, cast

import numba
import numpy as np

from hovertop import model
from hovertop._validation import FloatArray

__all__ = [
    "angular_velocity",
    "axial_rate",
    "axis",
    "coupling_points",
    "damping_flow",
    "derivative",
    "dipole_force_torque",
    "drift_about_L",
    "energy",
    "force_torque",
    "free_flight",
    "friction",
    "jz",
    "mechanical_spin",
    "physical_derivatives_many",
    "points_many",
    "reduced_poses",
    "reduced_rates",
    "spin_about_axis",
]

_F = TypeVar("_F", bound=Callable[..., Any])

#: Modules whose cached numba kernels inline the model's functions.
_INLINING = ("compiled_model", "fastpath")


def _drop_stale_caches() -> None:
    """Delete cached kernels (index files) of :data:`_INLINING` older than ``model.py``."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return  # a relocated cache: numba's own checks only
    source = Path(model.__file__)
    try:
        stamp = source.stat().st_mtime
        for name in _INLINING:
            for index in (source.parent / "__pycache__").glob(f"{name}.*.nbi"):
                if index.stat().st_mtime < stamp:
                    index.unlink()
    except OSError:  # read-only install or a race with another process: nothing to do
        return


_drop_stale_caches()


def _compile_model() -> dict[str, Any]:
    """numba.njit of every function of :mod:`hovertop.model`, sharing one globals namespace."""
    namespace: dict[str, Any] = dict(vars(model))
    compiled: dict[str, Any] = {}
    for name in model.__all__:
        fn = getattr(model, name)
        if not isinstance(fn, types.FunctionType):
            continue
        clone = types.FunctionType(
            fn.__code__, namespace, fn.__name__, fn.__defaults__, fn.__closure__
        )
        clone.__qualname__ = fn.__qualname__
        clone.__doc__ = fn.__doc__
        compiled[name] = numba.njit(inline="always")(clone)
    namespace.update(compiled)
    return compiled


_COMPILED = _compile_model()


def _get(name: str, like: _F) -> _F:
    return cast(_F, _COMPILED[name])


axis = _get("axis", model.axis)
node_lever = _get("node_lever", model.node_lever)
coupling_points = _get("coupling_points", model.coupling_points)
force_torque = _get("force_torque", model.force_torque)
dipole_force_torque = _get("dipole_force_torque", model.dipole_force_torque)
axial_rate = _get("axial_rate", model.axial_rate)
mechanical_spin = _get("mechanical_spin", model.mechanical_spin)
angular_velocity = _get("angular_velocity", model.angular_velocity)
friction = _get("friction", model.friction)
dissipation = _get("dissipation", model.dissipation)
physical_derivative = _get("physical_derivative", model.physical_derivative)
derivative = _get("derivative", model.derivative)
energy = _get("energy", model.energy)
jz = _get("jz", model.jz)
spin_decay = _get("spin_decay", model.spin_decay)
damping_flow = _get("damping_flow", model.damping_flow)
free_flight = _get("free_flight", model.free_flight)
spin_about_axis = _get("spin_about_axis", model.spin_about_axis)
drift_about_L = _get("drift_about_L", model.drift_about_L)


@numba.njit(cache=True)
def _points_many(nodes: FloatArray, r: FloatArray, n: FloatArray, out: FloatArray) -> None:
    for k in range(r.shape[0]):
        coupling_points(nodes, r[k, 0], r[k, 1], r[k, 2], n[k, 0], n[k, 1], n[k, 2], out[k])


@numba.njit(cache=True)
def _derivatives_many(
    params: FloatArray,
    nodes: FloatArray,
    weights: FloatArray,
    r: FloatArray,
    v: FloatArray,
    n: FloatArray,
    L: FloatArray,
    H: FloatArray,
    G: FloatArray,
    out: FloatArray,
) -> None:
    work = np.empty(12)
    for k in range(r.shape[0]):
        physical_derivative(
            params[k], nodes, weights, r[k], v[k], n[k], L[k], H[k], G[k], work, out[k]
        )


def points_many(nodes: FloatArray, r: FloatArray, n: FloatArray) -> FloatArray:
    """Coupling nodes in space for k poses: r, n (k, 3) -> (k, N, 3), units of R."""
    out = np.empty((r.shape[0], nodes.shape[0], 3))
    _points_many(nodes, np.ascontiguousarray(r), np.ascontiguousarray(n), out)
    return out


def physical_derivatives_many(
    params: FloatArray,
    nodes: FloatArray,
    weights: FloatArray,
    r: FloatArray,
    v: FloatArray,
    n: FloatArray,
    L: FloatArray,
    H: FloatArray,
    G: FloatArray,
) -> FloatArray:
    """:func:`hovertop.model.physical_derivative` for k states: (dr, dv, dn, dL), shape (k, 12).

    params (k, 12) (one row per state, layout :data:`hovertop.model.PARAMS`), r, v, n, L
    (k, 3), H (k, N, 3), G (k, N, 3, 3).
    """
    out = np.empty((r.shape[0], 12))
    c = np.ascontiguousarray
    _derivatives_many(c(params), nodes, weights, c(r), c(v), c(n), c(L), c(H), c(G), out)
    return out


# --------------------------------------------------------------------------------------------
# Reduced coordinates of the linearisation (hovertop.linearize, module notes)
# --------------------------------------------------------------------------------------------


@numba.njit(cache=True)
def _reduced_poses(
    position: FloatArray,
    axis0: FloatArray,
    e1: FloatArray,
    e2: FloatArray,
    ell: FloatArray,
    q: FloatArray,
    nodes: FloatArray,
    r: FloatArray,
    n: FloatArray,
    L: FloatArray,
    pts: FloatArray,
) -> None:
    for k in range(q.shape[0]):
        for j in range(q.shape[1]):
            qq = q[k, j]
            raw = np.empty(3)
            for i in range(3):
                r[k, j, i] = position[k, i] + qq[i]
                raw[i] = axis0[k, i] + qq[6] * e1[k, i] + qq[7] * e2[k, i]
            norm = math.sqrt(raw[0] * raw[0] + raw[1] * raw[1] + raw[2] * raw[2])
            for i in range(3):
                n[k, j, i] = raw[i] / norm
                L[k, j, i] = ell[k] * n[k, j, i] + qq[8] * e1[k, i] + qq[9] * e2[k, i]
            coupling_points(
                nodes,
                r[k, j, 0],
                r[k, j, 1],
                r[k, j, 2],
                n[k, j, 0],
                n[k, j, 1],
                n[k, j, 2],
                pts[k, j],
            )


def _writable(a: FloatArray) -> FloatArray:
    """``a`` as a C-contiguous, writable float64 array (a copy only where needed): a read-only
    view (np.broadcast_to) would make numba load a second specialisation of the kernel from
    its cache (~10-20 ms a process) for the same arithmetic."""
    out = np.ascontiguousarray(a, dtype=np.float64)
    return out if out.flags.writeable else out.copy()


def reduced_poses(
    position: FloatArray,
    axis0: FloatArray,
    e1: FloatArray,
    e2: FloatArray,
    ell: FloatArray,
    q: FloatArray,
    nodes: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """States of the reduced coordinates q (k, p, 10) about k equilibria, and their field points.

    position, axis0 (the unit axis n0), e1, e2 (an orthonormal basis perpendicular to n0):
    (k, 3); ell (k,): the spin L . n held fixed. With q = (dr, dv, a, b, alpha, beta):
    r = position + dr, n = (n0 + a e1 + b e2)/|...|, L = ell n + alpha e1 + beta e2.
    Returns r, n, L (k, p, 3) and the coupling's nodes in space (k, p, N, 3), units of R.
    """
    c = np.ascontiguousarray
    k, p = q.shape[0], q.shape[1]
    r, n, L = np.empty((k, p, 3)), np.empty((k, p, 3)), np.empty((k, p, 3))
    pts = np.empty((k, p, nodes.shape[0], 3))
    _reduced_poses(
        c(position),
        c(axis0),
        c(e1),
        c(e2),
        c(ell),
        _writable(q),
        c(nodes),
        r,
        n,
        L,
        pts,
    )
    return r, n, L, pts


@numba.njit(cache=True)
def _reduced_rates(
    params: FloatArray,
    nodes: FloatArray,
    weights: FloatArray,
    axis0: FloatArray,
    e1: FloatArray,
    e2: FloatArray,
    ell: FloatArray,
    q: FloatArray,
    r: FloatArray,
    n: FloatArray,
    L: FloatArray,
    H: FloatArray,
    G: FloatArray,
    out: FloatArray,
) -> None:
    work = np.empty(12)
    d = np.empty(12)
    Ld = np.empty(3)
    for k in range(q.shape[0]):
        n0, u1, u2 = axis0[k], e1[k], e2[k]
        for j in range(q.shape[1]):
            nn = n[k, j]
            v = q[k, j, 3:6]
            physical_derivative(
                params[k], nodes, weights, r[k, j], v, nn, L[k, j], H[k, j], G[k, j], work, d
            )
            # ell held fixed: the torque along n (spin-down) is removed
            ldn = d[9] * nn[0] + d[10] * nn[1] + d[11] * nn[2]
            for i in range(3):
                Ld[i] = d[9 + i] - ldn * nn[i]
            nn0 = nn[0] * n0[0] + nn[1] * n0[1] + nn[2] * n0[2]
            nd_n0 = d[6] * n0[0] + d[7] * n0[1] + d[8] * n0[2]
            nd_e1 = d[6] * u1[0] + d[7] * u1[1] + d[8] * u1[2]
            nd_e2 = d[6] * u2[0] + d[7] * u2[1] + d[8] * u2[2]
            n_e1 = nn[0] * u1[0] + nn[1] * u1[1] + nn[2] * u1[2]
            n_e2 = nn[0] * u2[0] + nn[1] * u2[1] + nn[2] * u2[2]
            o = out[k, j]
            for i in range(3):
                o[i] = v[i]
                o[3 + i] = d[3 + i]
            o[6] = nd_e1 / nn0 - n_e1 * nd_n0 / (nn0 * nn0)
            o[7] = nd_e2 / nn0 - n_e2 * nd_n0 / (nn0 * nn0)
            t0 = Ld[0] - ell[k] * d[6]
            t1 = Ld[1] - ell[k] * d[7]
            t2 = Ld[2] - ell[k] * d[8]
            o[8] = t0 * u1[0] + t1 * u1[1] + t2 * u1[2]
            o[9] = t0 * u2[0] + t1 * u2[1] + t2 * u2[2]


def reduced_rates(
    params: FloatArray,
    nodes: FloatArray,
    weights: FloatArray,
    axis0: FloatArray,
    e1: FloatArray,
    e2: FloatArray,
    ell: FloatArray,
    q: FloatArray,
    r: FloatArray,
    n: FloatArray,
    L: FloatArray,
    H: FloatArray,
    G: FloatArray,
) -> FloatArray:
    """dq/dt (k, p, 10) of the reduced coordinates from :func:`reduced_poses`' states.

    params (k, 12) (one row per equilibrium, layout :data:`hovertop.model.PARAMS`); H
    (k, p, N, 3) and G (k, p, N, 3, 3) at the field points. dL/dt loses its part along n
    (the spin ell is held fixed); da/dt, db/dt follow n through the chart, and
    dalpha/dt, dbeta/dt = (dL/dt - ell dn/dt) . (e1, e2).
    """
    c = np.ascontiguousarray
    out = np.empty((q.shape[0], q.shape[1], 10))
    _reduced_rates(
        c(params),
        c(nodes),
        c(weights),
        c(axis0),
        c(e1),
        c(e2),
        c(ell),
        _writable(q),
        r,
        n,
        L,
        c(H),
        c(G),
        out,
    )
    return out
