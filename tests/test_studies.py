"""The scan-then-refine primitives of :mod:`hovertop.scan` against closed forms.

Every check compares with a root or an edge known exactly (zeros of sin and of polynomials,
indicators of given intervals), so nothing here compares the module with itself.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hovertop.errors import InvalidParameterError
from hovertop.scan import (
    bisect_edge,
    bisect_edges,
    expand_bracket,
    grid_roots,
    indicator_intervals,
    refine_root,
    runs,
    sign_changes,
)


def test_sign_changes_directions_and_exact_zeros() -> None:
    values = [1.0, -1.0, 0.0, 2.0, 3.0, -4.0, np.nan, 5.0]
    assert sign_changes(values).tolist() == [0, 1, 4]  # a zero counts once, NaN cells skipped
    assert sign_changes(values, direction=-1).tolist() == [0, 4]
    assert sign_changes(values, direction=1).tolist() == [1]
    with pytest.raises(InvalidParameterError, match="direction must be"):
        sign_changes(values, direction=2)


@pytest.mark.parametrize("vectorised", [False, True])
def test_roots_of_sin(vectorised: bool) -> None:
    # sin has its zeros at k pi: every one in (0.1, 20) is found, to the xtol asked (1e-13,
    # plus the rounding of k pi)
    roots = grid_roots(np.sin, np.linspace(0.1, 20.0, 200), xtol=1e-13, vectorised=vectorised)
    exact = np.pi * np.arange(1, 7)
    assert roots.shape == exact.shape
    assert np.max(np.abs(roots - exact)) < 1e-12


def test_first_and_falling_roots_of_a_cubic() -> None:
    # (x + 1) x (x - 2): rising through -1 and 2, falling through 0
    def cubic(x: np.ndarray) -> np.ndarray:
        return np.asarray((x + 1.0) * x * (x - 2.0), dtype=float)

    grid = np.linspace(-3.0, 3.0, 61)[1::2]  # no grid point on a root
    assert grid_roots(cubic, grid, xtol=1e-14, direction=-1) == pytest.approx([0.0], abs=1e-13)
    rising = grid_roots(cubic, grid, xtol=1e-14, direction=1, cells=lambda i: i[-1:])
    assert rising == pytest.approx([2.0], abs=1e-13)
    # a grid point exactly on a root is itself a root, found once
    on = grid_roots(cubic, np.linspace(-2.0, 3.0, 11), xtol=1e-14)
    assert on.tolist() == [-1.0, 0.0, 2.0]


def test_refine_root_through_an_infinite_end() -> None:
    # f = -inf below x = 0.3, then x - 0.7: brentq alone cannot start, bisection on the sign
    # reaches the finite part and brentq finishes (root 0.7 to 1e-12)
    def f(x: float) -> float:
        return -math.inf if x < 0.3 else x - 0.7

    assert refine_root(f, 0.0, 1.0, xtol=1e-13) == pytest.approx(0.7, abs=1e-12)

    # infinite right up to the change: the finite end within xtol of the jump at 0.3
    def g(x: float) -> float:
        return -math.inf if x < 0.3 else 1.0

    assert refine_root(g, 0.0, 1.0, xtol=1e-10) == pytest.approx(0.3, abs=1e-10)


def test_edges_of_known_intervals() -> None:
    # the property holds on [0.25, 1/3] and [0.7, 0.9] and at x >= 1.8 (open at the grid's end)
    def holds(x: np.ndarray) -> np.ndarray:
        x = np.asarray(x)
        return ((x >= 0.25) & (x <= 1 / 3)) | ((x >= 0.7) & (x <= 0.9)) | (x >= 1.8)

    grid = np.linspace(0.0, 2.0, 41)
    for sections in (2, 32):
        got = indicator_intervals(holds, grid, xtol=1e-12, sections=sections)
        np.testing.assert_allclose(got[:2], [[0.25, 1 / 3], [0.7, 0.9]], rtol=0, atol=1e-12)
        assert got[2, 0] == pytest.approx(1.8, abs=1e-12)
        assert got[2, 1] == grid[-1]  # open at the end: the grid point itself


def test_scalar_and_vectorised_bisection_agree_with_the_edge() -> None:
    edge = 1 / 7
    assert bisect_edge(lambda x: x < edge, 0.0, 1.0, xtol=1e-12) == pytest.approx(edge, abs=1e-12)
    # relative tolerance, and a point that cannot be judged stops the refinement
    assert bisect_edge(lambda x: x < 3e5, 1e5, 1e6, rtol=1e-9) == pytest.approx(3e5, rel=1e-9)
    stopped = bisect_edge(lambda x: None if x < 0.6 else x < 0.9, 0.0, 1.0)
    assert stopped == 0.5  # the first middle could not be judged: the bracket stays [0, 1]

    # both edges of [1/7, 5/7] at once, to the last float: the rounds stop at adjacent floats
    def inside(x: np.ndarray) -> np.ndarray:
        return (np.asarray(x) >= edge) & (np.asarray(x) <= 5 * edge)

    exact = np.array([edge, 5 * edge])
    for sections in (2, 16):
        a, b = bisect_edges(inside, [0.5, 0.5], [0.0, 1.0], sections=sections)
        assert np.all(inside(a))
        assert not np.any(inside(b))
        assert np.all(np.abs(b - a) <= 2 * np.spacing(exact))
        assert np.all(np.abs(0.5 * (a + b) - exact) <= 2 * np.spacing(exact))
    with pytest.raises(InvalidParameterError, match="sections must be"):
        bisect_edges(lambda x: x, [0.0], [1.0], sections=1)


def test_expand_bracket() -> None:
    # fails from 5.0 on: steps 0.25, 0.5, ... 4, 8 -> bracket (4, 8) of the edge
    assert expand_bracket(lambda x: x < 5.0, 0.25, 200.0) == (4.0, 8.0)
    # from 1.0 in steps of 0.25 x 4^k: 1.25 holds, 2.0 fails
    assert expand_bracket(lambda x: x < 2.0, 0.25, 200.0, start=1.0, factor=4.0) == (1.25, 2.0)
    assert expand_bracket(lambda x: True, 0.25, 200.0) is None
    assert expand_bracket(lambda x: x < 0.1, 0.25, 200.0) == (0.0, 0.25)


@settings(max_examples=150, deadline=None)
@given(
    st.lists(st.floats(-50.0, 50.0), min_size=1, max_size=6, unique=True),
    st.booleans(),
)
def test_every_root_is_within_xtol_of_a_true_root(zeros: list[float], vectorised: bool) -> None:
    # a polynomial with simple roots at ``zeros`` scanned on a grid: each returned root lies
    # within the tolerance of a true one (xtol 1e-9), and the roots come in increasing order
    zs = np.array(sorted(zeros))

    def poly(x: np.ndarray) -> np.ndarray:
        return np.asarray(np.prod(np.asarray(x)[..., None] - zs, axis=-1) / 50.0 ** len(zs))

    grid = np.linspace(-60.0, 60.0, 997)
    roots = grid_roots(poly, grid, xtol=1e-9, vectorised=vectorised)
    assert np.all(np.diff(roots) >= -1e-9)  # in order, to the tolerance (a near-double root)
    for r in roots:
        assert np.min(np.abs(zs - r)) <= 1e-9
    # every root farther than a grid cell from the others changes sign and is found
    cell = grid[1] - grid[0]
    isolated = [z for z in zs if np.sum(np.abs(zs - z) < 2 * cell) == 1]
    for z in isolated:
        assert np.min(np.abs(roots - z)) <= 1e-9


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(0.0, 10.0), min_size=2, max_size=10, unique=True),
    st.sampled_from([2, 8, 32]),
)
def test_intervals_are_sorted_disjoint_and_exact(cuts: list[float], sections: int) -> None:
    # the property holds on alternate pieces between sorted cut points; every interval edge
    # strictly inside the grid is refined to 1e-12 of a cut, and the intervals are sorted and
    # disjoint; pieces wider than two cells are all found
    c = np.array(sorted(cuts))

    def holds(x: np.ndarray) -> np.ndarray:
        return np.asarray(np.searchsorted(c, np.asarray(x), side="right") % 2 == 1)

    grid = np.linspace(-0.5, 10.5, 221)
    got = indicator_intervals(holds, grid, xtol=1e-12, sections=sections)
    flat = got.ravel()
    assert np.all(np.diff(flat) >= 0)
    assert np.all(got[:, 1] >= got[:, 0])
    if got.size:
        assert np.all(got[1:, 0] > got[:-1, 1])
    for edge in flat:
        if grid[0] < edge < grid[-1]:
            assert np.min(np.abs(c - edge)) <= 1e-12
    cell = grid[1] - grid[0]
    pieces = [(c[i], c[i + 1]) for i in range(0, len(c) - 1, 2)]
    wide = [
        p
        for p in pieces
        if p[1] - p[0] > 2 * cell
        and all(abs(p[0] - q) > 2 * cell for q in c if q != p[0])
        and all(abs(p[1] - q) > 2 * cell for q in c if q != p[1])
    ]
    for lo, hi in wide:
        assert np.any((np.abs(got[:, 0] - lo) <= 1e-12) & (np.abs(got[:, 1] - hi) <= 1e-12))


def test_runs() -> None:
    assert runs([True, True, False, True, False, False, True]) == [(0, 1), (3, 3), (6, 6)]
    assert runs([False, False]) == []


def test_tiny_values_of_one_sign_are_no_sign_change() -> None:
    # 1e-200 x 1e-200 underflows to 0: the test must use the signs, not the product
    assert sign_changes([1e-200, 1e-200, -1e-200]).tolist() == [1]


@pytest.mark.parametrize("vectorised", [False, True])
def test_roots_of_a_flat_quadratic_through_a_grid_point(vectorised: bool) -> None:
    # (x - 6.1e-5)(x + 6e-8)/2500 is ~1e-15 near its roots and a grid point sits between
    # them: regula falsi steps there are tiny far from the root (a stop on the step size
    # returned 6e-8 off); the bracket-width stop keeps both within xtol = 1e-9
    zs = np.array([-5.960464477539063e-08, 6.103515625e-05])

    def quad(x: np.ndarray) -> np.ndarray:
        return np.asarray((x - zs[0]) * (x - zs[1]) / 2500.0)

    roots = grid_roots(quad, np.linspace(-60.0, 60.0, 997), xtol=1e-9, vectorised=vectorised)
    np.testing.assert_allclose(roots, zs, rtol=0, atol=1e-9)
