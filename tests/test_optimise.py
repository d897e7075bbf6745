"""hovertop optimise (issue 11): a small study against the paper's 0.66 R/a law, determinism,
resumption, outputs and bad input."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from hovertop.cli import main
from hovertop.design import load_design
from hovertop.equilibrium import equilibrium_mass
from hovertop.errors import InvalidParameterError
from hovertop.fields.loop import CurrentLoop
from hovertop.optimise import load_study, run_study, to_toml
from hovertop.stability import spin_windows
from hovertop.top import Top

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
PAPER_STUDY = EXAMPLES / "optimise_paper_loop.toml"
R_LOOP_M = 0.05  # the loop radius of examples/optimise_paper_loop.toml


@pytest.fixture(scope="module")
def paper_result():  # type: ignore[no-untyped-def]
    study = replace(load_study(PAPER_STUDY), confirm=1)
    return run_study(study, trials=16, workers=1)


def test_pareto_front_is_the_paper_trade_off(paper_result) -> None:  # type: ignore[no-untyped-def]
    """Along the front a larger top launches lower but has a narrower ratio Omega_max/Omega_min,
    and ratio * a / R stays near the paper's 0.66 (Sec. 4)."""
    front = paper_result.pareto
    assert len(front) >= 8  # every distinct radius is non-dominated (a strict trade-off)
    a = np.array([p["parameters"]["top.radius_m"] for p in front])
    ratio = np.array([p["spin_window_ratio"] for p in front])
    lower = np.array([p["spin_window_lower_rpm"] for p in front])
    order = np.argsort(a)
    assert np.all(np.diff(ratio[order]) < 0)
    assert np.all(np.diff(lower[order]) < 0)
    coefficient = ratio * a / R_LOOP_M
    # the paper states the law to two digits ("~ 0.66"); over a = 0.05-0.4 R at h = 0.55 R the
    # exact windows give 0.665-0.71 (a larger top widens it a little), so +-0.06 pointwise
    assert np.all(np.abs(coefficient - 0.66) < 0.06)
    # least-squares fit of ratio = C R / a over the front: within 0.02 of 0.66 (two quoted
    # digits, and the 0.009 by which h = 0.55 R lies above the height where C = 0.66)
    fit = np.sum(ratio * R_LOOP_M / a) / np.sum((R_LOOP_M / a) ** 2)
    assert fit == pytest.approx(0.66, abs=0.02)


def test_front_matches_the_window_code_and_the_paper(paper_result) -> None:  # type: ignore[no-untyped-def]
    """Independent of the optimiser: the disk top of each front radius above the paper's loop
    (units g = R = 1) with the mass that hovers at 0.55 R, through stability.spin_windows."""
    loop = CurrentLoop()
    h = 0.55
    m = equilibrium_mass(loop, h)
    for p in paper_result.pareto:
        a = p["parameters"]["top.radius_m"] / R_LOOP_M
        w = spin_windows(Top.disk(mass=m, radius=a, moment=1.0), loop.axial_field(h))[0]
        # same physics through another path (SI file -> scales -> paper units): rounding only
        assert p["spin_window_ratio"] == pytest.approx(w.upper / w.lower, rel=1e-6)
    # the baseline is the paper's top (a = 0.25 R): its published window 7.1 < Omega < 19.3
    # (half a unit in the last digit each: 7.05-7.15 and 19.25-19.35) bounds the ratio
    base = paper_result.baseline["spin_window_ratio"]
    assert 19.25 / 7.15 <= base <= 19.35 / 7.05


def test_small_top_limit_of_the_law() -> None:
    """The 0.66 R/a law is the small-top limit near h = 0.55 R (window code, paper units)."""
    loop = CurrentLoop()
    m = equilibrium_mass(loop, 0.55)
    a = 0.02
    w = spin_windows(Top.disk(mass=m, radius=a, moment=1.0), loop.axial_field(0.55))[0]
    # two quoted digits: half a unit (0.005) plus the 0.0045 by which h = 0.55 R exceeds it
    assert w.upper / w.lower * a == pytest.approx(0.66, abs=0.01)


def test_full_model_confirms_the_on_axis_window(paper_result) -> None:  # type: ignore[no-untyped-def]
    """The six-degree-of-freedom linearisation (numerical Jacobian in the loop's 3-D field)
    reproduces the secular equation's window (Eq. 17) at the best and baseline designs."""
    for entry in (paper_result.best, paper_result.baseline):
        full = entry["full_model"]["spin_window_rpm"][0]
        axis = entry["spin_window_rpm"][0]
        # bisection rtol 1e-6 and finite-difference Jacobian noise: 1e-5 relative
        assert full == pytest.approx(axis, rel=1e-5)


def test_seeded_study_is_deterministic() -> None:
    study = load_study(PAPER_STUDY)
    runs = [
        run_study(study, trials=10, workers=1, confirm=False, sensitivity=False) for _ in range(2)
    ]
    two = run_study(study, trials=10, workers=2, confirm=False, sensitivity=False)
    params = [[h["parameters"] for h in r.history] for r in (*runs, two)]
    assert params[0] == params[1] == params[2]
    other = run_study(study, trials=10, seed=7, confirm=False, sensitivity=False)
    assert [h["parameters"] for h in other.history] != params[0]


def test_resumes_from_its_storage(tmp_path: Path) -> None:
    study = load_study(PAPER_STUDY)
    first = run_study(study, trials=8, out_dir=tmp_path, confirm=False, sensitivity=False)
    again = run_study(study, trials=12, out_dir=tmp_path, confirm=False, sensitivity=False)
    assert first.trials_complete == 8
    assert again.trials_complete == 12
    assert [h["parameters"] for h in again.history[:8]] == [h["parameters"] for h in first.history]


def test_cli_writes_a_runnable_best_design(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    spec = tmp_path / "study.toml"  # the paper study without full-model confirmations (speed)
    spec.write_text(PAPER_STUDY.read_text().replace("confirm = 2", "confirm = 0"))
    status = main(["optimise", str(spec), "--trials", "8", "--out", str(out), "--json"])
    assert status == 0
    doc = json.loads(capsys.readouterr().out)
    for key in ("pareto", "best", "baseline", "sensitivity"):
        assert key in doc
    assert "spin_window_ratio" in doc["best"]
    assert "spin_window_ratio" in doc["baseline"]
    assert set(doc["files"]) >= {"pareto.png", "best_design.toml", "optimise.json", "pareto.csv"}
    design = load_design(out / "best_design.toml")  # ready to run: `hovertop design FILE`
    a = doc["best"]["parameters"]["top.radius_m"]
    assert design.top.I3_kgm2 == pytest.approx(0.5 * design.top.mass_kg * a * a, rel=1e-12)
    assert design.top.mass_kg * 1e3 == pytest.approx(doc["best"]["top_mass_g"], rel=1e-12)
    status = main(["optimise", str(spec), "--trials", "8", "--out", str(out)])  # resumes
    text = capsys.readouterr().out
    assert status == 0
    assert "spin_window_ratio [1]" in text
    assert "top.radius_m [m]" in text


def test_toml_round_trip() -> None:
    import tomllib

    doc = {
        "name": 'a "b"',
        "base": {"magnet": [{"type": "ring", "radius_m": 0.05}]},
        "top": {"part": [{"name": "x", "center_m": -0.1}], "name": "t"},
        "washers": {"mass_g": 0.25},
        "reference": {"spin_limits_rad_s": [1.0, 2.5]},
    }
    assert tomllib.loads(to_toml(doc, "header\nline")) == doc


def _spec(
    tmp_path: Path, optimise: str, top: str = "radius_m = { min = 0.01, max = 0.02 }"
) -> Path:
    text = PAPER_STUDY.read_text()
    head = text[: text.index("[top]")]
    path = tmp_path / "s.toml"
    path.write_text(
        head + f'[top]\nshape = "disk"\n{top}\nmass_g = 20.0\nmoment_Am2 = 0.65\n'
        f"[optimise]\n{optimise}\n"
    )
    return path


@pytest.mark.parametrize(
    ("optimise", "top", "match"),
    [
        ('objectives = ["speed"]', None, r"unknown objective 'speed'; valid: mass_tolerance"),
        ('objectives = ["spin_window_ratio"]\ntrails = 3', None, r"no key 'trails'"),
        (
            'objectives = ["spin_window_ratio"]',
            "radius_m = { min = 0.02, max = 0.01 }",
            r"top.radius_m must have min < max",
        ),
        ('objectives = ["spin_window_ratio"]', "radius_m = 0.01", r"the study varies nothing"),
        ('objectives = ["spin_window_ratio"]\nmass = "hover"', None, r"needs optimise.hover"),
    ],
)
def test_bad_input_is_one_clear_line(
    tmp_path: Path, optimise: str, top: str | None, match: str
) -> None:
    path = _spec(tmp_path, optimise, *(() if top is None else (top,)))
    with pytest.raises(InvalidParameterError, match=match):
        load_study(path)


def test_cli_bad_input_exit_status(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = _spec(tmp_path, 'objectives = ["speed"]')
    assert main(["optimise", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "unknown objective" in err[0]
    assert main(["optimise", str(PAPER_STUDY), "--trials", "0"]) == 2


def test_constraints_keep_the_front_feasible(tmp_path: Path) -> None:
    """A range of hover heights with a ceiling: no design above it reaches the front."""
    path = _spec(
        tmp_path,
        'objectives = ["spin_window_ratio"]\nmass = "hover"\n'
        "hover_height_m = { min = 0.026, max = 0.031 }\nmax_hover_height_m = 0.028\n"
        "trials = 12\nconfirm = 0",
        "radius_m = 0.0125",
    )
    result = run_study(load_study(path), sensitivity=False)
    assert result.pareto
    heights = [h["parameters"]["optimise.hover_height_m"] for h in result.history]
    assert max(heights) > 0.028  # the sampler did try beyond the ceiling
    for entry in result.pareto:
        # the hover height is the one asked (mass fixed by the hover), to the root's accuracy
        assert entry["hover_height_m"] <= 0.028 + 1e-9


def test_ferrite_study_baseline_is_the_example() -> None:
    """The shipped ferrite study's baseline (its `value`s, as built) is examples/ferrite_ring:
    the same top mass and the same mass tolerance as `hovertop design` reports for it."""
    from hovertop.design import hover_analysis, mass_window_near
    from hovertop.optimise import _task, evaluate_trial
    from hovertop.region import FixedInertia

    study = load_study(EXAMPLES / "optimise_ferrite_ring.toml")
    assert study.has_baseline
    task = replace(_task(study, {p.name: p.value for p in study.parameters}), mass="as_built")
    result = evaluate_trial(task)
    example = load_design(EXAMPLES / "ferrite_ring.toml")
    hover = hover_analysis(example, example.base, example.top)
    window = mass_window_near(hover["source"], FixedInertia(hover["top"]), hover["top"].mass)
    assert result["facts"]["top_mass_g"] == pytest.approx(example.top.mass_kg * 1e3, rel=1e-12)
    # the same file read two ways: equal to rounding
    assert result["values"]["mass_tolerance_percent"] == pytest.approx(
        window.tolerance_percent, rel=1e-9
    )


def test_trials_left_running_by_an_interrupt_are_evaluated(tmp_path: Path) -> None:
    """A run killed between ask() and tell() leaves RUNNING trials; the next run tells them."""
    import optuna

    study = load_study(PAPER_STUDY)
    stored = optuna.create_study(
        study_name=f"{study.name} (seed {study.seed})",
        storage=f"sqlite:///{tmp_path / 'study.db'}",
        directions=list(study.directions),
    )
    left = stored.ask({p.name: p.distribution() for p in study.parameters})
    result = run_study(study, trials=4, out_dir=tmp_path, confirm=False, sensitivity=False)
    assert result.trials_complete == 4
    assert result.history[0]["number"] == left.number
    assert result.history[0]["parameters"] == left.params


def test_hover_time_objective_is_the_design_hover_time() -> None:
    """The hover_time_s objective of the ferrite study's baseline equals the quasi-static hover
    time that hovertop.air's closed form t = (2 I3/k)(Omega_1^-1/2 - Omega_0^-1/2) gives for
    the example's top, computed here from the design report's own k, launch and fall spins."""
    from hovertop.design import hover_time_report
    from hovertop.optimise import _task, evaluate_trial
    from hovertop.units import rpm_to_rad_per_s

    study = replace(
        load_study(EXAMPLES / "optimise_ferrite_ring.toml"),
        objectives=("mass_tolerance_percent", "hover_time_s"),
        directions=("maximize", "maximize"),
    )
    task = replace(_task(study, {p.name: p.value for p in study.parameters}), mass="as_built")
    result = evaluate_trial(task)
    example = load_design(EXAMPLES / "ferrite_ring.toml")
    report = hover_time_report(example)
    k = report["spin_down_k_N_m_s1_5"]
    w0, w1 = rpm_to_rad_per_s(report["launch_spin_rpm"]), rpm_to_rad_per_s(report["fall_spin_rpm"])
    closed = 2.0 * example.top.I3_kgm2 / k * (w1**-0.5 - w0**-0.5)
    assert result["values"]["hover_time_s"] == pytest.approx(closed, rel=1e-9)
