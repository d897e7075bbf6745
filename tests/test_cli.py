"""Tests of :mod:`hovertop.cli`: ``hovertop window`` and ``hovertop paper``.

What each test checks against:

* **window, loop mode** -- the JSON window of the paper's case (disk a = 0.25 R at h = 0.55 R)
  against Gov, Shtrikman & Thomas's Fig. 2 (7.1 < Omega_s < 19.3, to half a unit in the last
  quoted digit), the hovering mass against Eq. (8) with the loop's closed-form H' (Eq. 18),
  the disk's moments of inertia against I1 = m a^2/4, I3 = m a^2/2, and the printed text
  against the JSON; the --I1/--I3 form against :func:`hovertop.spin_windows`.
* **window, SI mode** -- Simon et al.'s Levitron (Am. J. Phys. 65, 286 (1997), Table I): the
  JSON against :func:`hovertop.si.local_field_report`, rpm = rad/s x 60/(2 pi), a force
  imbalance reported as one warning line on stderr.
* **Unbounded edges** -- no input reachable from the command line has an infinite upper edge
  (that needs a homogeneous field, H' = H'' = 0, which neither the loop above h_min nor the SI
  mode's checks allow), so the window functions are stubbed to return one, to check that it is
  written as JSON ``null`` (strict JSON: no ``Infinity``) and as "∞" in text.
* **Bad input** -- every rejected command line exits non-zero (2 for bad input, 1 for physics
  failures; argparse errors as SystemExit) with exactly one stderr line naming the parameter,
  nothing on stdout and no traceback.
* **paper** (run once per module) -- files written, PNG signatures, CSV columns, the CSV's
  Fig. 2 curve against the JSON window, and the JSON rows and the printed table against the
  paper's quoted numbers.
* ``python -m hovertop --version`` in a subprocess and ``--help``.
"""

from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import hovertop
from hovertop import cli
from hovertop.fields import CurrentLoop
from hovertop.si import LocalFieldTop, local_field_report
from hovertop.stability import Window, spin_windows
from hovertop.top import Top

# ----------------------------------------------------------------------------- tolerances

# The paper quotes its Fig. 2 window to 0.1 sqrt(g/R): half a unit in the last digit.
PAPER_SPIN_ATOL = 0.05
# Quantities the paper quotes to three decimals (0.634, 0.658, 0.803, 0.859): half a unit.
PAPER_3DP_ATOL = 5e-4
# h_min = R/2 and h_c1 = sqrt(2/5) R are exact (roots of closed forms): root-finder precision.
EXACT_HEIGHT_ATOL = 1e-9
# The mass tolerance from the paper's rounded masses, 100 (0.859 - 0.803)/0.859 = 6.52 %,
# carries their rounding (+-5e-4 each) as about +-0.12 percentage points.
MASS_TOLERANCE_ATOL = 0.12
# Eq. (19) recomputed from the JSON's masses: float rounding only.
EQ19_RTOL = 1e-12
# Values printed with 6 (window text) or 7 (paper table) significant digits vs the JSON.
PRINTED_6_RTOL = 1e-5
# rpm are printed with 5 significant digits: half a unit in the 5th digit is <= 5e-5 relative.
PRINTED_5_RTOL = 5e-5
PRINTED_7_RTOL = 1e-6
# JSON floats round-trip exactly; the library computes the same numbers again.
SAME_RTOL = 1e-12
# Loop closed form vs the library's loop field (Eq. 18): float rounding.
CLOSED_FORM_RTOL = 1e-12
# Extrema of the CSV's sampled Fig. 2 curve vs the exact window edges: omega sampled at 0.2 %
# steps near the extrema (quadratic there) and 10 printed digits; measured 1e-6.
CSV_EXTREMUM_RTOL = 1e-5

PAPER_HEIGHT = 0.55
PAPER_RADIUS = 0.25

SIMON_FLAGS = {
    "--mass-kg": "0.02135",
    "--moment-Am2": "0.65",
    "--I1-kgm2": "1.32e-6",
    "--I3-kgm2": "2.20e-6",
    "--field-T": "0.0136",
    "--gradient-T-per-m": "-0.322",
    # Simon et al.'s K = 1.12 T/m^2 is (1/2) d2B/dz2 (their B_z = B0 + S z + K z^2 - K r^2/2)
    "--curvature-T-per-m2": "2.24",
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


# ----------------------------------------------------------------------------- helpers


def _reject_constant(name: str) -> Any:
    raise AssertionError(f"non-standard JSON constant {name} in the output")


def strict_json(text: str) -> Any:
    """Parse JSON, refusing NaN/Infinity (Python's json would otherwise accept them)."""
    return json.loads(text, parse_constant=_reject_constant)


def si_argv(**overrides: str) -> list[str]:
    """``window`` in SI mode with Simon et al.'s values, some flags replaced."""
    flags = dict(SIMON_FLAGS, **overrides)
    return ["window", *(x for pair in flags.items() for x in pair)]


def run(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    """(exit status, stdout, stderr) of ``main(argv)``, argparse's SystemExit included."""
    try:
        code = cli.main(argv)
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 1
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(err: str, *names: str) -> str:
    """stderr is exactly one line, no traceback, naming every one of ``names``."""
    assert "Traceback" not in err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert err.endswith("\n")
    for name in names:
        assert name in lines[0], (name, lines[0])
    return lines[0]


def loop_window_json(argv: list[str], capsys: pytest.CaptureFixture[str]) -> dict[str, Any]:
    code, out, err = run(["window", *argv, "--json"], capsys)
    assert code == 0, err
    assert err == ""
    doc: dict[str, Any] = strict_json(out)
    return doc


# ----------------------------------------------------------------------------- window, loop mode


def test_window_json_reproduces_fig2(capsys: pytest.CaptureFixture[str]) -> None:
    """--height 0.55 --top-radius 0.25: the window of Fig. 2, 7.1 < Omega_s < 19.3."""
    doc = loop_window_json(["--height", "0.55", "--top-radius", "0.25"], capsys)
    assert doc["unit"] == "sqrt(g/R)"
    ((low, high),) = doc["windows"]
    assert abs(low - 7.1) <= PAPER_SPIN_ATOL
    assert abs(high - 19.3) <= PAPER_SPIN_ATOL
    # Eq. (8) with mu = g = 1: m = H'(h), H(z) = -(1 + z^2)^(-3/2) (Eq. 18)
    z = PAPER_HEIGHT
    mass = 3 * z * (1 + z * z) ** -2.5
    assert doc["height"] == PAPER_HEIGHT
    assert math.isclose(doc["mass"], mass, rel_tol=CLOSED_FORM_RTOL)
    assert math.isclose(doc["I1"], mass * PAPER_RADIUS**2 / 4, rel_tol=CLOSED_FORM_RTOL)
    assert math.isclose(doc["I3"], mass * PAPER_RADIUS**2 / 2, rel_tol=CLOSED_FORM_RTOL)
    # modes at the window's centre: four real frequencies
    assert math.isclose(doc["spin"], 0.5 * (low + high), rel_tol=SAME_RTOL)
    assert len(doc["mode_frequencies"]) == 4
    assert doc["mode_frequencies_imag"] == [0.0] * 4
    assert "unstable pair" not in doc["mode_labels"]


def test_window_text_prints_the_window(capsys: pytest.CaptureFixture[str]) -> None:
    """Text mode prints 'stable for LOW < Omega_s < HIGH' with the JSON's numbers."""
    doc = loop_window_json(["--height", "0.55", "--top-radius", "0.25"], capsys)
    code, out, err = run(["window", "--height", "0.55", "--top-radius", "0.25"], capsys)
    assert code == 0
    assert err == ""
    match = re.search(r"stable for (\S+) < Omega_s < (\S+)", out)
    assert match, out
    low, high = doc["windows"][0]
    assert math.isclose(float(match.group(1)), low, rel_tol=PRINTED_6_RTOL)
    assert math.isclose(float(match.group(2)), high, rel_tol=PRINTED_6_RTOL)
    assert "sqrt(g/R)" in out
    assert "fast precession" in out


def test_window_inertia_mode_matches_spin_windows(capsys: pytest.CaptureFixture[str]) -> None:
    """--I1/--I3: the window of Top(m(h), I1, I3) from spin_windows at the loop field."""
    doc = loop_window_json(["--height", "0.6", "--I1", "0.01", "--I3", "0.03"], capsys)
    assert doc["I1"] == 0.01
    assert doc["I3"] == 0.03
    loop = CurrentLoop()
    top = Top(mass=doc["mass"], I1=0.01, I3=0.03)
    expected = [[w.lower, w.upper] for w in spin_windows(top, loop.axial_field(0.6))]
    assert len(doc["windows"]) == len(expected) >= 1
    np.testing.assert_allclose(doc["windows"], expected, rtol=SAME_RTOL)


def test_window_classical_spin_starts_at_zero(capsys: pytest.CaptureFixture[str]) -> None:
    """--I1 0 (Simon et al.'s classical spin): the window starts at 0, three modes."""
    doc = loop_window_json(["--height", "0.55", "--I1", "0", "--I3", "0.02"], capsys)
    ((low, high),) = doc["windows"]
    assert low == 0.0
    assert high is not None
    assert len(doc["mode_frequencies"]) == 3


def test_window_above_the_region_is_empty(capsys: pytest.CaptureFixture[str]) -> None:
    """h = 0.7 R is above h_c3 = 0.658 R (Fig. 4): no window, no modes, exit 0."""
    doc = loop_window_json(["--height", "0.7", "--top-radius", "0.25"], capsys)
    assert doc["windows"] == []
    assert "spin" not in doc
    code, out, _ = run(["window", "--height", "0.7", "--top-radius", "0.25"], capsys)
    assert code == 0
    assert "no spin is stable" in out


def test_window_at_given_spin_reports_unstable_modes(capsys: pytest.CaptureFixture[str]) -> None:
    """--spin 30 is above the window: a complex pair with growth rates."""
    doc = loop_window_json(["--height", "0.55", "--top-radius", "0.25", "--spin", "30"], capsys)
    assert doc["spin"] == 30.0
    assert doc["mode_labels"].count("unstable pair") == 2
    assert sum(1 for x in doc["mode_frequencies_imag"] if x != 0.0) == 2


# ----------------------------------------------------------------------------- window, SI mode


def test_si_window_json(capsys: pytest.CaptureFixture[str]) -> None:
    """SI mode: windows in rad/s from local_field_report, rpm = rad/s x 60/(2 pi)."""
    code, out, err = run([*si_argv(), "--json"], capsys)
    assert code == 0
    assert err == ""  # Simon's top balances: no warning
    doc = strict_json(out)
    assert {"windows", "unit", "windows_rpm"} <= set(doc)
    assert doc["unit"] == "rad/s"
    report = local_field_report(SIMON)
    np.testing.assert_allclose(doc["windows"], report.windows_rad_s, rtol=SAME_RTOL)
    assert len(doc["windows"]) == 1
    rpm = np.asarray(doc["windows"]) * 60.0 / (2.0 * math.pi)
    np.testing.assert_allclose(doc["windows_rpm"], rpm, rtol=SAME_RTOL)
    assert math.isclose(doc["force_balance_ratio"], SIMON.force_balance_ratio, rel_tol=SAME_RTOL)
    assert len(doc["mode_frequencies_Hz"]) == len(doc["mode_labels"]) == 4


def test_si_spin_rpm(capsys: pytest.CaptureFixture[str]) -> None:
    """--spin-rpm 1500 is 50 pi rad/s (25 rev/s)."""
    code, out, _ = run([*si_argv(), "--spin-rpm", "1500", "--json"], capsys)
    assert code == 0
    assert math.isclose(strict_json(out)["spin_rad_s"], 50 * math.pi, rel_tol=SAME_RTOL)


def test_si_window_text(capsys: pytest.CaptureFixture[str]) -> None:
    """SI text mode prints the window in rad/s and rpm."""
    code, out, err = run(si_argv(), capsys)
    assert code == 0
    assert err == ""
    match = re.search(r"stable for (\S+) < Omega_s < (\S+) rad/s\s+\((\S+) to (\S+) rpm\)", out)
    assert match, out
    report = local_field_report(SIMON)
    expected_values = (*report.windows_rad_s[0], *report.windows_rpm[0])
    printed = [float(g) for g in match.groups()]
    tolerances = (PRINTED_6_RTOL, PRINTED_6_RTOL, PRINTED_5_RTOL, PRINTED_5_RTOL)
    for got, expected, rtol in zip(printed, expected_values, tolerances, strict=True):
        assert math.isclose(got, expected, rel_tol=rtol)


def test_si_force_imbalance_is_one_warning_line(capsys: pytest.CaptureFixture[str]) -> None:
    """mu |B'| 8.7 % above m g: exit 0, valid JSON, one 'warning' line on stderr."""
    code, out, err = run([*si_argv(**{"--gradient-T-per-m": "-0.35"}), "--json"], capsys)
    assert code == 0
    doc = strict_json(out)
    assert doc["windows"]
    line = assert_one_line_error(err, "warning")
    assert "0.2275" in line  # the lift mu |B'| = 0.65 x 0.35 N
    assert "0.20937" in line  # the weight m g = 0.02135 x 9.80665 N


# ----------------------------------------------------------------------------- unbounded edges


def test_unbounded_upper_edge_is_null_in_loop_json(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """An infinite upper edge is JSON null (strict JSON) and '∞' in text."""
    monkeypatch.setattr(
        "hovertop.stability.spin_windows", lambda top, field: (Window(7.0, math.inf),)
    )
    doc = loop_window_json(["--height", "0.55", "--top-radius", "0.25"], capsys)
    assert doc["windows"] == [[7.0, None]]
    code, out, _ = run(["window", "--height", "0.55", "--top-radius", "0.25"], capsys)
    assert code == 0
    assert "< Omega_s < ∞" in out


def test_unbounded_upper_edge_is_null_in_si_json(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """In SI mode both windows and windows_rpm carry null for an infinite upper edge."""
    monkeypatch.setattr("hovertop.si.spin_windows", lambda top, field: (Window(7.0, math.inf),))
    code, out, _ = run([*si_argv(), "--json"], capsys)
    assert code == 0
    doc = strict_json(out)
    ((lo, hi),) = doc["windows"]
    ((lo_rpm, hi_rpm),) = doc["windows_rpm"]
    assert hi is None
    assert hi_rpm is None
    assert math.isclose(lo, 7.0 * SIMON.scales.omega0, rel_tol=SAME_RTOL)
    assert math.isclose(lo_rpm, lo * 60 / (2 * math.pi), rel_tol=SAME_RTOL)


# ----------------------------------------------------------------------------- bad input

LOOP = ["window", "--height", "0.55", "--top-radius", "0.25"]

BAD_COMMANDS = {
    # id: (argv, expected exit status, names the stderr line must contain)
    "negative_top_radius": (
        ["window", "--height", "0.55", "--top-radius", "-0.25"],
        2,
        ("--top-radius", "-0.25"),
    ),
    "zero_top_radius": (["window", "--height", "0.55", "--top-radius", "0"], 2, ("radius",)),
    "height_nan": (["window", "--height", "nan", "--top-radius", "0.25"], 2, ("height", "nan")),
    "height_inf": (["window", "--height", "inf", "--top-radius", "0.25"], 2, ("height",)),
    "height_zero": (["window", "--height", "0", "--top-radius", "0.25"], 2, ("height",)),
    "height_negative": (["window", "--height", "-1", "--top-radius", "0.25"], 2, ("height",)),
    "height_below_h_min": (
        ["window", "--height", "0.45", "--top-radius", "0.25"],
        1,
        ("height", "0.5", "0.45"),
    ),
    "height_missing": (["window", "--top-radius", "0.25"], 2, ("--height",)),
    "height_not_a_number": (
        ["window", "--height", "abc", "--top-radius", "0.25"],
        2,
        ("--height", "abc"),
    ),
    "spin_not_a_number": ([*LOOP, "--spin", "fast"], 2, ("--spin", "fast")),
    "spin_nan": ([*LOOP, "--spin", "nan"], 2, ("spin", "nan")),
    "si_spin_rpm_nan": ([*si_argv(), "--spin-rpm", "nan"], 2, ("spin", "nan")),
    "negative_I1": (["window", "--height", "0.55", "--I1", "-0.1", "--I3", "0.02"], 2, ("I1",)),
    "zero_I3": (["window", "--height", "0.55", "--I1", "0.01", "--I3", "0"], 2, ("I3",)),
    "I1_without_I3": (["window", "--height", "0.55", "--I1", "0.01"], 2, ("--I3",)),
    "radius_and_inertia": ([*LOOP, "--I1", "0.01", "--I3", "0.02"], 2, ("--top-radius", "--I1")),
    "si_zero_I3": (si_argv(**{"--I3-kgm2": "0"}), 2, ("--I3-kgm2",)),
    "si_zero_mass": (si_argv(**{"--mass-kg": "0"}), 2, ("--mass-kg",)),
    "si_negative_mass": (si_argv(**{"--mass-kg": "-0.02"}), 2, ("--mass-kg", "-0.02")),
    "si_field_zero": (si_argv(**{"--field-T": "0"}), 2, ("--field-T", "'0'", "1e-09", "100")),
    "si_field_nan": (si_argv(**{"--field-T": "nan"}), 2, ("--field-T", "nan")),
    "si_I3_not_a_number": (si_argv(**{"--I3-kgm2": "heavy"}), 2, ("--I3-kgm2", "heavy")),
    "si_gradient_wrong_sign": (
        si_argv(**{"--gradient-T-per-m": "0.322"}),
        1,
        ("--gradient-T-per-m", "0.322", "--field-T"),
    ),
    "si_curvature_wrong_sign": (
        si_argv(**{"--curvature-T-per-m2": "-2.24"}),
        1,
        ("--curvature-T-per-m2", "-2.24"),
    ),
    "si_missing_flags": (
        ["window", "--mass-kg", "0.02135", "--moment-Am2", "0.65"],
        2,
        ("--I1-kgm2", "--I3-kgm2", "--field-T", "--gradient-T-per-m", "--curvature-T-per-m2"),
    ),
    "mixing_modes_height": ([*si_argv(), "--height", "0.55"], 2, ("--height", "--mass-kg")),
    "mixing_modes_radius": ([*si_argv(), "--top-radius", "0.25"], 2, ("--top-radius",)),
    "unknown_flag": ([*LOOP, "--bogus", "1"], 2, ("--bogus",)),
    "paper_workers_zero": (["paper", "--workers", "0"], 2, ("--workers", "'0'", "[1, 64]")),
    "no_subcommand": ([], 2, ("command",)),
    "unknown_subcommand": (["fly"], 2, ("fly",)),
}


@pytest.mark.parametrize(
    ("argv", "status", "names"), list(BAD_COMMANDS.values()), ids=list(BAD_COMMANDS)
)
def test_bad_input_is_one_line_naming_the_parameter(
    argv: list[str], status: int, names: tuple[str, ...], capsys: pytest.CaptureFixture[str]
) -> None:
    """Non-zero exit (2 bad input, 1 physics), one stderr line naming it, empty stdout."""
    code, out, err = run(argv, capsys)
    assert code == status, err
    assert out == ""
    line = assert_one_line_error(err, *names)
    assert "error" in line


# ----------------------------------------------------------------------------- help and version


def test_help_exits_zero(capsys: pytest.CaptureFixture[str]) -> None:
    """--help prints usage listing both subcommands and exits with status 0."""
    with pytest.raises(SystemExit) as info:
        cli.main(["--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    assert "paper" in out
    assert "window" in out


def test_window_help_lists_si_flags(capsys: pytest.CaptureFixture[str]) -> None:
    """window --help exits 0 and documents the SI flags."""
    with pytest.raises(SystemExit) as info:
        cli.main(["window", "--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    for flag in SIMON_FLAGS:
        assert flag in out


def test_version_subprocess() -> None:
    """``python -m hovertop --version`` prints 'hovertop <version>' and exits 0."""
    result = subprocess.run(
        [sys.executable, "-m", "hovertop", "--version"],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == f"hovertop {hovertop.__version__}"
    assert "Traceback" not in result.stderr


# ----------------------------------------------------------------------------- paper


class PaperRun:
    """Outputs of one ``hovertop paper`` run."""

    def __init__(self, status: int, out: str, err: str, folder: Path, json_file: Path) -> None:
        self.status, self.out, self.err = status, out, err
        self.folder, self.json_file = folder, json_file

    @property
    def rows(self) -> dict[str, dict[str, Any]]:
        doc = strict_json(self.json_file.read_text())
        return {row["quantity"]: row for row in doc["rows"]}


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory: pytest.TempPathFactory) -> PaperRun:
    """Run ``hovertop paper --out DIR --json FILE`` once (about 5 s) for all paper tests."""
    base = tmp_path_factory.mktemp("paper")
    folder, json_file = base / "figures", base / "table.json"
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = cli.main(["paper", "--out", str(folder), "--json", str(json_file)])
    return PaperRun(status, out.getvalue(), err.getvalue(), folder, json_file)


REQUIRED_ROWS = (
    "spin_min",
    "spin_max",
    "h_min",
    "h_c1",
    "h_c2",
    "h_c3",
    "mass_min",
    "mass_max",
    "mass_tolerance_percent",
)


def test_paper_exits_zero_and_writes_figures(paper_run: PaperRun) -> None:
    """Exit 0; fig2..fig5 are PNG files; the figure data are CSV; no traceback."""
    assert paper_run.status == 0, paper_run.err
    assert "Traceback" not in paper_run.err
    for n in (2, 3, 4, 5):
        png = paper_run.folder / f"fig{n}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", png
    for name in ("fig2.csv", "fig3.csv", "fig4_fig5.csv"):
        with (paper_run.folder / name).open() as fh:
            rows = list(csv.reader(fh))
        assert len(rows) > 100, name
        assert all(len(r) == len(rows[0]) for r in rows)
        float(rows[1][0])  # numeric data under a header
    assert paper_run.json_file.is_file()


def test_paper_json_rows(paper_run: PaperRun) -> None:
    """The JSON has rows with quantity/paper/hovertop/unit for every required quantity."""
    rows = paper_run.rows
    for quantity in REQUIRED_ROWS:
        row = rows[quantity]
        assert {"quantity", "paper", "hovertop", "unit"} <= set(row), quantity
        assert isinstance(row["hovertop"], float), quantity
        assert isinstance(row["paper"], float), quantity
    units = {q: rows[q]["unit"] for q in REQUIRED_ROWS}
    assert units == {
        "spin_min": "sqrt(g/R)",
        "spin_max": "sqrt(g/R)",
        "h_min": "R",
        "h_c1": "R",
        "h_c2": "R",
        "h_c3": "R",
        "mass_min": "m0",
        "mass_max": "m0",
        "mass_tolerance_percent": "%",
    }


def test_paper_values_agree_with_the_paper(paper_run: PaperRun) -> None:
    """hovertop's numbers within the precision the paper quotes them to."""
    v = {q: r["hovertop"] for q, r in paper_run.rows.items()}
    assert abs(v["spin_min"] - 7.1) <= PAPER_SPIN_ATOL
    assert abs(v["spin_max"] - 19.3) <= PAPER_SPIN_ATOL
    assert abs(v["h_min"] - 0.5) <= EXACT_HEIGHT_ATOL  # 1 - 4 h^2 = 0 (Eq. 18)
    assert abs(v["h_c1"] - math.sqrt(2 / 5)) <= EXACT_HEIGHT_ATOL
    assert abs(v["h_c2"] - 0.634) <= PAPER_3DP_ATOL
    assert abs(v["h_c3"] - 0.658) <= PAPER_3DP_ATOL
    assert abs(v["mass_min"] - 0.803) <= PAPER_3DP_ATOL
    assert abs(v["mass_max"] - 0.859) <= PAPER_3DP_ATOL
    # Eq. (19) from hovertop's own masses, and against the paper's masses (its "≃ 7 %")
    eq19 = 100 * (v["mass_max"] - v["mass_min"]) / v["mass_max"]
    assert math.isclose(v["mass_tolerance_percent"], eq19, rel_tol=EQ19_RTOL)
    assert abs(v["mass_tolerance_percent"] - 100 * (0.859 - 0.803) / 0.859) <= MASS_TOLERANCE_ATOL


def test_paper_table_printed(paper_run: PaperRun) -> None:
    """The printed table has the header and a row per quantity matching the JSON."""
    lines = paper_run.out.splitlines()
    cells = [[c.strip() for c in line.split("|")] for line in lines if "|" in line]
    assert cells[0] == ["quantity", "paper", "hovertop", "unit", "rel. diff"]
    table = {c[0]: c for c in cells[1:]}
    rows = paper_run.rows
    for quantity in REQUIRED_ROWS:
        printed = table[quantity]
        assert printed[3] == rows[quantity]["unit"]
        assert math.isclose(float(printed[2]), rows[quantity]["hovertop"], rel_tol=PRINTED_7_RTOL)
    assert str(paper_run.json_file) in paper_run.out


def test_paper_fig2_csv_extrema_are_the_window(paper_run: PaperRun) -> None:
    """The Fig. 2 curve Omega_s(omega) has its local extrema at the window's edges."""
    data = np.genfromtxt(paper_run.folder / "fig2.csv", delimiter=",", names=True)
    omega, spin = data["omega_sqrt_g_over_R"], data["spin_inhomogeneous"]
    positive = omega > 0
    spin = spin[positive]
    slope = np.sign(np.diff(spin))
    extrema = spin[1:-1][slope[1:] != slope[:-1]]
    rows = paper_run.rows
    for edge in (rows["spin_min"]["hovertop"], rows["spin_max"]["hovertop"]):
        assert np.any(np.isclose(extrema, edge, rtol=CSV_EXTREMUM_RTOL, atol=0.0)), edge


# ----------------------------------------------------------------------------- Simon's K

# Simon, Heflinger & Ridgway's base and Levitron top (Am. J. Phys. 65, 286 (1997)); they write
# B_z = B0 + S z + K z^2 - K r^2/2, so K = 1.12 T/m^2 is half of d2B/dz2 = 2.24 T/m^2.
SIMON_K_T_PER_M2 = 1.12
# The GST quartic's window for their Levitron, as issue 7 quotes it (to 0.01 rad/s).
SIMON_WINDOW_RAD_S = (97.77, 235.31)
ISSUE_QUOTE_ATOL = 0.005 + 1e-9  # half a unit in the last quoted digit (rad/s)
# The independent edges below are bisected to 1e-7 rad/s; the library finds the extrema of
# Eq. (17) to about 1e-10 relative: 1e-8 relative covers both.
INDEPENDENT_EDGE_RTOL = 1e-8


def _quartic_is_stable(spin: float, m: float, mu: float, I1: float, I3: float) -> bool:
    """All four roots of the secular equation (Eq. 16) real at spin (rad/s), in SI.

    Written here in the paper's sign convention (field pointing down, moment up): H = -B,
    H' = -B' > 0, H'' = -d2B/dz2 < 0, with Simon et al.'s B, B' and d2B/dz2 = 2 K.
    """
    H, dH, d2H = -0.0136, 0.322, -2 * SIMON_K_T_PER_M2
    coefficients = [
        2 * m * I1,
        -2 * m * I3 * spin,
        -mu * (I1 * d2H + 2 * m * H),
        mu * I3 * spin * d2H,
        -(mu**2) * (0.5 * dH**2 - H * d2H),
    ]
    roots = np.roots(coefficients)
    # a double root at an edge splits into a complex pair of width ~sqrt(eps) |omega|;
    # 1e-6 |omega| separates real roots from the complex pairs beyond the edges
    return bool(np.all(np.abs(roots.imag) <= 1e-6 * np.max(np.abs(roots))))


def _independent_simon_window() -> tuple[float, float]:
    """The stable spin interval of Simon's Levitron from root counting and bisection."""
    args = (0.02135, 0.65, 1.32e-6, 2.20e-6)
    spins = np.arange(1.0, 400.0, 1.0)
    stable = np.array([_quartic_is_stable(s, *args) for s in spins])
    (inside,) = np.nonzero(stable)
    assert inside.size > 0
    assert np.all(np.diff(inside) == 1), "one contiguous window"

    def edge(outside: float, inner: float) -> float:
        while abs(inner - outside) > 1e-7:
            mid = 0.5 * (outside + inner)
            if _quartic_is_stable(mid, *args):
                inner = mid
            else:
                outside = mid
        return 0.5 * (outside + inner)

    lo = edge(spins[inside[0] - 1], spins[inside[0]])
    hi = edge(spins[inside[-1] + 1], spins[inside[-1]])
    return lo, hi


def test_simon_window_from_K_matches_an_independent_quartic(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """--K-T-per-m2 1.12 and --curvature-T-per-m2 2.24 give the same window: 97.77-235.31 rad/s.

    Checked against the secular equation written in this test (root counting with numpy, no
    hovertop code) and against the issue's quoted numbers; fails on the old command line,
    which had no --K-T-per-m2 and whose tests took 1.12 for d2B/dz2.
    """
    flags = dict(SIMON_FLAGS)
    del flags["--curvature-T-per-m2"]
    base = ["window", *(x for pair in flags.items() for x in pair), "--json"]
    code, out, err = run([*base, "--K-T-per-m2", str(SIMON_K_T_PER_M2)], capsys)
    assert code == 0, err
    from_k = strict_json(out)
    code, out, err = run([*base, "--curvature-T-per-m2", "2.24"], capsys)
    assert code == 0, err
    from_curvature = strict_json(out)
    np.testing.assert_allclose(from_k["windows"], from_curvature["windows"], rtol=SAME_RTOL)
    assert from_k["K_T_per_m2"] == pytest.approx(1.12, rel=SAME_RTOL)
    assert from_k["curvature_T_per_m2"] == pytest.approx(2.24, rel=SAME_RTOL)
    ((lo, hi),) = from_k["spin_window_rad_s"]
    expected = _independent_simon_window()
    np.testing.assert_allclose((lo, hi), expected, rtol=INDEPENDENT_EDGE_RTOL)
    assert abs(lo - SIMON_WINDOW_RAD_S[0]) <= ISSUE_QUOTE_ATOL
    assert abs(hi - SIMON_WINDOW_RAD_S[1]) <= ISSUE_QUOTE_ATOL
    # rpm = rad/s x 60 / (2 pi): the issue's 933.6-2247.1 rpm (to 0.05 rpm)
    ((lo_rpm, hi_rpm),) = from_k["spin_window_rpm"]
    assert abs(lo_rpm - 933.6) <= 0.05 + 1e-9
    assert abs(hi_rpm - 2247.1) <= 0.05 + 1e-9


def test_window_help_says_which_curvature_is_which(capsys: pytest.CaptureFixture[str]) -> None:
    """window --help names both curvature flags and says K = (1/2) d2B/dz2."""
    with pytest.raises(SystemExit):
        cli.main(["window", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "--K-T-per-m2" in out
    assert "K = (1/2) d2B/dz2" in out


# ----------------------------------------------------------------------------- JSON contract


def test_json_error_object_on_stdout(capsys: pytest.CaptureFixture[str]) -> None:
    """A failed --json run prints {"error": {message, kind, exit_status, command}} on stdout."""
    cases = [
        ([*LOOP, "--spin", "abc", "--json"], 2, "invalid_input"),  # argparse
        (["window", "--height", "0.55", "--top-radius", "0.25", "--bogus", "--json"], 2, None),
        ([*si_argv(**{"--I3-kgm2": "2.2e-6"}), "--I3", "0.1", "--json"], 2, "invalid_input"),
        (["window", "--height", "0.45", "--top-radius", "0.25", "--json"], 1, None),
        ([*si_argv(**{"--curvature-T-per-m2": "-2.24"}), "--json"], 1, "vertically_unstable"),
        ([*si_argv(**{"--gradient-T-per-m": "0.322"}), "--json"], 1, "no_equilibrium"),
    ]
    for argv, status, kind in cases:
        code, out, err = run(argv, capsys)
        assert code == status, (argv, err)
        line = assert_one_line_error(err)
        error = strict_json(out)["error"]
        assert set(error) == {"message", "kind", "exit_status", "command"}
        assert error["exit_status"] == status
        assert error["command"] == "window"
        assert error["message"] in line
        if kind is not None:
            assert error["kind"] == kind


def test_json_is_strict_whatever_a_command_prints(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """NaN and infinities that a command lets through become null (the documented rule)."""

    def fake(args: Any) -> int:
        print(json.dumps({"a_Hz": math.nan, "b": [1.0, math.inf], "c": {"d": -math.inf}}))
        return 0

    monkeypatch.setattr(cli, "_cmd_window", fake)
    code, out, _ = run([*LOOP, "--json"], capsys)
    assert code == 0
    assert strict_json(out) == {"a_Hz": None, "b": [1.0, None], "c": {"d": None}}


def test_unit_suffixed_keys_in_window_json(capsys: pytest.CaptureFixture[str]) -> None:
    """The naming rule's keys sit next to the old ones, with the same values."""
    loop = loop_window_json(["--height", "0.55", "--top-radius", "0.25"], capsys)
    pairs = {
        "windows": "spin_window_sqrt_g_over_R",
        "height": "hover_height_R",
        "mass": "mass_m0",
        "I1": "I1_m0_R2",
        "I3": "I3_m0_R2",
        "spin": "mode_spin_sqrt_g_over_R",
        "mode_frequencies": "mode_frequencies_sqrt_g_over_R",
    }
    for old, new in pairs.items():
        assert loop[new] == loop[old], new
    growth = [abs(x) for x in loop["mode_frequencies_imag"]]
    assert loop["mode_growth_rates_sqrt_g_over_R"] == growth
    code, out, _ = run([*si_argv(), "--json"], capsys)
    assert code == 0
    si = strict_json(out)
    assert si["spin_window_rad_s"] == si["windows"]
    assert si["spin_window_rpm"] == si["windows_rpm"]
    assert si["mode_spin_rad_s"] == si["spin_rad_s"]
    assert si["mode_spin_rpm"] == pytest.approx(si["spin_rad_s"] * 60 / (2 * math.pi))
    assert si["lateral_adiabatic_Hz"] == si["adiabatic_lateral_Hz"]


def test_aliases_for_older_commands() -> None:
    """simulate/tilt JSON get the suffixed names after their keys, nested lists included."""
    doc = {"spin": 12.0, "rows": [{"tilt_deg": 0.0, "mass_min": 0.8, "mass_max": 0.85}]}
    out = cli._with_aliases(doc, cli._JSON_ALIASES["tilt"])
    assert list(out) == ["spin", "spin_sqrt_g_over_R", "rows"]
    assert out["rows"] == [
        {
            "tilt_deg": 0.0,
            "mass_min": 0.8,
            "mass_min_m0": 0.8,
            "mass_max": 0.85,
            "mass_max_m0": 0.85,
        }
    ]
    # a key the command already writes is not overwritten
    doc2 = {"spin": 1.0, "spin_sqrt_g_over_R": 2.0}
    assert cli._with_aliases(doc2, cli._JSON_ALIASES["tilt"]) == doc2


# ----------------------------------------------------------------------------- paths checked first


def test_output_paths_are_checked_before_computing(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """An --out that is a file, or a --json FILE that is a folder: exit 2, nothing computed."""

    def must_not_run(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("computed before checking the output path")

    monkeypatch.setattr("hovertop.paper.reproduce", must_not_run)
    monkeypatch.setattr("hovertop.linearize.full_equilibrium", must_not_run)
    a_file = tmp_path / "a_file"
    a_file.write_text("")
    cases = [
        (["paper", "--out", str(a_file)], "--out"),
        (["paper", "--out", str(tmp_path / "figs"), "--json", str(tmp_path)], "--json"),
        ([*LOOP_SIM, "--out", str(a_file / "sub")], "--out"),
        ([*LOOP_SIM, "--out", str(a_file), "--json"], "--out"),
    ]
    for argv, flag in cases:
        code, out, err = run(argv, capsys)
        assert code == 2, (argv, err)
        assert_one_line_error(err, flag, str(tmp_path))
        assert ("--json" in argv and argv[0] != "paper") == bool(out)


LOOP_SIM = ["simulate", "--height", "0.55", "--top-radius", "0.25", "--spin", "12"]


def test_short_version_flag(capsys: pytest.CaptureFixture[str]) -> None:
    """-V prints the version like --version."""
    with pytest.raises(SystemExit) as info:
        cli.main(["-V"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"hovertop {hovertop.__version__}"


# ----------------------------------------------------------------------------- progress


class _FakeTerminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_is_plain_lines_off_a_terminal(capsys: pytest.CaptureFixture[str]) -> None:
    """stderr not a terminal: one line per 10 %, no carriage returns."""
    report = cli._progress_bar("simulate")
    for k in range(1, 41):
        report(k / 40)
    err = capsys.readouterr().err
    assert "\r" not in err
    assert err.splitlines() == [f"[hovertop simulate] {p:3d} % done" for p in range(10, 101, 10)]


def test_progress_bar_ends_its_line_when_a_flight_ends_early(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """On a terminal the bar is redrawn with \\r and ended by a newline before any result."""
    terminal = _FakeTerminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    monkeypatch.setattr(sys, "stdout", terminal)

    def flight_that_falls(args: Any) -> int:
        report = cli._progress_bar("simulate")
        report(0.2)
        report(0.4)  # ... and the top falls: no report(1.0)
        print("status: fell")
        return 0

    monkeypatch.setattr(cli, "_cmd_simulate", flight_that_falls)
    assert cli.main(LOOP_SIM) == 0
    text = terminal.getvalue()
    assert text.count("\r") == 2
    assert text.endswith(" 40.0 %\nstatus: fell\n")


def test_first_compile_is_announced(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """Without numba's cache the simulate bar is preceded by 'compiling the fast path'."""

    def flight(args: Any) -> int:
        cli._progress_bar("simulate")(1.0)
        return 0

    monkeypatch.setattr(cli, "_cmd_simulate", flight)
    monkeypatch.setattr(cli, "_fast_path_cached", lambda: False)
    assert cli.main(LOOP_SIM) == 0
    first = capsys.readouterr().err.splitlines()[0]
    assert "compiling the fast path (first run" in first
    monkeypatch.setattr(cli, "_fast_path_cached", lambda: True)
    assert cli.main(LOOP_SIM) == 0
    assert "compiling" not in capsys.readouterr().err


@pytest.mark.parametrize("command", ["paper", "window", "simulate"])
def test_help_says_what_and_how_long(command: str, capsys: pytest.CaptureFixture[str]) -> None:
    """Each command's --help says how long it takes."""
    with pytest.raises(SystemExit) as info:
        cli.main([command, "--help"])
    assert info.value.code == 0
    out = " ".join(capsys.readouterr().out.split())
    assert re.search(r"(about|few) (a )?(second|minute)", out), out


def test_simulate_json_has_the_suffixed_names(capsys: pytest.CaptureFixture[str]) -> None:
    """A short reference flight: every older key keeps its value beside its suffixed name."""
    code, out, err = run([*LOOP_SIM, "--method", "reference", "--t-end", "0.05", "--json"], capsys)
    assert code == 0, err
    doc = strict_json(out)
    for old, new in cli._JSON_ALIASES["simulate"].items():
        if "." in old:
            parent, key = old.split(".")
            for row in doc[parent]:
                assert row[new] == row[key], new
        else:
            assert doc[new] == doc[old], new


def test_interrupt_is_status_130_with_a_json_error(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    """Ctrl-C: exit status 130, one line, and the JSON error object with kind 'interrupted'."""

    def interrupted(args: Any) -> int:
        raise KeyboardInterrupt

    monkeypatch.setattr(cli, "_cmd_window", interrupted)
    code, out, err = run([*LOOP, "--json"], capsys)
    assert code == 130
    assert_one_line_error(err, "interrupted")
    assert strict_json(out)["error"]["kind"] == "interrupted"


def test_paper_json_tilt_row(paper_run: PaperRun) -> None:
    """The tilted-base row of the CLI's table: the paper's 0.45 deg beside hovertop's, with
    the reason they differ. The value itself is checked against an independent cusp of the
    tilted statics in test_tilt.py; here the CLI must carry it with its unit and reason, and
    it must lie where the window really closes for the paper's top (about 1 deg at spins
    inside the window, tests/test_tilt.py), not at the old capped 0.76 deg."""
    row = paper_run.rows["tilt_closing_deg"]
    assert row["unit"] == "deg"
    assert row["paper"] == 0.45
    assert 0.9 < row["hovertop"] < 1.1
    text = (row.get("description") or "") + " " + (row.get("note") or "")
    assert "0.45" in text or "paper" in text


def test_simulate_summary_json_has_the_same_keys_as_json_output(tmp_path, capsys):
    """--out's summary.json carries the unit-suffixed names that --json prints."""
    argv = ["simulate", "--height", "0.55", "--top-radius", "0.25", "--spin", "12"]
    argv += ["--t-end", "5", "--out", str(tmp_path), "--json"]
    assert cli.main(argv) == 0
    printed = strict_json(capsys.readouterr().out)
    summary = strict_json((tmp_path / "summary.json").read_text())
    for key in ("t_survived_sqrt_R_over_g", "hover_height_R", "spin_sqrt_g_over_R"):
        assert key in printed, key
        assert key in summary, key
        assert summary[key] == printed[key]


@pytest.mark.parametrize("command", ["simulate", "tilt"])
def test_full_model_refuses_a_top_that_is_not_a_rigid_body(command, capsys):
    """I3 <= I1 + I2 = 2 I1 for any rigid symmetric top; the full model's flights with
    I3 >> I1 once ran silently for minutes."""
    argv = [command, "--I1", "1e-8", "--I3", "1e4", "--spin", "12", "--json"]
    if command == "simulate":
        argv += ["--height", "0.55", "--t-end", "1"]
    assert cli.main(argv) == 2
    doc = strict_json(capsys.readouterr().out)
    assert "--I3" in doc["error"]["message"]


def test_a_growth_rate_at_rounding_level_prints_as_zero() -> None:
    """Undamped, in its window, every eigenvalue of the linearisation is imaginary (a
    conservative system): a real part of 4e-16 1/s beside a 46 Hz mode is rounding and reads
    0; a real one, 1e-3 of the fastest mode, is printed as computed."""
    modes = [45.8, 3.28, 0.659, -0.233]
    assert cli._growth_text(4.12e-16, modes).startswith("0 1/s (neutral")
    assert cli._growth_text(-4.12e-16, modes).startswith("0 1/s (neutral")
    assert cli._growth_text(0.288, modes) == "0.288 1/s"
    assert cli._growth_text(1e-16, []) == "1e-16 1/s"  # nothing to compare with
