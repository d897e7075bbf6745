"""Scan a grid, then refine: the roots and edges that every study of the package looks for.

A study of the top asks where something happens along one parameter (a height, a spin, a
mass, a temperature): where a smooth function crosses zero (a force balance, a curvature),
or where a yes/no property starts or stops holding (a spin window exists, the hover is
stable). Each is found the same way: a coarse scan on a grid brackets every change, and each
bracket is refined, by a root finder for a function or by bisection for a property. This
module writes that once. It is pure numerics (numpy and scipy, no physics, no units): the
parameter and the tolerances are in whatever units the caller's grid is in.

Primitives
----------
- :func:`sign_changes`: the cells of a grid where sampled values change sign.
- :func:`refine_root`: one bracketed root (brentq; bisection on the sign first where the
  function is infinite at an end).
- :func:`grid_roots`: every root bracketed on a grid, refined by brentq, or all at once by
  vectorised regula falsi (Illinois) when the function is vectorised.
- :func:`bisect_edge`: the boundary between a point where a property holds and one where it
  does not (scalar property).
- :func:`bisect_edges`: many such boundaries refined together, one call of a vectorised
  property per round (bisection, or multisection with several points per bracket).
- :func:`runs`, :func:`indicator_intervals`: the intervals where a property holds on a grid,
  with every edge inside the grid refined by :func:`bisect_edges`.
- :func:`expand_bracket`: a doubling scan outwards from a point, for an edge whose distance
  is not known in advance.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import numpy.typing as npt
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from hovertop.errors import InvalidParameterError

__all__ = [
    "bisect_edge",
    "bisect_edges",
    "expand_bracket",
    "grid_roots",
    "indicator_intervals",
    "refine_root",
    "runs",
    "sign_changes",
]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.intp]
BoolArray = npt.NDArray[np.bool_]

#: Steps of the vectorised regula falsi at most (it converges in ~10; with the bisection
#: safeguard a bracket at least halves every three steps, so 200 reach any float spacing).
_ILLINOIS_ITERATIONS = 200
#: Rounds of bisection before :func:`bisect_edge` gives up shrinking (2^-200 of any bracket
#: is far below the spacing of floats, so the no-progress test ends the loop first).
_MAX_ROUNDS = 200


def sign_changes(values: ArrayLike, direction: int = 0) -> IntArray:
    """Indices i of the cells [x_i, x_{i+1}] of a grid in which sampled values change sign.

    A cell brackets a root when f_i != 0 and f_i f_{i+1} <= 0, so a value exactly zero on the
    grid is found once, as the right end of the cell before it (a zero at the first point is
    not reported: :func:`grid_roots` adds it). Cells with a NaN at either end are skipped.

    Parameters
    ----------
    values : array_like, shape (n,)
        f at the grid points, in order.
    direction : {0, 1, -1}
        0: every change; +1: only rising ones (f_i < 0); -1: only falling ones (f_i > 0).

    Returns
    -------
    ndarray of int, shape (k,)
        The cell indices, increasing.
    """
    f = np.asarray(values, dtype=float)
    left, right = f[:-1], f[1:]
    # signs, not the product of the values: that underflows to 0 for tiny values
    cell = (
        (left != 0.0) & (np.sign(left) * np.sign(right) <= 0.0) & ~np.isnan(left) & ~np.isnan(right)
    )
    if direction == 1:
        cell &= left < 0.0
    elif direction == -1:
        cell &= left > 0.0
    elif direction != 0:
        raise InvalidParameterError(f"direction must be 0, 1 or -1; got {direction!r}.")
    return np.nonzero(cell)[0]


def refine_root(
    fn: Callable[[float], float],
    a: float,
    b: float,
    *,
    xtol: float,
    rtol: float | None = None,
    fa: float | None = None,
    fb: float | None = None,
) -> float:
    """The root of a scalar function in the bracket [a, b] (f(a), f(b) of opposite signs).

    brentq to ``xtol`` (and ``rtol``, default scipy's). Where f is infinite at an end (e.g.
    -inf where a barrier does not exist; an infinity counts with its sign), the bracket is
    first bisected on the sign of f until both ends are finite, then brentq finishes; if an
    end stays infinite down to a bracket of ``xtol``, the finite end is returned. f must not
    be NaN. ``fa``, ``fb``: f(a) and f(b) where the caller has them (saves two calls).
    Units: those of a, b.
    """
    fa = float(fn(a)) if fa is None else float(fa)
    fb = float(fn(b)) if fb is None else float(fb)
    while not (math.isfinite(fa) and math.isfinite(fb)):
        if abs(b - a) <= xtol:
            return float(b if math.isfinite(fb) else a)
        mid = 0.5 * (a + b)
        fm = float(fn(mid))
        if fm == 0.0:
            return mid
        if (fm > 0.0) == (fa > 0.0):
            a, fa = mid, fm
        else:
            b, fb = mid, fm
    if fa == 0.0:
        return float(a)
    if fb == 0.0:
        return float(b)
    kwargs = {} if rtol is None else {"rtol": rtol}
    return float(brentq(fn, a, b, xtol=xtol, **kwargs))


def _scalar(fn: Callable[[FloatArray], FloatArray]) -> Callable[[float], float]:
    """A vectorised function called at one point."""
    return lambda x: float(fn(np.array([x], dtype=float))[0])


def _illinois(
    fn: Callable[[FloatArray], FloatArray],
    a: FloatArray,
    b: FloatArray,
    fa: FloatArray,
    fb: FloatArray,
    xtol: float,
) -> FloatArray:
    """Regula falsi with the Illinois modification on every bracket at once.

    Each bracket [a, b] keeps a sign change; it is done when |b - a| <= xtol or f(b) = 0, so
    its root is within ``xtol`` of the returned b. A bracket that has not halved in two
    steps takes a bisection step (the safeguard that bounds the steps for flat functions).
    """
    width = np.abs(b - a)
    before = np.full_like(width, np.inf)  # the width one step ago
    long_before = np.full_like(width, np.inf)  # and two steps ago
    done = (width <= xtol) | (fb == 0.0)
    for _ in range(_ILLINOIS_ITERATIONS):
        if np.all(done):
            break
        with np.errstate(invalid="ignore", divide="ignore"):
            c = b - fb * (b - a) / (fb - fa)
        slow = width > 0.5 * long_before
        bisect = slow | ~np.isfinite(c) | (c == a) | (c == b)
        c = np.where(bisect, 0.5 * (a + b), c)
        fc = np.where(done, fb, fn(np.where(done, b, c)))
        swap = np.sign(fc) != np.sign(fb)
        keep_fa = np.where(bisect, fa, 0.5 * fa)  # Illinois: halve the value of the end kept
        new_a, new_fa = np.where(swap, b, a), np.where(swap, fb, keep_fa)
        a, fa = np.where(done, a, new_a), np.where(done, fa, new_fa)
        b, fb = np.where(done, b, c), np.where(done, fb, fc)
        long_before, before, width = before, width, np.abs(b - a)
        done |= (width <= xtol) | (fb == 0.0)
    return b


def grid_roots(
    fn: Callable[[FloatArray], FloatArray],
    grid: ArrayLike,
    *,
    xtol: float,
    values: ArrayLike | None = None,
    rtol: float | None = None,
    direction: int = 0,
    cells: Callable[[IntArray], IntArray] | None = None,
    vectorised: bool = False,
) -> FloatArray:
    """Roots of a vectorised function bracketed by sign changes on a grid, refined.

    Parameters
    ----------
    fn : callable
        f(x) for an array of x (same units as ``grid``), returning an array of floats.
    grid : array_like, shape (n,)
        Increasing or decreasing points at which f is scanned (one call).
    xtol, rtol : float
        Tolerances of the refinement, absolute (units of the grid) and relative.
    values : array_like, shape (n,), optional
        f on the grid, when the caller has it already (then the scan costs no call).
    direction : {0, 1, -1}
        Which sign changes count (:func:`sign_changes`), along the grid's order.
    cells : callable, optional
        Picks among the bracketing cells (e.g. ``lambda i: i[:1]`` for the first root).
    vectorised : bool
        False: each bracket refined by brentq (:func:`refine_root`) with f called at one point
        at a time. True: all brackets refined together by regula falsi (Illinois), one call
        of f per step (~10 steps); it stops when every bracket is narrower than ``xtol``, so
        each root is within ``xtol`` of a true one either way.

    Returns
    -------
    ndarray, shape (k,)
        The roots in the grid's order (two roots closer than ``xtol``, in neighbouring cells,
        may come out in either order). A grid point where f is exactly zero is a root.
    """
    x = np.asarray(grid, dtype=float)
    values = np.asarray(fn(x) if values is None else values, dtype=float)
    idx = sign_changes(values, direction)
    if cells is not None:
        idx = cells(idx)
    exact = x[:1] if values[0] == 0.0 and cells is None and direction == 0 else x[:0]
    if idx.size == 0:
        return exact.copy()
    if vectorised:
        refined = _illinois(fn, x[idx], x[idx + 1], values[idx], values[idx + 1], xtol)
        refined = np.where(values[idx + 1] == 0.0, x[idx + 1], refined)
    else:
        one = _scalar(fn)
        refined = np.array(
            [refine_root(one, float(x[i]), float(x[i + 1]), xtol=xtol, rtol=rtol) for i in idx]
        )
    return np.concatenate([exact, refined])


def bisect_edge(
    holds: Callable[[float], bool | None],
    inside: float,
    outside: float,
    *,
    xtol: float = 0.0,
    rtol: float = 0.0,
    max_rounds: int = _MAX_ROUNDS,
) -> float:
    """Boundary between ``inside`` (where ``holds`` is true) and ``outside`` (where it is not).

    Bisection until |outside - inside| <= xtol + rtol |inside|, for ``max_rounds`` rounds,
    or until the middle of the bracket is one of its ends (the spacing of floats). ``holds``
    may return None where the point cannot be judged: the refinement then stops there.
    Returns the middle of the final bracket (units of ``inside``).
    """
    for _ in range(max_rounds):
        if abs(outside - inside) <= xtol + rtol * abs(inside):
            break
        middle = 0.5 * (inside + outside)
        if middle in (inside, outside):
            break
        verdict = holds(middle)
        if verdict is None:
            break
        if verdict:
            inside = middle
        else:
            outside = middle
    return float(0.5 * (inside + outside))


def bisect_edges(
    holds: Callable[[FloatArray], ArrayLike],
    inside: ArrayLike,
    outside: ArrayLike,
    *,
    xtol: float = 0.0,
    rtol: float = 0.0,
    sections: int = 2,
    max_rounds: int = _MAX_ROUNDS,
) -> tuple[FloatArray, FloatArray]:
    """:func:`bisect_edge` for many brackets at once, one call of a vectorised ``holds``.

    Each round judges ``sections - 1`` evenly spaced points inside every bracket still wider
    than ``xtol + rtol |inside|`` (2: bisection; more: multisection, fewer rounds for more
    points per call) and shrinks it to the first change of ``holds`` seen from ``inside``.

    Parameters
    ----------
    holds : callable
        Array of points -> array of bool (the property at each).
    inside, outside : array_like, shape (k,)
        Bracket ends where the property holds and where it fails (units of the parameter).
    xtol, rtol : float
        Stop when |outside - inside| <= xtol + rtol |inside| (for every bracket).
    sections : int
        Sub-intervals per bracket and round (>= 2).
    max_rounds : int
        Rounds at most.

    Returns
    -------
    (inside, outside) : ndarray, ndarray
        The final brackets; their middle is the estimate of each edge, ``inside`` the last
        point known to hold.
    """
    if sections < 2:
        raise InvalidParameterError(f"sections must be >= 2; got {sections!r}.")
    a = np.array(inside, dtype=float).ravel()
    b = np.array(outside, dtype=float).ravel()
    fractions = np.arange(1, sections) / sections
    for _ in range(max_rounds):
        width = np.abs(b - a)
        active = np.nonzero((width > xtol + rtol * np.abs(a)) & (width > 0.0))[0]
        if active.size == 0:
            break
        if sections == 2:  # plain bisection: the middle as every scalar bisection takes it
            pts = (0.5 * (a[active] + b[active]))[:, None]
        else:
            pts = a[active, None] + (b - a)[active, None] * fractions  # (k, sections - 1)
        middle = 0.5 * (a[active] + b[active])
        crowded = (pts[:, 0] == a[active]) | (pts[:, -1] == b[active])
        pts[crowded] = middle[crowded, None]  # too narrow to multisect: bisect
        stuck = (middle == a[active]) | (middle == b[active])
        if np.all(stuck):
            break  # the brackets are as narrow as floats allow
        flags = np.asarray(holds(pts.ravel()), dtype=bool).reshape(pts.shape)
        all_hold = flags.all(axis=1)
        first_bad = np.argmin(flags, axis=1)
        rows = np.arange(active.size)
        new_b = np.where(all_hold, b[active], pts[rows, first_bad])
        prev = pts[rows, np.maximum(first_bad - 1, 0)]
        new_a = np.where(all_hold, pts[:, -1], np.where(first_bad > 0, prev, a[active]))
        a[active] = np.where(stuck, a[active], new_a)
        b[active] = np.where(stuck, b[active], new_b)
    return a, b


def runs(flags: ArrayLike) -> list[tuple[int, int]]:
    """The runs of True in a boolean sequence, as inclusive index pairs (first, last)."""
    f = np.concatenate([[False], np.asarray(flags, dtype=bool), [False]])
    change = np.nonzero(np.diff(f.astype(np.int8)))[0]
    return [(int(i), int(j) - 1) for i, j in zip(change[::2], change[1::2], strict=True)]


def indicator_intervals(
    holds: Callable[[FloatArray], ArrayLike],
    grid: ArrayLike,
    *,
    flags: ArrayLike | None = None,
    xtol: float = 0.0,
    rtol: float = 0.0,
    sections: int = 2,
    max_rounds: int = _MAX_ROUNDS,
) -> FloatArray:
    """Intervals of a parameter where a property holds, from a grid scan refined at the edges.

    The property is judged on ``grid`` (or given as ``flags``); each run of grid points where
    it holds is one interval, and every edge between a point that holds and its neighbour
    that does not is refined by :func:`bisect_edges` (all edges together; the estimate is the
    middle of the final bracket). A run that reaches an end of the grid keeps that grid
    point, exactly, as its edge (the caller can test ``== grid[0]`` for "open there").
    Features narrower than a grid cell can be missed: the grid sets the resolution.

    Parameters
    ----------
    holds : callable
        Array of points (units of the grid) -> array of bool.
    grid : array_like, shape (n,)
        Increasing points.
    flags : array_like of bool, shape (n,), optional
        The property on the grid, when the caller has it already.
    xtol, rtol, sections, max_rounds
        As for :func:`bisect_edges`.

    Returns
    -------
    ndarray, shape (k, 2)
        (lower, upper) of each interval: sorted, disjoint.
    """
    x = np.asarray(grid, dtype=float)
    f = np.asarray(holds(x) if flags is None else flags, dtype=bool)
    found = runs(f)
    out = np.empty((len(found), 2))
    inside: list[float] = []
    outside: list[float] = []
    slots: list[tuple[int, int]] = []
    for k, (i, j) in enumerate(found):
        out[k] = x[i], x[j]
        if i > 0:
            inside.append(float(x[i]))
            outside.append(float(x[i - 1]))
            slots.append((k, 0))
        if j < x.size - 1:
            inside.append(float(x[j]))
            outside.append(float(x[j + 1]))
            slots.append((k, 1))
    if slots:
        a, b = bisect_edges(
            holds, inside, outside, xtol=xtol, rtol=rtol, sections=sections, max_rounds=max_rounds
        )
        for (k, end), edge in zip(slots, 0.5 * (a + b), strict=True):
            out[k, end] = edge
    return out


def expand_bracket(
    holds: Callable[[float], bool],
    first_step: float,
    limit: float,
    *,
    start: float = 0.0,
    factor: float = 2.0,
) -> tuple[float, float] | None:
    """Grow a step from ``start`` until the property fails: a bracket of its edge.

    Steps ``first_step``, ``factor`` x that, ... (away from ``start``) are judged in turn;
    the first that fails and the last that held (or ``start``) bracket the edge. Returns
    (held, failed) as points, or None when every step up to ``limit`` (the largest step)
    holds. Units: those of ``start``.

    Parameters
    ----------
    holds : callable
        Point -> bool; assumed true at ``start``.
    first_step : float
        The first step (> 0), units of the parameter.
    limit : float
        The largest step tried.
    start : float
        Where the property holds.
    factor : float
        Growth of the step per trial (> 1).
    """
    if not first_step > 0.0 or not factor > 1.0:
        raise InvalidParameterError(
            f"first_step must be > 0 and factor > 1; got {first_step!r} and {factor!r}."
        )
    good, step = 0.0, first_step
    while step <= limit:
        if not holds(start + step):
            return start + good, start + step
        good, step = step, factor * step
    return None
