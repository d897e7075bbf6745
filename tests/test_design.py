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


def quick(name: str, launch: bool = False):
    """An example design without the (slow) tilt search and, unless asked, launch window."""
    return dataclasses.replace(load_design(EXAMPLES / name), tilt=False, launch=launch)


def test_equivalent_loop_gives_back_the_measurement():
    # Simon et al.'s field: B0, S and d2B/dz2 = 2 K = 2.24 T/m^2
    coil, h = equivalent_loop(0.0136, -0.322, 2.24)
    B, dB, d2B = coil.axial_derivatives_si([h], 2)[:, 0]
    assert (B, dB, d2B) == (
        pytest.approx(0.0136, rel=EXACT),
        pytest.approx(-0.322, rel=EXACT),
        pytest.approx(2.24, rel=EXACT),
    )
    assert 0.02 < h < 0.04  # the Levitron floats about 3 cm up (Sec. 1.1)


# Simon, Heflinger & Ridgway, Am. J. Phys. 65, 286 (1997): B_z = B0 + S z + K z^2 - K r^2/2.
SIMON_B0, SIMON_S, SIMON_K = 0.0136, -0.322, 1.12
SIMON_ETA = 0.70  # their (S/2)^2/(B0 K) - 1, two digits
SIMON_HEIGHT_M = 0.032  # "about 3.2 cm"


def test_levitron_example_is_simons_field_with_K_half_d2B():
    """Regression (the example once gave d2B/dz2 = 1.12 T/m^2, Simon's K itself): the base of
    levitron_simon.toml must have, at the measured point, B0 and S as published and
    d2B/dz2 = 2 K, so that Simon's closed form eta = (S/2)^2/(B0 K) - 1 gives their 0.70; and
    their off-axis expansion B_z(r) = B0 - K r^2/2 must hold for the base's full field
    (a 2nd-order expansion: r = 1 mm leaves O(r^4) ~ 1e-6 relative)."""
    design = quick("levitron_simon.toml")
    h = design.measured_height_m
    b0, slope, d2b = design.base.axial_derivatives_si([h], 2)[:, 0]
    k = d2b / 2.0
    assert b0 == pytest.approx(SIMON_B0, rel=EXACT)
    assert slope == pytest.approx(SIMON_S, rel=EXACT)
    assert k == pytest.approx(SIMON_K, rel=EXACT)
    eta = (slope / 2) ** 2 / (b0 * k) - 1
    assert eta == pytest.approx(SIMON_ETA, abs=5e-3)
    r = 1e-3
    bz = design.base.field_si([[r, 0.0, h]])[0, 2]
    assert bz == pytest.approx(SIMON_B0 - SIMON_K * r * r / 2, rel=1e-5)


def test_levitron_report_compares_with_simon():
    """The window against Simon et al.: the lower edge is their homogeneous-field bound
    sqrt(4 mu B0 I1)/I3 = 98.2 rad/s to the GST gradient correction (0.5 %) and rounds to
    their 98 (theory and simulation); the upper edge lies within 5 % of their linear theory's
    227 (GST's quartic gives 235, 3.6 % above) and below their measured 254. The matched-loop
    hover height is within 10 % of their "about 3.2 cm". Their numbers are printed beside
    ours from the example's [reference]."""
    doc = analyse(quick("levitron_simon.toml")).as_json()
    top = LEVITRON_TOP_SIMON
    ((lo, hi),) = doc["spin_window_rad_s"]
    bound = math.sqrt(4 * top.moment_Am2 * SIMON_B0 * top.I1_kgm2) / top.I3_kgm2
    assert lo == pytest.approx(bound, rel=5e-3)
    assert round(lo) == 98
    assert hi == pytest.approx(227.0, rel=0.05)
    assert hi < 254.0
    assert doc["hover_height_m"] == pytest.approx(SIMON_HEIGHT_M, rel=0.10)
    ref = doc["reference"]
    assert ref["theory_spin_limits_rad_s"] == [98, 227]
    assert ref["simulation_spin_limits_rad_s"] == [98, 251]
    assert ref["hover_height_m"] == SIMON_HEIGHT_M
    assert "Simon" in ref["source"]


def test_K_and_curvature_are_the_same_base(tmp_path):
    """[base.measured] takes Simon's K (= d2B/dz2 / 2) or d2B/dz2 itself, exactly one."""
    head = "[top]\npreset = 'levitron-simon'\n[base.measured]\nfield_T = 0.0136\n"
    head += "gradient_T_per_m = -0.322\n"
    bases = []
    for line in ("K_T_per_m2 = 1.12\n", "curvature_T_per_m2 = 2.24\n"):
        path = tmp_path / "m.toml"
        path.write_text(head + line)
        bases.append(load_design(path).base)
    assert bases[0] == bases[1]
    for lines in ("", "K_T_per_m2 = 1.12\ncurvature_T_per_m2 = 2.24\n"):
        path.write_text(head + lines)
        with pytest.raises(InvalidParameterError, match="exactly one of curvature_T_per_m2"):
            load_design(path)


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
    assert lo_g < 21.35 < hi_g  # Simon's top (21.35 g, their Table I) hovers on their base


def test_paper_loop_scaled_to_10cm_reproduces_the_paper():
    doc = analyse(quick("paper_loop_10cm.toml", launch=True)).as_json()
    omega0 = math.sqrt(9.80665 / 0.05)  # sqrt(g/R) with R the loop radius
    ((lo, hi),) = doc["spin_window_rad_s"]
    # the paper's printed 7.1 and 19.3 sqrt(g/R), to half a unit of their last digit (the
    # exact SI numbers are worked out by hand in test_design_by_hand.py)
    assert lo / omega0 == pytest.approx(7.1, abs=0.05)
    assert hi / omega0 == pytest.approx(19.3, abs=0.05)
    # the file's current is rounded to 6 digits: heights agree to ~1e-5
    assert doc["hover_height_m"] == pytest.approx(0.55 * 0.05, rel=1e-4)
    # the paper's Eq. 19: "≃ 7 %" (its rounded masses give 6.52 %)
    assert doc["mass_tolerance_percent"] == pytest.approx(6.5, abs=0.05)
    # issue 9: the gentle launch's window is the loop's (in m0, launch_mass_window of the
    # paper's units) times this coil's m0 = mu B_c / (g a), B_c = mu0 |I| / (2 a), worked out
    # here from the file's numbers; the window's edges lie where some spin holds the top for
    # either inertia model, so the washers' fixed inertia does not move them. rtol: the
    # edges' root-finding tolerance (1e-10 R in height).
    from hovertop.fields.loop import CurrentLoop
    from hovertop.launch import GENTLE_LAUNCH_M_S, REACTION_TIME_S, launch_mass_window
    from hovertop.top import Top

    a, g = 0.05, 9.80665  # the loop's radius (m) is the paper's R here
    w = launch_mass_window(
        CurrentLoop(),
        Top.disk(mass=1.0, radius=0.25),
        GENTLE_LAUNCH_M_S / math.sqrt(g * a),
        REACTION_TIME_S / math.sqrt(a / g),
    )
    m0_g = 0.65 * mu_0 * 1408.83 / (2 * 0.05) / (9.80665 * 0.05) * 1e3
    np.testing.assert_allclose(
        doc["launch_mass_window_g"], [w.mass_min * m0_g, w.mass_max * m0_g], rtol=1e-7
    )


def test_ferrite_ring_design_hovers_and_reports_everything():
    doc = analyse(quick("ferrite_ring.toml")).as_json()
    assert doc["spin_window_rpm"]
    lo_g, hi_g = doc["mass_window_g"]
    assert lo_g < doc["top_mass_g"] < hi_g
    # the grams, heights, rates per kelvin are worked out by hand in test_design_by_hand.py;
    # here: the report is complete, and the finite magnet (the real model) leads the verdict
    assert set(doc["temperature_margin_K"]) == {"warmer", "cooler"}
    fm = doc["finite_magnet"]
    assert doc["verdict"] == ("hovers" if fm["spin_window_rad_s"] else "does not hover")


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


def test_design_figures_drawn_in_a_worker_are_those_drawn_here(tmp_path, another_thread):
    """``design --out`` draws its two region figures in a forked worker (a fresh Python, which
    forks) while it draws the others: the same files in the same order, the JSON to the
    byte and the figures to the pixel, as this process writes them with a thread alive (no
    fork). Exact: the same computation in another process."""
    import multiprocessing
    import subprocess
    import sys

    import matplotlib.image as mpimg

    from hovertop.forked import usable_cpus

    if "fork" not in multiprocessing.get_all_start_methods() or usable_cpus() < 2:
        pytest.skip("no fork, or one CPU: nothing is forked")
    path = str(EXAMPLES / "levitron_simon.toml")
    there, here = tmp_path / "there", tmp_path / "here"
    done = subprocess.run(
        [sys.executable, "-m", "hovertop", "design", path, "--json", "--out", str(there)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert "(the region figures in a worker process)" in done.stderr, done.stderr
    assert main(["design", path, "--json", "--out", str(here)]) == 0
    names = json.loads(done.stdout)["files"]
    assert names == [
        "modes_rpm.png",
        "stability_region_rpm_mm.png",
        "mass_window_g.png",
        "spin_down.png",
        "design.json",
    ]
    assert sorted(p.name for p in here.iterdir()) == sorted(names)
    for name in names:
        if name.endswith(".png"):
            assert np.array_equal(mpimg.imread(there / name), mpimg.imread(here / name)), name
        else:
            assert (there / name).read_bytes() == (here / name).read_bytes(), name


def test_cli_design_errors_are_one_line(tmp_path, capsys):
    code = main(["design", str(tmp_path / "nope.toml")])
    err = capsys.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1


def test_plates_square_agrees_rectangular_is_destabilised():
    """A square plate differs from its azimuthal average only by 4-fold harmonics, which do
    not enter the linearisation: the full model reproduces the on-axis window. A 100 x 90 mm
    plate has a 2-fold term that the on-axis analysis cannot see; the full model finds a
    lateral mode growing at every spin: the verdict says it does not hover."""
    square = analyse(quick("square_plate.toml")).as_json()
    (on_axis,) = square["spin_window_rpm"]
    (full,) = square["full_model"]["spin_window_rpm"]
    np.testing.assert_allclose(full, on_axis, rtol=1e-6)
    rect = analyse(quick("rectangular_plate.toml")).as_json()
    assert rect["spin_window_rpm"]  # the axisymmetric part alone would hover
    assert rect["full_model"]["spin_window_rpm"] == []
    assert rect["full_model"]["growth_rate_per_s_at_mode_spin"] > 1.0
    # the headline leads with it, not the last line
    assert rect["verdict"] == "does not hover"
    assert rect["headline"].startswith("does not hover")
    assert "full six-degree-of-freedom model" in rect["headline"]
    assert square["verdict"] != "does not hover"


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
    with pytest.raises(InvalidParameterError, match=r"washers.mass_g must be in \[1e-06"):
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
    # the spread per edge, and the share of plausible fields with no window (a fraction)
    n = prof["monte_carlo_samples"]
    assert prof["share_without_window"] == pytest.approx(1 - prof["samples_with_window"] / n)
    assert 0.0 <= prof["share_without_window"] < 1.0
    lo_mean, hi_mean = prof["spin_window_rpm_mean"]
    assert lo_mean < hi_mean
    assert "points_m" not in json.dumps(profile)  # internal messages are translated


# ----------------------------------------------------------------------------- two magnets

TWO_MAGNETS = """
name = "ring on a disk"
[[base.magnet]]
type = "ring"
radius_m = 0.05
inner_radius_m = 0.02
thickness_m = 0.01
polarization_T = -0.38
z_center_m = -0.005
[[base.magnet]]
type = "disk"
radius_m = 0.03
thickness_m = 0.01
polarization_T = -0.5
z_center_m = -0.015
[top]
mass_g = 33.2
moment_Am2 = 0.65
I1_kgm2 = 1.32e-6
I3_kgm2 = 2.20e-6
[analysis]
tilt = false
"""


def test_two_magnet_base_against_magpylib(tmp_path):
    """Regression (two [[base.magnet]] entries crashed: 'Superposition' object has no
    attribute 'in_paper_units'). The design's base must be magpylib's Collection of the two
    magnets (1e-9 relative off the axis: both are closed forms, magpylib's elliptic integrals
    agree with ours to ~1e-12, see test_magnets), and its spin window must be the SI
    local-field window for B, B', B'' taken from magpylib's on-axis field by five-point
    differences (step 0.25 mm: truncation ~step^4, measured 8e-7 relative in B'' at 1 mm and
    5e-8 at 0.5 mm, so ~3e-9 here; rounding ~1e-11), so 1e-6 on the window."""
    magpy = pytest.importorskip("magpylib")
    path = tmp_path / "two.toml"
    path.write_text(TWO_MAGNETS)
    design = load_design(path)
    collection = magpy.Collection(
        magpy.magnet.CylinderSegment(
            dimension=(0.02, 0.05, 0.01, 0, 360),
            polarization=(0, 0, -0.38),
            position=(0, 0, -0.005),
        ),
        magpy.magnet.Cylinder(
            dimension=(0.06, 0.01), polarization=(0, 0, -0.5), position=(0, 0, -0.015)
        ),
    )
    rng = np.random.default_rng(3)
    points = np.column_stack(
        [rng.uniform(-0.03, 0.03, 40), rng.uniform(-0.03, 0.03, 40), rng.uniform(0.01, 0.09, 40)]
    )
    expected = collection.getB(points)
    np.testing.assert_allclose(design.base.field_si(points), expected, rtol=1e-9, atol=1e-13)

    doc = analyse(design).as_json()
    h = doc["hover_height_m"]
    step = 2.5e-4
    z = h + step * np.arange(-2, 3)
    b = collection.getB(np.column_stack([np.zeros(5), np.zeros(5), z]))[:, 2]
    dB = (b[0] - 8 * b[1] + 8 * b[3] - b[4]) / (12 * step)  # five-point stencils, O(step^4)
    d2B = (-b[0] + 16 * b[1] - 30 * b[2] + 16 * b[3] - b[4]) / (12 * step**2)
    local = local_field_report(LocalFieldTop.from_top(design.top, b[2], dB, d2B))
    np.testing.assert_allclose(doc["spin_window_rad_s"], local.windows_rad_s, rtol=1e-6)
    assert doc["verdict"] in ("hovers", "marginal")


# ----------------------------------------------------------------------------- honest reports


def test_finite_magnet_without_window_changes_the_verdict():
    """A finite-magnet result (JSON key finite_magnet, filled by the finite-magnet model) with
    no spin window makes the design 'does not hover', with the ballast in grams."""
    from hovertop.design import _verdict

    doc = analyse(quick("paper_loop_10cm.toml")).as_json()
    assert doc["verdict"] == "hovers"
    doc["finite_magnet"] = {
        "hover_height_m": 0.03,
        "spin_window_rad_s": [],
        "mass_window_g": [20.5, 21.5],
        "ballast_g": 1.0,
    }
    verdict, headline = _verdict(doc)
    assert verdict == "does not hover"
    assert "finite top magnet" in headline
    assert "add 1 g of ballast" in headline
    doc["finite_magnet"] = {"hover_height_m": 0.03, "spin_window_rad_s": [[100.0, 200.0]]}
    verdict, headline = _verdict(doc)
    assert verdict == "hovers"
    assert "finite magnet" in headline


def test_temperature_margin_is_where_the_top_falls():
    """The kelvin margins are edges of the hover: the SI local-field window (an independent
    path: the field from the scaled base at the scaled equilibrium, Eq. 8 solved here by
    brentq) exists 0.01 K inside each margin and not 0.01 K outside it. The Levitron with
    the right curvature survives 3 K of warming (the old 1.12 T/m^2 example fell at 0.6 K)."""
    from dataclasses import replace as dc_replace

    from scipy.optimize import brentq

    from hovertop.design import scaled_base

    design = quick("levitron_simon.toml")
    doc = analyse(design).as_json()
    margin = doc["temperature_margin_K"]
    assert 2.0 < margin["warmer"] < 5.0
    assert margin["cooler"] > margin["warmer"]
    assert doc["verdict"] == "hovers"

    def has_window(kelvin: float) -> bool:
        factor = 1 + design.base_coefficient_per_K * kelvin
        base = scaled_base(design.base, factor)
        top = dc_replace(
            design.top,
            moment_Am2=design.top.moment_Am2 * (1 + design.top_coefficient_per_K * kelvin),
        )
        weight = top.mass_kg * 9.80665

        def balance(z: float) -> float:
            return -float(base.axial_derivatives_si([z], 1)[1, 0]) * top.moment_Am2 - weight

        try:  # the stable equilibrium lies above the lift's maximum (about 27 mm here)
            z = brentq(balance, 0.027, 0.045)
        except ValueError:
            return False
        B, dB, d2B = base.axial_derivatives_si([z], 2)[:, 0]
        try:
            return bool(local_field_report(LocalFieldTop.from_top(top, B, dB, d2B)).windows_rad_s)
        except (InvalidParameterError, NoEquilibriumError, ValueError):
            return False

    for sign, key in ((1.0, "warmer"), (-1.0, "cooler")):
        assert has_window(sign * (margin[key] - 0.01))
        assert not has_window(sign * (margin[key] + 0.01))


def test_too_few_washers_is_said_in_grams(tmp_path):
    """A top far below its mass window: the advice is grams of ballast (window middle minus
    the top's mass), not a count of 50 washers; the JSON keeps washers and adds ballast_g."""
    path = tmp_path / "light.toml"
    path.write_text(
        TWO_MAGNETS.replace("mass_g = 33.2", "mass_g = 20.0") + "[washers]\nmass_g = 0.25\n"
    )
    doc = analyse(load_design(path)).as_json()
    lo, hi = doc["mass_window_g"]
    assert doc["ballast_g"] == pytest.approx(0.5 * (lo + hi) - 20.0, rel=EXACT)
    assert doc["washers"]["ballast_g"] == doc["ballast_g"]
    assert doc["washers"]["change"] > 12
    assert doc["washers"]["advice"] == f"add {doc['ballast_g']:.3g} g of ballast"
    assert doc["verdict"] == "does not hover"
    assert "g of ballast" in doc["headline"]


def test_coil_base_has_no_ferrite_temperature_default():
    """A base of coils gets coefficient 0 unless the file says otherwise, and says so; the
    lift then changes only with the top's magnet (-0.2 %/K)."""
    design = quick("paper_loop_10cm.toml")
    assert design.base_coefficient_per_K == 0.0
    assert "coils" in design.coefficient_notes["base"]
    temp = analyse(design).as_json()["temperature"]
    assert temp["lift_percent_per_K"] == pytest.approx(-0.2, rel=EXACT)


def test_internal_messages_are_translated():
    """An internal argument name (points_m[:, 2]) never reaches a report."""
    from hovertop.design import _plain

    text = _plain(
        "no stable hover: points_m[:, 2] must lie in the profile's interval [0.035, 0.075] "
        "(units of m); got 0.03370505956198854."
    )
    assert "points_m" not in text
    assert "33.71 mm" in text
    assert "35 to 75 mm" in text


def test_text_report_leads_with_the_verdict_and_the_finite_magnet():
    """The verdict is the report's second line; a finite_magnet result comes before the
    point-dipole figures, with its ballast in grams."""
    from hovertop.cli import _design_lines
    from hovertop.design import _verdict

    doc = analyse(quick("paper_loop_10cm.toml")).as_json()
    doc["finite_magnet"] = {
        "hover_height_m": 0.0281,
        "spin_window_rad_s": [],
        "mass_window_g": [19.0, 19.8],
        "ballast_g": -0.6,
    }
    doc["verdict"], doc["headline"] = _verdict(doc)
    lines = _design_lines(doc)
    assert lines[1].startswith("  verdict: does not hover")
    finite = next(i for i, line in enumerate(lines) if line.startswith("  finite top magnet"))
    # the point-dipole block comes after it, nested under its own header
    header = next(i for i, line in enumerate(lines) if line.startswith("  point dipole"))
    height = next(i for i, line in enumerate(lines) if line.startswith("    hover height"))
    assert finite < header < height
    assert "28.1 mm" in lines[finite]
    assert "remove 0.6 g of ballast" in lines[finite]


def test_superposition_and_tilted_in_paper_units():
    """Superposition.in_paper_units is the sum of its members' views (Maxwell's equations are
    linear; the same Scales factors, so equal to rounding, 1e-12); a tilted SI source has one
    too; a sum of dimensionless sources is already in the paper's units and says so."""
    from hovertop.fields.composite import Superposition, Tilted
    from hovertop.fields.loop import CurrentLoop
    from hovertop.fields.magnets import CircularCoil, CylinderMagnet
    from hovertop.units import Scales

    a = CylinderMagnet(radius_m=0.05, thickness_m=0.01, polarization_T=-0.38, z_center_m=-0.005)
    b = CircularCoil(radius_m=0.03, current_A=-300.0, z_m=-0.02)
    s = Scales(length_m=0.05, field_T=0.01, moment_Am2=0.65)
    pts = np.array([[0.1, -0.2, 0.6], [0.0, 0.0, 0.4], [0.3, 0.1, 1.1]])
    total = Superposition((a, b)).in_paper_units(s)
    np.testing.assert_allclose(
        total.field(pts),
        a.in_paper_units(s).field(pts) + b.in_paper_units(s).field(pts),
        rtol=1e-12,
    )
    on_axis = total.axial_field(0.5).H
    parts = a.in_paper_units(s).axial_field(0.5).H + b.in_paper_units(s).axial_field(0.5).H
    assert on_axis == pytest.approx(parts, rel=1e-12)
    tilted = Tilted.by_angle(a, 0.0).in_paper_units(s)
    np.testing.assert_allclose(tilted.field(pts), a.in_paper_units(s).field(pts), rtol=1e-12)
    with pytest.raises(InvalidParameterError, match="in_paper_units needs SI sources"):
        Superposition((CurrentLoop(), CurrentLoop())).in_paper_units(s)


# ----------------------------------------------------------------- found by a new-user review


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "design.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_cancelling_magnets_get_one_line_not_a_zero_division(tmp_path, capsys):
    """Two coaxial coils with opposite currents cancel exactly (Biot-Savart is linear): the
    base lifts nothing, which is a physics failure (exit 1) explained in one line."""
    coil = 'type = "coil"\nradius_m = 0.05\nz_m = 0.0\n'
    text = (
        f"[[base.magnet]]\n{coil}current_A = -1408.83\n"
        f"[[base.magnet]]\n{coil}current_A = 1408.83\n"
        '[top]\nshape = "disk"\nradius_m = 0.0125\nmass_g = 20.0\nmoment_Am2 = 0.65\n'
        "[analysis]\ntilt = false\n"
    )
    code = main(["design", str(_write(tmp_path, text)), "--json"])
    out = capsys.readouterr()
    assert code == 1
    doc = json.loads(out.out)
    assert "cancel" in doc["error"]["message"]
    assert "ZeroDivision" not in out.err
    assert len(out.err.strip().splitlines()) <= 2  # a progress line and the error line


def test_a_mirrored_measured_field_gives_the_same_report(tmp_path):
    """B -> -B everywhere (with the top's moment following it) is a symmetry of Eqs. 3-4, so
    Simon's field entered with the opposite overall sign must give the same hover, windows
    and temperature margins (it was once refused, then once given the coil's zero
    temperature default, doubling the margins)."""
    base = load_design(EXAMPLES / "levitron_simon.toml")
    text = (
        "[base.measured]\nfield_T = -0.0136\ngradient_T_per_m = 0.322\nK_T_per_m2 = -1.12\n"
        '[top]\npreset = "levitron-simon"\n[analysis]\ntilt = false\n'
    )
    flipped = analyse(load_design(_write(tmp_path, text))).as_json()
    same = analyse(dataclasses.replace(base, tilt=False)).as_json()
    assert flipped["hover_height_m"] == pytest.approx(same["hover_height_m"], rel=1e-9)
    np.testing.assert_allclose(flipped["spin_window_rad_s"], same["spin_window_rad_s"], rtol=1e-9)
    for side in ("warmer", "cooler"):  # bisected to 5 mK
        assert flipped["temperature_margin_K"][side] == pytest.approx(
            same["temperature_margin_K"][side], abs=0.01
        )


def test_tilt_requested_without_a_window_says_so(tmp_path):
    """A top too light for any stable spin has no mass window to close: the report says so
    instead of dropping the tilt section."""
    text = (
        "[base.measured]\nfield_T = 0.0136\ngradient_T_per_m = -0.322\nK_T_per_m2 = 1.12\n"
        "[top]\nmass_g = 18.0\nmoment_Am2 = 0.65\nI1_kgm2 = 1.32e-6\nI3_kgm2 = 2.2e-6\n"
        "[analysis]\ntilt = true\n"
    )
    doc = analyse(load_design(_write(tmp_path, text))).as_json()
    if doc["spin_window_rad_s"]:
        pytest.skip("this top has a window; the case needs one without")
    assert doc["tilt"]["status"] == "no_window"
    assert doc["tilt"]["closing_tilt_deg"] is None


def test_design_region_has_no_spurious_maximum_at_the_vertical_limit():
    """At the vertical-stability limit (B'' = 0) Eq. (17)'s maximum degenerates (it once
    plotted a 1e25 rpm spike); the plotted Omega_max stays within the windows' scale."""
    from hovertop.design import region_si

    report = analyse(quick("ferrite_ring.toml"))
    region = region_si(report)
    upper = region["windows_rpm"][..., 1]
    top = np.nanmax(upper)
    assert np.nanmax(region["max_rpm"]) < 1.5 * top


def test_too_heavy_for_the_point_dipole_but_not_for_the_finite_magnet():
    """A ferrite top made 4.1 g heavier is beyond the point dipole's largest lift (37.6 g)
    but within the finite magnet's (its heaviest stable mass, the upper edge of the finite
    mass window, 41.67 g): the refusal must say so, with the finite magnet's lift."""
    import re

    design = quick("ferrite_ring.toml")
    upper_g = analyse(design).as_json()["finite_magnet"]["mass_window_g"][1]
    heavy = dataclasses.replace(design, top=design.top.with_extra_mass(0.0041))
    with pytest.raises(NoEquilibriumError) as info:
        analyse(heavy)
    message = str(info.value)
    assert "finite top magnet" in message
    assert "\n" not in message
    lifted = float(re.search(r"lifts up to ([0-9.]+) g", message).group(1))
    # the largest lift is the mass at the top of the finite trap: 4 printed digits
    assert lifted == pytest.approx(upper_g, abs=0.01)


def test_friction_growth_time_matches_the_damped_secular_equation():
    # design's friction_growth_time_s comes from the linearised full model with the air's
    # translational and tilt drag; a second formulation is Eq. (16) with the same drag
    # (stability.damped_mode_growth_rates), solved on the axis from H, H', H''. The full model
    # and the secular equation agree to ~1e-7 (tests/test_eom.py); 1e-4 leaves room for the
    # finite-difference Jacobian at the tiny air drag rates (~1e-4 1/s).
    from hovertop.design import hover_analysis
    from hovertop.stability import damped_mode_growth_rates
    from hovertop.units import rpm_to_rad_per_s

    design = quick("paper_loop_10cm.toml")
    report = analyse(design)
    doc = report.as_json()
    growth_time = doc["friction_growth_time_s"]
    air = doc["air"]
    hover = hover_analysis(design, design.base, design.top)
    w0 = hover["scales"].omega0
    field = hover["source"].axial_field(hover["height"])
    spin = rpm_to_rad_per_s(doc["launch_spin_rpm"]) / w0
    rates = damped_mode_growth_rates(
        hover["top"],
        field,
        spin,
        translational=air["damping_paper_units"]["translational"],
        tilt=air["damping_paper_units"]["tilt"],
    )
    assert max(rates) > 0  # GST Sec. 4: with friction the hover is unstable
    assert growth_time == pytest.approx(1.0 / (max(rates) * w0), rel=1e-4)
    assert growth_time > doc["hover_time_s"]  # air drag: the spin falls out long before


@pytest.mark.parametrize("example", ["levitron_simon", "paper_loop_10cm", "ferrite_ring"])
def test_studies_in_worker_processes_change_no_number(example: str, another_thread) -> None:
    """With a second core free, the launch, temperature, finite-magnet and tilt studies run
    in forked workers (hovertop.forked) while the main process does the rest; the report is
    the same to the bit and in the same key order as one process computes it (here: a fresh
    Python, which forks, against this process with a thread alive, which does not). Levitron
    has the tilt study, the scaled paper loop the launch and temperature ones, the ferrite
    ring the finite magnet."""
    import multiprocessing
    import subprocess
    import sys

    from hovertop.forked import usable_cpus

    if "fork" not in multiprocessing.get_all_start_methods() or usable_cpus() < 2:
        pytest.skip("no fork, or one CPU: nothing is forked")
    path = EXAMPLES / f"{example}.toml"
    code = (
        "import json, sys\n"
        "from hovertop.design import analyse, load_design\n"
        "said = []\n"
        f"report = analyse(load_design({str(path)!r}), progress=said.append)\n"
        "print(json.dumps([said, report.doc], default=repr))\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=False
    )
    assert done.returncode == 0, done.stderr
    said_there, doc_there = json.loads(done.stdout)
    assert any("in a worker process" in m for m in said_there), said_there
    said_here: list[str] = []
    doc_here = analyse(load_design(path), progress=said_here.append).doc
    assert not any("in a worker process" in m for m in said_here), said_here
    here = json.loads(json.dumps(doc_here, default=repr))
    assert list(doc_there) == list(here)  # key order: the report reads the same
    assert json.dumps(doc_there) == json.dumps(here)
