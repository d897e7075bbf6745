"""Real bases and tops in SI units: presets, tops from parts, `hovertop design`.

Independent references: Eq. (18) for the loop fitted to a measured field (it must give back
the three measured numbers); the paper's windows for its loop scaled to a 10 cm base (7.085 and
19.316 sqrt(g/R), the tolerance 6.49 %); the SI local-field mode (hovertop.si) at the design's
hover point; textbook moments of inertia and the parallel-axis theorem; the moment B_r V/mu0.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.constants import mu_0

from hovertop.cli import main
from hovertop.design import analyse, equivalent_loop, load_design
from hovertop.errors import InvalidParameterError, NoEquilibriumError
from hovertop.presets import LEVITRON_TOP_SIMON, annulus, rod, top_from_parts
from hovertop.si import LocalFieldTop, local_field_report

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
EXACT = 1e-10  # the same closed forms evaluated along two paths


def quick(name: str):
    """An example design without the (slow) tilt search."""
    return dataclasses.replace(load_design(EXAMPLES / name), tilt=False)


def test_equivalent_loop_gives_back_the_measurement():
    coil, h = equivalent_loop(0.0136, -0.322, 1.12)
    B, dB, d2B = coil.axial_derivatives_si([h], 2)[:, 0]
    assert (B, dB, d2B) == (
        pytest.approx(0.0136, rel=EXACT),
        pytest.approx(-0.322, rel=EXACT),
        pytest.approx(1.12, rel=EXACT),
    )
    assert 0.02 < h < 0.04  # the Levitron floats about 3 cm up (Sec. 1.1)


def test_levitron_design_matches_the_local_field_mode():
    report = analyse(quick("levitron_simon.toml"))
    doc = report.as_json()
    design = quick("levitron_simon.toml")
    B, dB, d2B = design.base.axial_derivatives_si([doc["hover_height_m"]], 2)[:, 0]
    top = LEVITRON_TOP_SIMON
    local = local_field_report(
        LocalFieldTop(
            mass_kg=top.mass_kg,
            moment_Am2=top.moment_Am2,
            I1_kgm2=top.I1_kgm2,
            I3_kgm2=top.I3_kgm2,
            field_T=B,
            gradient_T_per_m=dB,
            curvature_T_per_m2=d2B,
        )
    )
    np.testing.assert_allclose(doc["spin_window_rad_s"], local.windows_rad_s, rtol=1e-8)
    np.testing.assert_allclose(
        doc["spin_window_rpm"], np.array(local.windows_rad_s) * 60 / (2 * math.pi), rtol=1e-12
    )
    lo_g, hi_g = doc["mass_window_g"]
    assert lo_g < 21.35 < hi_g  # Simon's top hovers
    assert doc["reference"]["measured_spin_limits_rad_s"] == [114, 254]


def test_paper_loop_scaled_to_10cm_reproduces_the_paper():
    doc = analyse(quick("paper_loop_10cm.toml")).as_json()
    omega0 = math.sqrt(9.80665 / 0.05)  # sqrt(g/R) with R the loop radius
    ((lo, hi),) = doc["spin_window_rad_s"]
    assert lo / omega0 == pytest.approx(7.0853, abs=5e-4)
    assert hi / omega0 == pytest.approx(19.3162, abs=5e-4)
    # the file's current is rounded to 6 digits: heights agree to ~1e-5
    assert doc["hover_height_m"] == pytest.approx(0.55 * 0.05, rel=1e-4)
    # the design tunes the mass with washers at fixed I1, I3; the paper's disks keep I/m,
    # which gives 6.4918 %: the two differ by 3e-3 percentage points
    assert doc["mass_tolerance_percent"] == pytest.approx(6.4918, abs=5e-3)


def test_ferrite_ring_design_hovers_and_reports_everything():
    doc = analyse(quick("ferrite_ring.toml")).as_json()
    assert doc["spin_window_rpm"]
    lo_g, hi_g = doc["mass_window_g"]
    assert lo_g < doc["top_mass_g"] < hi_g
    assert doc["washers"]["advice"] == "no change"
    temp = doc["temperature"]
    assert temp["lift_percent_per_K"] == pytest.approx(100 * (0.998 * 0.998 - 1))
    fs = doc["finite_size"]
    assert abs(fs["lift_change_percent"]) < 20  # a 15 mm magnet 52 mm up: a few percent


def test_mass_window_scales_with_the_base_field():
    """Lift ~ mu B: doubling the base's current doubles the masses that hover (Eq. 8), for a
    top whose mass and inertia double too (every term of Eq. 16 then scales alike)."""
    design = quick("paper_loop_10cm.toml")
    base2 = dataclasses.replace(design.base, current_A=2 * design.base.current_A)
    top2 = dataclasses.replace(
        design.top,
        mass_kg=2 * design.top.mass_kg,
        I1_kgm2=2 * design.top.I1_kgm2,
        I3_kgm2=2 * design.top.I3_kgm2,
    )
    doc1 = analyse(design).as_json()
    doc2 = analyse(dataclasses.replace(design, base=base2, top=top2)).as_json()
    np.testing.assert_allclose(
        doc2["mass_window_g"], 2 * np.array(doc1["mass_window_g"]), rtol=1e-9
    )


def test_too_heavy_is_explained_with_a_remedy(tmp_path):
    text = (EXAMPLES / "paper_loop_10cm.toml").read_text().replace("mass_g = 20.0", "mass_g = 40.0")
    path = tmp_path / "heavy.toml"
    path.write_text(text)
    with pytest.raises(NoEquilibriumError, match=r"too heavy.*Remove [0-9.]+ g"):
        analyse(dataclasses.replace(load_design(path), tilt=False))


def test_top_from_parts_parallel_axis():
    magnet = annulus(
        name="m",
        outer_radius_m=0.015,
        inner_radius_m=0.004,
        thickness_m=0.006,
        density_kg_m3=4900,
        remanence_T=0.38,
        center_m=0.0,
    )
    spindle = rod(name="s", radius_m=0.002, length_m=0.03, density_kg_m3=8500, center_m=0.01)
    top = top_from_parts([magnet, spindle])
    volume = math.pi * (0.015**2 - 0.004**2) * 0.006
    assert magnet.mass_kg == pytest.approx(4900 * volume)
    assert top.moment_Am2 == pytest.approx(0.38 * volume / mu_0)
    z_cm = spindle.mass_kg * 0.01 / (magnet.mass_kg + spindle.mass_kg)
    i1 = (
        magnet.I1_kgm2
        + magnet.mass_kg * z_cm**2
        + spindle.I1_kgm2
        + spindle.mass_kg * (0.01 - z_cm) ** 2
    )
    assert top.I1_kgm2 == pytest.approx(i1)
    assert top.I3_kgm2 == pytest.approx(
        magnet.mass_kg * (0.015**2 + 0.004**2) / 2 + spindle.mass_kg * 0.002**2 / 2
    )
    assert top.dipole_offset_m == pytest.approx(-z_cm)


def test_bad_design_files(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[top]\npreset = 'levitron-simon'\n")
    with pytest.raises(InvalidParameterError, match=r"\[base\]"):
        load_design(path)
    path.write_text("[[base.magnet]]\ntype = 'blob'\n[top]\npreset = 'levitron-simon'\n")
    with pytest.raises(InvalidParameterError, match="type must be one of"):
        load_design(path)
    path.write_text("[base.measured]\nfield_T = 0.01\n")
    with pytest.raises(InvalidParameterError, match="gradient_T_per_m is required"):
        load_design(path)
    with pytest.raises(InvalidParameterError, match="readable TOML"):
        load_design(tmp_path / "missing.toml")


def test_cli_design_json_and_figures(tmp_path, capsys):
    text = (EXAMPLES / "paper_loop_10cm.toml").read_text()
    path = tmp_path / "d.toml"
    path.write_text(text)
    code = main(["design", str(path), "--json", "--out", str(tmp_path / "out")])
    doc = json.loads(capsys.readouterr().out)
    assert code == 0
    for key in ("hover_height_m", "spin_window_rpm", "mass_window_g"):
        assert key in doc
    for name in (
        "modes_rpm.png",
        "stability_region_rpm_mm.png",
        "mass_window_g.png",
        "design.json",
    ):
        assert (tmp_path / "out" / name).stat().st_size > 0


def test_cli_design_errors_are_one_line(tmp_path, capsys):
    code = main(["design", str(tmp_path / "nope.toml")])
    err = capsys.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1


def test_plates_square_agrees_rectangular_is_destabilised():
    """A square plate differs from its azimuthal average only by 4-fold harmonics, which do
    not enter the linearisation: the full model reproduces the on-axis window. A 100 x 90 mm
    plate has a 2-fold term that the on-axis analysis cannot see; the full model finds a
    lateral mode growing at every spin."""
    square = analyse(quick("square_plate.toml")).as_json()
    (on_axis,) = square["spin_window_rpm"]
    (full,) = square["full_model"]["spin_window_rpm"]
    np.testing.assert_allclose(full, on_axis, rtol=1e-6)
    rect = analyse(quick("rectangular_plate.toml")).as_json()
    assert rect["spin_window_rpm"]  # the axisymmetric part alone would hover
    assert rect["full_model"]["spin_window_rpm"] == []
    assert rect["full_model"]["growth_rate_per_s_at_mode_spin"] > 1.0


def test_temperature_counts_both_magnets():
    """Only the product of the two magnetisations matters: cooling the top alone by the same
    fraction as the base alone moves the hover height identically (Eq. 8: m g = mu B')."""
    design = quick("paper_loop_10cm.toml")
    top_only = analyse(
        dataclasses.replace(design, base_coefficient_per_K=0.0, top_coefficient_per_K=-0.002)
    ).as_json()
    base_only = analyse(
        dataclasses.replace(design, base_coefficient_per_K=-0.002, top_coefficient_per_K=0.0)
    ).as_json()
    shift = top_only["temperature"]["hover_height_mm_per_K"]
    assert shift < 0  # weaker lift: the top sinks
    assert shift == pytest.approx(base_only["temperature"]["hover_height_mm_per_K"], rel=1e-9)


def test_zero_washer_mass_is_rejected(tmp_path):
    text = (EXAMPLES / "paper_loop_10cm.toml").read_text().replace("mass_g = 0.2", "mass_g = 0")
    path = tmp_path / "w.toml"
    path.write_text(text)
    with pytest.raises(InvalidParameterError, match=r"washers.mass_g must be > 0"):
        load_design(path)


def test_hall_probe_profile_recovers_the_ring_within_its_uncertainty():
    """The shipped readings come from ferrite_ring.toml's magnet plus 0.05 mT noise: the fitted
    B, B', B'' at the hover height must agree with the magnet's closed form within 3 sigma,
    and the hover height with the noise-free design's to a few mm."""
    profile = analyse(quick("hall_probe_profile.toml")).as_json()
    exact = quick("ferrite_ring.toml")
    h = profile["hover_height_m"]
    truth = exact.base.axial_derivatives_si([h], 2)[:, 0]
    prof = profile["profile"]
    for value, sigma, true in zip(
        (prof["B_T"], prof["dB_T_per_m"], prof["d2B_T_per_m2"]),
        (prof["sigma_B_T"], prof["sigma_dB_T_per_m"], prof["sigma_d2B_T_per_m2"]),
        truth,
        strict=True,
    ):
        assert abs(value - true) < 3 * sigma
    assert h == pytest.approx(analyse(exact).as_json()["hover_height_m"], abs=3e-3)
