"""The adiabatic approximation, E_eff = m g z + mu |H| (Eq. 1).

References: finite differences of E_eff built from the exact off-axis loop field (independent
of the axial closed forms used by ``adiabatic_stiffness``), and the paper's closed-form lateral
limit h = sqrt(2/5) R.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hovertop import CurrentLoop, Top, equilibrium_mass
from hovertop.adiabatic import (
    adiabatic_frequencies,
    adiabatic_stiffness,
    effective_energy,
    lateral_stability_limit,
)

LOOP = CurrentLoop()
STEP = 1e-3  # FD step in R: truncation O(STEP^2) ~ 1e-6 relative, rounding ~1e-16/STEP^2 ~ 1e-10
FD_TOL = 1e-5


@given(h=st.floats(0.3, 1.2))
def test_stiffness_against_finite_differences_of_exact_field(h: float):
    top = Top.disk(mass=equilibrium_mass(LOOP, h), radius=0.25)
    k = adiabatic_stiffness(top, LOOP.axial_field(h))
    e = lambda x, z: effective_energy(LOOP, top, [[x, 0.0, z]])[0]  # noqa: E731
    lateral = (e(STEP, h) - 2 * e(0.0, h) + e(-STEP, h)) / STEP**2
    vertical = (e(0.0, h + STEP) - 2 * e(0.0, h) + e(0.0, h - STEP)) / STEP**2
    assert lateral == pytest.approx(k.lateral, abs=FD_TOL * max(1.0, abs(k.lateral)))
    assert vertical == pytest.approx(k.vertical, abs=FD_TOL * max(1.0, abs(k.vertical)))
    # the equilibrium mass makes the vertical force vanish: dE/dz = 0
    slope = (e(0.0, h + STEP) - e(0.0, h - STEP)) / (2 * STEP)
    assert abs(slope) < FD_TOL


def test_lateral_limit_is_sqrt_two_fifths():
    assert lateral_stability_limit(LOOP) == pytest.approx(math.sqrt(2 / 5), abs=1e-14)


def test_frequencies_nan_where_no_trap():
    h = 0.7  # above sqrt(2/5): laterally untrapped in the adiabatic picture
    top = Top.disk(mass=equilibrium_mass(LOOP, h), radius=0.25)
    vertical, lateral = adiabatic_frequencies(top, LOOP.axial_field(h))
    assert vertical > 0
    assert np.isnan(lateral)


def test_adiabatic_vertical_is_eq11():
    """Eq. (11): m d2z/dt2 = mu H'' z, so omega_z = sqrt(-mu H''/m)."""
    h = 0.55
    top = Top.disk(mass=equilibrium_mass(LOOP, h), radius=0.25)
    f = LOOP.axial_field(h)
    assert adiabatic_frequencies(top, f)[0] == pytest.approx(math.sqrt(-f.d2H / top.mass))
