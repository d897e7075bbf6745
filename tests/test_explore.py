"""The numbers behind `hovertop explore`, the animations, and their command-line edges.

Checked against the paper's printed values (spin window at h = 0.55 R, mass window, h_c1 =
sqrt(2/5) R), against scaling laws of the point-dipole force balance m g = mu B'(h) (which the
design view's knobs must obey exactly), and against the closed-form loop field (Eq. 18) for
the equivalent loop a design's flight uses. The browser itself is driven in
tests/test_explore_browser.py.
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import numpy as np
import pytest

from hovertop.animation import FlightView, animation_html, check_animation_path, write_animation
from hovertop.cli import main
from hovertop.design import Design, load_design
from hovertop.errors import InvalidParameterError
from hovertop.explore import (
    DesignKnobs,
    _equivalent_loop,
    design_exact,
    design_view,
    fly,
    paper_exact,
    paper_view,
    tuned_design,
)
from hovertop.fields.loop import CurrentLoop
from hovertop.top import Top

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_paper_view_at_fig2_height_is_the_papers_window() -> None:
    v = paper_view(0.55, 0.25, 12.0)
    ((lower, upper),) = v.windows
    # the paper prints 7.1 and 19.3: half of the last quoted digit (as tests/test_paper.py)
    assert abs(lower - 7.1) <= 0.05
    assert abs(upper - 19.3) <= 0.05
    assert v.stable  # 12 lies inside the window
    assert sorted(v.labels) == sorted(
        ["fast precession", "slow precession", "vibrational", "vibrational"]
    )
    # Eq. (17): every mode frequency at the cursor lies on the drawn curve Omega_s(omega)
    from hovertop.stability import secular_coefficients, spin_of_frequency

    top = Top.disk(mass=v.mass, radius=0.25)
    field = CurrentLoop().axial_field(0.55)
    back = spin_of_frequency(secular_coefficients(top, field), np.real(v.frequencies))
    np.testing.assert_allclose(back, 12.0, rtol=1e-9)  # roots polished to ~1e-12


def test_paper_exact_edges_are_the_papers() -> None:
    exact = paper_exact(0.25)
    assert exact["h_min"] == pytest.approx(0.5, abs=1e-12)  # H'' = 0 at R/2 (Eq. 18)
    assert exact["h_c1"] == pytest.approx(math.sqrt(2 / 5), abs=1e-9)  # closed form, Sec. 3
    # the paper prints 0.803 <= m <= 0.859 m0: half of the last digit
    assert abs(float(exact["mass_min"] or 0) - 0.803) <= 0.0005
    assert abs(float(exact["mass_max"] or 0) - 0.859) <= 0.0005
    # the live (grid) window differs from the exact one by at most one grid cell's change of
    # the lift m(h) = mu H'(h) (Eq. 8)
    v = paper_view(0.55, 0.25, 12.0)
    cell = float(np.nanmax(np.abs(np.diff(v.region["masses"]))))
    assert v.grid_mass_window is not None
    assert abs(v.grid_mass_window[0] - float(exact["mass_min"] or 0)) <= cell
    assert abs(v.grid_mass_window[1] - float(exact["mass_max"] or 0)) <= cell


def test_paper_view_rejects_values_off_the_sliders() -> None:
    with pytest.raises(InvalidParameterError, match="height"):
        paper_view(0.3)
    with pytest.raises(InvalidParameterError, match="spin"):
        paper_view(0.55, 0.25, -1.0)


@pytest.fixture(scope="module")
def ring() -> Design:
    return load_design(EXAMPLES / "ferrite_ring.toml")


def test_design_knobs_obey_the_force_balance_scaling(ring: Design) -> None:
    """m g = mu B'(h): the hover height depends on the field and the mass only through B'/m."""
    design = ring
    base = design_view(design)
    mass_g = base.top_mass_g
    # the equilibrium root is found to ~1e-12 R; 1e-9 relative leaves room for the brackets
    tol = 1e-9
    # magnetisation x f  <=>  mass / f (ballast on the axis adds no inertia: the height is
    # the force balance alone)
    f = 1.03
    stronger = design_view(design, DesignKnobs(magnetisation_factor=f))
    lighter = design_view(design, DesignKnobs(ballast_g=mass_g * (1 / f - 1)))
    assert stronger.hover_height_mm == pytest.approx(lighter.hover_height_mm, rel=tol)
    assert stronger.hover_height_mm > base.hover_height_mm  # a stronger field lifts higher
    # temperature dT  <=>  base magnetisation x (1 + c_b dT)(1 + c_t dT) (the lift is mu B')
    d = design
    dT = 5.0
    warm = design_view(d, DesignKnobs(temperature_K=dT))
    factor = (1 + d.base_coefficient_per_K * dT) * (1 + d.top_coefficient_per_K * dT)
    same = design_view(d, DesignKnobs(magnetisation_factor=factor))
    assert warm.hover_height_mm == pytest.approx(same.hover_height_mm, rel=tol)
    # every length of a magnet base x s: B(s r) keeps its value, B' falls as 1/s, so the top
    # of mass m / s hovers s times higher
    s = 1.1
    big = design_view(d, DesignKnobs(size_factor=s, ballast_g=mass_g * (1 / s - 1)))
    assert big.hover_height_mm == pytest.approx(s * base.hover_height_mm, rel=tol)


def test_design_exact_mass_window_brackets_the_grid(ring: Design) -> None:
    v = design_view(ring)
    exact = design_exact(v)["mass_window_g"]
    assert exact is not None
    assert v.grid_mass_window_g is not None
    cell = float(np.nanmax(np.abs(np.diff(v.region["mass_g"]))))  # one grid cell of m(h)
    assert abs(v.grid_mass_window_g[0] - exact[0]) <= cell
    assert abs(v.grid_mass_window_g[1] - exact[1]) <= cell
    assert exact[0] < v.top_mass_g < exact[1] or v.spin_windows_rpm == ()


def test_tuned_design_errors_name_the_knob(ring: Design) -> None:
    with pytest.raises(InvalidParameterError, match="temperature_K"):
        tuned_design(ring, DesignKnobs(temperature_K=1000.0))
    with pytest.raises(InvalidParameterError, match="size_factor"):
        tuned_design(ring, DesignKnobs(size_factor=0.0))


def test_equivalent_loop_has_the_bases_field_at_the_hover(ring: Design) -> None:
    """The design's flight flies over the loop with the same H, H', H'' (Eq. 18 closed form)."""
    v = design_view(ring)
    source, h = v.hover["source"], v.hover["height"]
    loop, h_loop = _equivalent_loop(source, h)
    want, got = source.axial_field(h), loop.axial_field(h_loop)
    for a, b in ((want.H, got.H), (want.dH, got.dH), (want.d2H, got.d2H)):
        assert b == pytest.approx(a, rel=1e-10)  # three equations solved in closed form


def test_fly_on_the_fast_path_completes_inside_the_window() -> None:
    loop = CurrentLoop()
    from hovertop.equilibrium import equilibrium_mass

    top = Top.disk(mass=equilibrium_mass(loop, 0.55), radius=0.25)
    traj, ring_radius, note = fly(loop, top, 0.55, 12.0)
    assert traj.status == "completed"
    assert ring_radius == 1.0
    assert note == ""
    # the splitting is symplectic: the energy is held to ~1e-10 (tests/test_fastpath.py)
    assert traj.energy_drift < 1e-8


def test_fly_over_a_ring_magnet_flies_the_ring_itself(ring: Design) -> None:
    """The fast path takes every axisymmetric base, so the design view's flight is over the
    ferrite ring itself, not over the loop with its B, B', B'' at the hover: the energy of
    the flight, computed with the ring's own field (hovertop.dynamics.energy, the reference
    formulation), holds to the splitting's ~1e-12; flown over the matched loop and measured
    in the ring's field it would wander by ~1e-7 (the fields differ at third order in the
    0.01 R kick), so 1e-9 tells the two apart with room on both sides."""
    from hovertop.dynamics import System, energy
    from hovertop.units import Quantity

    hover = design_view(ring).hover
    lo, hi = hover["windows_rad_s"][0]
    spin = 0.5 * (lo + hi) / hover["scales"].factor(Quantity.FREQUENCY)
    traj, ring_radius, note = fly(hover["source"], hover["top"], hover["height"], spin)
    assert (traj.status, note, ring_radius) == ("completed", "", 1.0)  # R = the base's size
    real = System(hover["source"], hover["top"])
    e = np.array([energy(y, real) for y in traj.y[::20]])
    assert np.ptp(e) / abs(e[0]) < 1e-9


def _view(k: int = 50) -> FlightView:
    t = np.linspace(0.0, 10.0, k)
    pos = np.c_[0.01 * np.cos(t), 0.01 * np.sin(t), 0.55 + 0.001 * np.sin(3 * t)]
    axis = np.c_[0.01 * np.cos(t), 0.01 * np.sin(t), np.ones(k)]
    return FlightView(t, pos, axis / np.linalg.norm(axis, axis=1, keepdims=True), 0.25)


def test_flight_view_tilt_and_offset_are_the_geometry() -> None:
    v = _view()
    np.testing.assert_allclose(v.offset, 0.01, rtol=1e-12)
    np.testing.assert_allclose(v.tilt_deg, np.degrees(np.arctan(0.01)), rtol=1e-9)
    with pytest.raises(InvalidParameterError, match="shape"):
        FlightView(v.t, v.position[:-1], v.axis, 0.25)
    with pytest.raises(InvalidParameterError, match="top_radius"):
        FlightView(v.t, v.position, v.axis, 0.0)


def test_animation_html_is_offline_with_frames_and_controls() -> None:
    html = animation_html(_view(), frames=20, magnify=5.0)
    # plotly.js is inlined (the browser test also blocks and records every network request)
    assert "<script src=" not in html
    assert len(html) > 1_000_000
    assert html.count('"name":"') >= 20  # one named frame per step
    for control in ("▶ play", "❚❚ pause", "×2", "×½", "hovertop-flight", "drawn ×5"):
        assert json.dumps(control)[1:-1] in html  # in plotly's JSON, non-ASCII is escaped


def test_gif_has_the_frames(tmp_path: Path) -> None:
    from PIL import Image

    out = write_animation(_view(), tmp_path / "f.gif", frames=3)
    with Image.open(out) as im:
        assert im.n_frames == 3


def test_mp4_needs_ffmpeg(tmp_path: Path) -> None:
    from matplotlib import animation

    if animation.writers.is_available("ffmpeg"):
        out = write_animation(_view(), tmp_path / "f.mp4", frames=3)
        assert out.stat().st_size > 0
    else:
        with pytest.raises(InvalidParameterError, match="ffmpeg"):
            check_animation_path(tmp_path / "f.mp4")


def test_cli_animate_bad_suffix_is_one_line_before_flying(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    args = ["simulate", "--height", "0.55", "--top-radius", "0.25", "--spin", "12"]
    assert main([*args, "--animate", str(tmp_path / "f.avi")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "--animate" in err[0]
    assert ".html, .gif, .mp4" in err[0]
    assert main([*args, "--animate", str(tmp_path / "no" / "f.html")]) == 2
    assert "existing folder" in capsys.readouterr().err


def test_cli_explore_bad_port_and_missing_design(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["explore", "--port", "70000", "--no-browser"]) == 2
    assert "--port" in capsys.readouterr().err
    status = main(["explore", str(tmp_path / "missing.toml"), "--no-browser", "--port", "0"])
    assert status != 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "missing.toml" in err[0]


def test_design_tab_unchanged_by_replace(ring: Design) -> None:
    """Knobs at their defaults leave the design as it is (dataclasses.replace round trip)."""
    same = tuned_design(ring, DesignKnobs())
    assert dataclasses.replace(same, top=ring.top) == ring


@pytest.mark.parametrize("name", ["ferrite_ring", "levitron_simon", "hall_probe_profile"])
def test_quick_hover_is_the_design_reports_hover(name: str) -> None:
    """The explorer's vectorised force balance finds the design report's (brentq) hover."""
    from hovertop.design import hover_analysis
    from hovertop.explore import _quick_hover

    design = load_design(EXAMPLES / f"{name}.toml")
    ref = hover_analysis(design, design.base, design.top)
    got = _quick_hover(design)
    # both refine the same bracket of Eq. (8) to 1e-14 R; heights are ~1 R
    assert got["height"] == pytest.approx(ref["height"], rel=1e-12, abs=0.0)
    assert len(got["windows_rad_s"]) == len(ref["windows_rad_s"])
    for (lo, hi), (rlo, rhi) in zip(got["windows_rad_s"], ref["windows_rad_s"], strict=True):
        # the window edges are smooth in h: 1e-12 in h gives ~1e-11 in the edges
        assert lo == pytest.approx(rlo, rel=1e-10)
        assert hi == pytest.approx(rhi, rel=1e-10)


def test_the_pages_callbacks_follow_the_sliders(ring: Design) -> None:
    """The Bokeh document in-process: a slider change reruns the API and updates the readout."""
    import re
    from concurrent.futures import ThreadPoolExecutor

    from bokeh.document import Document

    from hovertop.explore import make_document

    doc = Document()
    with ThreadPoolExecutor(max_workers=1) as pool:
        make_document(ring, Path("."), pool)(doc)
        height = doc.get_model_by_name("height")
        height.value = 0.6
        text = doc.get_model_by_name("readout").text
        lower = float(re.search(r"data-lower='([^']+)'", text).group(1))  # type: ignore[union-attr]
        assert lower == paper_view(0.6, 0.25, 12.0).windows[0][0]  # the same call: to the bit
        mag = doc.get_model_by_name("d-mag")
        mag.value = 1.03
        text = doc.get_model_by_name("d-readout").text
        mm = float(re.search(r"data-mm='([^']+)'", text).group(1))  # type: ignore[union-attr]
        want = design_view(ring, DesignKnobs(magnetisation_factor=1.03)).hover_height_mm
        assert mm == want
        mag.value = 0.5  # far too weak: the page says so instead of failing
        assert "does not hover" in doc.get_model_by_name("d-readout").text
