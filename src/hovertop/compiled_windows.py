"""Compiled twin of :func:`hovertop.stability.spin_window_kernel` for many hover points.

The same closed-form method, operation for operation (the cubic for the extrema of
Omega_s(omega) in u = omega^2 solved in closed form and polished by Newton steps, the extremal
spins, one test spin per interval between them), written as a per-point loop compiled with
numba instead of whole-array numpy operations. :mod:`hovertop.stability` calls it for large
batches (a sweep over heights), where it is several times faster: numpy's kernel makes a few
hundred passes over (n, 3)/(n, 4) temporaries, this one keeps each point in registers.
Results agree with the numpy kernel to rounding (tests/test_stability.py).

Units are the paper's (spins and frequencies in sqrt(g/R)); see :mod:`hovertop.stability`
for the meaning of the coefficients (Eq. 16) and of the outputs.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any, TypeVar, cast

import numba
import numpy as np
import numpy.typing as npt

__all__ = ["window_kernel"]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]
_F = TypeVar("_F", bound=Callable[..., Any])


def _jit(**options: Any) -> Callable[[_F], _F]:
    """``numba.njit`` (numpy error model: x/0 gives inf/nan as numpy does) for mypy."""
    options.setdefault("error_model", "numpy")
    return cast(Callable[[_F], _F], numba.njit(**options))


@_jit(cache=True, inline="always")
def _newton_monic(r: float, b: float, c: float, d: float) -> float:
    """One Newton step on u^3 + b u^2 + c u + d (no step where the derivative vanishes)."""
    f = ((r + b) * r + c) * r + d
    fp = (3.0 * r + 2.0 * b) * r + c
    return r - f / fp if fp != 0.0 else r


@_jit(cache=True)
def _cubic_roots(c3: float, c2: float, c1: float, c0: float, out: FloatArray) -> None:
    """Real roots of c3 u^3 + c2 u^2 + c1 u + c0 into out (3,), NaN where absent.

    The formulas and their order of operations are those of ``stability._real_cubic_roots``.
    """
    nan = math.nan
    out[0] = nan
    out[1] = nan
    out[2] = nan
    if c3 != 0.0:
        b = c2 / c3
        c = c1 / c3
        d = c0 / c3
        p = c - b * b / 3.0
        q = 2.0 * math.pow(b, 3.0) / 27.0 - b * c / 3.0 + d  # numpy's b**3 is pow()
        shift = -b / 3.0
        disc = (q / 2.0) ** 2 + math.pow(p / 3.0, 3.0)
        if disc < 0.0:
            r = 2.0 * math.sqrt(-p / 3.0)
            arg = min(max(3.0 * q / (p * r), -1.0), 1.0)
            theta = math.acos(arg) / 3.0
            t0 = r * math.cos(theta) + shift
            t1 = r * math.cos(theta - 2.0 * math.pi / 3.0) + shift
            t2 = r * math.cos(theta - 2.0 * math.pi * 2.0 / 3.0) + shift
            r1 = t0
            if abs(t1) > abs(r1):
                r1 = t1
            if abs(t2) > abs(r1):
                r1 = t2
            for _ in range(3):
                r1 = _newton_monic(r1, b, c, d)
            if r1 != 0.0:
                prod = -d / r1
                total = (c - prod) / r1
                disc2 = max(total * total - 4.0 * prod, 0.0)
                r2 = 0.5 * (total + math.copysign(math.sqrt(disc2), total))
                r3 = prod / r2 if r2 != 0.0 else 0.0
                t0, t1, t2 = r1, r2, r3
            out[0] = (t0 - shift) + shift
            out[1] = (t1 - shift) + shift
            out[2] = (t2 - shift) + shift
        else:
            big = -math.copysign(np.cbrt(abs(q) / 2.0 + math.sqrt(disc)), q)
            t = big - p / (3.0 * big) if big != 0.0 else 0.0
            out[0] = t + shift
        for _ in range(2):
            for i in range(3):
                r_i = out[i]
                if r_i == r_i:  # not NaN
                    out[i] = _newton_monic(r_i, b, c, d)
    elif c2 != 0.0:
        a, b, c = c2, c1, c0
        disc = b * b - 4.0 * a * c
        if disc >= 0.0:
            big = -0.5 * (b + math.copysign(math.sqrt(disc), b))
            out[0] = big / a
            if big != 0.0:
                out[1] = c / big


@_jit(cache=True, inline="always")
def _crossings(ends: FloatArray, level: float) -> int:
    """Monotone pieces between consecutive ``ends`` (5,) whose open range contains level."""
    count = 0
    for j in range(4):
        a = ends[j]
        b = ends[j + 1]
        lo = a if a <= b else b
        hi = b if a <= b else a
        if a != a or b != b:  # NaN: numpy's minimum/maximum give NaN, no crossing
            continue
        if lo < level < hi:
            count += 1
    return count


@_jit(cache=True)
def _kernel(
    A4: FloatArray,
    A2: FloatArray,
    A0: FloatArray,
    B3: FloatArray,
    B1: FloatArray,
    windows: FloatArray,
    omega: FloatArray,
    spin: FloatArray,
    is_max: BoolArray,
    vertical: BoolArray,
) -> None:
    inf = math.inf
    nan = math.nan
    u = np.empty(3)
    ends = np.empty(5)
    brk = np.empty(3)
    edges = np.empty(5)
    for i in range(A4.shape[0]):
        a4, a2, a0, b3, b1 = A4[i], A2[i], A0[i], B3[i], B1[i]
        _cubic_roots(-a4 * b3, a2 * b3 - 3.0 * a4 * b1, 3.0 * a0 * b3 - a2 * b1, a0 * b1, u)
        for j in range(3):
            if not u[j] > 0.0:
                u[j] = nan
        # sort three values ascending, NaN last
        for j in range(2):
            for k in range(2 - j):
                x, y = u[k], u[k + 1]
                if (x != x and y == y) or (x == x and y == y and y < x):
                    u[k], u[k + 1] = y, x
        if a0 != 0.0:
            f0 = inf if a0 > 0.0 else -inf
        elif b1 != 0.0:
            f0 = -a2 / b1
        elif a2 != 0.0:
            f0 = inf if a2 > 0.0 else -inf
        else:
            f0 = 0.0
        finf = inf if a4 > 0.0 else 0.0
        ends[0] = f0
        ends[4] = finf
        for j in range(3):
            w = math.sqrt(u[j])
            w2 = w * w
            s = -((a4 * w2 + a2) * w2 + a0) / (w * (b3 * w2 + b1))
            omega[i, j] = w
            spin[i, j] = s
            ends[j + 1] = s if s == s else finf
        for j in range(3):
            s = spin[i, j]
            prev = f0 if j == 0 else ends[j]
            is_max[i, j] = s == s and s > prev
        degree = 4 if a4 > 0.0 else 3
        if a0 == 0.0:
            degree -= 1
            if b1 == 0.0:
                degree -= 1
        count_b = 0
        for j in range(3):
            s = spin[i, j]
            x = abs(s) if s == s else nan
            brk[j] = x if x > 0.0 else nan
        for j in range(2):
            for k in range(2 - j):
                x, y = brk[k], brk[k + 1]
                if (x != x and y == y) or (x == x and y == y and y < x):
                    brk[k], brk[k + 1] = y, x
        edges[0] = 0.0
        for j in range(3):
            edges[j + 1] = brk[j]
            if brk[j] == brk[j]:
                count_b += 1
        edges[4] = nan
        edges[count_b + 1] = inf
        for j in range(2):
            windows[i, j, 0] = nan
            windows[i, j, 1] = nan
        n_windows = 0
        open_lower = nan
        vert = b1 < 0.0 or (b1 == 0.0 and a0 == 0.0)
        vertical[i] = vert
        for k in range(4):
            lo = edges[k]
            hi = edges[k + 1]
            valid = hi == hi and lo == lo
            if not valid:
                test = 1.0
            elif hi == inf or hi == -inf:
                test = 2.0 * lo if lo > 0 else 1.0
            else:
                test = 0.5 * (lo + hi)
            count = _crossings(ends, test) + _crossings(ends, -test)
            stable = valid and count == degree and vert
            if stable and open_lower != open_lower:
                open_lower = lo
            if not stable and open_lower == open_lower and valid:
                idx = min(n_windows, 1)
                windows[i, idx, 0] = open_lower
                windows[i, idx, 1] = lo
                n_windows += 1
                open_lower = nan
            if stable and (hi == inf or hi == -inf):
                idx = min(n_windows, 1)
                windows[i, idx, 0] = open_lower
                windows[i, idx, 1] = inf
                n_windows += 1
                open_lower = nan


def window_kernel(
    A4: FloatArray, A2: FloatArray, A0: FloatArray, B3: FloatArray, B1: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray, BoolArray, BoolArray]:
    """Windows (n, 2, 2), extrema omega (n, 3), spins (n, 3), is_max (n, 3), vertical (n,).

    Inputs are 1-d float64 arrays of one length n: the coefficients of Eq. (16). The outputs
    are those of :class:`hovertop.stability.KernelResult`, in the same order.
    """
    a4, a2, a0, b3, b1 = (np.ascontiguousarray(v, dtype=np.float64) for v in (A4, A2, A0, B3, B1))
    n = a4.shape[0]
    windows = np.empty((n, 2, 2))
    omega = np.empty((n, 3))
    spin = np.empty((n, 3))
    is_max = np.empty((n, 3), dtype=np.bool_)
    vertical = np.empty(n, dtype=np.bool_)
    _kernel(a4, a2, a0, b3, b1, windows, omega, spin, is_max, vertical)
    return windows, omega, spin, is_max, vertical
