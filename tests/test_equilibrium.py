"""Equilibrium on the axis (Eq. 8) and vertical stability (Eq. 11).

References: the closed-form loop field Eq. (18) (typed out here), whose lift 3 h (1+h^2)^(-5/2)
peaks at h = R/2 with value 3/2 (5/4)^(-5/2) = 0.85865 m0 g; and the point dipole, whose
equilibrium height solves m = 3 mu p / (2 pi h^4) in closed form.
"""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from hovertop import CurrentLoop, NoEquilibriumError, PointDipole
from hovertop.equilibrium import (
    equilibrium_heights,
    equilibrium_mass,
    maximum_lift,
    scanned_roots,
    vertical_stability_height,
)

LOOP = CurrentLoop()
ROOT_TOL = 1e-12  # brentq with xtol 1e-14 on a smooth function
PEAK_LIFT = 1.5 * 1.25**-2.5  # 3 h (1+h^2)^(-5/2) at h = 1/2


def closed_form_lift(h: float) -> float:
    return 3 * h * (1 + h * h) ** -2.5  # Eq. (18): mu H' with mu = H0 = R = 1


@given(h=st.floats(0.01, 5.0))
def test_mass_for_height_is_eq8(h: float):
    assert equilibrium_mass(LOOP, h) == pytest.approx(closed_form_lift(h), rel=ROOT_TOL)


@given(h=st.floats(0.51, 3.0))
def test_heights_for_mass_invert_eq8(h: float):
    eq = equilibrium_heights(LOOP, closed_form_lift(h))
    assert len(eq.heights) == 2  # one below R/2 (vertically unstable) and one above
    assert eq.vertically_stable == (False, True)
    assert eq.stable_heights[0] == pytest.approx(h, rel=1e-9)


def test_maximum_lift_and_h_min():
    best = maximum_lift(LOOP)
    assert best.height == pytest.approx(0.5, abs=ROOT_TOL)
    assert best.lift == pytest.approx(PEAK_LIFT, rel=ROOT_TOL)
    assert vertical_stability_height(LOOP) == pytest.approx(0.5, abs=ROOT_TOL)


def test_too_heavy_is_explained_with_numbers():
    with pytest.raises(NoEquilibriumError) as info:
        equilibrium_heights(LOOP, 0.95)
    text = str(info.value)
    assert "0.95" in text
    assert f"{PEAK_LIFT:.4g}" in text
    assert "h = 0.5 R" in text
    assert "%" in text  # the remedy says by how much


def test_dipole_equilibrium_closed_form():
    """Dipole base p along -z: H = -p/(2 pi z^3), lift 3 p/(2 pi z^4) for mu = 1."""
    p = 4.0
    dip = PointDipole(moment=-p)
    h = 1.3
    mass = 3 * p / (2 * math.pi * h**4)
    assert equilibrium_mass(dip, h) == pytest.approx(mass, rel=1e-12)
    eq = equilibrium_heights(dip, mass, height_range=(0.2, 10.0))
    assert eq.heights == pytest.approx((h,), rel=1e-9)
    assert eq.vertically_stable == (True,)  # a dipole's |H| is convex: no h_min


class _GrowingField:
    """|H| = 1 + z grows upward: the force on an antiparallel moment points down."""

    def axial_derivatives(self, heights, order=2):
        import numpy as np

        z = np.atleast_1d(np.asarray(heights, dtype=float))
        rows = [-(1 + z), -np.ones_like(z)] + [np.zeros_like(z)] * (order - 1)
        return np.array(rows[: order + 1])


def test_no_lift_where_the_field_grows_upward():
    with pytest.raises(NoEquilibriumError, match=r"no mass hovers at height 0\.3 R"):
        equilibrium_mass(_GrowingField(), 0.3)


def test_vertically_stable_from_the_surface():
    """A dipole's |H| is convex everywhere above it: stability starts at the lowest height."""
    dip = PointDipole(moment=-1.0)
    assert vertical_stability_height(dip, (0.1, 5.0)) == pytest.approx(0.1)


def test_scanned_roots_of_the_loop_against_brentq_on_the_closed_form():
    """The loop's force balance 3 h (1 + h^2)^(-5/2) = m (Eq. 18), two roots for m below the
    peak lift: scanned_roots on the closed form agrees with scalar brentq on it (ROOT_TOL),
    and equilibrium_heights on the loop source finds the same heights; a skipped jump cell
    gives no root."""
    import numpy as np
    from scipy.optimize import brentq

    m = 0.8 * PEAK_LIFT
    grid = np.linspace(1e-3, 20.0, 4001)
    found = scanned_roots(lambda h: 3 * h * (1 + h * h) ** -2.5 - m, grid, xtol=1e-14)
    expected = [
        brentq(lambda h: closed_form_lift(h) - m, 1e-3, 0.5, xtol=1e-14),
        brentq(lambda h: closed_form_lift(h) - m, 0.5, 20.0, xtol=1e-14),
    ]
    assert found == pytest.approx(expected, abs=ROOT_TOL)
    assert list(equilibrium_heights(LOOP, m).heights) == pytest.approx(expected, abs=ROOT_TOL)
    residual = lambda h: 3 * h * (1 + h * h) ** -2.5 - m  # noqa: E731
    cells = np.zeros(grid.size - 1, dtype=bool)
    cells[np.searchsorted(grid, expected[0]) - 1] = True
    only = scanned_roots(residual, grid, xtol=1e-14, jumps=cells)
    assert only == pytest.approx(expected[1:], abs=ROOT_TOL)
