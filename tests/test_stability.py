"""Secular quartic (Eq. 16), Omega_s(omega) (Eq. 17), mode labels and exact spin windows.

Independent references: the paper's Eq. (17) typed out separately; ``numpy.roots`` of the
quartic with bisection on "all roots real" (an oracle that shares no code with the window
kernel); the homogeneous-field closed form sqrt(4 mu |H| I1)/I3; the I1 -> 0 limit; the
fast- and slow-precession asymptotes; and scaling symmetries of the equations.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hovertop import AxialField, CurrentLoop, Top, equilibrium_mass
from hovertop.stability import (
    SecularCoefficients,
    boundary_branches,
    coefficients_from_arrays,
    homogeneous_minimum_spin,
    mode_frequencies,
    secular_coefficients,
    spin_of_frequency,
    spin_window_kernel,
    spin_windows,
)

LOOP = CurrentLoop()
H_C3 = 0.6582755620753  # top of the region for a = 0.25 R (from the cubic's discriminant)

ROOT_RESIDUAL_TOL = 1e-9  # |P(w)| / sum|c_k w^k|: numpy.roots' backward error is ~1e-14
ORACLE_TOL = 1e-7  # bisection on numpy.roots realness is limited by root conditioning at edges
REALNESS = 1e-7  # |Im w| / max|w| below which numpy.roots' roots count as real near an edge
EXACT = 1e-12  # the same formula evaluated two ways: only rounding differs


def disk_at(height: float, radius: float = 0.25) -> tuple[Top, AxialField]:
    return Top.disk(mass=equilibrium_mass(LOOP, height), radius=radius), LOOP.axial_field(height)


def all_real(top: Top, field: AxialField, spin: float) -> bool:
    roots = np.roots(secular_coefficients(top, field).polynomial(spin))
    return bool(np.all(np.abs(roots.imag) <= REALNESS * np.max(np.abs(roots))))


def bisect_edge(top: Top, field: AxialField, inside: float, outside: float) -> float:
    for _ in range(60):
        mid = 0.5 * (inside + outside)
        if all_real(top, field, mid):
            inside = mid
        else:
            outside = mid
    return 0.5 * (inside + outside)


def test_eq17_matches_eq16_at_equilibrium():
    """Eq. (17) is Eq. (16) solved for the spin using m g = mu H' (typed out independently)."""
    h = 0.55
    top, f = disk_at(h)
    H, dH, d2H = f.H, f.dH, f.d2H
    m, I1, I3, g = top.mass, top.I1, top.I3, 1.0
    w = np.linspace(0.05, 30, 200)
    eq17 = (
        2 * I1 * dH * w**4
        - g * (I1 * d2H + 2 * m * H) * w**2
        - m * g**2 * (0.5 * dH - H * d2H / dH)
    ) / (2 * I3 * dH * w**3 - g * I3 * d2H * w)
    np.testing.assert_allclose(spin_of_frequency(secular_coefficients(top, f), w), eq17, rtol=EXACT)


@given(
    h=st.floats(0.3, 1.5),
    a=st.floats(0.05, 0.6),
    spin=st.floats(-40, 40).filter(lambda s: abs(s) > 1e-3),
)
def test_quartic_vanishes_at_mode_frequencies(h: float, a: float, spin: float):
    top, f = disk_at(h, a)
    modes = mode_frequencies(top, f, spin)
    coeffs = secular_coefficients(top, f).polynomial(spin)
    assert modes.frequencies.size == 4
    for w in modes.frequencies:
        terms = coeffs * w ** np.arange(coeffs.size - 1, -1, -1)
        assert abs(terms.sum()) <= ROOT_RESIDUAL_TOL * np.abs(terms).sum()


@given(h=st.floats(0.501, 0.658), a=st.floats(0.1, 0.4))
def test_edges_against_numpy_roots_bisection(h: float, a: float):
    """Spins just inside a window give four real roots; just outside they do not."""
    top, f = disk_at(h, a)
    windows = spin_windows(top, f)
    for w in windows:
        assert all_real(top, f, w.lower * (1 + 1e-6))
        assert all_real(top, f, w.upper * (1 - 1e-6))
        assert not all_real(top, f, w.lower * (1 - 1e-6))
        assert not all_real(top, f, w.upper * (1 + 1e-6))
        mid = 0.5 * (w.lower + w.upper)
        lo = bisect_edge(top, f, mid, 0.5 * w.lower)
        hi = bisect_edge(top, f, mid, 2 * w.upper)
        assert lo == pytest.approx(w.lower, rel=ORACLE_TOL)
        assert hi == pytest.approx(w.upper, rel=ORACLE_TOL)


def test_no_window_above_the_region_and_below_h_min():
    for h in (0.66, 0.8, 0.45, 0.3):
        assert spin_windows(*disk_at(h)) == ()


def test_kernel_vectorised_matches_scalar():
    heights = np.linspace(0.505, 0.657, 37)
    masses = LOOP.axial_derivatives(heights, 2)[1]
    H, dH, d2H = LOOP.axial_derivatives(heights, 2)
    c = coefficients_from_arrays(masses, 1.0, masses / 64, masses / 32, H, dH, d2H)
    windows = spin_window_kernel(c).windows
    for i, h in enumerate(heights):
        (w,) = spin_windows(*disk_at(h))
        assert windows[i, 0, 0] == pytest.approx(w.lower, rel=EXACT)
        assert windows[i, 0, 1] == pytest.approx(w.upper, rel=EXACT)
        assert np.isnan(windows[i, 1]).all()


def test_homogeneous_field_closed_form():
    """H' = H'' = 0: Omega_s > sqrt(4 mu |H| I1)/I3, no upper bound (Sec. 3)."""
    top, f = disk_at(0.55)
    hom = AxialField(H=f.H, dH=0.0, d2H=0.0)
    (w,) = spin_windows(top, hom)
    expected = math.sqrt(4 * top.moment * abs(f.H) * top.I1) / top.I3
    assert w.lower == pytest.approx(expected, rel=EXACT)
    assert homogeneous_minimum_spin(top, f) == pytest.approx(expected, rel=EXACT)
    assert math.isinf(w.upper)


@given(spin=st.floats(8.0, 1e4))
def test_homogeneous_modes_are_the_paper_formula(spin: float):
    """Homogeneous field: roots of Omega_s = (I1/I3) w + mu |H|/(I3 w) (Sec. 3)."""
    top, f = disk_at(0.55)
    modes = mode_frequencies(top, AxialField(H=f.H, dH=0.0, d2H=0.0), spin)
    nonzero = modes.frequencies[np.abs(modes.frequencies) > 1e-9]
    assert nonzero.size == 2
    for w in nonzero.real:
        assert top.I1 / top.I3 * w + abs(f.H) / (top.I3 * w) == pytest.approx(spin, rel=1e-9)


def test_classical_spin_limit_has_no_minimum_spin():
    """I1 = 0 (Simon et al.'s classical spin): the lower edge is 0 and small I1 tends to it."""
    top, f = disk_at(0.55)
    spin_top = Top.classical_spin(mass=top.mass, I3=top.I3)
    (w0,) = spin_windows(spin_top, f)
    assert w0.lower == 0.0
    assert math.isfinite(w0.upper)
    previous = math.inf
    for eps in (1e-2, 1e-4, 1e-6, 1e-8):
        (w,) = spin_windows(Top(mass=top.mass, I1=eps * top.I1, I3=top.I3), f)
        assert w.lower < previous  # the minimum spin vanishes like sqrt(I1)
        previous = w.lower
        # homogeneous-like scaling of the lower edge, sqrt(I1)
        assert w.lower == pytest.approx(
            homogeneous_minimum_spin(Top(mass=top.mass, I1=eps * top.I1, I3=top.I3), f),
            rel=0.05,
        )
    assert w.upper == pytest.approx(w0.upper, rel=1e-6)


def test_fast_precession_asymptote():
    """For Omega_s >> omega0 the fastest mode tends to omega = (I3/I1) Omega_s (Sec. 3)."""
    top, f = disk_at(0.55)
    for spin in (1e3, 1e4, 1e5):
        fastest = mode_frequencies(top, f, spin).frequencies[0].real
        # relative correction ~ I1 mu |H| / (I3 Omega_s)^2
        tol = 10 * top.I1 * abs(f.H) / (top.I3 * spin) ** 2
        assert fastest / spin == pytest.approx(top.I3 / top.I1, rel=tol)


def test_slow_precession_goes_like_mu_H_over_I3_spin():
    """The slow precession follows omega ~ mu |H| / (I3 Omega_s) inside the window ('roughly')."""
    top, f = disk_at(0.55)
    for spin in (9.0, 12.0, 15.0):
        modes = mode_frequencies(top, f, spin)
        (slow,) = [
            w.real
            for w, lab in zip(modes.frequencies, modes.labels, strict=True)
            if lab == "slow precession"
        ]
        assert slow == pytest.approx(abs(f.H) / (top.I3 * spin), rel=0.2)


def test_mode_labels_inside_and_outside():
    top, f = disk_at(0.55)
    inside = mode_frequencies(top, f, 12.0)
    assert inside.stable
    assert inside.labels == ("fast precession", "slow precession", "vibrational", "vibrational")
    below = mode_frequencies(top, f, 5.0)
    assert not below.stable
    assert below.labels.count("unstable pair") == 2
    above = mode_frequencies(top, f, 25.0)
    assert not above.stable
    assert above.labels[0] == "fast precession"  # the precessions survive; slow+vibration merge


@given(spin=st.floats(0.5, 40.0))
def test_negative_spin_mirrors_frequencies(spin: float):
    top, f = disk_at(0.6)
    plus = np.sort_complex(mode_frequencies(top, f, spin).frequencies)
    minus = np.sort_complex(-mode_frequencies(top, f, -spin).frequencies)
    np.testing.assert_allclose(plus, minus, rtol=1e-9, atol=1e-12)


@given(lam=st.floats(0.2, 5.0), h=st.floats(0.51, 0.65), a=st.floats(0.1, 0.4))
def test_length_scaling(lam: float, h: float, a: float):
    """Loop radius lam, height lam h, top radius lam a: spins scale as lam^(-1/2) (g fixed)."""
    big = CurrentLoop(radius=lam)
    top = Top.disk(mass=equilibrium_mass(big, lam * h), radius=lam * a)
    scaled = spin_windows(top, big.axial_field(lam * h))
    reference = spin_windows(*disk_at(h, a))
    assert len(scaled) == len(reference)
    for s, r in zip(scaled, reference, strict=True):
        assert s.lower == pytest.approx(r.lower / math.sqrt(lam), rel=1e-9)
        assert s.upper == pytest.approx(r.upper / math.sqrt(lam), rel=1e-9)


@given(c=st.floats(0.1, 10.0), sign=st.sampled_from([-1.0, 1.0]))
def test_field_strength_and_sign_invariance(c: float, sign: float):
    """Field x c (mass and inertia x c by Eq. 8) and overall field sign leave windows unchanged."""
    strong = CurrentLoop(center_field=-sign * c)
    top = Top.disk(mass=equilibrium_mass(strong, 0.55), radius=0.25)
    (w,) = spin_windows(top, strong.axial_field(0.55))
    (ref,) = spin_windows(*disk_at(0.55))
    assert w.lower == pytest.approx(ref.lower, rel=1e-10)
    assert w.upper == pytest.approx(ref.upper, rel=1e-10)


def test_branches_at_paper_heights():
    """Fig. 3/4: one minimum and one maximum below h_c1; a second minimum above it."""
    b = boundary_branches(*disk_at(0.55))
    assert np.isnan(b.min2[0])
    assert b.min1[0] == pytest.approx(7.0853, abs=1e-4)
    assert b.max[0] == pytest.approx(19.3162, abs=1e-4)
    b = boundary_branches(*disk_at(0.64))
    assert b.min1[0] < b.min2[0] < b.max[0]
    (w,) = spin_windows(*disk_at(0.64))
    assert w.lower == pytest.approx(b.min2[0], rel=EXACT)  # above h_c2, min2 sets the lower edge


def test_polynomial_rejects_arrays():
    c = coefficients_from_arrays(
        [1, 1], 1, [0.1, 0.1], [0.2, 0.2], [-0.6] * 2, [0.8] * 2, [-0.3] * 2
    )
    with pytest.raises(ValueError, match="scalar coefficients"):
        c.polynomial(10.0)


def test_cubic_solver_near_the_merge_point():
    """At h_c3 two extrema merge; just below, the window is narrow but found by the kernel."""
    top, f = disk_at(H_C3 - 1e-6)
    (w,) = spin_windows(top, f)
    assert 0 < w.width < 1e-2
    assert spin_windows(*disk_at(H_C3 + 1e-6)) == ()


def test_secular_coefficients_dataclass_shapes():
    c = SecularCoefficients(A4=1.0, A2=2.0, A0=-1.0, B3=-1.0, B1=-0.5)
    assert c.polynomial(2.0).tolist() == [1.0, -2.0, 2.0, -1.0, -1.0]
