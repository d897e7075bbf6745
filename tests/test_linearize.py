"""Numerical linearisation of the full model (hovertop.linearize).

Independent references: the paper's secular quartic (Eq. 16) and vertical mode (Eq. 11) for
the axisymmetric loop, which the finite-difference Jacobian of the full equations must
reproduce; the analytic spin windows; the adiabatic stiffness (Eq. 1) for the linear response
of the equilibrium to a small tilt; the Hamiltonian pairing of eigenvalues.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hovertop import CurrentLoop, Top, equilibrium_mass, mode_frequencies, spin_windows
from hovertop.adiabatic import adiabatic_stiffness
from hovertop.dynamics import System
from hovertop.linearize import (
    full_equilibrium,
    linear_modes,
    mass_window_at_spin,
    numerical_spin_windows,
    tilt_scan,
)
from hovertop.region import stability_region

LOOP = CurrentLoop()
SHAPE = Top.disk(mass=1.0, radius=0.25)
MODE_RTOL = 1e-6  # the target; the Richardson FD Jacobian is good to ~1e-10
EDGE_RTOL = 1e-6  # same target for the window edges (bisection to 1e-10)


def disk_system(h: float, a: float = 0.25, tilt: float = 0.0) -> System:
    return System(LOOP, Top.disk(mass=equilibrium_mass(LOOP, h), radius=a), tilt)


def eq18(h: float) -> tuple[float, float, float]:
    """H, H', H'' on the loop's axis (Eq. 18, typed out; H0 = R = 1, field pointing down)."""
    s = 1.0 + h * h
    return -(s**-1.5), 3.0 * h * s**-2.5, 3.0 * (1.0 - 4.0 * h * h) * s**-3.5


def typed_quartic(h: float, a: float, spin: float) -> np.ndarray:
    """Roots of Eq. (16) for the thin disk (I1 = m a^2/4, I3 = m a^2/2, m = H' by Eq. 8)."""
    H, dH, d2H = eq18(h)
    m = dH
    I1, I3 = m * a * a / 4, m * a * a / 2
    return np.roots(
        [
            2 * m * I1,
            -2 * m * I3 * spin,
            -(I1 * d2H + 2 * m * H),
            I3 * spin * d2H,
            -(0.5 * dH**2 - H * d2H),
        ]
    )


@settings(max_examples=15, deadline=None)
@given(h=st.floats(0.505, 0.65), a=st.floats(0.15, 0.35), frac=st.floats(0.05, 0.95))
def test_modes_reproduce_the_quartic(h: float, a: float, frac: float):
    system = disk_system(h, a)
    (w,) = spin_windows(system.top, LOOP.axial_field(h)) or (None,)
    if w is None:
        return
    spin = w.lower + frac * w.width
    numeric = linear_modes(system, spin)
    assert numeric.stable
    # the quartic and the vertical mode sqrt(-mu H''/m) (Eq. 11), typed from the paper
    quartic = np.abs(typed_quartic(h, a, spin).real)
    vertical = math.sqrt(-eq18(h)[2] / eq18(h)[1])
    expected = np.sort(np.append(quartic, vertical))[::-1]
    np.testing.assert_allclose(numeric.frequencies, expected, rtol=MODE_RTOL)
    # and the analytic modes of hovertop.stability agree with both
    analytic = np.abs(mode_frequencies(system.top, LOOP.axial_field(h), spin).frequencies.real)
    np.testing.assert_allclose(np.sort(analytic), np.sort(quartic), rtol=MODE_RTOL)


@pytest.mark.parametrize("h", [0.55, 0.64])
def test_windows_reproduce_the_analytic_edges(h: float):
    system = disk_system(h)
    (analytic,) = spin_windows(system.top, LOOP.axial_field(h))
    (numeric,) = numerical_spin_windows(system, spin_max=30.0, n_scan=61)
    assert numeric.lower == pytest.approx(analytic.lower, rel=EDGE_RTOL)
    assert numeric.upper == pytest.approx(analytic.upper, rel=EDGE_RTOL)


def test_eigenvalues_pair_up_hamiltonian():
    """A Hamiltonian linearisation has eigenvalues in +-lambda pairs (stable or not)."""
    system = disk_system(0.56, tilt=0.2)
    for spin in (4.0, 12.0, 25.0):
        lam = linear_modes(system, spin).eigenvalues
        scale = np.max(np.abs(lam))
        for value in lam:
            assert np.min(np.abs(lam + value)) < 1e-7 * scale


def test_untilted_equilibrium_is_eq8():
    """The full model's force balance puts the top of mass 3h(1+h^2)^(-5/2) (Eq. 8 with
    Eq. 18, typed here) at height h on the axis, axis up (root finder to ~1e-14)."""
    h = 0.58
    top = Top.disk(mass=eq18(h)[1], radius=0.25)
    eq = full_equilibrium(System(LOOP, top), [0.0, 0.0, 0.6])
    np.testing.assert_allclose(eq.position, [0.0, 0.0, h], atol=1e-12)
    np.testing.assert_allclose(eq.axis, [0.0, 0.0, 1.0], atol=1e-12)


@pytest.mark.parametrize("h", [0.53, 0.57])
def test_small_tilt_displacement_is_the_adiabatic_linear_response(h: float):
    """x / tilt -> -m g / k_lateral as the tilt -> 0 (balance of Eq. 1's force and gravity)."""
    system0 = disk_system(h)
    k = adiabatic_stiffness(system0.top, LOOP.axial_field(h)).lateral
    tilt = 1e-3  # degrees: the nonlinear correction is ~(x/R)^2 ~ 1e-8
    eq = full_equilibrium(disk_system(h, tilt=tilt))
    expected = -system0.top.mass * math.sin(math.radians(tilt)) / k
    assert eq.position[0] == pytest.approx(expected, rel=1e-4)
    assert eq.residual < 1e-11
    # the axis follows the local field: antiparallel to H at the new point
    H = LOOP.field(eq.position[np.newaxis, :])[0]
    np.testing.assert_allclose(eq.axis, -H / np.linalg.norm(H), atol=1e-12)


def test_untilted_mass_window_matches_the_linear_theory():
    """At tilt 0 the masses stable at spin 12 are those whose height has 12 in its window."""
    row = mass_window_at_spin(LOOP, SHAPE, 12.0, 0.0, n_scan=16, rtol=1e-9)
    heights = np.linspace(0.5 + 1e-9, 0.66, 40001)
    region = stability_region(LOOP, SHAPE, heights)
    inside = (region.windows[:, 0, 0] < 12.0) & (region.windows[:, 0, 1] > 12.0)
    assert row.mass_min == pytest.approx(region.masses[inside].min(), rel=1e-5)
    assert row.mass_max == pytest.approx(region.masses[inside].max(), rel=1e-5)


#: The level base's largest lift, max of 3 z (1 + z^2)^(-5/2) (Eq. 18) at z = R/2, units of m0.
LEVEL_LIFT = 1.5 * 1.25**-2.5
#: m(h_c1), h_c1 = sqrt(2/5) R: where the on-axis equilibrium branch meets a second one (the
#: lateral stiffness of Eq. 1 vanishes), Eq. 8 with Eq. 18.
MASS_AT_HC1 = 3 * math.sqrt(0.4) * 1.4**-2.5


def test_tilt_shrinks_the_mass_window():
    """Small tilts: the heavy edge is the fold at h = R/2 moved off the axis, its mass growing
    like tilt^2 (the fold is a maximum of the lift, even in x); the light edge is the unfolded
    pitchfork at h_c1, a fold whose mass lies above m(h_c1) by ~tilt^(2/3) (the normal form of
    an imperfect pitchfork). The level base's window is the closed-form fold and a spin edge.
    """
    rows = tilt_scan(LOOP, SHAPE, 12.0, [0.0, 0.05, 0.1])
    level, small, double = rows
    assert (level.lower_kind, level.upper_kind) == ("spin", "fold")
    assert level.mass_max == pytest.approx(LEVEL_LIFT, rel=1e-9)  # edge bisection to 1e-9
    for row in (small, double):
        assert (row.lower_kind, row.upper_kind) == ("fold", "fold")
        assert row.mass_min > MASS_AT_HC1  # the light masses below m(h_c1) lose their hover
        assert row.mass_max > LEVEL_LIFT  # and a tilted base lifts more than a level one
    # tilt^2: the next order is tilt^4 relative (tilt ~ 1e-3 rad), 1 % is generous
    assert (double.mass_max - LEVEL_LIFT) / (small.mass_max - LEVEL_LIFT) == pytest.approx(
        4.0, rel=0.01
    )
    # tilt^(2/3): corrections ~tilt^(2/3) ~ 1 % relative at these tilts; 2 % margin
    assert (double.mass_min - MASS_AT_HC1) / (small.mass_min - MASS_AT_HC1) == pytest.approx(
        2 ** (2 / 3), rel=0.02
    )
    tolerances = [r.tolerance_percent for r in rows]
    assert tolerances[0] > tolerances[1] > tolerances[2] > 0.0


def test_a_mass_cap_at_the_level_lift_closes_the_window_too_early():
    """The old scan stopped at the level lift: at 0.8 deg that leaves nothing, though masses
    just above it hover (closing tilt 0.759 deg then, about 0.99 deg without the cap)."""
    capped = mass_window_at_spin(LOOP, SHAPE, 12.0, 0.8, mass_range=(0.85, LEVEL_LIFT))
    assert np.isnan(capped.mass_min)
    assert capped.intervals == ()
    free = mass_window_at_spin(LOOP, SHAPE, 12.0, 0.8)
    assert free.mass_min > LEVEL_LIFT
    cut = mass_window_at_spin(LOOP, SHAPE, 12.0, 0.8, mass_range=(0.85, free.mass_max - 1e-4))
    assert (cut.lower_kind, cut.upper_kind) == ("fold", "mass_range")
    assert cut.mass_min == free.mass_min


def test_tilt_scan_on_two_cores_is_the_same_scan(another_thread):
    """tilt_scan hands the second half of the tilts to a forked worker (hovertop.forked) when
    a second core is free: the rows, their order and the progress calls are exactly those of
    one process (here: a fresh Python, which forks, against this process with a thread alive,
    which does not). Exact: the same computation in another process."""
    import multiprocessing
    import subprocess
    import sys

    from hovertop.forked import usable_cpus

    if "fork" not in multiprocessing.get_all_start_methods() or usable_cpus() < 2:
        pytest.skip("no fork, or one CPU: nothing is forked")
    tilts = [0.0, 0.05, 0.1, 0.15]
    code = (
        "from hovertop import CurrentLoop, Top\n"
        "from hovertop.linearize import tilt_scan\n"
        "import hovertop.forked as F\n"
        "forked = []\n"
        "class Spy(F.Background):\n"
        "    def __init__(self, *a, **k):\n"
        "        super().__init__(*a, **k)\n"
        "        forked.append(self.forked)\n"
        "F.Background = Spy\n"
        "calls = []\n"
        "shape = Top.disk(mass=1.0, radius=0.25)\n"
        f"rows = tilt_scan(CurrentLoop(), shape, 12.0, {tilts!r}, n_scan=12,\n"
        "                 progress=lambda i, n, r: calls.append((i, n, r.tilt_deg)))\n"
        "print(forked, calls)\n"
        "print([(r.tilt_deg, r.mass_min.hex(), r.mass_max.hex(), r.lower_kind, r.upper_kind)"
        " for r in rows])\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=False
    )
    assert done.returncode == 0, done.stderr
    there = done.stdout.splitlines()
    calls: list[tuple[int, int, float]] = []
    rows = tilt_scan(
        LOOP,
        SHAPE,
        12.0,
        tilts,
        n_scan=12,
        progress=lambda i, n, r: calls.append((i, n, r.tilt_deg)),
    )
    here = [
        (r.tilt_deg, r.mass_min.hex(), r.mass_max.hex(), r.lower_kind, r.upper_kind) for r in rows
    ]
    assert there[0] == f"[True] {calls!r}"  # the fresh Python forked a worker
    assert there[1] == repr(here)
