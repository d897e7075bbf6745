"""Tests of :mod:`hovertop.sweep` and ``hovertop sweep`` (issue 9, sweeps at scale).

What each test checks against:

* **The issue's spec, as written** -- 4000 heights from 0.501 to 0.66 R with both ends exact and
  even spacing (numpy.linspace's definition); three of its points evaluated by the sweep's
  window function against :func:`hovertop.spin_windows` called directly, and the row at
  h = 0.55 R against the paper's Fig. 2 window 7.1 < Omega_s < 19.3 sqrt(g/R).
* **Kill and resume** -- a real ``hovertop sweep`` subprocess is SIGKILLed after some chunks are
  on disk; the rerun computes exactly the missing points (the count of points it computed plus
  the points in the surviving files equals the spec's size, and the surviving files are not
  rewritten: same inode and modification time); the dataset then has every point id once, the
  spec's heights, status "error" exactly below the paper's h_min = 0.5 R (Eq. 11), windows
  equal to :func:`hovertop.spin_windows` at several heights, the paper's window at 0.55 R, and
  no window above the paper's h_c3 = 0.658 R (Sec. 3: "hovering is not possible for h > h_c3").
* **Dask** -- a real ``distributed.LocalCluster`` on 127.0.0.1 (no dashboard), reached through
  ``scheduler=`` (the CLI's path); its rows equal the API's windows.
* **Samples** -- the Latin-hypercube property (each of the n equal strata of each parameter
  holds exactly one sample) and the ranges of uniform samples; the same seed gives the same
  points.
* **Bad specs** -- one line naming the key, the value and what is valid; ``hovertop sweep`` exits 2.
"""

from __future__ import annotations

import itertools
import json
import math
import os
import signal
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import pytest

from hovertop import CurrentLoop, Top, equilibrium_mass, spin_windows
from hovertop.cli import main
from hovertop.errors import InvalidParameterError
from hovertop.sweep import load_spec, parse_spec, read_results, run_sweep, window_point

ISSUE_SPEC = """\
[sweep]
command = "window"
[sweep.fixed]
top_radius = 0.25
[sweep.grid]
height = { start = 0.501, stop = 0.66, num = 4000 }
"""

#: The paper's Fig. 2 window at h = 0.55 R for the disk a = 0.25 R, quoted to one decimal:
#: half a unit of the last digit is the tolerance.
PAPER_WINDOW_055 = (7.1, 19.3)
PAPER_TOLERANCE = 0.05
#: Heights of the paper's Sec. 3 (units of R): vertical stability needs h > h_min (Eq. 11);
#: no stable spin above h_c3.
PAPER_H_MIN, PAPER_H_C3 = 0.5, 0.658


def api_window(height: float) -> tuple[float | None, float | None]:
    """The first spin window of the paper's disk top at ``height``, by the stability API."""
    loop = CurrentLoop()
    top = Top.disk(mass=equilibrium_mass(loop, height), radius=0.25)
    windows = spin_windows(top, loop.axial_field(height))
    if not windows:
        return None, None
    return windows[0].lower, windows[0].upper


def same(value: float | None, expected: float | None) -> bool:
    """Equal to rounding (1e-12 relative: the same code on the same inputs), or both null."""
    if expected is None:
        return value is None
    return value is not None and math.isclose(value, expected, rel_tol=1e-12)


def spec_file(tmp_path: Path, body: str, name: str = "spec.toml") -> Path:
    path = tmp_path / name
    path.write_text(body)
    return path


def test_issue_spec_as_written(tmp_path: Path) -> None:
    spec = load_spec(spec_file(tmp_path, ISSUE_SPEC))
    points = spec.points()
    assert spec.n_points == len(points) == 4000
    heights = [p["height"] for p in points]
    assert heights[0] == 0.501
    assert heights[-1] == 0.66
    step = (0.66 - 0.501) / 3999
    # even spacing, to rounding of numbers near 0.6 (a few ulp, 1e-15)
    assert all(abs(b - a - step) < 1e-14 for a, b in itertools.pairwise(heights))
    assert all(p["top_radius"] == 0.25 for p in points)
    for i in (0, 1234, 3999):
        row = window_point(dict(points[i]))
        low, high = api_window(heights[i])
        assert same(row["window_low"], low)
        assert same(row["window_high"], high)
    at_055 = window_point({"top_radius": 0.25, "height": 0.55})
    assert at_055["window_low"] == pytest.approx(PAPER_WINDOW_055[0], abs=PAPER_TOLERANCE)
    assert at_055["window_high"] == pytest.approx(PAPER_WINDOW_055[1], abs=PAPER_TOLERANCE)


def _run_cli(spec: Path, out: Path, log: Any) -> subprocess.Popen[bytes]:
    env = dict(os.environ)
    src = str(Path(__file__).resolve().parents[1] / "src")
    env["PYTHONPATH"] = src + os.pathsep + env.get("PYTHONPATH", "")
    cmd = [sys.executable, "-m", "hovertop", "sweep", str(spec), "--out", str(out)]
    cmd += ["--workers", "1", "--chunk-size", "4", "--quiet"]
    return subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=log)


def test_kill_and_resume(tmp_path: Path) -> None:
    num = 61  # heights 0.49 to 0.67 R in steps of 0.003 R: errors, one window, none
    spec = spec_file(
        tmp_path,
        "[sweep]\ncommand = 'window'\n[sweep.fixed]\ntop_radius = 0.25\n"
        f"[sweep.grid]\nheight = {{ start = 0.49, stop = 0.67, num = {num} }}\n",
    )
    out = tmp_path / "out"
    log = tmp_path / "stderr.txt"
    with log.open("wb") as fh, _run_cli(spec, out, fh) as proc:
        deadline = time.monotonic() + 60.0
        try:
            while len(list(out.glob("part-*.parquet"))) < 3:
                assert proc.poll() is None, log.read_text()
                assert time.monotonic() < deadline, "no chunk written within 60 s"
                time.sleep(0.01)
        finally:
            proc.send_signal(signal.SIGKILL)
            proc.wait()
    assert proc.returncode == -signal.SIGKILL
    survivors = {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in out.glob("part-*")}
    n_chunks = math.ceil(num / 4)
    assert 3 <= len(survivors) < n_chunks, "the sweep must be killed mid-run"
    n_survived = read_results(out).num_rows
    stale = out / ".part-000000999.parquet.tmp-12345"  # what a kill during a write leaves
    stale.write_bytes(b"half a file")

    result = run_sweep(spec, out, workers=1, chunk_size=7)  # another chunking: still no overlap
    assert result.n_done_before == n_survived
    assert result.n_computed == num - n_survived  # only what was missing
    assert result.complete
    for name, stamp in survivors.items():  # the first run's files are kept, not rewritten
        path = out / name
        assert (path.stat().st_ino, path.stat().st_mtime_ns) == stamp
    assert not stale.exists()
    assert not list(out.glob(".*tmp*"))

    rows = read_results(out).to_pylist()
    ids = [r["point_id"] for r in rows]
    assert ids == list(range(num))  # complete, each point once
    heights = [p["height"] for p in load_spec(spec).points()]
    assert [r["height"] for r in rows] == heights
    for r in rows:
        below = r["height"] <= PAPER_H_MIN
        assert (r["status"] == "error") == below, r
        if below:
            assert "--height" in r["error"]
            assert r["window_low"] is None
    for i in (5, 20, 35, 45, 52):  # 0.505, 0.55, 0.595, 0.625, 0.646 R
        low, high = api_window(heights[i])
        assert same(rows[i]["window_low"], low)
        assert same(rows[i]["window_high"], high)
    at_055 = min(rows, key=lambda r: abs(r["height"] - 0.55))
    assert abs(at_055["height"] - 0.55) < 1e-12
    assert at_055["window_low"] == pytest.approx(PAPER_WINDOW_055[0], abs=PAPER_TOLERANCE)
    assert at_055["window_high"] == pytest.approx(PAPER_WINDOW_055[1], abs=PAPER_TOLERANCE)
    # the paper's h_c3 is quoted to 1e-3 R: above h_c3 + 1e-3 R no spin is stable
    for r in rows:
        if r["height"] > PAPER_H_C3 + 1e-3:
            assert r["window_low"] is None
            assert r["window_high"] is None
            assert r["n_windows"] == 0

    again = run_sweep(spec, out, workers=1)  # a finished sweep computes nothing
    assert again.n_computed == 0
    assert again.n_done_before == num
    other = spec_file(tmp_path, spec.read_text().replace("0.67", "0.68"), "other.toml")
    with pytest.raises(InvalidParameterError, match="another spec"):
        run_sweep(other, out, workers=1)


def test_local_cluster(tmp_path: Path) -> None:
    distributed = pytest.importorskip("distributed")
    heights = [0.52, 0.55, 0.6, 0.64, 0.66]
    spec = parse_spec(
        {
            "sweep": {
                "command": "window",
                "fixed": {"top_radius": 0.25},
                "grid": {"height": {"values": heights}},
            }
        }
    )
    with distributed.LocalCluster(
        n_workers=1,
        threads_per_worker=2,
        processes=False,
        protocol="tcp",
        host="127.0.0.1",
        dashboard_address=None,  # no dashboard; its bare HTTP server on a free loopback port:
        scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},  # (8787 may be in use)
    ) as cluster:
        result = run_sweep(spec, tmp_path / "dask", scheduler=cluster.scheduler_address)
    assert result.complete
    assert result.n_errors == 0
    rows = read_results(tmp_path / "dask").to_pylist()
    assert [r["height"] for r in rows] == heights
    for r in rows:
        low, high = api_window(r["height"])
        assert same(r["window_low"], low)
        assert same(r["window_high"], high)
    # any concurrent.futures.Executor: threads (points run one at a time per process)
    with ThreadPoolExecutor(2) as pool:
        threaded = run_sweep(spec, tmp_path / "threads", executor=pool, chunk_size=2)
    assert threaded.complete
    by_threads = read_results(tmp_path / "threads").to_pylist()
    assert [r["window_low"] for r in by_threads] == [r["window_low"] for r in rows]


def test_latin_hypercube_and_random() -> None:
    n = 16
    ranges = {"height": {"start": 0.52, "stop": 0.62}, "spin": {"start": 5.0, "stop": 25.0}}
    lhs = parse_spec({"sweep": {"command": "window", "lhs": {"n": n, "seed": 3, **ranges}}})
    points = lhs.points()
    assert len(points) == n
    for name, r in ranges.items():
        a, b = r["start"], r["stop"]
        strata = sorted(int((p[name] - a) / (b - a) * n) for p in points)
        assert strata == list(range(n))  # one sample in each of the n strata
    assert (
        parse_spec({"sweep": {"command": "window", "lhs": {"n": n, "seed": 3, **ranges}}}).points()
        == points
    )  # the seed fixes the sample
    rnd = parse_spec({"sweep": {"command": "window", "random": {"n": 50, "seed": 1, **ranges}}})
    for p in rnd.points():
        assert 0.52 <= p["height"] <= 0.62
        assert 5.0 <= p["spin"] <= 25.0
    grid = parse_spec(
        {
            "sweep": {
                "command": "window",
                "grid": {"height": {"values": [0.55, 0.6]}},
                "random": {"n": 3, "seed": 1, "spin": {"start": 5.0, "stop": 25.0}},
            }
        }
    )
    assert grid.n_points == 6
    assert [p["height"] for p in grid.points()] == [0.55] * 3 + [0.6] * 3  # grid outer
    log = parse_spec(
        {
            "sweep": {
                "command": "window",
                "grid": {"I1": {"start": 1e-3, "stop": 1e-1, "num": 3, "log": True}},
            }
        }
    )
    assert [p["I1"] for p in log.points()] == pytest.approx([1e-3, 1e-2, 1e-1], rel=1e-12)


@pytest.mark.parametrize(
    ("sweep", "words"),
    [
        ({"command": "windw"}, ["sweep.command", "'windw'", "'window'"]),
        ({"command": "window", "grid": {"heigth": {"values": [0.5]}}}, ["heigth", "'height'"]),
        (
            {"command": "window", "grid": {"height": {"start": 0.5, "stop": 0.6, "num": 0}}},
            ["sweep.grid.height.num", ">= 1", "0"],
        ),
        ({"command": "window", "fixed": {"top_radius": 100}}, ["top_radius", "[0.0001, 10]"]),
        ({"command": "simulate", "fixed": {"method": "slow"}}, ["method", "'fast'", "'slow'"]),
        (
            {"command": "window", "fixed": {"height": 0.5}, "grid": {"height": {"values": [1]}}},
            ["height", "already given in sweep.fixed"],
        ),
        (
            {
                "command": "window",
                "random": {"n": 2, "spin": {"start": 1, "stop": 2}},
                "lhs": {"n": 2, "spin": {"start": 1, "stop": 2}},
            },
            ["random", "lhs", "not both"],
        ),
        ({"command": "window", "lhs": {"n": 4, "spin": {"start": 1}}}, ["sweep.lhs.spin", "stop"]),
        ({"command": "simulate", "fixed": {"out": "x"}}, ["out", "not a parameter"]),
    ],
)
def test_bad_specs(sweep: dict[str, Any], words: list[str]) -> None:
    with pytest.raises(InvalidParameterError) as info:
        parse_spec({"sweep": sweep})
    message = str(info.value)
    assert "\n" not in message
    for word in words:
        assert word in message


def test_cli_bad_spec_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    spec = spec_file(tmp_path, ISSUE_SPEC.replace("num = 4000", "num = -3"))
    status = main(["sweep", str(spec), "--out", str(tmp_path / "o"), "--json"])
    captured = capsys.readouterr()
    assert status == 2
    assert captured.err.count("\n") == 1
    assert "sweep.grid.height.num" in captured.err
    assert json.loads(captured.out)["error"]["kind"] == "invalid_input"


def test_cli_summary_and_design_parameters(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = spec_file(tmp_path, ISSUE_SPEC.replace("num = 4000", "num = 3"))
    argv = ["sweep", str(spec), "--out", str(tmp_path / "o"), "--workers", "1", "--json"]
    status = main([*argv, "--chunk-size", "1"])
    doc = json.loads(capsys.readouterr().out)
    assert status == 0
    assert doc["n_points"] == 3
    assert doc["n_computed"] == 3
    assert doc["complete"]
    # a damaged part file (a crash of the machine) is set aside and its point computed again
    part = sorted((tmp_path / "o").glob("part-*.parquet"))[0]
    part.write_bytes(b"not parquet")
    redo = run_sweep(spec, tmp_path / "o", workers=1)
    assert (redo.n_done_before, redo.n_computed) == (2, 1)
    assert [r["point_id"] for r in read_results(tmp_path / "o").to_pylist()] == [0, 1, 2]
    design = parse_spec(
        {"sweep": {"command": "design", "grid": {"file": {"values": ["a.toml", "b.toml"]}}}}
    )
    assert design.n_points == 2


EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "paper_loop_10cm.toml"


def test_design_keys_as_parameters() -> None:
    import tomllib

    from hovertop.sweep import _design_text

    # the changed file, read back by tomllib (an independent reader): the key set, the rest kept
    original = tomllib.loads(EXAMPLE.read_text())
    changed = tomllib.loads(_design_text(EXAMPLE, {"top.mass_g": 19.5, "base.magnet.0.z_m": 0.001}))
    assert changed["top"]["mass_g"] == 19.5
    assert changed["base"]["magnet"][0]["z_m"] == 0.001
    changed["top"]["mass_g"] = original["top"]["mass_g"]
    changed["base"]["magnet"][0]["z_m"] = original["base"]["magnet"][0]["z_m"]
    assert changed == original
    for key, words in [
        ("top.mass_gg", ["mass_gg", "'mass_g'"]),  # design's own reader names the nearest key
        ("tpo.mass_g", ["tpo.mass_g", "no table tpo"]),
        ("base.magnet.3.radius_m", ["base.magnet.3", "0 to 0"]),
    ]:
        with pytest.raises(InvalidParameterError) as info:
            parse_spec({"sweep": {"command": "design", "fixed": {"file": str(EXAMPLE), key: 1.0}}})
        assert all(w in str(info.value) for w in words), str(info.value)
    with pytest.raises(InvalidParameterError, match="needs file"):
        parse_spec({"sweep": {"command": "design", "fixed": {"top.mass_g": 1.0}}})


# not marked slow (9 s): the only end-to-end check of a design sweep, so it stays in the run
def test_design_sweep_over_top_mass(tmp_path: Path) -> None:
    spec = parse_spec(
        {
            "sweep": {
                "command": "design",
                "fixed": {"file": str(EXAMPLE)},
                "grid": {"top.mass_g": {"values": [19.5, 20.0]}},
            }
        }
    )
    result = run_sweep(spec, tmp_path / "d", workers=1)
    rows = read_results(tmp_path / "d").to_pylist()
    assert result.complete
    assert [r["top_mass_g"] for r in rows] == [19.5, 20.0]
    # the example's comment: a 20 g top hovers at h = 0.55 R = 27.5 mm of the R = 5 cm loop
    assert rows[1]["hover_height_m"] == pytest.approx(0.0275, rel=1e-3)


def test_simulate_sweep_row(tmp_path: Path) -> None:
    spec = parse_spec(
        {
            "sweep": {
                "command": "simulate",
                "fixed": {"top_radius": 0.25, "height": 0.55, "t_end": 4.0},
                "grid": {"spin": {"values": [12.0]}},
            }
        }
    )
    run_sweep(spec, tmp_path / "s", workers=1)
    (row,) = read_results(tmp_path / "s").to_pylist()
    assert row["status"] == "ok"
    assert row["simulate_status"] == "completed"  # the flight's own status, renamed
    assert row["t_survived_sqrt_R_over_g"] == 4.0  # the names main() adds are there too
    # energy is conserved by the symplectic fast path: bounded drift, far below 1e-8
    assert row["energy_drift"] < 1e-8
    assert json.loads(row["linear_modes"])[0]["label"]  # lists of objects: JSON text


def test_window_si_mode_negative_values_and_warnings(tmp_path: Path) -> None:
    # Simon, Heflinger & Ridgway's Levitron (Am. J. Phys. 65, 286 (1997)): their linear theory
    # gives a lower spin limit of 98 rad/s, quoted to 1 rad/s (tolerance: half of that)
    levitron = {"moment_Am2": 0.65, "I1_kgm2": 1.32e-6, "I3_kgm2": 2.20e-6, "field_T": 0.0136}
    levitron |= {"gradient_T_per_m": -0.322, "K_T_per_m2": 1.12}  # a negative flag value
    spec = parse_spec(
        {
            "sweep": {
                "command": "window",
                "fixed": levitron,
                "grid": {"mass_kg": {"values": [0.02135, 0.03]}},
            }
        }
    )
    run_sweep(spec, tmp_path / "si", workers=1)
    right, heavy = read_results(tmp_path / "si").to_pylist()
    assert right["status"] == "ok"
    assert right["unit"] == "rad/s"
    assert right["window_low"] == pytest.approx(98.0, abs=0.5)
    assert right["warnings"] is None
    assert "does not hover" in heavy["warnings"]  # 30 g is too heavy: the command's warning
