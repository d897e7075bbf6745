"""Secular quartic (Eq. 16), Omega_s(omega) (Eq. 17), mode labels and exact spin windows.

Independent references: an oracle written here from the paper alone (Eq. 18 for the loop's
H, H', H''; the disk's I1 = m a^2/4, I3 = m a^2/2; Eq. 16 for the quartic and Eq. 17 for
Omega_s(omega), whose extrema are found on a dense grid and refined with scipy.optimize, and
whose extremum cubic gives h_c3 by brentq on its discriminant); ``numpy.roots`` of the typed-out
quartic with bisection on "all roots real"; the homogeneous-field closed form
sqrt(4 mu |H| I1)/I3; the I1 -> 0 limit; the fast-precession asymptote; and scaling symmetries
of the equations.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import brentq, minimize_scalar

from hovertop import AxialField, CurrentLoop, Top, equilibrium_mass, stability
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

ROOT_RESIDUAL_TOL = 1e-9  # |P(w)| / sum|c_k w^k|: numpy.roots' backward error is ~1e-14
ORACLE_TOL = 1e-7  # bisection on numpy.roots realness is limited by root conditioning at edges
REALNESS = 1e-7  # |Im w| / max|w| below which numpy.roots' roots count as real near an edge
EXACT = 1e-12  # the same formula evaluated two ways: only rounding differs
ORACLE_EXTREMUM = 1e-9  # minimize_scalar (xtol 1e-12 in omega) at a quadratic extremum: ~1e-16


# ------------------------------------------------------------------------------------------
# The oracle: the paper's equations typed out here (g = R = mu = H0 = 1), no hovertop code.
# ------------------------------------------------------------------------------------------


def eq18(h: float) -> tuple[float, float, float]:
    """H, H', H'' on the axis of the loop (Eq. 18, field pointing down)."""
    s = 1.0 + h * h
    return -(s**-1.5), 3.0 * h * s**-2.5, 3.0 * (1.0 - 4.0 * h * h) * s**-3.5


def paper_disk(h: float, a: float) -> tuple[float, float, float]:
    """m (Eq. 8: m g = mu H'), I1 = m a^2/4 and I3 = m a^2/2 (Sec. 3) of the disk at h."""
    m = eq18(h)[1]
    return m, m * a * a / 4.0, m * a * a / 2.0


def eq17_parts(h: float, a: float) -> tuple[np.polynomial.Polynomial, np.polynomial.Polynomial]:
    """Numerator and denominator of Eq. (17) as polynomials in omega."""
    H, dH, d2H = eq18(h)
    m, I1, I3 = paper_disk(h, a)
    P = np.polynomial.Polynomial
    num = P([-m * (0.5 * dH - H * d2H / dH), 0.0, -(I1 * d2H + 2 * m * H), 0.0, 2 * I1 * dH])
    den = P([0.0, -I3 * d2H, 0.0, 2 * I3 * dH])
    return num, den


def eq17(omega: np.ndarray | float, h: float, a: float = 0.25) -> np.ndarray:
    num, den = eq17_parts(h, a)
    return np.asarray(num(omega) / den(omega))


def eq16_roots(h: float, a: float, spin: float) -> np.ndarray:
    """Roots omega of the secular quartic (Eq. 16) with m g = mu H'."""
    H, dH, d2H = eq18(h)
    m, I1, I3 = paper_disk(h, a)
    return np.roots(
        [
            2 * m * I1,
            -2 * m * I3 * spin,
            -(I1 * d2H + 2 * m * H),
            I3 * spin * d2H,
            -(0.5 * dH**2 - H * d2H),
        ]
    )


def oracle_extrema(h: float, a: float = 0.25) -> list[tuple[str, float]]:
    """Local extrema of Omega_s(omega) over omega > 0, ordered by omega: ("min"|"max", value).

    A geometric grid of 20001 points over 1e-2..200 (spacing 0.05 %) brackets every extremum
    further apart than that; each is refined by minimize_scalar on +-Omega_s.
    """
    w = np.geomspace(1e-2, 200.0, 20001)
    d = np.diff(eq17(w, h, a))
    out = []
    for i in np.nonzero(np.sign(d[1:]) != np.sign(d[:-1]))[0] + 1:
        kind = "max" if d[i - 1] > 0 else "min"
        sign = -1.0 if kind == "max" else 1.0
        res = minimize_scalar(
            lambda x, sg=sign: sg * float(eq17(x, h, a)),
            bracket=(w[i - 1], w[i], w[i + 1]),
            tol=1e-12,
        )
        out.append((kind, float(eq17(res.x, h, a))))
    return out


def extremum_cubic_discriminant(h: float, a: float = 0.25) -> float:
    """Discriminant of the cubic in u = omega^2 whose roots are the extrema of Eq. (17).

    d Omega_s/d omega = (N' D - N D') / D^2; N' D - N D' is even in omega, a cubic in u. Two
    extrema merge (and the window above h_c1 closes) where it has a double root.
    """
    num, den = eq17_parts(h, a)
    even = (num.deriv() * den - num * den.deriv()).coef  # degree 6, odd coefficients ~ 0
    d, c, b, a3 = even[0], even[2], even[4], even[6]
    return 18 * a3 * b * c * d - 4 * b**3 * d + b * b * c * c - 4 * a3 * c**3 - 27 * a3**2 * d**2


H_C3 = brentq(extremum_cubic_discriminant, 0.645, 0.67, xtol=1e-15)  # ~0.658 (Fig. 4)


def disk_at(height: float, radius: float = 0.25) -> tuple[Top, AxialField]:
    return Top.disk(mass=equilibrium_mass(LOOP, height), radius=radius), LOOP.axial_field(height)


def all_real(h: float, a: float, spin: float) -> bool:
    roots = eq16_roots(h, a, spin)
    return bool(np.all(np.abs(roots.imag) <= REALNESS * np.max(np.abs(roots))))


def bisect_edge(h: float, a: float, inside: float, outside: float) -> float:
    for _ in range(60):
        mid = 0.5 * (inside + outside)
        if all_real(h, a, mid):
            inside = mid
        else:
            outside = mid
    return 0.5 * (inside + outside)


def test_eq17_matches_eq16_at_equilibrium():
    """Eq. (17) is Eq. (16) solved for the spin using m g = mu H' (typed out independently)."""
    h = 0.55
    w = np.linspace(0.05, 30, 200)
    np.testing.assert_allclose(
        spin_of_frequency(secular_coefficients(*disk_at(h)), w), eq17(w, h), rtol=EXACT
    )


@given(
    h=st.floats(0.3, 1.5),
    a=st.floats(0.05, 0.6),
    spin=st.floats(-40, 40).filter(lambda s: abs(s) > 1e-3),
)
def test_mode_frequencies_are_the_roots_of_eq16(h: float, a: float, spin: float):
    """The four mode frequencies are numpy.roots of the quartic typed from the paper, and
    changing the sense of the spin mirrors them (omega -> -omega), both to rounding."""
    top, f = disk_at(h, a)
    expected = np.sort_complex(eq16_roots(h, a, spin))
    scale = np.max(np.abs(expected))
    for sense in (1.0, -1.0):
        modes = mode_frequencies(top, f, sense * spin)
        assert modes.frequencies.size == 4
        got = np.sort_complex(sense * modes.frequencies)
        # numpy.roots' backward error ~1e-14; a near-double root loses half the digits
        np.testing.assert_allclose(got, expected, rtol=0, atol=1e-6 * scale)
        # stable: four real roots and vertically trapped, H'' < 0 (Eq. 11)
        real = bool(np.all(np.abs(expected.imag) <= REALNESS * scale))
        assert modes.stable == (real and eq18(h)[2] < 0)


@given(h=st.floats(0.501, 0.658), a=st.floats(0.1, 0.4))
def test_edges_against_numpy_roots_bisection(h: float, a: float):
    """Spins just inside a window give four real roots; just outside they do not."""
    windows = spin_windows(*disk_at(h, a))
    for w in windows:
        assert all_real(h, a, w.lower * (1 + 1e-6))
        assert all_real(h, a, w.upper * (1 - 1e-6))
        assert not all_real(h, a, w.lower * (1 - 1e-6))
        assert not all_real(h, a, w.upper * (1 + 1e-6))
        mid = 0.5 * (w.lower + w.upper)
        lo = bisect_edge(h, a, mid, 0.5 * w.lower)
        hi = bisect_edge(h, a, mid, 2 * w.upper)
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


def _disk_sweep(heights: np.ndarray) -> SecularCoefficients:
    """Eq. (16) coefficients of the paper's disk (a = 0.25 R) hovering at ``heights``."""
    H, dH, d2H = LOOP.axial_derivatives(heights, 2)
    return coefficients_from_arrays(dH, 1.0, dH / 64, dH / 32, H, dH, d2H)


def test_compiled_kernel_edges_against_numpy_roots_and_paper():
    """A sweep large enough for the compiled kernel (hovertop.compiled_windows) gives the
    paper's window at h = 0.55 (7.0853, 19.3162; Sec. 3, 4 decimals as printed) and, at a few
    heights, the edges found by bisection on the realness of numpy.roots of the quartic typed
    from the paper (independent oracle; ORACLE_TOL as in the bisection test above)."""
    heights = np.linspace(0.505, 0.657, stability.COMPILED_MIN_POINTS + 1)
    heights[0] = 0.55
    windows = spin_window_kernel(_disk_sweep(heights)).windows
    assert windows[0, 0, 0] == pytest.approx(7.0853, abs=5e-5)
    assert windows[0, 0, 1] == pytest.approx(19.3162, abs=5e-5)
    for i in (1, 3000, 6000, heights.size - 1):
        h = float(heights[i])
        lower, upper = windows[i, 0]
        mid = 0.5 * (lower + upper)
        assert bisect_edge(h, 0.25, mid, 0.5 * lower) == pytest.approx(lower, rel=ORACLE_TOL)
        assert bisect_edge(h, 0.25, mid, 2 * upper) == pytest.approx(upper, rel=ORACLE_TOL)


def test_compiled_kernel_agrees_with_numpy_kernel(monkeypatch: pytest.MonkeyPatch):
    """The compiled kernel and the whole-array numpy kernel are two codings of one method:
    the same windows and extrema to rounding (EXACT), on the paper's sweep (windows from the
    first and from the second minimum, none above h_c3 and below h_min) and on random
    coefficients of either sign (including I1 = 0, A0 = 0 and B1 = 0 rows). Only extrema at
    u = omega^2 within rounding of 0 may differ (one solver sees +1e-47, the other 0), so
    those are compared through the windows only."""
    rng = np.random.default_rng(8)
    n = 20_000
    sweep = _disk_sweep(np.linspace(0.45, 0.7, n))
    random = SecularCoefficients(
        A4=rng.choice([0.0, 1.0], n) * rng.uniform(0, 2, n),
        A2=rng.normal(size=n),
        A0=rng.normal(size=n) * rng.choice([0.0, 1.0], n, p=[0.1, 0.9]),
        B3=-rng.uniform(0.1, 2, n),
        B1=rng.normal(size=n) * rng.choice([0.0, 1.0], n, p=[0.1, 0.9]),
    )
    for coeffs in (sweep, random):
        monkeypatch.setattr(stability, "COMPILED_MIN_POINTS", 10**12)
        ref = spin_window_kernel(coeffs)
        monkeypatch.setattr(stability, "COMPILED_MIN_POINTS", 1)
        got = spin_window_kernel(coeffs)
        np.testing.assert_allclose(got.windows, ref.windows, rtol=EXACT, atol=0)
        np.testing.assert_array_equal(got.vertically_stable, ref.vertically_stable)
        clear = ~(np.abs(ref.extrema_omega) < 1e-20) & ~(np.abs(got.extrema_omega) < 1e-20)
        for name in ("extrema_omega", "extrema_spin"):
            a, b = getattr(got, name), getattr(ref, name)
            np.testing.assert_allclose(a[clear], b[clear], rtol=EXACT, atol=0)
        np.testing.assert_array_equal(got.extrema_is_max[clear], ref.extrema_is_max[clear])
        has = ~np.isnan(ref.windows[:, 0, 0])
        assert has.any()  # rows with a window were compared...
        assert not has.all()  # ... and rows without one


def test_homogeneous_field_closed_form():
    """H' = H'' = 0: Omega_s > sqrt(4 mu |H| I1)/I3, no upper bound (Sec. 3)."""
    top, f = disk_at(0.55)
    hom = AxialField(H=f.H, dH=0.0, d2H=0.0)
    (w,) = spin_windows(top, hom)
    _, I1, I3 = paper_disk(0.55, 0.25)
    expected = math.sqrt(4 * abs(eq18(0.55)[0]) * I1) / I3  # typed from Sec. 3, mu = 1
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
    _, I1, I3 = paper_disk(0.55, 0.25)
    for w in nonzero.real:
        assert I1 / I3 * w + abs(eq18(0.55)[0]) / (I3 * w) == pytest.approx(spin, rel=1e-9)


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
        # the lower edge tends to the homogeneous sqrt(4 mu |H| I1)/I3 (typed here): the
        # field's gradients shift it by a relative O(1 %) at eps = 1e-2, less for smaller I1
        _, I1, I3 = paper_disk(0.55, 0.25)
        closed = math.sqrt(4 * abs(eq18(0.55)[0]) * eps * I1) / I3
        assert w.lower == pytest.approx(closed, rel=0.05)
    assert w.upper == pytest.approx(w0.upper, rel=1e-6)


def test_fast_precession_asymptote():
    """For Omega_s >> omega0 the fastest mode tends to omega = (I3/I1) Omega_s = 2 Omega_s for
    the thin disk (Sec. 3)."""
    top, f = disk_at(0.55)
    _, I1, I3 = paper_disk(0.55, 0.25)
    for spin in (1e3, 1e4, 1e5):
        fastest = mode_frequencies(top, f, spin).frequencies[0].real
        # relative correction ~ I1 mu |H| / (I3 Omega_s)^2 (< 1e-7 here)
        tol = 10 * I1 * abs(eq18(0.55)[0]) / (I3 * spin) ** 2
        assert fastest / spin == pytest.approx(2.0, rel=tol)


def test_slow_precession_is_the_second_root_of_eq16():
    """The mode labelled slow precession is the second-fastest real root of the quartic typed
    from the paper (to 1e-9: numpy.roots of a well-separated root), and it goes 'roughly like'
    mu |H| / (I3 Omega_s) (Sec. 3): the coupling to the vibration moves it by 19 %, 3 % and 8 %
    at these spins, so the paper's 'roughly' is held only to 25 %."""
    top, f = disk_at(0.55)
    _, _, I3 = paper_disk(0.55, 0.25)
    for spin in (9.0, 12.0, 15.0):
        modes = mode_frequencies(top, f, spin)
        (slow,) = [
            w.real
            for w, lab in zip(modes.frequencies, modes.labels, strict=True)
            if lab == "slow precession"
        ]
        exact = np.sort(eq16_roots(0.55, 0.25, spin).real)[-2]
        assert slow == pytest.approx(exact, rel=1e-9)
        assert slow == pytest.approx(abs(eq18(0.55)[0]) / (I3 * spin), rel=0.25)


def test_homogeneous_slow_precession_closed_form():
    """H' = H'' = 0: the slow root of Omega_s = (I1/I3) w + mu |H|/(I3 w) is exactly
    (I3 Omega_s - sqrt(I3^2 Omega_s^2 - 4 I1 mu |H|)) / (2 I1) -> mu |H|/(I3 Omega_s)."""
    top, f = disk_at(0.55)
    _, I1, I3 = paper_disk(0.55, 0.25)
    H = abs(eq18(0.55)[0])
    for spin in (9.0, 30.0, 300.0):
        modes = mode_frequencies(top, AxialField(H=f.H, dH=0.0, d2H=0.0), spin)
        positive = np.sort(modes.frequencies.real[modes.frequencies.real > 1e-9])
        exact = (I3 * spin - math.sqrt((I3 * spin) ** 2 - 4 * I1 * H)) / (2 * I1)
        assert positive[0] == pytest.approx(exact, rel=1e-9)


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
    """Fig. 3/4: one minimum and one maximum below h_c1; a second minimum above it. Every
    branch value against the oracle's extrema of Eq. (17)."""
    b = boundary_branches(*disk_at(0.55))
    assert np.isnan(b.min2[0])
    (k1, v1), (k2, v2) = oracle_extrema(0.55)  # 19.3162 then 7.0853 (Fig. 2: 19.3 and 7.1)
    assert (k1, k2) == ("max", "min")
    assert b.max[0] == pytest.approx(v1, rel=ORACLE_EXTREMUM)
    assert b.min1[0] == pytest.approx(v2, rel=ORACLE_EXTREMUM)
    assert round(v1, 1) == 19.3
    assert round(v2, 1) == 7.1
    b = boundary_branches(*disk_at(0.64))
    kinds = oracle_extrema(0.64)  # omega increasing: min2, max, min1
    assert [k for k, _ in kinds] == ["min", "max", "min"]
    assert b.min2[0] == pytest.approx(kinds[0][1], rel=ORACLE_EXTREMUM)
    assert b.max[0] == pytest.approx(kinds[1][1], rel=ORACLE_EXTREMUM)
    assert b.min1[0] == pytest.approx(kinds[2][1], rel=ORACLE_EXTREMUM)
    (w,) = spin_windows(*disk_at(0.64))
    assert w.lower == pytest.approx(b.min2[0], rel=EXACT)  # above h_c2, min2 sets the lower edge


def test_polynomial_rejects_arrays():
    c = coefficients_from_arrays(
        [1, 1], 1, [0.1, 0.1], [0.2, 0.2], [-0.6] * 2, [0.8] * 2, [-0.3] * 2
    )
    with pytest.raises(ValueError, match="scalar coefficients"):
        c.polynomial(10.0)


def test_cubic_solver_near_the_merge_point():
    """At h_c3 (the oracle's double root of the extremum cubic) min2 and max merge; just below,
    the window is narrow but found by the kernel, and its edges are the oracle's extrema."""
    h = H_C3 - 1e-6
    (w,) = spin_windows(*disk_at(h))
    assert 0 < w.width < 1e-2
    (_, min2), (_, top_edge), _ = oracle_extrema(h)
    assert w.lower == pytest.approx(min2, rel=1e-9)
    assert w.upper == pytest.approx(top_edge, rel=1e-9)
    assert spin_windows(*disk_at(H_C3 + 1e-6)) == ()
    assert round(H_C3, 3) == 0.658  # Fig. 4


def test_secular_coefficients_dataclass_shapes():
    c = SecularCoefficients(A4=1.0, A2=2.0, A0=-1.0, B3=-1.0, B1=-0.5)
    assert c.polynomial(2.0).tolist() == [1.0, -2.0, 2.0, -1.0, -1.0]


def test_compiled_kernel_context_for_small_batches():
    """Inside stability.compiled_kernel() a one-point batch goes to the compiled kernel
    (hovertop.compiled_windows) and still gives the paper's window at h = 0.55 (7.0853,
    19.3162; Sec. 3, 4 decimals as printed) and the numpy kernel's edges to EXACT; outside,
    and after the context, the numpy kernel runs again (checked through a spy)."""
    from hovertop import compiled_windows

    coeffs = _disk_sweep(np.array([0.55]))
    calls = []
    original = compiled_windows.window_kernel

    def spy(*args):
        calls.append(1)
        return original(*args)

    numpy_windows = spin_window_kernel(coeffs).windows
    try:
        compiled_windows.window_kernel = spy
        with stability.compiled_kernel():
            inside = spin_window_kernel(coeffs).windows
        after = spin_window_kernel(coeffs).windows
    finally:
        compiled_windows.window_kernel = original
    assert len(calls) == 1
    assert inside[0, 0, 0] == pytest.approx(7.0853, abs=5e-5)
    assert inside[0, 0, 1] == pytest.approx(19.3162, abs=5e-5)
    np.testing.assert_allclose(inside, numpy_windows, rtol=EXACT, atol=0)
    np.testing.assert_array_equal(after, numpy_windows)
