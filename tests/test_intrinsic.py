"""Tests of :mod:`hovertop.intrinsic` and ``hovertop window --intrinsic`` (issue 12, part 1).

What each test checks against:

* **Constants** -- gamma_e = g_e mu_B / hbar against CODATA's own "electron gyromag. ratio"
  entry (scipy.constants), and s for g = 2 against mu m_e / e written here.
* **s -> 0** -- both senses' windows equal :func:`hovertop.stability.spin_windows` bit for
  bit, and Eq. 16 (written in this test) maps omega -> -omega under Omega_s -> -Omega_s.
* **The shift** -- with a large s the window edges, Omega_s -> Omega_s -/+ s/I3, are checked by
  counting real roots of Eq. 16 in ell = I3 Omega_s + s, written here in SI with numpy.
* **I1 = 0** -- the ell window is (0, ell_max), ell_max from the closed form of Eq. 17 with
  I1 = 0 derived in this test; s alone is stable exactly when |s| < ell_max.
* **Simon's Levitron** -- s ~ -3.7e-12 kg m^2/s against I3 Omega_min ~ 2.2e-4 kg m^2/s: the
  edge shift |s|/I3 in rad/s and the relative asymmetry ~1.7e-8.
* **CLI** -- the new JSON keys, the one-line errors, and the output without --intrinsic
  unchanged (the JSON and text are those with --intrinsic less its additions).
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np
import pytest
from scipy import constants
from scipy.integrate import solve_ivp

from hovertop import cli, model
from hovertop.damping import Damping
from hovertop.dynamics import (
    FlightLimits,
    System,
    axis_of,
    initial_state,
    model_params,
    rotation_matrix,
)
from hovertop.equilibrium import equilibrium_mass
from hovertop.errors import InvalidParameterError
from hovertop.fastpath import fly
from hovertop.fields import CurrentLoop
from hovertop.intrinsic import (
    ELECTRON_G_FACTOR,
    ELECTRON_GYROMAGNETIC_RATIO,
    angular_momentum_unit,
    gyromagnetic_ratio,
    intrinsic_angular_momentum,
    spin_windows_with_intrinsic,
)
from hovertop.linearize import full_equilibrium, linear_modes, numerical_spin_windows
from hovertop.si import LocalFieldTop, local_field_report
from hovertop.simulate import simulate, spin_of
from hovertop.stability import spin_windows
from hovertop.top import Top

# CODATA 2022 gives gamma_e and mu_B to 11-12 significant digits; their ratio check is limited
# by that rounding (measured 7e-12): 1e-9.
CODATA_RTOL = 1e-9
# Window edges computed two ways in floating point (a subtraction of s/I3): rounding only.
FLOAT_RTOL = 1e-12
# Root counting just inside/outside an edge: the offset (relative) and the imaginary-part
# threshold. A double root at the edge splits into a complex pair of size ~sqrt(offset) |omega|
# = 1e-2 |omega| beyond it, far above numpy.roots' ~1e-13 and the 1e-6 threshold.
EDGE_OFFSET = 1e-4
IMAG_THRESHOLD = 1e-6
# The window edges (rad/s, ~1e2) differ by |s|/I3 ~ 1.7e-6 rad/s: float cancellation leaves
# ~1e-14 / 1.7e-6 ~ 1e-8 relative; 1e-6.
SHIFT_RTOL = 1e-6

SIMON_FLAGS = {
    "--mass-kg": "0.02135",
    "--moment-Am2": "0.65",
    "--I1-kgm2": "1.32e-6",
    "--I3-kgm2": "2.20e-6",
    "--field-T": "0.0136",
    "--gradient-T-per-m": "-0.322",
    "--curvature-T-per-m2": "2.24",  # 2 K, Simon et al.'s K = 1.12 T/m^2
}
SIMON = LocalFieldTop(
    mass_kg=0.02135,
    moment_Am2=0.65,
    I1_kgm2=1.32e-6,
    I3_kgm2=2.20e-6,
    field_T=0.0136,
    gradient_T_per_m=-0.322,
    curvature_T_per_m2=2.24,
)
# The paper's sign convention (field down, moment up): H = -B, H' = -B' > 0, H'' < 0.
SIMON_H = (-0.0136, 0.322, -2.24)


def eq16_roots(ell: float, m: float, mu: float, I1: float) -> Any:
    """Roots omega of Eq. 16 with I3 Omega_s -> ell, in SI (Simon's field; written here)."""
    H, dH, d2H = SIMON_H
    coefficients = [
        2 * m * I1,
        -2 * m * ell,
        -mu * (I1 * d2H + 2 * m * H),
        mu * ell * d2H,
        -(mu**2) * (0.5 * dH**2 - H * d2H),
    ]
    return np.roots(coefficients)


def stable_si(omega_s: float, s: float) -> bool:
    """All roots of Eq. 16 real for Simon's top at spin omega_s (rad/s) with intrinsic s."""
    roots = eq16_roots(SIMON.I3_kgm2 * omega_s + s, SIMON.mass_kg, SIMON.moment_Am2, SIMON.I1_kgm2)
    return bool(np.all(np.abs(roots.imag) <= IMAG_THRESHOLD * np.max(np.abs(roots))))


def paper_case() -> tuple[Top, Any]:
    loop = CurrentLoop()
    return Top.disk(mass=equilibrium_mass(loop, 0.55), radius=0.25), loop.axial_field(0.55)


# ----------------------------------------------------------------------------- constants


def test_electron_gyromagnetic_ratio_is_codata() -> None:
    """|gamma_e| = g_e mu_B/hbar is CODATA's electron gyromagnetic ratio; gamma_e < 0."""
    codata = constants.physical_constants["electron gyromag. ratio"][0]
    assert ELECTRON_GYROMAGNETIC_RATIO < 0.0
    assert abs(ELECTRON_G_FACTOR + 2.00231930436) < 1e-10  # CODATA's 12 digits
    assert abs(ELECTRON_GYROMAGNETIC_RATIO) == pytest.approx(codata, rel=CODATA_RTOL)


def test_simon_s_is_mu_me_over_e() -> None:
    """For g = 2, gamma = e/m_e, so s = mu m_e/e = 3.7e-12 kg m^2/s for mu = 0.65 A m^2."""
    m_e, e = constants.m_e, constants.e
    expected_g2 = 0.65 * m_e / e
    assert expected_g2 == pytest.approx(3.7e-12, rel=0.01)  # the estimate
    assert intrinsic_angular_momentum(0.65, gyromagnetic_ratio(2.0)) == pytest.approx(
        expected_g2, rel=CODATA_RTOL
    )
    # the default, g_e: |s| smaller by 2/|g_e| and negative
    s = intrinsic_angular_momentum(0.65)
    assert s == pytest.approx(-expected_g2 * 2.0 / abs(ELECTRON_G_FACTOR), rel=CODATA_RTOL)


# ----------------------------------------------------------------------------- s -> 0


@pytest.mark.parametrize("case", ["paper", "simon"])
def test_zero_s_recovers_todays_windows_exactly(case: str) -> None:
    """s = 0: both senses give spin_windows' windows, bit for bit; s tiny: continuously."""
    top, field = paper_case() if case == "paper" else SIMON.dimensionless()
    base = spin_windows(top, field)
    assert base
    result = spin_windows_with_intrinsic(top, field, 0.0)
    for windows in (result.positive, result.negative):
        assert [(w.lower, w.upper) for w in windows] == [(w.lower, w.upper) for w in base]
    assert result.edge_shift == 0.0
    assert not result.alone_stable
    tiny = spin_windows_with_intrinsic(top, field, 1e-12 * top.I3 * base[0].lower)
    for windows in (tiny.positive, tiny.negative):
        np.testing.assert_allclose(
            [(w.lower, w.upper) for w in windows],
            [(w.lower, w.upper) for w in base],
            rtol=FLOAT_RTOL,
        )


def test_sign_symmetry_of_eq16_at_zero_s() -> None:
    """Eq. 16: the roots at -Omega_s are minus those at Omega_s, so -Omega's window mirrors."""
    for omega_s in (50.0, 120.0, 300.0):
        ell = SIMON.I3_kgm2 * omega_s
        args = (SIMON.mass_kg, SIMON.moment_Am2, SIMON.I1_kgm2)
        plus = np.sort_complex(eq16_roots(ell, *args))
        minus = np.sort_complex(-eq16_roots(-ell, *args))
        np.testing.assert_allclose(plus, minus, rtol=1e-9, atol=1e-9 * np.max(np.abs(plus)))
        assert stable_si(omega_s, 0.0) == stable_si(-omega_s, 0.0)


# ----------------------------------------------------------------------------- the shift


@pytest.mark.parametrize("sign", [-1.0, 1.0])
def test_edges_shift_by_s_over_I3(sign: float) -> None:
    """Each edge moves by -s/I3 (Omega_s > 0) or +s/I3 (|Omega_s|, Omega_s < 0), and the
    moved edges are where the Eq. 16 written here in ell = I3 Omega_s + s changes stability."""
    top, field = SIMON.dimensionless()
    scales = SIMON.scales
    w0, L0 = scales.omega0, angular_momentum_unit(scales)
    ((base,),) = (spin_windows(top, field),)
    s_si = sign * 0.3 * SIMON.I3_kgm2 * base.lower * w0  # 30 % of I3 Omega_min: resolvable
    result = spin_windows_with_intrinsic(top, field, s_si / L0)
    ((pos,), (neg,)) = (result.positive, result.negative)
    shift_rad_s = s_si / SIMON.I3_kgm2  # closed form, SI
    for got, expected in (
        (pos.lower, base.lower * w0 - shift_rad_s),
        (pos.upper, base.upper * w0 - shift_rad_s),
        (neg.lower, base.lower * w0 + shift_rad_s),
        (neg.upper, base.upper * w0 + shift_rad_s),
    ):
        assert got * w0 == pytest.approx(expected, rel=FLOAT_RTOL)
    assert result.edge_shift * w0 == pytest.approx(-shift_rad_s, rel=FLOAT_RTOL)
    for window, sense in ((pos, 1.0), (neg, -1.0)):
        lo, hi = window.lower * w0, window.upper * w0
        assert stable_si(sense * lo * (1 + EDGE_OFFSET), s_si)
        assert not stable_si(sense * lo * (1 - EDGE_OFFSET), s_si)
        assert stable_si(sense * hi * (1 - EDGE_OFFSET), s_si)
        assert not stable_si(sense * hi * (1 + EDGE_OFFSET), s_si)
    # the left-right difference of the minimum spins is 2 |s| / I3
    assert abs(pos.lower - neg.lower) * w0 == pytest.approx(2 * abs(shift_rad_s), rel=1e-9)


# ----------------------------------------------------------------------------- I1 = 0


def classical_spin_ell_max(m: float, H: float, dH: float, d2H: float) -> float:
    """ell_max of Eq. 17 with I1 = 0 (g = 1, mu H' = m g), in closed form.

    ell(omega) = I3 Omega_s = (a u + b) / (omega (c u + d)), u = omega^2, with a = -2 m H,
    b = -m (H'/2 - H H''/H'), c = 2 H', d = -H''. d ell/d omega = 0 gives the quadratic
    a c u^2 - (a d - 3 b c) u + b d = 0; the window's upper edge is the largest extremal
    value at a positive root u (the lower edge is 0: no minimum spin).
    """
    a, b, c, d = -2 * m * H, -m * (dH / 2 - H * d2H / dH), 2 * dH, -d2H
    qa, qb, qc = a * c, -(a * d - 3 * b * c), b * d
    disc = math.sqrt(qb * qb - 4 * qa * qc)
    values = []
    for u in ((-qb + disc) / (2 * qa), (-qb - disc) / (2 * qa)):
        if u > 0:
            w = math.sqrt(u)
            values.append((a * u + b) / (w * (c * u + d)))
    return max(values)


def test_classical_spin_window_and_levitation_by_s_alone() -> None:
    """I1 = 0: the ell window is (0, ell_max) of the closed form; s alone is stable iff
    |s| < ell_max (either sign of s), and with it Omega_s = 0 lies in a window."""
    loop = CurrentLoop()
    m = equilibrium_mass(loop, 0.55)
    top = Top.classical_spin(mass=m, I3=m * 0.25**2 / 2)
    field = loop.axial_field(0.55)
    H, dH, d2H = (-abs(field.H), abs(field.dH), -abs(field.d2H))  # paper signs
    ell_max = classical_spin_ell_max(m, H, dH, d2H)
    result = spin_windows_with_intrinsic(top, field, 0.0)
    ((ell_window,),) = (result.ell_windows,)
    assert ell_window.lower == 0.0
    assert ell_window.upper == pytest.approx(ell_max, rel=1e-9)  # root finder vs closed form
    for fraction, alone in ((0.5, True), (-0.5, True), (0.99, True), (1.5, False), (-1.5, False)):
        r = spin_windows_with_intrinsic(top, field, fraction * ell_max)
        assert r.alone_stable is alone, fraction
        # Omega_s = 0 stable means both senses have a window starting at 0
        starts = {w.lower for w in (*r.positive, *r.negative)}
        assert (0.0 in starts) is alone, (fraction, starts)
        if alone:
            assert r.positive[0].lower == r.negative[0].lower == 0.0
        # the same-sense window is gone once |s| > ell_max: ell = I3 Omega_s + s > ell_max
        if fraction == 1.5:
            assert r.positive == ()


# ----------------------------------------------------------------------------- Simon's top


def test_simon_asymmetry_is_about_1e_minus_8() -> None:
    """Simon's Levitron: |s|/I3 = 1.68e-6 rad/s on a 97.77 rad/s minimum, relative 1.7e-8."""
    s_si = 0.65 * constants.m_e / constants.e * 2.0 / abs(ELECTRON_G_FACTOR)
    assert s_si == pytest.approx(3.69e-12, rel=1e-3)
    (window,) = local_field_report(SIMON).windows_rad_s
    ell_min = SIMON.I3_kgm2 * window[0]
    assert ell_min == pytest.approx(2.15e-4, rel=0.01)  # 2.2e-6 kg m^2 x 97.77 rad/s
    top, field = SIMON.dimensionless()
    r = spin_windows_with_intrinsic(
        top, field, intrinsic_angular_momentum(0.65) / angular_momentum_unit(SIMON.scales)
    )
    assert r.relative_asymmetry == pytest.approx(s_si / ell_min, rel=CODATA_RTOL)
    assert 1e-8 < r.relative_asymmetry < 2e-8
    assert r.edge_shift * SIMON.scales.omega0 == pytest.approx(s_si / 2.2e-6, rel=CODATA_RTOL)
    assert not r.alone_stable


# ----------------------------------------------------------------------------- CLI


def run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    try:
        code = cli.main(argv)
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 1
    out, err = capsys.readouterr()
    return code, out, err


SI_ARGV = ["window", *(x for pair in SIMON_FLAGS.items() for x in pair)]
NEW_KEYS = {
    "windows_positive_spin",
    "windows_negative_spin",
    "windows_positive_spin_rad_s",
    "windows_negative_spin_rad_s",
    "intrinsic_angular_momentum_kg_m2_s",
    "gyromagnetic_ratio_rad_per_s_T",
    "edge_shift_rad_s",
    "relative_asymmetry",
    "levitates_on_intrinsic_alone",
}


def test_window_intrinsic_json(capsys: pytest.CaptureFixture[str]) -> None:
    """The issue's keys exist; the windows move by |s|/I3 rad/s (SI closed form) each way."""
    code, out, err = run([*SI_ARGV, "--json"], capsys)
    assert code == 0, err
    plain = json.loads(out)
    code, out, err = run([*SI_ARGV, "--intrinsic", "--json"], capsys)
    assert code == 0, err
    doc = json.loads(out)
    assert set(doc) >= NEW_KEYS
    assert not NEW_KEYS & set(plain)
    # without --intrinsic nothing changes: the rest of the document is the same
    assert {k: v for k, v in doc.items() if k not in NEW_KEYS} == plain
    assert doc["windows_positive_spin_rad_s"] == doc["windows_positive_spin"]
    assert doc["windows_negative_spin_rad_s"] == doc["windows_negative_spin"]
    gamma = constants.physical_constants["electron gyromag. ratio"][0]
    assert doc["gyromagnetic_ratio_rad_per_s_T"] == pytest.approx(-gamma, rel=CODATA_RTOL)
    s = doc["intrinsic_angular_momentum_kg_m2_s"]
    assert s == pytest.approx(-0.65 / gamma, rel=CODATA_RTOL)
    shift = abs(s) / 2.2e-6  # rad/s
    ((lo, hi),) = plain["windows"]
    ((plo, phi),) = doc["windows_positive_spin"]
    ((nlo, nhi),) = doc["windows_negative_spin"]
    # s < 0 (against the moment): rotating along the moment needs |s|/I3 more
    assert plo - lo == pytest.approx(shift, rel=SHIFT_RTOL)
    assert phi - hi == pytest.approx(shift, rel=SHIFT_RTOL)
    assert lo - nlo == pytest.approx(shift, rel=SHIFT_RTOL)
    assert hi - nhi == pytest.approx(shift, rel=SHIFT_RTOL)
    assert doc["levitates_on_intrinsic_alone"] is False


def test_window_intrinsic_text_appends_only(capsys: pytest.CaptureFixture[str]) -> None:
    """Text: the no-flag output is unchanged; --intrinsic appends both senses and the asymmetry."""
    code, plain, _ = run(SI_ARGV, capsys)
    assert code == 0
    code, out, _ = run([*SI_ARGV, "--intrinsic"], capsys)
    assert code == 0
    assert out.startswith(plain)
    assert "intrinsic" not in plain
    added = out[len(plain) :]
    for text in ("Omega_s > 0", "Omega_s < 0", "rpm"):
        assert text in added
    assert "asymmetry" in added


def test_window_intrinsic_levitation_alone_with_small_gamma(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """A (hypothetical) gamma giving s = 3e-4 kg m^2/s, inside I3 x (97.8, 235.3): Omega_s = 0
    is stable, as Eq. 16 written here confirms."""
    gamma = 0.65 / 3e-4
    code, out, err = run(
        [*SI_ARGV, "--intrinsic", "--gyromagnetic-ratio", repr(gamma), "--json"], capsys
    )
    assert code == 0, err
    doc = json.loads(out)
    assert doc["levitates_on_intrinsic_alone"] is True
    assert stable_si(0.0, 3e-4)
    assert doc["windows_positive_spin"][0][0] == 0.0
    assert doc["windows_negative_spin"][0][0] == 0.0


@pytest.mark.parametrize(
    "argv",
    [
        ["window", "--height", "0.55", "--top-radius", "0.25", "--intrinsic"],
        [*SI_ARGV, "--gyromagnetic-ratio", "1e11"],
        [*SI_ARGV, "--intrinsic", "--gyromagnetic-ratio", "0"],
    ],
)
def test_window_intrinsic_bad_input_is_one_line(
    argv: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    """--intrinsic outside SI mode, the ratio without it, or gamma = 0: one stderr line."""
    code, out, err = run(argv, capsys)
    assert code == 2
    assert out == ""
    assert "Traceback" not in err
    assert len(err.splitlines()) == 1, err
    assert ("--intrinsic" in err) or ("--gyromagnetic-ratio" in err)


def test_small_I1_tends_to_the_classical_spin() -> None:
    """I1 -> 0: the ell window's lower edge falls as sqrt(I1) (the sleeping-top bound
    sqrt(4 mu |H| I1) scaling) and its upper edge tends to the I1 = 0 closed form's ell_max;
    then s = ell_max/2 alone levitates."""
    loop = CurrentLoop()
    m = equilibrium_mass(loop, 0.55)
    field = loop.axial_field(0.55)
    I3 = m * 0.25**2 / 2
    ell_max = classical_spin_ell_max(m, -abs(field.H), abs(field.dH), -abs(field.d2H))
    lows = []
    for fraction in (1e-6, 1e-8):
        top = Top(mass=m, I1=fraction * I3, I3=I3)
        ((w,),) = (spin_windows_with_intrinsic(top, field, 0.0).ell_windows,)
        lows.append(w.lower)
        # the upper edge moves by O(I1): measured 4.4e-8 relative at I1 = 1e-6 I3 and 4.4e-10
        # at 1e-8 I3; tolerances 100 x I1/I3 (the computed edges themselves: ~1e-12)
        assert w.upper == pytest.approx(ell_max, rel=100 * fraction)
        assert spin_windows_with_intrinsic(top, field, -0.5 * ell_max).alone_stable
    # sqrt(I1) scaling: a factor 100 in I1 is a factor 10 in ell_min; O(I1/I3) corrections,
    # measured 6e-9: 1e-6
    assert lows[0] / lows[1] == pytest.approx(10.0, rel=1e-6)


# ------------------------------------------------- the full model (System.intrinsic, issue 12)
#
# Independent references here: the pre-change code (final states and mode frequencies recorded
# from commit 30070b1, before s entered the model), the gyrostat's free rotation integrated by
# scipy from omega = I^-1 (L - s n) written in body axes in this file, Hamilton's
# omega = dT/dL by finite differences, the secular equation in ell = I3 Omega_s + s
# (spin_windows_with_intrinsic, tested above against Eq. 16 written here), conservation laws,
# the two integrators against each other, and the spin-down closed form of the body's spin.

LOOP_ = CurrentLoop()
H_ = 0.55
TOP_ = Top.disk(mass=equilibrium_mass(LOOP_, H_), radius=0.25)
FIELD_ = LOOP_.axial_field(H_)
#: A large intrinsic angular momentum, paper units: 0.3 I3 moves every edge by 0.3 sqrt(g/R)
#: (physically s is ~1e-8 of I3 Omega_min; the model is the model).
S_BIG = 0.3 * TOP_.I3
#: Numerical edges (bisection to rtol 1e-10 on the eigenvalue test) against the secular
#: equation: measured 3e-10 (lower) and 6e-10 (upper) sqrt(g/R); 1e-8.
EDGE_ATOL = 1e-8

# Recorded with commit 30070b1 (before this change) by fly(System(LOOP_, TOP_[, damping]),
# GOLDEN_Y0, 10.0); bit for bit equal on the machine that wrote this test (max difference 0.0),
# compared at 1e-12 relative so that another libm's last-bit sin/cos cannot fail it.
GOLDEN_RTOL = 1e-12
GOLDEN_DAMPING = Damping(translational=0.01, tilt=0.02, spin=1e-4, spin_exponent=1.5)
GOLDEN_FINAL = (
    [-0.01392614433879019, 0.016619867738813198, 0.5488403247216788, -0.005724603208631689,
     -0.0030569642423762594, 0.00041790238380661995, -0.9429634836424573, 0.012930052066435015,
     0.0059849377342412365, -0.3325911345642843, -0.010244095903738634, 0.009166128118434001,
     0.31931247417820363],
    [-0.009569996186910344, 0.01109632653611247, 0.5484916105367599, 0.00603111492211771,
     0.0029579990294692445, 0.0003927236775586735, 0.9829311113948428, 0.005644558387205614,
     -0.0029601901263793537, -0.18386355399352022, -0.0021097861231809288, -0.006209475981328505,
     0.28167870025263],
)  # fmt: skip
GOLDEN_FREQUENCIES = [
    21.670204184047023, 2.1613122361101724, 0.5414264105303427, 0.5208307733892726,
    0.35234719354646454,
]  # fmt: skip
GOLDEN_DAMPED_GROWTH = 0.0034809128327960917


def _golden_y0() -> np.ndarray:
    return initial_state(
        TOP_, [0.01, 0.0, H_], spin=12.0, axis=[0.02, 0.0, 1.0], transverse_rate=[0.3, -0.2, 0.0]
    )


def test_zero_intrinsic_reproduces_the_pre_change_model() -> None:
    """s = 0 (the default) gives the flights and the linearisation of the code before s."""
    for system, golden in zip(
        (System(LOOP_, TOP_), System(LOOP_, TOP_, damping=GOLDEN_DAMPING, intrinsic=0.0)),
        GOLDEN_FINAL,
        strict=True,
    ):
        final = fly(system, _golden_y0(), 10.0).y[-1]
        np.testing.assert_allclose(final, golden, rtol=GOLDEN_RTOL, atol=1e-15)
    modes = linear_modes(System(LOOP_, TOP_, intrinsic=0.0), 12.0)
    # the frequencies come from the finite-difference Jacobian at the hover, whose rounding
    # follows the hover point: moving it by 1e-15 R (the spread of equally good roots of
    # Eq. 8) moves them by up to 1.1e-11 relative (measured), so 1e-10, not GOLDEN_RTOL
    np.testing.assert_allclose(modes.frequencies, GOLDEN_FREQUENCIES, rtol=1e-10)
    damped = linear_modes(System(LOOP_, TOP_, damping=GOLDEN_DAMPING), 12.0)
    assert damped.growth_rate == pytest.approx(GOLDEN_DAMPED_GROWTH, rel=1e-9)  # FD noise 1e-12


def test_zero_intrinsic_terms_vanish_exactly_in_the_plain_model() -> None:
    """At s = 0 the model's s-terms are exact no-ops: the pre-change formulas written here
    (omega = L/I1 + (1/I3 - 1/I1)(L.n) n, T = L_perp^2/2I1 + (L.n)^2/2I3) agree bit for bit."""
    system = System(LOOP_, TOP_)
    p = model_params(system)
    rng = np.random.default_rng(12)
    for _ in range(20):
        y = _golden_y0()
        y[10:13] = rng.normal(size=3)
        n = model.axis(*y[6:10])
        Ln = y[10] * n[0] + y[11] * n[1] + y[12] * n[2]
        c = (1.0 / TOP_.I3 - 1.0 / TOP_.I1) * Ln
        old = tuple(y[10 + j] / TOP_.I1 + c * n[j] for j in range(3))
        assert model.angular_velocity(p, *y[10:13], *n) == old
        L2 = y[10] ** 2 + y[11] ** 2 + y[12] ** 2
        zero_h = np.zeros((1, 3))
        old_rot = 0.5 * (L2 - Ln * Ln) / TOP_.I1 + 0.5 * Ln * Ln / TOP_.I3
        expected = old_rot + (-TOP_.mass * (p[4] * y[0] + p[5] * y[1] + p[6] * y[2]))
        kinetic = 0.5 * TOP_.mass * (y[3] ** 2 + y[4] ** 2 + y[5] ** 2)
        assert model.energy(p, np.ones(1), y, zero_h) == kinetic + expected


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array(
        [
            w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
            w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
            w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
        ]
    )


@pytest.mark.parametrize("s", [-S_BIG, S_BIG])
def test_free_flight_is_the_gyrostats_rotation(s: float) -> None:
    """The splitting's exact drift against scipy on dq/dt = q (x) (0, omega_body) / 2 with the
    gyrostat's body rate omega_body = diag(I1, I1, I3)^-1 (R^T L - s e3) (L fixed, written
    here); n's precession about L does not depend on s, the body's angle about n gains
    -s h / I3."""
    p = model_params(System(LOOP_, TOP_, intrinsic=s))
    y = _golden_y0()
    y[10:13] = [0.05, -0.03, TOP_.I3 * 12.0 + s]
    h = 0.7
    inertia = np.array([TOP_.I1, TOP_.I1, TOP_.I3])
    L = y[10:13].copy()

    def rate(_t: float, q: np.ndarray) -> np.ndarray:
        q = q / np.linalg.norm(q)
        body_L = rotation_matrix(q).T @ L
        omega_body = (body_L - s * np.array([0.0, 0.0, 1.0])) / inertia
        return 0.5 * _quat_mul(q, np.concatenate([[0.0], omega_body]))

    sol = solve_ivp(rate, (0.0, h), y[6:10], method="DOP853", rtol=1e-12, atol=1e-14)
    exact = y.copy()
    model.free_flight(p, exact, h)
    q_ref = sol.y[:, -1] / np.linalg.norm(sol.y[:, -1])
    # DOP853 at rtol 1e-12 over ~12 radians of nutation: ~1e-11
    np.testing.assert_allclose(exact[6:10], q_ref, atol=1e-10)
    np.testing.assert_allclose(exact[0:3], y[0:3] + h * y[3:6], rtol=1e-15)
    no_s = y.copy()
    no_s[10:13] = L
    model.free_flight(model_params(System(LOOP_, TOP_)), no_s, h)
    n_s, n_0 = axis_of(exact[6:10]), axis_of(no_s[6:10])
    np.testing.assert_allclose(n_s, n_0, atol=1e-14)  # precession of n about L unchanged
    e1_s, e1_0 = rotation_matrix(exact[6:10])[:, 0], rotation_matrix(no_s[6:10])[:, 0]
    angle = math.atan2(float(np.cross(e1_0, e1_s) @ n_0), float(e1_0 @ e1_s))
    assert angle == pytest.approx(-s * h / TOP_.I3, abs=1e-13)


def test_angular_velocity_is_the_gradient_of_the_rotational_energy() -> None:
    """Hamilton: omega = dT_rot/dL (central differences of model.energy at fixed r, q), s != 0;
    and omega . n is the body's spin (L . n - s)/I3."""
    p = model_params(System(LOOP_, TOP_, intrinsic=-S_BIG))
    y = _golden_y0()
    y[10:13] = [0.04, 0.02, 0.3]
    zero_h, w = np.zeros((1, 3)), np.ones(1)
    step = 1e-6
    grad = []
    for j in range(3):
        up, down = y.copy(), y.copy()
        up[10 + j] += step
        down[10 + j] -= step
        difference = model.energy(p, w, up, zero_h) - model.energy(p, w, down, zero_h)
        grad.append(difference / (2 * step))
    n = model.axis(*y[6:10])
    omega = np.array(model.angular_velocity(p, *y[10:13], *n))
    # T is quadratic in L: the central difference is exact up to rounding ~1e-16 T / step
    np.testing.assert_allclose(grad, omega, rtol=0, atol=1e-8)
    L_n = float(np.dot(y[10:13], n))
    assert float(omega @ np.array(n)) == pytest.approx((L_n + S_BIG) / TOP_.I3, rel=1e-13)


@pytest.fixture(scope="module")
def numerical_windows() -> dict[float, tuple[Any, Any]]:
    """numerical_spin_windows of the full model for both senses at s = 0, +S_BIG, -S_BIG."""
    eq = full_equilibrium(System(LOOP_, TOP_))  # the statics do not depend on s
    out = {}
    for s in (0.0, S_BIG, -S_BIG):
        system = System(LOOP_, TOP_, intrinsic=s)
        out[s] = tuple(
            numerical_spin_windows(system, spin_max=25.0, n_scan=25, equilibrium=eq, sense=sense)
            for sense in (1, -1)
        )
    return out


@pytest.mark.parametrize("s", [-S_BIG, S_BIG])
def test_full_model_windows_shift_by_s_over_I3(
    numerical_windows: dict[float, tuple[Any, Any]], s: float
) -> None:
    """The eigenvalues of the full model's numerical Jacobian (both senses of rotation) put the
    edges where the secular equation in ell = I3 Omega_s + s does, and -s/I3 (Omega_s > 0) or
    +s/I3 (Omega_s < 0) from the s = 0 edges."""
    ((base,), (base_neg,)) = numerical_windows[0.0]
    ((pos,), (neg,)) = numerical_windows[s]
    assert (base_neg.lower, base_neg.upper) == (base.lower, base.upper)  # s = 0: symmetric
    secular = spin_windows_with_intrinsic(TOP_, FIELD_, s)
    ((sec_pos,), (sec_neg,)) = (secular.positive, secular.negative)
    shift = s / TOP_.I3
    for got, secular_edge, from_zero in (
        (pos.lower, sec_pos.lower, base.lower - shift),
        (pos.upper, sec_pos.upper, base.upper - shift),
        (neg.lower, sec_neg.lower, base.lower + shift),
        (neg.upper, sec_neg.upper, base.upper + shift),
    ):
        assert got == pytest.approx(secular_edge, abs=EDGE_ATOL)
        assert got == pytest.approx(from_zero, abs=EDGE_ATOL)


def test_full_model_left_right_asymmetry_is_2s_over_I3(
    numerical_windows: dict[float, tuple[Any, Any]],
) -> None:
    """The minimum (and maximum) spins of the two senses differ by 2 |s| / I3, and s -> -s
    swaps the senses (the mirror Omega_s -> -Omega_s, s -> -s of the model)."""
    ((pos,), (neg,)) = numerical_windows[S_BIG]
    ((pos_m,), (neg_m,)) = numerical_windows[-S_BIG]
    two = 2.0 * S_BIG / TOP_.I3
    assert neg.lower - pos.lower == pytest.approx(two, abs=2 * EDGE_ATOL)
    assert neg.upper - pos.upper == pytest.approx(two, abs=2 * EDGE_ATOL)
    assert pos_m.lower == pytest.approx(neg.lower, abs=2 * EDGE_ATOL)
    assert neg_m.upper == pytest.approx(pos.upper, abs=2 * EDGE_ATOL)


@pytest.mark.parametrize("s", [-S_BIG, S_BIG])
def test_intrinsic_flights_conserve_energy_and_jz_and_agree(s: float) -> None:
    """Fast (exact gyrostat drift) and reference (DOP853 on rhs) flights with s != 0: the
    energy and J_z drifts of the s = 0 flights, and the same trajectory and body orientation."""
    system = System(LOOP_, TOP_, intrinsic=s)
    y0 = initial_state(TOP_, [0.005, 0.0, H_ + 0.002], spin=12.0, intrinsic=s)
    fast = simulate(system, y0, 4.0, method="fast", sample_dt=0.5)
    ref = simulate(system, y0, 4.0, method="reference", sample_dt=0.5)
    assert fast.status == ref.status == "completed"
    # s = 0 figures (test_fastpath): splitting energy ~1e-12, J_z to rounding; DOP853 ~1e-10
    assert fast.energy_drift < 1e-9
    assert fast.jz_drift < 1e-12
    assert ref.energy_drift < 1e-8
    assert ref.jz_drift < 1e-8
    # order-4 splitting against DOP853: ~1e-9 R after a few time units (as for s = 0)
    np.testing.assert_allclose(fast.position, ref.position, atol=1e-8)
    sign = np.sign(np.sum(fast.y[:, 6:10] * ref.y[:, 6:10], axis=1))[:, None]
    # the whole quaternion, so the body's angle about n (the -s/I3 rate) is compared too
    np.testing.assert_allclose(fast.y[:, 6:10], sign * ref.y[:, 6:10], atol=1e-7)
    # L . n = I3 Omega_s + s is conserved (the torque is perpendicular to n): the body's spin
    np.testing.assert_allclose(spin_of(fast, TOP_, s), 12.0, rtol=1e-11)


@pytest.mark.parametrize("method", ["fast", "reference"])
def test_spin_down_acts_on_the_bodys_spin(method: str) -> None:
    """Friction k |Omega_3|^(3/2) on the body's spin Omega_3 = (L.n - s)/I3 follows the closed
    form Omega^(-1/2) = Omega_0^(-1/2) + k t/(2 I3), and the flight ends as spun_down at
    Omega_1 (FlightLimits.for_system)."""
    omega0, omega1, t_fall = 12.0, 10.0, 3.0
    k = 2.0 * TOP_.I3 * (omega1**-0.5 - omega0**-0.5) / t_fall
    system = System(LOOP_, TOP_, damping=Damping(spin=k), intrinsic=-S_BIG)
    y0 = initial_state(TOP_, [0.001, 0.0, H_], spin=omega0, intrinsic=-S_BIG)
    limits = FlightLimits().for_system(system, omega1)
    traj = simulate(system, y0, 6.0, method=method, sample_dt=0.1, limits=limits)
    assert traj.status == "spun_down"
    assert traj.t_survived == pytest.approx(t_fall, abs=0.05 if method == "fast" else 1e-6)
    closed = (omega0**-0.5 + k * traj.t / (2.0 * TOP_.I3)) ** -2.0
    np.testing.assert_allclose(spin_of(traj, TOP_, -S_BIG), closed, rtol=1e-8)  # as for s = 0
    with pytest.raises(InvalidParameterError, match=r"limits\.intrinsic"):
        simulate(system, y0, 1.0, method=method, limits=FlightLimits().for_top(TOP_, omega1))


def test_levitation_by_intrinsic_angular_momentum_alone() -> None:
    """I3 Omega_s = 0, L . n = s: stable where s lies in the ell window (linear theory), a flight
    hovers; below or above it the linear theory says unstable and the flight leaves."""
    ((ell_window,),) = (spin_windows_with_intrinsic(TOP_, FIELD_, 0.0).ell_windows,)
    for s, inside in (
        (12.0 * TOP_.I3, True),  # ell = 0.32 in (0.19, 0.51) m0 R^2 sqrt(g/R)
        (5.0 * TOP_.I3, False),  # below: the "minimum spin"
        (22.0 * TOP_.I3, False),  # above the window's upper edge
    ):
        assert (s in ell_window) is inside
        assert spin_windows_with_intrinsic(TOP_, FIELD_, s).alone_stable is inside
        system = System(LOOP_, TOP_, intrinsic=s)
        assert linear_modes(system, 0.0).stable is inside
        y0 = initial_state(TOP_, [0.005, 0.0, H_], spin=0.0, intrinsic=s)
        flight = simulate(system, y0, 100.0, method="fast", sample_dt=0.5)
        if inside:
            assert flight.status == "completed"
            # bounded: the lateral offset stays within twice its start (measured 1.2x)
            assert float(np.max(flight.radial_offset)) < 0.01
            assert flight.energy_drift < 1e-9
        else:
            assert flight.status in ("flipped", "fell", "escaped")


def test_system_intrinsic_bad_input_is_one_line() -> None:
    with pytest.raises(InvalidParameterError, match="intrinsic"):
        System(LOOP_, TOP_, intrinsic=math.nan)


@pytest.mark.parametrize("s", ["0.008", "-0.008"])
def test_cli_window_loop_intrinsic_s(capsys: pytest.CaptureFixture[str], s: str) -> None:
    """Loop mode --intrinsic-s: both senses' windows (sqrt(g/R)) edge -/+ s/I3 of the s = 0
    windows, which stay under their own keys."""
    flags = ["window", "--height", "0.55", "--top-radius", "0.25", "--json"]
    assert cli.main(flags) == 0
    plain = json.loads(capsys.readouterr().out)
    assert cli.main([*flags, "--intrinsic-s", s]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["windows"] == plain["windows"]
    shift = float(s) / plain["I3"]
    ((lo, hi),) = plain["windows"]
    ((plo, phi),) = doc["windows_positive_spin"]
    ((nlo, nhi),) = doc["windows_negative_spin"]
    assert (plo, phi) == pytest.approx((lo - shift, hi - shift), rel=FLOAT_RTOL)
    assert (nlo, nhi) == pytest.approx((lo + shift, hi + shift), rel=FLOAT_RTOL)
    assert doc["intrinsic_s"] == float(s)
    assert doc["levitates_on_intrinsic_alone"] is False
    # modes at ell = I3 Omega_s + s: the s = 0 modes at Omega_s + s/I3 (Eq. 16 in ell)
    spin = doc["spin"]
    assert cli.main([*flags, "--spin", repr(spin + shift)]) == 0
    shifted = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(doc["mode_frequencies"], shifted["mode_frequencies"], rtol=1e-12)
    assert cli.main([*flags[:-1], "--intrinsic-s", s]) == 0
    assert "Omega_s < 0 (against it)" in capsys.readouterr().out


def test_cli_window_si_refuses_intrinsic_s(capsys: pytest.CaptureFixture[str]) -> None:
    args = ["window", *[x for kv in SIMON_FLAGS.items() for x in kv], "--intrinsic-s", "0.1"]
    assert cli.main(args) != 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "--intrinsic-s" in err[0]


def test_cli_simulate_intrinsic_s(capsys: pytest.CaptureFixture[str]) -> None:
    """simulate --intrinsic-s: the JSON echoes s, the flight conserves energy and J_z, and the
    linear frequencies are those of the s = 0 top at the spin ell/I3 = Omega_s + s/I3 (the
    full model depends on ell only)."""
    s = -0.02
    flags = ["simulate", "--height", "0.55", "--top-radius", "0.25", "--json"]
    assert cli.main([*flags, "--spin", "12", "--intrinsic-s", str(s), "--t-end", "5"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["intrinsic_s"] == s
    assert doc["status"] == "completed"
    assert doc["energy_drift"] < 1e-9  # as for s = 0 (test_fastpath)
    assert doc["linear_stable"] is True
    spin_ell = 12.0 + s / TOP_.I3
    assert cli.main([*flags, "--spin", repr(spin_ell), "--t-end", "1"]) == 0
    plain = json.loads(capsys.readouterr().out)
    assert plain["intrinsic_s"] == 0.0
    # Jacobians by finite differences (noise ~1e-12 relative) at the same ell: 1e-9
    np.testing.assert_allclose(doc["linear_frequencies"], plain["linear_frequencies"], rtol=1e-9)
