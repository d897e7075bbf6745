"""`hovertop hover-time`, the design's [air] section and `simulate --air` (hovertop.air).

The hover time printed is checked against the closed form worked here from the design
file's own numbers (a disk top: I3 = m a^2 / 2), and against the quasi-static scaling laws
(k ~ sqrt(p) at fixed temperature); bad [air] input gives one line naming the key.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import pytest

from hovertop import cli
from hovertop.air import air_preset
from hovertop.design import analyse, load_design

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
PAPER_LOOP = EXAMPLES / "paper_loop_10cm.toml"


def _run(capsys: pytest.CaptureFixture[str], argv: list[str]) -> tuple[int, str, str]:
    status = cli.main(argv)
    out, err = capsys.readouterr()
    return status, out, err


def _with_air(tmp_path: Path, air: str) -> Path:
    path = tmp_path / "design.toml"
    path.write_text(PAPER_LOOP.read_text() + "\n[air]\n" + air + "\n")
    return path


def test_hover_time_json_matches_closed_form(capsys: pytest.CaptureFixture[str]) -> None:
    """t = (2 I3/k)(Omega_1^(-1/2) - Omega_0^(-1/2)) with I3 = m a^2/2 of the file's disk
    (20 g, 12.5 mm), the launch given and the lower edge printed; 1e-9 (rounding only)."""
    status, out, _ = _run(capsys, ["hover-time", str(PAPER_LOOP), "--launch-rpm", "2000", "--json"])
    assert status == 0
    doc = json.loads(out)
    I3 = 0.020 * 0.0125**2 / 2
    w0, w1 = (rpm * 2 * math.pi / 60 for rpm in (doc["launch_spin_rpm"], doc["fall_spin_rpm"]))
    t = 2 * I3 / doc["spin_down_k_N_m_s1_5"] * (w1**-0.5 - w0**-0.5)
    assert doc["launch_spin_rpm"] == pytest.approx(2000.0, rel=1e-12)
    assert doc["hover_time_s"] == pytest.approx(t, rel=1e-9)
    assert doc["fall_spin_rpm"] == pytest.approx(doc["spin_window_rpm"][0][0], rel=1e-12)
    assert doc["air"]["radius_m"] == pytest.approx(0.0125, rel=1e-12)  # the disk's own radius
    assert doc["air"]["regime_ok"]
    assert doc["air"]["law"] == "laminar"


def test_hover_time_text_has_units(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = _run(capsys, ["hover-time", str(PAPER_LOOP), "--launch-rpm", "2000"])
    assert status == 0
    lines = out.splitlines()
    assert lines[0].startswith("launch at 2000 rpm: hovers ")
    assert " s (falls at " in lines[0]
    assert "rpm" in lines[0]
    assert "N m s^1.5" in lines[1]
    assert "kg/m^3" in lines[1]
    assert " Pa" in lines[1]


def test_launch_below_window_says_it_does_not_hover(capsys: pytest.CaptureFixture[str]) -> None:
    status, out, _ = _run(capsys, ["hover-time", str(PAPER_LOOP), "--launch-rpm", "500", "--json"])
    doc = json.loads(out)
    assert status == 0
    assert doc["hover_time_s"] is None
    assert doc["air"]["status"] == "below_window"


def test_air_section_pressure_scaling(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """At fixed temperature mu is fixed and rho ~ p, so k ~ rho nu^(1/2) = sqrt(rho mu) ~
    sqrt(p): a quarter of the pressure halves k and doubles the hover time (1e-6: the ideal
    gas is exact here)."""
    times = []
    for p in (100000.0, 25000.0):
        path = _with_air(tmp_path, f'law = "laminar"\nshape_factor = 1.0\npressure_Pa = {p}')
        status, out, _ = _run(capsys, ["hover-time", str(path), "--launch-rpm", "2000", "--json"])
        assert status == 0
        times.append(json.loads(out)["hover_time_s"])
    assert times[1] == pytest.approx(2 * times[0], rel=1e-6)


def test_preset_flat_disk_is_the_calibrated_times_factor(
    capsys: pytest.CaptureFixture[str],
) -> None:
    """The flat disk hovers shape_factor times longer than the calibrated preset (t ~ 1/k)."""
    docs = []
    for air in ("flat-disk", "default"):
        argv = ["hover-time", str(PAPER_LOOP), "--launch-rpm", "2000", "--air", air, "--json"]
        status, out, _ = _run(capsys, argv)
        assert status == 0
        docs.append(json.loads(out))
    factor = air_preset("levitron").shape_factor
    assert docs[0]["hover_time_s"] == pytest.approx(factor * docs[1]["hover_time_s"], rel=1e-12)


@pytest.mark.parametrize(
    ("air", "words"),
    [
        ("temprature_C = 25.0", ("temprature_C", "did you mean 'temperature_C'")),
        ('preset = "levitron"\nlaw = "stokes"', ("air.preset sets the law", "remove law")),
        ('law = "viscous"', ("air.law must be one of laminar, stokes, turbulent",)),
        ("pressure_Pa = -3", ("air.pressure_Pa must be in [1000, 200000] Pa", "-3")),
        ('preset = "glass"', ("air.preset must be one of default, levitron, flat-disk",)),
    ],
)
def test_bad_air_section_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], air: str, words: tuple[str, ...]
) -> None:
    status, out, err = _run(capsys, ["hover-time", str(_with_air(tmp_path, air))])
    assert status == 2
    assert out == ""
    assert len(err.strip().splitlines()) == 1
    for w in words:
        assert w in err


def test_design_report_has_the_air_keys(tmp_path: Path) -> None:
    """analyse() gains launch_spin_rpm (the window's middle by default), hover_time_s,
    fall_spin_rpm (the lower edge) and spin_down_k_N_m_s1_5; the file's launch spin is used."""
    doc = analyse(load_design(PAPER_LOOP)).as_json()
    lo, hi = doc["spin_window_rpm"][0]
    assert doc["launch_spin_rpm"] == pytest.approx(0.5 * (lo + hi), rel=1e-12)
    assert doc["fall_spin_rpm"] == pytest.approx(lo, rel=1e-12)
    assert doc["hover_time_s"] > 0
    assert doc["spin_down_k_N_m_s1_5"] > 0
    design = load_design(_with_air(tmp_path, "launch_spin_rpm = 1500.0"))
    assert design.air.launch_spin_rpm == 1500.0
    assert design.air.name == "levitron"  # the default preset, with the file's launch spin


def test_simulate_air_damping_by_hand() -> None:
    """--air for a flight in the paper's units: the translational rate is c_t / m divided by
    omega0 = sqrt(g/R) worked by hand (1e-12), and the exponent is the laminar 3/2."""
    from hovertop.top import Top

    top = Top(mass=0.8, I1=0.8 * 0.25**2 / 4, I3=0.8 * 0.25**2 / 2)
    args = argparse.Namespace(air="flat-disk", loop_radius_m=0.05, top_mass_g=20.0, top_radius=0.25)
    damping, doc = cli._simulate_air(args, top)
    assert doc is not None
    assert damping is not None
    model = air_preset("flat-disk")
    a = 0.0125
    omega0 = math.sqrt(9.80665 / 0.05)
    assert damping.translational == pytest.approx(
        model.translational_drag(a) / 0.020 / omega0, rel=1e-12
    )
    assert damping.spin_exponent == 1.5
    none, nodoc = cli._simulate_air(argparse.Namespace(air="none"), top)
    assert none is None
    assert nodoc is None
