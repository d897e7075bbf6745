"""The equations of motion of :mod:`hovertop.model`, compiled by numba (the model is not copied).

Each public function of :mod:`hovertop.model` is compiled from its own code object: a clone
of the function whose globals see the compiled siblings (so ``model.derivative`` calling
``model.axis`` compiles into a call of the compiled ``axis``). The source of the equations
stays the one plain-Python module; numba is imported here and in the other compiled modules
only. The compiled functions are inlined into the integrator's kernels
(:mod:`hovertop.fastpath`).

Besides the model itself, two batch helpers serve the linearisation: :func:`points_many`
(where the field is needed for k states) and :func:`physical_derivatives_many`.

numba's on-disk cache of a kernel that inlines these functions checks only the kernel's own
source file, not ``model.py``; so at import, cached kernels of the modules that inline the
model (:data:`_INLINING`) that are older than ``model.py`` are deleted and recompile.
"""

from __future__ import annotations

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
    "drift_about_L",
    "energy",
    "force_torque",
    "free_flight",
    "friction",
    "jz",
    "mechanical_spin",
    "physical_derivatives_many",
    "points_many",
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
