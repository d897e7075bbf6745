"""Nonlinear flights against the linear theory (hovertop.simulate, CLI simulate and tilt).

Independent references: the secular quartic's signed mode frequencies (Eq. 16) and the
vertical mode (Eq. 11), which small oscillations of the full nonlinear model must show; the
analytic spin window 7.085 < Omega_s < 19.316 at h = 0.55 R (inside: the top stays; outside:
it leaves, flipping below and sliding out sideways above); conservation of energy and of J_z.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from hovertop import CurrentLoop, InvalidParameterError, Top, equilibrium_mass, mode_frequencies
from hovertop.cli import main
from hovertop.dynamics import System, initial_state
from hovertop.simulate import dominant_frequencies, simulate

LOOP = CurrentLoop()
H = 0.55
TOP = Top.disk(mass=equilibrium_mass(LOOP, H), radius=0.25)
SYSTEM = System(LOOP, TOP)
FREQ_RTOL = 5e-3  # the issue: FFT peaks within 0.5 % or the FFT resolution, whichever larger
LONG_ENERGY_TOL = 1e-10  # fast path over 1e4 time units; measured ~1e-12 (order-4 splitting)
JZ_TOL = 1e-12  # J_z is conserved by both substeps of the splitting: rounding only
REF_ENERGY_TOL = 1e-10  # DOP853 at rtol 1e-10 over 10 time units; measured ~1e-13


def small_kick(spin: float) -> np.ndarray:
    a = math.radians(0.1)
    return initial_state(
        TOP, [0.002, 0.0, H + 0.001], axis=[math.sin(a), 0.0, math.cos(a)], spin=spin
    )


def test_small_oscillations_are_the_linear_modes():
    spin = 12.0
    traj = simulate(SYSTEM, small_kick(spin), 1500.0, method="fast", sample_dt=0.05)
    assert traj.status == "completed"
    resolution = 2 * math.pi / traj.t[-1]
    lateral = traj.y[:, 0] + 1j * traj.y[:, 1]
    axis = traj.axis[:, 0] + 1j * traj.axis[:, 1]
    lines = np.concatenate(
        [dominant_frequencies(traj.t, s, 6, min_relative=1e-4)[0] for s in (lateral, axis)]
    )
    signed = mode_frequencies(TOP, LOOP.axial_field(H), spin).frequencies.real
    for w in signed:  # the sense of rotation must match too (Eq. 15)
        nearest = lines[np.argmin(np.abs(lines - w))]
        assert abs(nearest - w) <= max(FREQ_RTOL * abs(w), resolution), (w, lines)
    vertical = dominant_frequencies(traj.t, traj.y[:, 2], 1)[0][0]
    omega_z = math.sqrt(-LOOP.axial_field(H).d2H / TOP.mass)
    assert abs(vertical - omega_z) <= max(FREQ_RTOL * omega_z, resolution)


def test_inside_the_window_it_stays_for_1000_lateral_periods():
    slowest = np.min(np.abs(mode_frequencies(TOP, LOOP.axial_field(H), 12.0).frequencies))
    t_end = 1000 * 2 * math.pi / slowest  # ~1.8e4 time units
    traj = simulate(SYSTEM, small_kick(12.0), t_end, method="fast", sample_dt=5.0)
    assert traj.status == "completed"
    assert traj.t_survived == pytest.approx(t_end)
    assert np.max(traj.radial_offset) < 0.01  # started at 0.002 R: bounded, not drifting out
    assert traj.energy_drift < LONG_ENERGY_TOL
    assert traj.jz_drift < JZ_TOL


def test_below_the_window_the_axis_turns_over():
    """Below 7.085 the two precession modes couple (Sec. 3): the axis tilts over and the top,
    no longer repelled, drops out of the trap."""
    traj = simulate(SYSTEM, small_kick(6.0), 3000.0, method="fast", sample_dt=0.05)
    assert traj.status in {"flipped", "fell"}
    assert traj.t_survived < 100.0
    assert np.max(traj.axis_tilt_deg) > 30.0
    assert np.max(traj.radial_offset) < 0.2  # it leaves by turning over, not sideways


def test_above_the_window_it_slides_out_sideways():
    """Above 19.316 the axis is too stiff to follow the field: Earnshaw's lateral instability
    (Sec. 1.2) carries the centre out of the escape radius."""
    traj = simulate(SYSTEM, small_kick(22.0), 3000.0, method="fast", sample_dt=0.05)
    assert traj.status == "escaped"
    assert traj.radial_offset[-1] >= 1.0 - 1e-9


def test_reference_path_conserves_and_agrees_with_fast():
    y0 = small_kick(12.0)
    ref = simulate(SYSTEM, y0, 10.0, method="reference", sample_dt=0.5)
    fast = simulate(SYSTEM, y0, 10.0, method="fast", sample_dt=0.5)
    assert ref.energy_drift < REF_ENERGY_TOL
    assert ref.jz_drift < JZ_TOL
    np.testing.assert_allclose(fast.t, ref.t, atol=1e-12)
    np.testing.assert_allclose(fast.position, ref.position, atol=1e-7)
    np.testing.assert_allclose(fast.axis, ref.axis, atol=1e-6)


def test_progress_reports_and_keeps_pieces():
    seen: list[float] = []
    traj = simulate(SYSTEM, small_kick(12.0), 50.0, method="fast", progress=seen.append, chunks=5)
    assert seen == pytest.approx([0.2, 0.4, 0.6, 0.8, 1.0])
    assert traj.t[-1] == pytest.approx(50.0)
    assert np.all(np.diff(traj.t) > 0)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"t_end": -1.0}, "t_end must be > 0"),
        ({"t_end": 1.0, "method": "rk4"}, "method must be one of"),
        ({"t_end": 1.0, "sample_dt": 0.0}, "sample_dt must be > 0"),
    ],
)
def test_bad_input(kwargs, message):
    with pytest.raises(InvalidParameterError, match=message):
        simulate(SYSTEM, small_kick(12.0), **kwargs)


def paper_quartic_roots(h: float, a: float, spin: float) -> np.ndarray:
    """Signed roots of the secular equation (Eq. 16) for the disk top above the loop, written
    from the paper (field of Eq. 18 with H0 = mu = 1, m = mu H'/g, I1 = m a^2/4, I3 = m a^2/2),
    independent of hovertop.stability."""
    Hf = -((1 + h * h) ** -1.5)
    dH = 3 * h * (1 + h * h) ** -2.5
    d2H = 3 * (1 - 4 * h * h) * (1 + h * h) ** -3.5
    m = dH
    I1, I3 = m * a * a / 4, m * a * a / 2
    coeffs = [
        2 * m * I1,
        -2 * m * I3 * spin,
        -(I1 * d2H + 2 * m * Hf),
        I3 * spin * d2H,
        -(0.5 * dH**2 - Hf * d2H),
    ]
    return np.sort(np.roots(coeffs).real)[::-1]


def strict_json(text: str) -> dict:
    """json.loads that refuses NaN and Infinity (not JSON)."""

    def refuse(name: str) -> None:
        raise AssertionError(f"non-JSON constant {name} in the output")

    return json.loads(text, parse_constant=refuse)


def test_match_modes_on_a_synthetic_signal():
    """Lines written here: each mode must get its own line from its own signal, by sense."""
    from hovertop.simulate import LinearMode, match_modes, spectral_lines

    t = np.arange(0.0, 200.0, 0.05)
    res = 2 * math.pi / (t[-1] - t[0])  # 0.0314: 0.5208 and 0.5414 are closer than this
    lateral = 0.01 * np.exp(0.5208j * t) + 0.008 * np.exp(-0.3523j * t)
    lateral += 1e-4 * np.exp(2.1613j * t)
    axis = 0.02 * np.exp(2.1613j * t) + 1e-3 * np.exp(21.67j * t) + 2e-3 * np.exp(0.5208j * t)
    vertical = 3e-5 * np.cos(0.5414 * t) + 1e-5 * np.cos(0.8724 * t)  # 0.87: a combination
    lines = spectral_lines(t, {"lateral": lateral, "axis": axis, "vertical": vertical})
    modes = [
        LinearMode(21.67, "fast precession"),
        LinearMode(2.1613, "slow precession"),
        LinearMode(0.5414, "vertical"),
        LinearMode(0.5208, "vibrational"),
        LinearMode(-0.3523, "vibrational"),
        LinearMode(0.3523, "vibrational"),  # wrong sense: no line turns this way
        LinearMode(5.0, "slow precession"),  # not in the signal
        LinearMode(0.04, "vibrational"),  # under two bins
    ]
    got = {(m.mode.frequency, m.mode.label): m for m in match_modes(lines, modes, res)}
    expect_signal = {
        (21.67, "fast precession"): "axis",
        (2.1613, "slow precession"): "axis",
        (0.5414, "vertical"): "vertical",
        (0.5208, "vibrational"): "lateral",
        (-0.3523, "vibrational"): "lateral",
    }
    for key, signal in expect_signal.items():
        m = got[key]
        assert m.status == "matched", m
        assert m.line is not None
        assert m.line.signal == signal
        # a line on its own is placed far inside one bin by the parabolic refinement
        assert abs(m.line.frequency - key[0]) < 0.1 * res
    # amplitudes in the signal's units (Hann scalloping costs up to 15 % between bins)
    assert got[(0.5208, "vibrational")].line.amplitude == pytest.approx(0.01, rel=0.16)
    assert got[(0.5414, "vertical")].line.amplitude == pytest.approx(3e-5, rel=0.16)
    assert got[(0.5414, "vertical")].close_to == (0.5208,)
    assert got[(0.3523, "vibrational")].status == "not found"
    assert got[(5.0, "slow precession")].status == "not found"
    assert got[(0.04, "vibrational")].status == "below resolution"


def test_no_far_match_in_a_short_record():
    """One bin of a short record is wide: a line 10 % away must not be called the mode."""
    from hovertop.simulate import LinearMode, match_modes, spectral_lines

    t = np.arange(0.0, 20.0, 0.05)
    res = 2 * math.pi / (t[-1] - t[0])  # 0.31
    lines = spectral_lines(t, {"lateral": np.exp(1.1j * t)})
    (m,) = match_modes(lines, [LinearMode(1.0, "vibrational")], res)
    assert abs(lines[0].frequency - 1.1) < 0.05 * res  # the line is within one bin of 1.0
    assert m.status == "not found"
    assert m.rel_diff is None


def test_cli_simulate_json(capsys):
    """Regression (issue 7): at t-end 200 the strongest lateral line (the +0.5208 vibrational
    mode) was "not excited" while a z line 350 times weaker took its place."""
    code = main(
        [
            "simulate",
            "--height",
            "0.55",
            "--top-radius",
            "0.25",
            "--spin",
            "12",
            "--t-end",
            "200",
            "--json",
        ]
    )
    doc = strict_json(capsys.readouterr().out)
    assert code == 0
    for key in ("status", "t_survived", "energy_drift", "frequencies", "linear_frequencies"):
        assert key in doc
    assert doc["status"] == "completed"
    res = doc["fft_resolution"]
    assert res == pytest.approx(2 * math.pi / 200, rel=1e-9)
    quartic = paper_quartic_roots(0.55, 0.25, 12.0)  # +21.67, +2.161, +0.5208, -0.3523
    omega_z = math.sqrt(
        -(3 * (1 - 4 * 0.55**2) * (1 + 0.55**2) ** -3.5) / (3 * 0.55 * (1 + 0.55**2) ** -2.5)
    )
    by_label = {}
    for m in doc["matched_frequencies"]:
        assert m["match"] in ("matched", "unresolved"), m
        by_label.setdefault(m["label"], []).append(m)
    lateral = sorted(
        (m for m in doc["matched_frequencies"] if m["label"] != "vertical"),
        key=lambda m: -m["linear_signed"],
    )
    assert [m["label"] for m in lateral] == [
        "fast precession",
        "slow precession",
        "vibrational",
        "vibrational",
    ]
    for m, w in zip(lateral, quartic, strict=True):
        # full-model linearisation against the paper's quartic: finite differences ~1e-10
        assert m["linear_signed"] == pytest.approx(w, rel=1e-7)
        assert abs(m["motion"] - w) <= res  # the flight's line, same sense, within one bin
    (vert,) = by_label["vertical"]
    assert vert["signal"] == "vertical"
    assert abs(vert["motion"] - omega_z) <= res
    vib = next(m for m in lateral if m["linear_signed"] == pytest.approx(quartic[2]))
    assert vib["signal"] == "lateral"
    assert vib["amplitude"] > 100 * vert["amplitude"]  # the strong line is the one kept
    assert vert["closer_than_resolution_to"] == [pytest.approx(quartic[2], rel=1e-7)]
    # the peak-interpolated lines of a 200-long flight sit within ~1e-3 of the linear modes
    # (measured 0.1 %); 5e-3 is a sixth of the bin 2 pi/T relative to the 0.5 mode
    for m in doc["matched_frequencies"]:
        assert abs(m["rel_diff"]) < 5e-3


@pytest.mark.parametrize("method", ["reference", "fast"])
def test_cli_simulate_axis_horizontal(capsys, method):
    """Regression: --method reference crashed when the flip came before the first sample."""
    argv = ["simulate", "--height", "0.55", "--top-radius", "0.25", "--spin", "12"]
    argv += ["--t-end", "5", "--perturb", "tilt_deg=90", "--method", method, "--json"]
    code = main(argv)
    doc = strict_json(capsys.readouterr().out)
    assert code == 0
    assert doc["status"] == "flipped"
    assert doc["t_survived"] < 0.1


def test_cli_simulate_tilted_base_past_the_fold(capsys):
    """Regression: --tilt-deg 1 failed although the tilted statics have equilibria. The
    on-axis hover's branch ends at a fold below 1 deg; the flight starts from the nearest
    equilibrium, which the linear theory calls unstable, and the top leaves."""
    argv = ["simulate", "--height", "0.55", "--top-radius", "0.25", "--spin", "12"]
    code = main([*argv, "--t-end", "30", "--tilt-deg", "1", "--json"])
    doc = strict_json(capsys.readouterr().out)
    assert code == 0
    assert doc["equilibrium_note"]
    assert doc["linear_stable"] is False
    assert doc["status"] in {"fell", "flipped", "escaped"}
    r = np.array(doc["equilibrium"])
    assert abs(r[1]) < 1e-9  # the statics are mirror-symmetric about the plane of the tilt
    # It is an equilibrium: the force on the dipole (moment 1, antiparallel to H) from
    # magpylib's field of the loop (current -2 A on a 2 m diameter: H(0) = -1 A/m, i.e. the
    # paper's H0 = R = 1) balances gravity -m g (sin 1 deg, 0, cos 1 deg), m = mu H'(0.55)/g.
    import magpylib as magpy

    loop = magpy.current.Circle(current=-2.0, diameter=2.0)
    field = loop.getH(r)
    n = -field / np.linalg.norm(field)
    step = 1e-4  # central differences: error ~ step^2 |d3H| ~ 1e-8
    grad = np.array(
        [(loop.getH(r + step * e) - loop.getH(r - step * e)) / (2 * step) for e in np.eye(3)]
    )  # grad[i, j] = d H_j / d x_i
    mass = 3 * 0.55 * (1 + 0.55**2) ** -2.5
    tilt = math.radians(1.0)
    force = grad @ n - mass * np.array([math.sin(tilt), 0.0, math.cos(tilt)])
    assert np.linalg.norm(force) < 1e-6


def test_cli_simulate_overflowing_kick_is_refused(capsys):
    """--perturb dvx=1e300 once ran a flight that turned NaN; it is now refused before any
    computing (velocities are limited to +-10 sqrt(gR)), as one line and a JSON error object.
    A flight that does turn non-finite is reported as failed: see
    test_a_flight_that_turns_nan_fails_and_keeps_the_finite_part."""
    argv = ["simulate", "--height", "0.55", "--top-radius", "0.25", "--spin", "12"]
    code = main([*argv, "--t-end", "5", "--perturb", "dvx=1e300", "--json"])
    out = capsys.readouterr()
    doc = strict_json(out.out)
    assert code == 2
    assert doc["error"]["kind"] == "invalid_input"
    assert "dvx" in doc["error"]["message"]
    assert len(out.err.strip().splitlines()) == 1


def test_cli_simulate_writes_files(tmp_path, capsys):
    code = main(
        [
            "simulate",
            "--height",
            "0.55",
            "--top-radius",
            "0.25",
            "--spin",
            "5",
            "--t-end",
            "50",
            "--out",
            str(tmp_path),
        ]
    )
    out = capsys.readouterr().out
    assert code == 0
    assert "flipped" in out
    for name in ("trajectory.csv", "summary.json", "flight.png"):
        assert (tmp_path / name).stat().st_size > 0


def test_cli_simulate_bad_perturb(capsys):
    code = main(
        [
            "simulate",
            "--height",
            "0.55",
            "--top-radius",
            "0.25",
            "--spin",
            "12",
            "--perturb",
            "dq=1",
        ]
    )
    err = capsys.readouterr().err
    assert code == 2
    assert "--perturb" in err
    assert len(err.strip().splitlines()) == 1


#: The level loop's largest lift, max of 3 z (1 + z^2)^(-5/2) (Eq. 18) at z = R/2, units of m0.
LEVEL_LIFT = 1.5 * 1.25**-2.5


def test_cli_tilt_json(capsys):
    """The level base's heavy edge is the closed-form fold at h = R/2; at 0.9 deg every stable
    mass is heavier than that (the cap of the old scan hid them) and both edges are folds; the
    window closes beyond the open row, where two folds meet above the level lift (the cusp of
    the statics, checked against an independent computation in test_tilt.py)."""
    code = main(["tilt", "--spin", "12", "--top-radius", "0.25", "--tilts-deg", "0,0.9", "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0
    assert doc["spin"] == 12.0
    level, tilted = doc["rows"]
    assert [level["tilt_deg"], tilted["tilt_deg"]] == [0.0, 0.9]
    assert level["mass_max"] == pytest.approx(LEVEL_LIFT, rel=1e-9)  # edge bisection to 1e-9
    assert (level["lower_kind"], level["upper_kind"]) == ("spin", "fold")
    assert tilted["mass_min"] > LEVEL_LIFT
    assert (tilted["lower_kind"], tilted["upper_kind"]) == ("fold", "fold")
    assert [(i["mass_min"], i["mass_max"]) for i in tilted["intervals"]] == [
        (tilted["mass_min"], tilted["mass_max"])
    ]
    assert tilted["tolerance_percent"] == pytest.approx(
        100 * (tilted["mass_max"] - tilted["mass_min"]) / tilted["mass_max"], rel=1e-12
    )
    assert doc["closing_status"] == "closes"
    assert doc["window_at_zero_tilt"] is True
    assert doc["closing_edge_kinds"] == ["fold", "fold"]
    assert doc["closing_tilt_deg"] > 0.9  # open at 0.9 deg
    assert doc["closing_mass"] > tilted["mass_max"] > LEVEL_LIFT


def test_cli_tilt_with_a_worker_is_the_same_report(capsys, another_thread):
    """``hovertop tilt`` searches the closing tilt in a forked worker while it scans the
    tilts: a fresh Python (which forks) prints the same JSON, to the last digit, as this
    process with a thread alive (which computes everything itself), and the same progress
    lines but for the worker's note. Exact: the same computation in another process."""
    import multiprocessing
    import subprocess
    import sys

    from hovertop.forked import usable_cpus

    if "fork" not in multiprocessing.get_all_start_methods() or usable_cpus() < 2:
        pytest.skip("no fork, or one CPU: nothing is forked")
    argv = ["tilt", "--spin", "12", "--top-radius", "0.25", "--tilts-deg", "0,0.3,0.6", "--json"]
    done = subprocess.run(
        [sys.executable, "-m", "hovertop", *argv],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert main(argv) == 0
    here = capsys.readouterr()
    assert json.loads(done.stdout) == json.loads(here.out), (done.stdout, here.out)
    assert "searching the closing tilt (in a worker process, meanwhile)" in done.stderr, done.stderr
    assert done.stderr.replace(" (in a worker process, meanwhile)", "") == here.err, (
        done.stderr,
        here.err,
    )
    assert [line.split(":")[0] for line in here.err.splitlines()][:3] == [
        "[hovertop tilt] 1/3",
        "[hovertop tilt] 2/3",
        "[hovertop tilt] 3/3",
    ]


def test_cli_tilt_without_a_window_says_so(capsys):
    """Spin 3 is below every spin window of the loop (Omega_min > 7 at all heights, Fig. 4)."""
    code = main(["tilt", "--spin", "3", "--top-radius", "0.25", "--tilts-deg", "0", "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0
    assert doc["closing_status"] == "no_window"
    assert doc["closing_tilt_deg"] is None
    assert doc["window_at_zero_tilt"] is False
    assert doc["rows"][0]["mass_min"] is None
    assert "no mass hovers stably at spin 3" in doc["message"]
    code = main(["tilt", "--spin", "3", "--top-radius", "0.25", "--tilts-deg", "0"])
    out = capsys.readouterr().out
    assert "no mass hovers stably" in out
    assert "closes" not in out


@pytest.mark.parametrize(
    ("flag", "value"), [("--spin", "1e300"), ("--spin", "-2"), ("--tilts-deg", "0,95")]
)
def test_cli_tilt_bad_input_is_one_line(capsys, flag: str, value: str):
    args = {"--spin": "12", "--tilts-deg": "0"} | {flag: value}
    code = main(["tilt", "--top-radius", "0.25", *[x for kv in args.items() for x in kv]])
    err = capsys.readouterr().err
    assert code == 2
    assert flag in err
    assert len(err.strip().splitlines()) == 1


def test_upside_down_top_above_an_upward_field_is_not_flipped():
    """Flipping the field and the top together is a symmetry: the flight must not end."""
    loop_up = CurrentLoop(center_field=1.0)
    system = System(loop_up, TOP)
    y0 = initial_state(TOP, [0.002, 0.0, H], axis=[0.0, 0.0, -1.0], spin=12.0)
    traj = simulate(system, y0, 200.0, method="fast", sample_dt=0.5)
    assert traj.status == "completed"


class _PoisonedLoop:
    """The loop's field, NaN beyond x = 0.0025 R: a stand-in for a field that fails."""

    def __init__(self) -> None:
        self.loop = CurrentLoop()

    def field(self, points):
        out = np.array(self.loop.field(points))
        out[np.asarray(points)[:, 0] > 0.0025] = np.nan
        return out

    def gradient(self, points):
        out = np.array(self.loop.gradient(points))
        out[np.asarray(points)[:, 0] > 0.0025] = np.nan
        return out

    def axial_field(self, h):
        return self.loop.axial_field(h)


def test_a_flight_that_turns_nan_fails_and_keeps_the_finite_part():
    y0 = initial_state(TOP, [0.002, 0.0, H], velocity=[0.001, 0.0, 0.0], spin=12.0)
    system = System(_PoisonedLoop(), TOP)
    # pieces of 0.1: a failing piece loses its own samples only (the field fails at t ~ 0.47)
    traj = simulate(
        system, y0, 5.0, method="reference", sample_dt=0.05, progress=lambda _f: None, chunks=50
    )
    assert traj.status == "failed"
    assert "non-finite" in traj.message
    assert np.all(np.isfinite(traj.y))
    assert 0.0 < traj.t_survived < 5.0
    assert traj.t[-1] <= traj.t_survived
    assert traj.t.size > 1
    assert np.isfinite(traj.energy_drift)
    assert np.max(traj.y[:, 0]) <= 0.0025
