"""Tests of :mod:`hovertop.si`: the spin window of a measured base, in SI units.

What each test checks against:

* **The SI secular quartic by hand** -- Eq. (16) of Gov, Shtrikman & Thomas written in SI,

      2 m I1 w^4 - 2 m I3 W w^3 - mu (I1 B'' + 2 m B) w^2 + mu I3 W B'' w
      - mu^2 (B'^2/2 - B B'') = 0

  (paper convention B < 0, B' > 0; B, B', B'' all flipped when B > 0), solved with
  ``numpy.roots`` on a log scan of spins W and bisected on "all roots real" at each change.
  This uses neither the library's units nor its cubic-extremum kernel. The window of
  :func:`~hovertop.si.local_field_report` must agree for Simon et al.'s Levitron, its mirror
  image, the paper's loop case expressed in SI, a cigar-like top, the classical spin I1 = 0
  and a top out of force balance. The mode frequencies are checked against the same roots.
* **Independence of the internal unit** -- converting the SI problem to the paper's units with
  any :class:`~hovertop.units.Scales` (any R and B0) and multiplying the dimensionless window
  by omega0 gives the same rad/s window (hypothesis).
* **Scaling laws** (hypothesis), derived from the homogeneity of the SI quartic, in which g
  does not appear:

  - lengths x lambda with B fixed (B' -> B'/lambda, B'' -> B''/lambda^2, I -> I lambda^2, m
    and mu fixed): every term scales alike if w -> w/lambda, so the window scales as
    lambda^-1. With g -> g/lambda the force balance mu |B'| = m g is kept and the
    dimensionless problem is unchanged; with g fixed the window is the same (g is not in
    Eq. 16) but the top no longer balances (a ForceBalanceWarning).
  - lengths x lambda with B' fixed (B -> lambda B, B'' -> B''/lambda, I -> I lambda^2, m, mu
    and g fixed): force balance is kept, R = |B/B'| -> lambda R, the dimensionless problem is
    unchanged and the window scales as omega0 = sqrt(g/R), i.e. lambda^-1/2.
  - masses x kappa (m, I and mu all x kappa): the quartic scales by kappa^2, the window is
    unchanged.
  - g alone: the window in rad/s does not change.
* **Overall sign** -- flipping B, B' and B'' together changes nothing.
* **Simon, Heflinger & Ridgway**, Am. J. Phys. 65, 286 (1997), Table I: no ForceBalanceWarning
  (mu |B'| / m g = 0.99966), one window, equal to ``spin_windows`` x omega0; the adiabatic
  vertical and lateral frequencies against Eq. (1) with Eq. (2) worked out by hand.
* **Force balance** -- a mismatch above 1 % warns, quoting both the lift and the weight.
* **Bad input** -- each invalid parameter raises the matching hovertop error naming it.
* **I1 = 0** -- the classical spin of Simon et al. has no minimum spin (the window starts at
  0), and a small I1 gives the homogeneous-field minimum sqrt(4 mu |B| I1)/I3 (Sec. 3).
"""

from __future__ import annotations

import dataclasses
import math
import re
import warnings
from collections.abc import Sequence
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hovertop.errors import (
    ForceBalanceWarning,
    HovertopError,
    InvalidParameterError,
    NoEquilibriumError,
    VerticallyUnstableError,
)
from hovertop.fields.base import AxialField
from hovertop.si import (
    FORCE_BALANCE_TOLERANCE,
    LocalFieldTop,
    first_window_rpm,
    local_field_report,
)
from hovertop.stability import spin_windows
from hovertop.top import Top
from hovertop.units import STANDARD_GRAVITY, Quantity, Scales, rad_per_s_to_rpm

# ----------------------------------------------------------------------------- tolerances

# A root pair counts as real when |Im w| <= IMAG_TOL |w|. numpy.roots leaves real double roots
# with |Im| ~ sqrt(eps) |w| at worst; past an edge Im grows like sqrt(distance), so the
# bisected edge is off by ~IMAG_TOL^2 relative.
IMAG_TOL = 1e-6
# Hand-bisected edges vs the library's closed-form edges: measured <= 1.2e-12.
HAND_RTOL = 1e-8
# Mode frequencies at one spin: both are eigenvalues of the same quartic, measured ~1e-14.
MODES_RTOL = 1e-9
# The same window through a different internal unit (other R and B0): the library's cubic
# roots are polished by Newton steps; measured ~1e-14, allow for ill-conditioned scales.
INTERNAL_UNIT_RTOL = 1e-9
# Exact scaling laws: only float rounding of the rescaled inputs and of the kernel.
SCALING_RTOL = 1e-9
# Flipping all signs is exact in floating point (the library flips them back).
SIGN_RTOL = 1e-14
# Hand values typed from 30-digit decimal arithmetic: float64 rounding only.
DECIMAL_RTOL = 1e-12
# Numbers quoted in a warning with 5 significant digits: rounding 5e-5 relative.
QUOTED_RTOL = 1e-4
# I1 = 1e-4 of Simon's: the limits' corrections are O(I1) relative, measured 4.3e-7.
SMALL_I1_RTOL = 1e-4
# The paper quotes its Fig. 2 window to 0.1 sqrt(g/R): half a unit in the last digit.
PAPER_SPIN_ATOL = 0.05

HYPOTHESIS = settings(max_examples=30, deadline=None)

# ----------------------------------------------------------------------------- problems

#: Simon, Heflinger & Ridgway (1997), Table I: the Levitron's top at its hover point. They write
#: B_z = B0 + S z + K z^2 - K r^2/2 with K = 1.12 T/m^2, so d2B/dz2 = 2 K = 2.24 T/m^2 (their
#: eta = (S/2)^2/(B0 K) - 1 = 0.70 holds only with this K; see test_simon_eta_needs_half_d2B).
SIMON = LocalFieldTop(
    mass_kg=21.35e-3,
    moment_Am2=0.65,
    I1_kgm2=1.32e-6,
    I3_kgm2=2.20e-6,
    field_T=0.0136,
    gradient_T_per_m=-0.322,
    curvature_T_per_m2=2.24,
)


def flipped(p: LocalFieldTop) -> LocalFieldTop:
    """The mirror problem: B, B' and B'' all change sign (the top flips with them)."""
    return dataclasses.replace(
        p,
        field_T=-p.field_T,
        gradient_T_per_m=-p.gradient_T_per_m,
        curvature_T_per_m2=-p.curvature_T_per_m2,
    )


def paper_case_si() -> LocalFieldTop:
    """The paper's Fig. 2 case (disk a = 0.25 R at h = 0.55 R above a loop) in SI units.

    On the loop's axis H(z) = -(1 + z^2)^(-3/2) (Eq. 18, H0 = |H(0)|), so
    H' = 3 z (1 + z^2)^(-5/2) and H'' = 3 (1 - 4 z^2) (1 + z^2)^(-7/2); the hovering mass is
    m = mu H' (Eq. 8 with g = mu = 1) and the disk has I1 = m a^2/4, I3 = m a^2/2.
    Expressed in SI with R = 3 cm / 0.55 (the Levitron of Sec. 1.2), B0 = 0.0136 T and
    mu = 0.65 A m^2; the library then uses its own length unit |B/B'| != R.
    """
    z, a = 0.55, 0.25
    H = -((1 + z * z) ** -1.5)
    dH = 3 * z * (1 + z * z) ** -2.5
    d2H = 3 * (1 - 4 * z * z) * (1 + z * z) ** -3.5
    m = dH
    s = Scales(length_m=0.03 / 0.55, field_T=0.0136, moment_Am2=0.65)
    return LocalFieldTop(
        mass_kg=s.to_si(Quantity.MASS, m),
        moment_Am2=0.65,
        I1_kgm2=s.to_si(Quantity.INERTIA, m * a * a / 4),
        I3_kgm2=s.to_si(Quantity.INERTIA, m * a * a / 2),
        field_T=s.to_si(Quantity.FIELD, H),
        gradient_T_per_m=s.to_si(Quantity.FIELD_GRADIENT, dH),
        curvature_T_per_m2=s.to_si(Quantity.FIELD_CURVATURE, d2H),
    )


def report_quietly(p: LocalFieldTop) -> tuple[tuple[float, float], ...]:
    """The rad/s windows of ``p``, ignoring a ForceBalanceWarning (tests that expect one)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ForceBalanceWarning)
        return local_field_report(p).windows_rad_s


# ----------------------------------------------------------------------------- the quartic by hand


def si_quartic(p: LocalFieldTop, spin: float) -> list[float]:
    """Coefficients (highest power first) of Eq. (16) in SI at spin W, rad/s."""
    m, mu, I1, I3 = p.mass_kg, p.moment_Am2, p.I1_kgm2, p.I3_kgm2
    B, dB, d2B = p.field_T, p.gradient_T_per_m, p.curvature_T_per_m2
    if B > 0:  # paper convention: B < 0 (field down, moment up)
        B, dB, d2B = -B, -dB, -d2B
    coeffs = [
        2 * m * I1,
        -2 * m * I3 * spin,
        -mu * (I1 * d2B + 2 * m * B),
        mu * I3 * spin * d2B,
        -(mu**2) * (dB**2 / 2 - B * d2B),
    ]
    return coeffs if I1 > 0 else coeffs[1:]  # a cubic for the classical spin


def all_roots_real(p: LocalFieldTop, spin: float) -> bool:
    """Whether every mode frequency at spin W is real (stable lateral and tilt motion)."""
    roots = np.roots(si_quartic(p, spin))
    return bool(np.all(np.abs(roots.imag) <= IMAG_TOL * np.abs(roots)))


def hand_windows(p: LocalFieldTop, n: int = 800) -> list[tuple[float, float]]:
    """Stable spin intervals, rad/s, by a log scan over eight decades and bisection.

    The scan is centred on sqrt(mu |B| / I), the precession scale of the top; a stable first
    (last) scan point means the window extends to 0 (infinity).
    """
    inertia = max(p.I1_kgm2, p.I3_kgm2)
    centre = math.sqrt(p.moment_Am2 * abs(p.field_T) / inertia)
    spins = np.geomspace(centre * 1e-4, centre * 1e4, n)
    stable = [all_roots_real(p, float(w)) for w in spins]
    edges: list[float] = [0.0] if stable[0] else []
    for i in range(n - 1):
        if stable[i] == stable[i + 1]:
            continue
        lo, hi = float(spins[i]), float(spins[i + 1])
        while True:
            mid = 0.5 * (lo + hi)
            if mid in (lo, hi):
                break
            if all_roots_real(p, mid) == stable[i]:
                lo = mid
            else:
                hi = mid
        edges.append(0.5 * (lo + hi))
    if stable[-1]:
        edges.append(math.inf)
    return list(zip(edges[::2], edges[1::2], strict=True))


Windows = Sequence[tuple[float, float]]


def assert_windows_close(got: Windows, expected: Windows, rtol: float) -> None:
    """Same number of windows, each edge within ``rtol`` (0 and inf must match exactly)."""
    assert len(got) == len(expected), (got, expected)
    for (lo, hi), (elo, ehi) in zip(got, expected, strict=True):
        for a, b in ((lo, elo), (hi, ehi)):
            if b == 0.0 or math.isinf(b):
                assert a == b, (got, expected)
            else:
                assert math.isclose(a, b, rel_tol=rtol), (got, expected)


# ----------------------------------------------------------------------------- (1) vs the quartic

HAND_CASES = {
    "simon": SIMON,
    "simon_flipped": flipped(SIMON),
    "paper_loop_in_si": paper_case_si(),
    "cigar": dataclasses.replace(SIMON, I1_kgm2=3.0e-6),
    "classical_spin": dataclasses.replace(SIMON, I1_kgm2=0.0),
}


@pytest.mark.parametrize("problem", list(HAND_CASES.values()), ids=list(HAND_CASES))
def test_window_matches_hand_quartic(problem: LocalFieldTop) -> None:
    """The report's rad/s window equals the hand-bisected window of the SI quartic."""
    expected = hand_windows(problem)
    assert expected, "the hand scan found no stable spin"
    assert_windows_close(local_field_report(problem).windows_rad_s, expected, HAND_RTOL)


def test_window_matches_hand_quartic_out_of_balance() -> None:
    """A top 5 % too light still gets the window of Eq. (16) for the given field (and a warning)."""
    light = dataclasses.replace(SIMON, mass_kg=SIMON.mass_kg / 1.05)
    with pytest.warns(ForceBalanceWarning):
        report = local_field_report(light)
    assert_windows_close(report.windows_rad_s, hand_windows(light), HAND_RTOL)


def test_paper_case_in_si_gives_fig2_window() -> None:
    """The paper's case in SI: window / sqrt(g/R) is Fig. 2's 7.1 < Omega_s < 19.3."""
    problem = paper_case_si()
    omega0 = math.sqrt(STANDARD_GRAVITY / (0.03 / 0.55))
    ((lo, hi),) = local_field_report(problem).windows_rad_s
    assert abs(lo / omega0 - 7.1) <= PAPER_SPIN_ATOL
    assert abs(hi / omega0 - 19.3) <= PAPER_SPIN_ATOL


@pytest.mark.parametrize("problem", [SIMON, flipped(SIMON)], ids=["simon", "simon_flipped"])
def test_mode_frequencies_are_roots_of_the_si_quartic(problem: LocalFieldTop) -> None:
    """mode_frequencies_Hz are the real parts of the SI quartic's roots at the spin, / 2 pi."""
    spin = 150.0
    report = local_field_report(problem, spin_rad_s=spin)
    assert report.spin_rad_s == spin
    roots = np.sort(np.roots(si_quartic(problem, spin)).real / (2 * math.pi))
    np.testing.assert_allclose(np.sort(report.mode_frequencies_Hz), roots, rtol=MODES_RTOL)
    assert report.modes_stable is True
    assert len(report.mode_labels) == 4


def test_unstable_spin_reports_unstable_modes() -> None:
    """At a spin above the window the quartic has complex roots and the report says so."""
    spin = 400.0
    assert not all_roots_real(SIMON, spin)
    report = local_field_report(SIMON, spin_rad_s=spin)
    assert report.modes_stable is False
    assert "unstable pair" in report.mode_labels


# ----------------------------------------------------------------------------- internal unit

scale_factors = st.floats(math.log(1e-3), math.log(1e3)).map(math.exp)


@HYPOTHESIS
@given(r_factor=scale_factors, b_factor=scale_factors)
def test_window_does_not_depend_on_internal_units(r_factor: float, b_factor: float) -> None:
    """Any R and B0 for the paper's units give the same window in rad/s."""
    p = SIMON
    s = Scales(
        length_m=r_factor * 0.04,
        field_T=b_factor * 0.0136,
        moment_Am2=p.moment_Am2,
        gravity_m_s2=p.gravity_m_s2,
    )
    top = Top(
        mass=s.from_si(Quantity.MASS, p.mass_kg),
        I1=s.from_si(Quantity.INERTIA, p.I1_kgm2),
        I3=s.from_si(Quantity.INERTIA, p.I3_kgm2),
        moment=s.from_si(Quantity.MOMENT, p.moment_Am2),
    )
    field = AxialField(
        H=s.from_si(Quantity.FIELD, p.field_T),
        dH=s.from_si(Quantity.FIELD_GRADIENT, p.gradient_T_per_m),
        d2H=s.from_si(Quantity.FIELD_CURVATURE, p.curvature_T_per_m2),
    )
    mine = [(w.lower * s.omega0, w.upper * s.omega0) for w in spin_windows(top, field)]
    assert_windows_close(mine, local_field_report(p).windows_rad_s, INTERNAL_UNIT_RTOL)


# ----------------------------------------------------------------------------- scaling laws

lambdas = st.floats(math.log(0.1), math.log(10.0)).map(math.exp)


def _scaled_windows(windows: Windows, factor: float) -> list[tuple[float, float]]:
    return [(lo * factor, hi * factor) for lo, hi in windows]


def _assert_same_dimensionless(a: LocalFieldTop, b: LocalFieldTop) -> None:
    """The two problems are the same in the paper's units (top and field)."""
    (ta, fa), (tb, fb) = a.dimensionless(), b.dimensionless()
    got = [tb.mass, tb.I1, tb.I3, tb.moment, fb.H, fb.dH, fb.d2H]
    expected = [ta.mass, ta.I1, ta.I3, ta.moment, fa.H, fa.dH, fa.d2H]
    np.testing.assert_allclose(got, expected, rtol=SCALING_RTOL)


@HYPOTHESIS
@given(lam=lambdas)
def test_lengths_scaled_at_fixed_field_with_gravity_scale_window_by_inverse_lambda(
    lam: float,
) -> None:
    """B fixed, B'/lambda, B''/lambda^2, I lambda^2, g/lambda: same dimensionless problem,
    window x 1/lambda, force balance kept (no warning)."""
    p = SIMON
    q = dataclasses.replace(
        p,
        gradient_T_per_m=p.gradient_T_per_m / lam,
        curvature_T_per_m2=p.curvature_T_per_m2 / lam**2,
        I1_kgm2=p.I1_kgm2 * lam**2,
        I3_kgm2=p.I3_kgm2 * lam**2,
        gravity_m_s2=p.gravity_m_s2 / lam,
    )
    assert math.isclose(q.force_balance_ratio, p.force_balance_ratio, rel_tol=SCALING_RTOL)
    _assert_same_dimensionless(p, q)
    assert math.isclose(q.scales.length_m, lam * p.scales.length_m, rel_tol=SCALING_RTOL)
    expected = _scaled_windows(local_field_report(p).windows_rad_s, 1.0 / lam)
    assert_windows_close(local_field_report(q).windows_rad_s, expected, SCALING_RTOL)


@HYPOTHESIS
@given(lam=lambdas)
def test_lengths_scaled_at_fixed_field_and_gravity_scale_window_by_inverse_lambda(
    lam: float,
) -> None:
    """The same with g fixed: the window still scales as 1/lambda (g is not in Eq. 16),
    although the rescaled top no longer balances."""
    p = SIMON
    q = dataclasses.replace(
        p,
        gradient_T_per_m=p.gradient_T_per_m / lam,
        curvature_T_per_m2=p.curvature_T_per_m2 / lam**2,
        I1_kgm2=p.I1_kgm2 * lam**2,
        I3_kgm2=p.I3_kgm2 * lam**2,
    )
    assert math.isclose(q.force_balance_ratio, p.force_balance_ratio / lam, rel_tol=SCALING_RTOL)
    expected = _scaled_windows(local_field_report(p).windows_rad_s, 1.0 / lam)
    assert_windows_close(report_quietly(q), expected, SCALING_RTOL)


@HYPOTHESIS
@given(lam=lambdas)
def test_lengths_scaled_at_fixed_gradient_scale_window_by_inverse_sqrt_lambda(lam: float) -> None:
    """lambda B, B' fixed, B''/lambda, I lambda^2, g fixed: R -> lambda R, same dimensionless
    problem, force balance kept, window x lambda^-1/2 (omega0 = sqrt(g/R))."""
    p = SIMON
    q = dataclasses.replace(
        p,
        field_T=p.field_T * lam,
        curvature_T_per_m2=p.curvature_T_per_m2 / lam,
        I1_kgm2=p.I1_kgm2 * lam**2,
        I3_kgm2=p.I3_kgm2 * lam**2,
    )
    assert q.force_balance_ratio == p.force_balance_ratio
    _assert_same_dimensionless(p, q)
    assert math.isclose(q.scales.length_m, lam * p.scales.length_m, rel_tol=SCALING_RTOL)
    expected = _scaled_windows(local_field_report(p).windows_rad_s, lam**-0.5)
    assert_windows_close(local_field_report(q).windows_rad_s, expected, SCALING_RTOL)


@HYPOTHESIS
@given(kappa=lambdas)
def test_scaling_mass_inertia_and_moment_together_keeps_the_window(kappa: float) -> None:
    """m, I1, I3 and mu all x kappa: Eq. (16) is multiplied by kappa^2, the window is kept."""
    p = SIMON
    q = dataclasses.replace(
        p,
        mass_kg=p.mass_kg * kappa,
        moment_Am2=p.moment_Am2 * kappa,
        I1_kgm2=p.I1_kgm2 * kappa,
        I3_kgm2=p.I3_kgm2 * kappa,
    )
    assert_windows_close(
        local_field_report(q).windows_rad_s, local_field_report(p).windows_rad_s, SCALING_RTOL
    )


@HYPOTHESIS
@given(g=st.floats(1.0, 30.0))
def test_window_in_rad_s_does_not_depend_on_gravity(g: float) -> None:
    """g only sets the units (and the force balance): the rad/s window is independent of it."""
    q = dataclasses.replace(SIMON, gravity_m_s2=g)
    assert_windows_close(
        report_quietly(q), local_field_report(SIMON).windows_rad_s, INTERNAL_UNIT_RTOL
    )


# ----------------------------------------------------------------------------- (3) overall sign


@pytest.mark.parametrize(
    "problem",
    [SIMON, dataclasses.replace(SIMON, I1_kgm2=0.0), paper_case_si()],
    ids=["simon", "classical_spin", "paper_loop_in_si"],
)
def test_flipping_all_signs_changes_nothing(problem: LocalFieldTop) -> None:
    """B, B', B'' -> -B, -B', -B'': same windows, mode frequencies and adiabatic frequencies."""
    a, b = local_field_report(problem), local_field_report(flipped(problem))
    assert_windows_close(b.windows_rad_s, a.windows_rad_s, SIGN_RTOL)
    np.testing.assert_allclose(b.mode_frequencies_Hz, a.mode_frequencies_Hz, rtol=SIGN_RTOL)
    assert b.mode_labels == a.mode_labels
    assert math.isclose(b.vertical_Hz, a.vertical_Hz, rel_tol=SIGN_RTOL)
    assert math.isclose(b.adiabatic_lateral_Hz, a.adiabatic_lateral_Hz, rel_tol=SIGN_RTOL)


# ----------------------------------------------------------------------------- (4) Simon et al.


def test_simon_levitron_balances_and_has_one_window() -> None:
    """Table I of Simon et al.: mu |B'| / m g = 0.99966 (30-digit decimal), no warning,
    one window, and the internal unit R = |B/B'| = 0.0136/0.322 m."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        report = local_field_report(SIMON)
    assert not [w for w in caught if issubclass(w.category, ForceBalanceWarning)]
    assert math.isclose(SIMON.force_balance_ratio, 0.999656221902952605, rel_tol=DECIMAL_RTOL)
    assert report.force_balance_ratio == SIMON.force_balance_ratio
    assert abs(report.force_balance_ratio - 1.0) < FORCE_BALANCE_TOLERANCE
    s = SIMON.scales
    assert math.isclose(s.length_m, 0.0422360248447204969, rel_tol=DECIMAL_RTOL)
    assert math.isclose(s.omega0, 15.2376789667625445, rel_tol=DECIMAL_RTOL)
    ((lo, hi),) = report.windows_rad_s
    assert 0.0 < lo < hi < math.inf


def test_simon_eta_needs_half_d2B() -> None:
    """Simon et al.'s eta = (S/2)^2/(B0 K) - 1 is 0.70 (their value) with K = d2B/dz2 / 2.

    A regression test: SIMON once carried d2B/dz2 = 1.12 T/m^2 (their K itself), which gives
    eta = 2.40 instead. Their quoted 0.70 is two digits: 5e-3.
    """
    K = SIMON.curvature_T_per_m2 / 2.0
    eta = (SIMON.gradient_T_per_m / 2.0) ** 2 / (SIMON.field_T * K) - 1.0
    assert eta == pytest.approx(0.70, abs=5e-3)


def test_from_simon_takes_K_as_half_the_curvature() -> None:
    """LocalFieldTop.from_simon(top, B0, S, K) is the field with d2B/dz2 = 2 K."""
    from hovertop.presets import LEVITRON_TOP_SIMON

    p = LocalFieldTop.from_simon(LEVITRON_TOP_SIMON, 0.0136, -0.322, 1.12)
    assert p == SIMON


def test_simon_window_against_their_linear_theory() -> None:
    """Their linear theory gives 98 and 227 rad/s. The lower limit is the homogeneous-field
    bound sqrt(4 mu B0 I1)/I3 = 98.2 rad/s, which the GST quartic reproduces to its gradient
    correction (0.5 %); the upper one is 235.3 rad/s here, 3.6 % above their 227, whose
    derivation differs (GST's quartic keeps the I1 terms). The hand quartic
    (all_roots_real) confirms the edges independently: stable just inside, not just outside.
    """
    ((lo, hi),) = local_field_report(SIMON).windows_rad_s
    bound = math.sqrt(4 * SIMON.moment_Am2 * SIMON.field_T * SIMON.I1_kgm2) / SIMON.I3_kgm2
    assert lo == pytest.approx(bound, rel=5e-3)
    assert round(lo) == 98  # their linear theory and simulation, to their two digits
    assert hi == pytest.approx(227.0, rel=0.05)  # their linear theory, within its 3.6 %
    assert all_roots_real(SIMON, 1.001 * lo)
    assert all_roots_real(SIMON, 0.999 * hi)
    assert not all_roots_real(SIMON, 0.999 * lo)
    assert not all_roots_real(SIMON, 1.001 * hi)


def test_simon_window_is_dimensionless_window_times_omega0() -> None:
    """The report's window is spin_windows(top, field) x sqrt(g/R), and rpm = rad/s x 60/2pi."""
    report = local_field_report(SIMON)
    top, field = SIMON.dimensionless()
    assert math.isclose(top.mass, 1.0, rel_tol=DECIMAL_RTOL)  # B0 = m g R / mu: mass 1 m0
    assert top.moment == 1.0
    w0 = SIMON.scales.omega0
    expected = [(w.lower * w0, w.upper * w0) for w in spin_windows(top, field)]
    assert_windows_close(report.windows_rad_s, expected, SIGN_RTOL)
    rpm = [(rad_per_s_to_rpm(lo), rad_per_s_to_rpm(hi)) for lo, hi in report.windows_rad_s]
    assert_windows_close(report.windows_rpm, rpm, SIGN_RTOL)
    ((lo, hi),) = report.windows_rad_s
    assert math.isclose(report.windows_rpm[0][0], lo * 60 / (2 * math.pi), rel_tol=SIGN_RTOL)
    # default spin for the modes: the middle of the window, where the top is stable
    assert math.isclose(report.spin_rad_s or 0.0, 0.5 * (lo + hi), rel_tol=SIGN_RTOL)
    assert report.modes_stable is True
    assert report.mode_labels == (
        "fast precession",
        "slow precession",
        "vibrational",
        "vibrational",
    )


def test_simon_adiabatic_frequencies_by_hand() -> None:
    """Eq. (1) with Eq. (2): f_z = sqrt(mu |B''| / m)/2pi and
    f_rho = sqrt(mu (B'^2 - 2 B B'') / (4 |B| m))/2pi in the paper's sign convention."""
    m, mu = SIMON.mass_kg, SIMON.moment_Am2
    B, dB, d2B = -0.0136, 0.322, -2.24  # flipped to B < 0
    vertical = math.sqrt(mu * abs(d2B) / m) / (2 * math.pi)
    lateral = math.sqrt(mu * (dB**2 - 2 * B * d2B) / (4 * abs(B) * m)) / (2 * math.pi)
    report = local_field_report(SIMON)
    assert math.isclose(report.vertical_Hz, vertical, rel_tol=DECIMAL_RTOL)
    assert math.isclose(report.adiabatic_lateral_Hz, lateral, rel_tol=DECIMAL_RTOL)


# ----------------------------------------------------------------------------- (5) force balance

NUMBER = re.compile(r"[-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?")


def _quotes(message: str, value: float) -> bool:
    """Whether ``message`` contains a number equal to ``value`` to QUOTED_RTOL."""
    return any(math.isclose(float(x), value, rel_tol=QUOTED_RTOL) for x in NUMBER.findall(message))


@pytest.mark.parametrize("ratio", [0.9, 0.985, 1.015, 1.3])
def test_force_imbalance_warns_with_lift_and_weight(ratio: float) -> None:
    """|mu |B'| / m g - 1| > 1 %: ForceBalanceWarning quoting mu |B'| and m g (N)."""
    lift = SIMON.moment_Am2 * abs(SIMON.gradient_T_per_m)
    problem = dataclasses.replace(SIMON, mass_kg=lift / (ratio * SIMON.gravity_m_s2))
    weight = problem.mass_kg * problem.gravity_m_s2
    with pytest.warns(ForceBalanceWarning) as record:
        report = local_field_report(problem)
    (warning,) = [w for w in record if issubclass(w.category, ForceBalanceWarning)]
    message = str(warning.message)
    assert _quotes(message, lift), message
    assert _quotes(message, weight), message
    assert math.isclose(report.force_balance_ratio, ratio, rel_tol=SCALING_RTOL)
    assert report.windows_rad_s  # computed anyway


@pytest.mark.parametrize("ratio", [0.995, 1.005])
def test_small_imbalance_does_not_warn(ratio: float) -> None:
    """Within the 1 % tolerance no warning is given (filterwarnings = error would fail)."""
    lift = SIMON.moment_Am2 * abs(SIMON.gradient_T_per_m)
    problem = dataclasses.replace(SIMON, mass_kg=lift / (ratio * SIMON.gravity_m_s2))
    assert local_field_report(problem).windows_rad_s


# ----------------------------------------------------------------------------- (6) bad input

BAD_INPUT = [
    ("mass_kg", 0.0, InvalidParameterError),
    ("mass_kg", -0.02, InvalidParameterError),
    ("mass_kg", math.nan, InvalidParameterError),
    ("mass_kg", True, InvalidParameterError),
    ("moment_Am2", 0.0, InvalidParameterError),
    ("moment_Am2", -0.65, InvalidParameterError),
    ("I1_kgm2", -1e-6, InvalidParameterError),
    ("I1_kgm2", math.nan, InvalidParameterError),
    ("I3_kgm2", 0.0, InvalidParameterError),
    ("I3_kgm2", -2.2e-6, InvalidParameterError),
    ("field_T", math.nan, InvalidParameterError),
    ("field_T", math.inf, InvalidParameterError),
    ("field_T", 0.0, InvalidParameterError),
    ("gradient_T_per_m", math.nan, InvalidParameterError),
    ("gradient_T_per_m", 0.322, NoEquilibriumError),  # same sign as B: |B| grows upward
    ("gradient_T_per_m", 0.0, NoEquilibriumError),  # no lift at all
    ("curvature_T_per_m2", math.nan, InvalidParameterError),
    ("curvature_T_per_m2", -2.24, VerticallyUnstableError),  # d2|B|/dz2 < 0
    ("curvature_T_per_m2", 0.0, VerticallyUnstableError),
    ("gravity_m_s2", 0.0, InvalidParameterError),
    ("gravity_m_s2", "9.81", InvalidParameterError),
]


@pytest.mark.parametrize(("name", "value", "error"), BAD_INPUT, ids=lambda x: repr(x))
@pytest.mark.parametrize("sign", [1.0, -1.0], ids=["B>0", "B<0"])
def test_bad_input_raises_naming_the_parameter(
    name: str, value: object, error: type[Exception], sign: float
) -> None:
    """Each bad value raises the matching hovertop error (a ValueError) naming the parameter.

    For the mirrored problem (B < 0) the sign-dependent values are mirrored too.
    """
    base = SIMON if sign > 0 else flipped(SIMON)
    mirrored = {"field_T", "gradient_T_per_m", "curvature_T_per_m2"}
    if name in mirrored and isinstance(value, float) and math.isfinite(value):
        value = sign * value
    changes: dict[str, Any] = {name: value}
    with pytest.raises(error, match=name) as info:
        dataclasses.replace(base, **changes)
    assert isinstance(info.value, HovertopError)
    assert isinstance(info.value, ValueError)


def test_bad_spin_for_modes_raises() -> None:
    """A non-finite spin for the mode frequencies is rejected by name."""
    with pytest.raises(InvalidParameterError, match="spin_rad_s"):
        local_field_report(SIMON, spin_rad_s=math.nan)


# ----------------------------------------------------------------------------- (7) I1 = 0


def test_classical_spin_window_starts_at_zero() -> None:
    """I1 = 0 (Simon et al.'s classical spin): no minimum spin, a finite maximum, and the
    hand quartic (a cubic) is stable at spins far below the scan."""
    classical = dataclasses.replace(SIMON, I1_kgm2=0.0)
    ((lo, hi),) = local_field_report(classical).windows_rad_s
    assert lo == 0.0
    assert math.isfinite(hi)
    assert all(all_roots_real(classical, w) for w in (1e-6, 1e-3, 1.0, 0.5 * hi))
    assert not all_roots_real(classical, 1.01 * hi)
    assert local_field_report(classical).windows_rpm[0][0] == 0.0


def test_small_I1_tends_to_the_classical_spin() -> None:
    """I1 -> 0: the minimum spin tends to sqrt(4 mu |B| I1)/I3 (the homogeneous-field bound,
    Sec. 3) and the maximum to the classical spin's."""
    classical_hi = local_field_report(dataclasses.replace(SIMON, I1_kgm2=0.0)).windows_rad_s[0][1]
    small = dataclasses.replace(SIMON, I1_kgm2=SIMON.I1_kgm2 * 1e-4)
    ((lo, hi),) = local_field_report(small).windows_rad_s
    homogeneous = math.sqrt(4 * small.moment_Am2 * abs(small.field_T) * small.I1_kgm2)
    homogeneous /= small.I3_kgm2
    assert math.isclose(lo, homogeneous, rel_tol=SMALL_I1_RTOL)
    assert math.isclose(hi, classical_hi, rel_tol=SMALL_I1_RTOL)


def test_first_window_rpm_many_fields_at_once() -> None:
    """The vectorised first window (design's profile Monte Carlo) of 200 fields around
    Simon's point, with rows that LocalFieldTop refuses (B = 0, a gradient that attracts,
    d2|B|/dz2 < 0, NaN) and rows out of balance: NaN where the report has no window or
    refuses, else its edges to 1e-12 (the same conversions per field; only the kernel's
    batching differs, so rounding only); and at a few rows the hand quartic (an independent
    oracle) is stable 0.1 % inside each edge and not 0.1 % outside."""
    from hovertop.presets import LEVITRON_TOP_SIMON

    rng = np.random.default_rng(3)
    n = 200
    B = SIMON.field_T * rng.normal(1.0, 0.3, n)
    dB = SIMON.gradient_T_per_m * rng.normal(1.0, 0.05, n)
    d2B = SIMON.curvature_T_per_m2 * rng.normal(1.0, 0.5, n)  # some rows negative
    B[:4], dB[4:8], d2B[8:12], B[12] = 0.0, -dB[4:8], -abs(d2B[8:12]), math.nan
    got = first_window_rpm(LEVITRON_TOP_SIMON, B, dB, d2B)
    assert got.shape == (n, 2)
    checked = 0
    for i in range(n):
        try:
            p = LocalFieldTop.from_top(LEVITRON_TOP_SIMON, B[i], dB[i], d2B[i])
        except (HovertopError, ValueError):
            assert np.all(np.isnan(got[i])), i
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ForceBalanceWarning)
            windows = local_field_report(p).windows_rpm
        if not windows:
            assert np.all(np.isnan(got[i])), i
            continue
        np.testing.assert_allclose(got[i], windows[0], rtol=1e-12)
        if checked < 5:
            lo, hi = (rpm * 2 * math.pi / 60 for rpm in got[i])
            assert all_roots_real(p, 1.001 * lo)
            assert not all_roots_real(p, 0.999 * lo)
            if math.isfinite(hi):
                assert all_roots_real(p, 0.999 * hi)
                assert not all_roots_real(p, 1.001 * hi)
            checked += 1
    assert np.isnan(got[:13]).all()
    assert checked > 0  # rows with a window were compared...
    assert np.isnan(got[:, 0]).sum() > 13  # ... and rows without one beyond the refused
