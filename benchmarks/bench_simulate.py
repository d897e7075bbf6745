"""Benchmark: the compiled fast path (hovertop.fastpath) against scipy's DOP853, and its batch API.

Problem: the paper's disk top (Sec. 3: a = 0.25 R, I3 = m a^2/2, I1 = m a^2/4, the mass that
hovers at h = 0.55 R above the current loop), launched at (0.01, 0, 0.55) R with spin
12 sqrt(g/R), inside the spin window 7.09 < Omega_s < 19.32.

1. Single flight, one core. The fast path (:func:`hovertop.fastpath.fly`, default order-4 scheme
   and step) flies ``--t-compare`` time units; its relative energy drift max |E - E0| / |E0| on
   a grid of 0.5 time units is measured. scipy ``solve_ivp(method="DOP853")`` on the numpy
   right-hand side :func:`hovertop.dynamics.rhs` then flies the same flight for a scan of
   ``rtol`` (atol = rtol/100), loosest first, until its drift on the same grid is <= the fast
   path's: that is the baseline "at the same energy drift". ``speedup_vs_scipy`` is the ratio
   of simulated time per wall second of the two on that flight. The fast path then also flies
   ``--t-long`` time units for ``sim_time_per_wall_s`` (samples every time unit).
2. Batch, all cores. :func:`hovertop.fastpath.fly_batch` flies ``--n-flights`` launches (random
   offsets of up to 0.02 R, velocities up to 0.01 sqrt(gR), spins uniform in [7.5, 19]) for
   ``--t-batch`` time units each; ``batch_flights_per_s`` = flights / wall time. It is also
   run on one thread, for the scaling.

Times are in sqrt(R/g). One core for part 1: BLAS/OpenMP thread counts are set to 1 below,
before numpy is imported, numba's threads are set to 1, and the process is pinned to one CPU
(``os.sched_setaffinity``, restored for the batch part).

Run ``python benchmarks/bench_simulate.py`` (text, about 2 minutes, mostly the scipy scan),
``--json`` (one JSON object) or ``--quick`` (smoke run, about 15 s with compiled kernels cached).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"  # one core for BLAS: set before numpy is first imported

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Sequence  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import llvmlite  # type: ignore[import-untyped]  # noqa: E402
import numba  # noqa: E402
import numpy as np  # noqa: E402
import numpy.typing as npt  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

import _common  # noqa: E402  (benchmarks/_common.py, beside this script)
import _compiled_rhs  # noqa: E402  (the strong baseline: numba rhs for DOP853, beside this script)
from hovertop import CurrentLoop, Top, equilibrium_mass  # noqa: E402
from hovertop.dynamics import FlightLimits, System, energy, initial_state, rhs  # noqa: E402
from hovertop.fastpath import SCHEMES, default_step, fly, fly_batch  # noqa: E402

FloatArray = npt.NDArray[np.float64]

HEIGHT = 0.55
DISK_RADIUS = 0.25
SPIN = 12.0
LAUNCH = (0.01, 0.0, HEIGHT)
#: Grid on which both integrators' energies are compared, units of sqrt(R/g).
DRIFT_GRID = 0.5
#: DOP853 tolerances tried, loosest first (atol = rtol * ATOL_FACTOR).
RTOLS = (1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13)
ATOL_FACTOR = 1e-2
#: Bracket of the bisection over log10(rtol) for the compiled-rhs DOP853 baseline.
LOG_RTOL_RANGE = (-13.5, -5.0)
#: Tolerance of the reference trajectory (DOP853 on the compiled rhs) for the equal-error ratio.
REFERENCE_RTOL = 1e-13
#: Example bases (ring, Levitron): lateral launch offset, units of the example's R.
EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
EXAMPLE_OFFSET = 0.01
#: The Levitron flight: seconds, and the spin at its end relative to the window's lower edge.
LEVITRON_FLIGHT_S = 120.0
LEVITRON_END_SPIN = 1.05
#: Relative agreement of the flight's final spin with the closed-form spin-down (the torque
#: k Omega^(3/2) alone changes L.n, so only the integrator's error separates them).
LEVITRON_SPIN_TOL = 1e-3
#: Batch ensemble: spins inside the window, small random offsets.
BATCH_SPINS = (7.5, 19.0)
BATCH_OFFSET = 0.02
BATCH_VELOCITY = 0.01

DEFAULTS = {
    "ring_t_compare": 20.0,
    "ring_t_long": 2000.0,
    "t_compare": 50.0,
    "t_long": 5000.0,
    "n_flights": 1000,
    "t_batch": 100.0,
    "bisection_steps": 10,
}
QUICK = {
    "ring_t_compare": 2.0,
    "ring_t_long": 100.0,
    "t_compare": 4.0,
    "t_long": 500.0,
    "n_flights": 200,
    "t_batch": 10.0,
    "bisection_steps": 5,
}

TARGET_SIM_TIME_PER_WALL_S = 2000.0
TARGET_SPEEDUP = 100.0
#: Issue 8's targets: >= 100x DOP853 on a compiled rhs at equal drift; the ring base at >= 5000
#: time units per wall second (one core); the two-minute damped Levitron flight under 1 s.
TARGET_SPEEDUP_COMPILED = 100.0
TARGET_RING_SIM_TIME_PER_WALL_S = 5000.0
TARGET_LEVITRON_WALL_S = 1.0


def _at_least(value: float | None, target: float) -> bool | None:
    """value >= target, or None when the value was not measured."""
    return None if value is None else value >= target


def paper_system() -> tuple[System, Top]:
    """The paper's disk top above the paper's current loop."""
    loop = CurrentLoop()
    top = Top.disk(mass=equilibrium_mass(loop, HEIGHT), radius=DISK_RADIUS)
    return System(loop, top), top


def relative_drift(energies: FloatArray) -> float:
    """max |E - E0| / |E0|."""
    return float(np.max(np.abs(energies - energies[0])) / abs(energies[0]))


def best_time(func: Any, repeats: int) -> tuple[float, Any]:
    """Best wall time of ``repeats`` calls and the last result."""
    best = float("inf")
    result = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = func()
        best = min(best, time.perf_counter() - t0)
    return best, result


def scipy_flight(system: System, y0: FloatArray, t_end: float, rtol: float) -> dict[str, Any]:
    """DOP853 on the numpy right-hand side; drift on the comparison grid."""
    grid = np.arange(0.0, t_end + 0.5 * DRIFT_GRID, DRIFT_GRID)
    t0 = time.perf_counter()
    sol = solve_ivp(
        rhs,
        (0.0, t_end),
        y0,
        method="DOP853",
        rtol=rtol,
        atol=rtol * ATOL_FACTOR,
        t_eval=grid,
        args=(system,),
    )
    wall = time.perf_counter() - t0
    energies = np.array([energy(y, system) for y in sol.y.T])
    return {
        "rtol": rtol,
        "atol": rtol * ATOL_FACTOR,
        "wall_s": wall,
        "sim_time_per_wall_s": t_end / wall,
        "energy_drift": relative_drift(energies),
        "nfev": int(sol.nfev),
        "success": bool(sol.success),
    }


# --------------------------------------------------------------------------------------------
# The strong baseline: DOP853 driving a numba-compiled right-hand side (benchmarks/_compiled_rhs)
# --------------------------------------------------------------------------------------------


def compiled_dop853(
    terms: FloatArray, params: FloatArray, y0: FloatArray, t_end: float, rtol: float
) -> dict[str, Any]:
    """DOP853 on the compiled rhs, samples on the drift grid; drift from the compiled energy."""
    grid = np.arange(0.0, t_end + 0.5 * DRIFT_GRID, DRIFT_GRID)
    t0 = time.perf_counter()
    c0 = time.process_time()
    sol = solve_ivp(
        _compiled_rhs.rhs,
        (0.0, t_end),
        y0,
        method="DOP853",
        rtol=rtol,
        atol=rtol * ATOL_FACTOR,
        t_eval=grid,
        args=(terms, params),
    )
    wall = time.perf_counter() - t0
    cpu = time.process_time() - c0
    states = np.ascontiguousarray(sol.y.T)
    return {
        "rtol": rtol,
        "atol": rtol * ATOL_FACTOR,
        "wall_s": wall,
        "cpu_s": cpu,
        "sim_time_per_wall_s": t_end / wall,
        "energy_drift": relative_drift(_compiled_rhs.energies(states, terms, params)),
        "nfev": int(sol.nfev),
        "success": bool(sol.success) and states.shape[0] == grid.size,
        "_positions": states[:, 0:3],
    }


def bisect_rtol(
    run: Any, metric: Any, target: float, steps: int
) -> tuple[dict[str, Any], bool, list[dict[str, Any]]]:
    """Largest rtol (bisection over log10 rtol in LOG_RTOL_RANGE) whose metric is <= target.

    Returns the record of that rtol, whether the target was reached, and the trace (rtol,
    metric) of every run. The metric need not be exactly monotone in rtol; the bisection finds
    one crossing, to 10^(range / 2^steps) in rtol.
    """
    lo, hi = LOG_RTOL_RANGE  # 10^lo: tight (small metric); 10^hi: loose
    trace: list[dict[str, Any]] = []

    def evaluate(log_rtol: float) -> tuple[dict[str, Any], float]:
        record = run(10.0**log_rtol)
        value = metric(record) if record["success"] else float("inf")
        trace.append({"rtol": record["rtol"], "metric": value, "wall_s": record["wall_s"]})
        return record, value

    loose, value = evaluate(hi)
    if value <= target:
        return loose, True, trace
    best, value = evaluate(lo)
    if value > target:
        return best, False, trace
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        record, value = evaluate(mid)
        if value <= target:
            lo, best = mid, record
        else:
            hi = mid
    return best, True, trace


def strong_baseline(
    system: System, y0: FloatArray, t_end: float, fast: Any, fast_wall: float, args: Any
) -> dict[str, Any]:
    """Fast path vs DOP853 + compiled rhs, at equal energy drift and at equal position error.

    ``fast`` is the fast path's flight of ``t_end`` sampled on the drift grid, flown in
    ``fast_wall`` seconds (best of the repeats). The reference trajectory is DOP853 at
    rtol REFERENCE_RTOL on the compiled rhs, checked against the fast path's order-6 scheme at
    a quarter of its default step (``reference_check_position_diff``, R).
    """
    # the baseline builds its own field from the base's profile: unwrap hovertop's compiled table
    source = getattr(system.source, "source", system.source)
    terms = _compiled_rhs.axial_terms(source)
    if terms is None:
        raise ValueError(f"no compiled baseline field for {system.source!r}")
    params = _compiled_rhs.params_of(system)
    y_start = np.asarray(fast.y[0], dtype=np.float64)  # normalised quaternion, as flown
    _compiled_rhs.rhs(0.0, y_start, terms, params)  # compile, or load the cached kernels
    field_err = _compiled_rhs.field_error(system.source, terms, fast.y[:, 0:3])
    fast_cpu = float("inf")
    for _ in range(args.repeats):
        c0 = time.process_time()
        fly(system, y_start, t_end, sample_dt=DRIFT_GRID)
        fast_cpu = min(fast_cpu, time.process_time() - c0)

    def run(rtol: float) -> dict[str, Any]:
        return compiled_dop853(terms, params, y_start, t_end, rtol)

    fast_times = {"wall_s": fast_wall, "cpu_s": fast_cpu}

    def best_of(record: dict[str, Any]) -> dict[str, Any]:
        """Time the chosen tolerance ``repeats`` times in all, each run next to a fast-path
        flight (so both see the same load on a shared machine); keep the best of each."""
        runs = [record]
        for _ in range(args.repeats - 1):
            runs.append(run(record["rtol"]))
            t0 = time.perf_counter()
            c0 = time.process_time()
            fly(system, y_start, t_end, sample_dt=DRIFT_GRID)
            fast_times["cpu_s"] = min(fast_times["cpu_s"], time.process_time() - c0)
            fast_times["wall_s"] = min(fast_times["wall_s"], time.perf_counter() - t0)
        record = dict(
            record,
            wall_s=min(r["wall_s"] for r in runs),
            cpu_s=min(r["cpu_s"] for r in runs),
        )
        record["sim_time_per_wall_s"] = t_end / record["wall_s"]
        return record

    # equal energy drift
    drift_rec, drift_ok, drift_trace = bisect_rtol(
        run, lambda r: r["energy_drift"], fast.energy_drift, args.bisection_steps
    )
    drift_rec = best_of(drift_rec)

    # equal trajectory (position) error against a tight reference
    reference = run(REFERENCE_RTOL)
    ref_pos = reference["_positions"]
    n = min(ref_pos.shape[0], fast.y.shape[0])
    check = fly(system, y_start, t_end, dt=0.25 * fast.dt, order=6, sample_dt=DRIFT_GRID)
    ref_check = float(np.max(np.linalg.norm(check.y[:n, 0:3] - ref_pos[:n], axis=1)))
    fast_err = float(np.max(np.linalg.norm(fast.y[:n, 0:3] - ref_pos[:n], axis=1)))

    def position_error(record: dict[str, Any]) -> float:
        pos = record["_positions"]
        if pos.shape != ref_pos.shape:
            return float("inf")
        return float(np.max(np.linalg.norm(pos - ref_pos, axis=1)))

    err_rec, err_ok, err_trace = bisect_rtol(run, position_error, fast_err, args.bisection_steps)
    err_value = position_error(err_rec)
    err_rec = best_of(err_rec)

    fast_rate = t_end / fast_times["wall_s"]
    fast_cpu = fast_times["cpu_s"]

    def public(record: dict[str, Any]) -> dict[str, Any]:
        return {k: v for k, v in record.items() if not k.startswith("_")}

    return {
        "speedup_vs_compiled_dop853": fast_rate / drift_rec["sim_time_per_wall_s"],
        "speedup_vs_compiled_dop853_equal_error": fast_rate / err_rec["sim_time_per_wall_s"],
        "compiled_dop853": {
            "field_rel_err": field_err,
            "fast_sim_time_per_wall_s": fast_rate,
            "fast_energy_drift": fast.energy_drift,
            "fast_cpu_s": fast_cpu,
            "cpu_speedup_equal_drift": drift_rec["cpu_s"] / fast_cpu,
            "cpu_speedup_equal_error": err_rec["cpu_s"] / fast_cpu,
            "equal_drift_matched": drift_ok,
            "equal_drift": public(drift_rec),
            "equal_drift_us_per_rhs": 1e6 * drift_rec["wall_s"] / drift_rec["nfev"],
            "equal_drift_bisection": drift_trace,
            "fast_position_error": fast_err,
            "equal_error_matched": err_ok,
            "equal_error": dict(public(err_rec), position_error=err_value),
            "equal_error_bisection": err_trace,
            "reference": {
                "rtol": REFERENCE_RTOL,
                "atol": REFERENCE_RTOL * ATOL_FACTOR,
                "wall_s": reference["wall_s"],
                "energy_drift": reference["energy_drift"],
                "check": "fast path order 6 at dt/4",
                "check_position_diff": ref_check,
            },
        },
    }


def batch_launches(top: Top, n: int, seed: int = 12) -> FloatArray:
    """The batch ensemble: random offsets, velocities and spins around the hover point."""
    rng = np.random.default_rng(seed)
    states = []
    for _ in range(n):
        offset = rng.uniform(-BATCH_OFFSET, BATCH_OFFSET, 3) * np.array([1.0, 1.0, 0.5])
        velocity = rng.uniform(-BATCH_VELOCITY, BATCH_VELOCITY, 3)
        spin = rng.uniform(*BATCH_SPINS)
        states.append(initial_state(top, np.array(LAUNCH) + offset, velocity=velocity, spin=spin))
    return np.array(states)


def scipy_scan(
    system: System, y0: FloatArray, t_end: float, drift: float
) -> tuple[list[dict[str, Any]], dict[str, Any] | None, dict[str, Any]]:
    """DOP853 + numpy rhs over RTOLS, loosest first, until its drift is <= ``drift``."""
    scans = []
    matched = None
    for rtol in RTOLS:
        record = scipy_flight(system, y0, t_end, rtol)
        scans.append(record)
        if record["energy_drift"] <= drift:
            matched = record
            break
    return scans, matched, matched if matched is not None else scans[-1]


# --------------------------------------------------------------------------------------------
# Example bases: the ferrite ring, and the damped two-minute Levitron flight
# --------------------------------------------------------------------------------------------


def example_flight(name: str) -> tuple[System, FloatArray, dict[str, Any]]:
    """System, launch state and description of ``examples/<name>``, as ``design`` sees it.

    The hover point, the scales and the spin window are those of the design report
    (``hovertop.design``: the lowest stable height with a window); the top is launched
    EXAMPLE_OFFSET R off the axis at the middle of the window.
    """
    from hovertop.design import hover_analysis, load_design  # the design report's own hover point

    design = load_design(EXAMPLES / name)
    hover = hover_analysis(design, design.base, design.top)
    scales = hover["scales"]
    w0 = float(scales.omega0)
    top = hover["top"]
    height = float(hover["height"])
    lower, upper = (x / w0 for x in hover["windows_rad_s"][0])
    spin = float(hover["middle_rad_s"]) / w0
    from hovertop.linearize import full_equilibrium

    # the hover's axis: up or down, whichever way the base's field makes the top hover
    eq = full_equilibrium(System(hover["source"], top), [0.0, 0.0, height])
    y0 = initial_state(top, (EXAMPLE_OFFSET, 0.0, height), spin=spin, axis=eq.axis)
    info = {
        "example": f"examples/{name}",
        "height_R": height,
        "length_unit_m": float(scales.length_m),
        "time_unit_s": 1.0 / w0,
        "spin": spin,
        "window": [lower, upper],
        "launch_offset_R": EXAMPLE_OFFSET,
        "axis_z": float(eq.axis[2]),
    }
    return System(hover["source"], top), y0, info


def fast_path_refusal(system: System, y0: FloatArray) -> str | None:
    """None when ``fly`` takes this system, else its one-line reason."""
    try:
        fly(system, y0, 0.05)
    except Exception as exc:  # any refusal is a reason to report
        return f"{type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"
    return None


RING_KEYS = (
    "ring_speedup_vs_compiled_dop853",
    "ring_speedup_vs_compiled_dop853_equal_error",
    "ring_sim_time_per_wall_s",
    "ring_speedup_vs_scipy",
    "ring_energy_drift",
)


def ring(args: argparse.Namespace) -> dict[str, Any]:
    """The ferrite ring base: the fast path against both DOP853 baselines (one core).

    Null keys with ``ring_reason`` while :func:`hovertop.fastpath.fly` refuses ring magnets.
    """
    out: dict[str, Any] = dict.fromkeys(RING_KEYS)
    try:
        system, y0, info = example_flight("ferrite_ring.toml")
    except Exception as exc:
        out["ring_reason"] = f"could not set up examples/ferrite_ring.toml: {exc}"
        return out
    out["ring_problem"] = info
    refusal = fast_path_refusal(system, y0)
    if refusal is not None:
        out["ring_reason"] = f"the fast path does not take the ring magnet yet ({refusal})"
        return out
    t_cmp = args.ring_t_compare
    wall, fast = best_time(lambda: fly(system, y0, t_cmp, sample_dt=DRIFT_GRID), args.repeats)
    strong = strong_baseline(system, y0, t_cmp, fast, wall, args)
    scans, matched, baseline = scipy_scan(system, y0, t_cmp, fast.energy_drift)
    long_wall, long_flight = best_time(
        lambda: fly(system, y0, args.ring_t_long, sample_dt=1.0), args.repeats
    )
    out.update(
        ring_speedup_vs_compiled_dop853=strong["speedup_vs_compiled_dop853"],
        ring_speedup_vs_compiled_dop853_equal_error=strong[
            "speedup_vs_compiled_dop853_equal_error"
        ],
        ring_sim_time_per_wall_s=args.ring_t_long / long_wall,
        ring_speedup_vs_scipy=(t_cmp / wall) / baseline["sim_time_per_wall_s"],
        ring_energy_drift=long_flight.energy_drift,
        ring_reason=None,
        ring_details={
            "t_compare": t_cmp,
            "t_long": args.ring_t_long,
            "dt": fast.dt,
            "compare_energy_drift": fast.energy_drift,
            "long_status": long_flight.status_name,
            "long_jz_drift": long_flight.jz_drift,
            "scipy_scan": scans,
            "scipy_matched": matched is not None,
            "compiled_dop853": strong["compiled_dop853"],
        },
    )
    return out


def levitron(args: argparse.Namespace) -> dict[str, Any]:
    """A full two-minute damped flight of the Levitron (Simon et al. 1997), one core.

    Spin-down only (T = k Omega_3^(3/2), the laminar rotating-disk law), with k chosen by the
    quasi-static closed form t = (2 I3/k)(Omega_1^(-1/2) - Omega_0^(-1/2)) so that the spin
    falls from the middle of the window to LEVITRON_END_SPIN x its lower edge in
    LEVITRON_FLIGHT_S seconds: the top hovers the whole flight. The flight is checked against
    that closed form (L.n is changed by the spin-down torque only). Null keys with
    ``levitron_reason`` until ``System`` takes ``damping`` and the fast path takes the base.
    """
    out: dict[str, Any] = {"levitron_2min_wall_s": None}
    import dataclasses

    if "damping" not in {f.name for f in dataclasses.fields(System)}:
        out["levitron_reason"] = (
            "hovertop.dynamics.System has no damping field yet (issue 8: friction in the one "
            "statement of the equations of motion)"
        )
        return out
    from hovertop.damping import Damping

    try:
        plain, y0, info = example_flight("levitron_simon.toml")
    except Exception as exc:
        out["levitron_reason"] = f"could not set up examples/levitron_simon.toml: {exc}"
        return out
    top = plain.top
    t_end = LEVITRON_FLIGHT_S / info["time_unit_s"]
    spin0 = info["spin"]
    spin1 = LEVITRON_END_SPIN * info["window"][0]
    k = 2.0 * top.I3 * (spin1**-0.5 - spin0**-0.5) / t_end
    damping = Damping(spin=k, spin_exponent=1.5)
    system = System(plain.source, top, damping=damping)
    info.update(flight_s=LEVITRON_FLIGHT_S, t_end=t_end, spin_down_k=k, end_spin_expected=spin1)
    out["levitron_problem"] = info
    refusal = fast_path_refusal(system, y0)
    if refusal is not None:
        out["levitron_reason"] = f"the fast path does not take this system yet ({refusal})"
        return out
    h = float(info["height_R"])  # the Levitron hovers at 0.28 R of its loop: scale the limits
    up = 1.0 if info["axis_z"] >= 0 else -1.0  # a top hovering upside down is not "flipped"
    limits = FlightLimits(floor=0.5 * h, ceiling=h + 1.0, escape_radius=0.5, up=up)
    wall, flight = best_time(
        lambda: fly(system, y0, t_end, limits=limits, sample_dt=1.0), args.repeats
    )
    q = flight.y[-1, 6:10]
    n = np.array(
        [
            2 * (q[1] * q[3] + q[0] * q[2]),
            2 * (q[2] * q[3] - q[0] * q[1]),
            1 - 2 * (q[1] ** 2 + q[2] ** 2),
        ]
    ) / float(q @ q)
    end_spin = float(flight.y[-1, 10:13] @ n) / top.I3
    expected = (spin0**-0.5 + k * flight.t_final / (2.0 * top.I3)) ** -2.0
    info.update(
        status=flight.status_name,
        t_final=flight.t_final,
        end_spin=end_spin,
        end_spin_closed_form=expected,
        steps=flight.steps,
        dt=flight.dt,
    )
    if flight.status_name != "completed":
        out["levitron_reason"] = (
            f"the two-minute flight ended early: {flight.status_name} at t = {flight.t_final:.4g}"
        )
        return out
    if abs(end_spin - expected) > LEVITRON_SPIN_TOL * expected:
        out["levitron_reason"] = (
            f"the flight's spin at t = {flight.t_final:.4g} is {end_spin:.6g}, not the closed "
            f"form's {expected:.6g}: the fast path does not apply the spin-down torque"
        )
        return out
    out["levitron_2min_wall_s"] = wall
    out["levitron_reason"] = None
    return out


def single_core(args: argparse.Namespace) -> dict[str, Any]:
    """Part 1: fast path vs DOP853 at the same drift, and the long flight (one core)."""
    system, top = paper_system()
    y0 = initial_state(top, LAUNCH, spin=SPIN)
    t0 = time.perf_counter()
    fly(system, y0, 1.0)  # compile, or load the cached kernels
    first_call = time.perf_counter() - t0

    t_cmp = args.t_compare
    fast_wall, fast = best_time(lambda: fly(system, y0, t_cmp, sample_dt=DRIFT_GRID), args.repeats)
    fast_drift = fast.energy_drift
    fast_rate_cmp = t_cmp / fast_wall

    scans, matched, baseline = scipy_scan(system, y0, t_cmp, fast_drift)
    strong = strong_baseline(system, y0, t_cmp, fast, fast_wall, args)

    long_wall, long_flight = best_time(
        lambda: fly(system, y0, args.t_long, sample_dt=1.0), args.repeats
    )
    scheme = SCHEMES[long_flight.scheme]
    return {
        "first_call_s": first_call,
        "dt": long_flight.dt,
        "default_step": default_step(system, y0),
        "scheme": scheme.name,
        "order": scheme.order,
        "field_evaluations_per_step": scheme.evaluations,
        "t_compare": t_cmp,
        "fast_compare_wall_s": fast_wall,
        "fast_compare_sim_time_per_wall_s": fast_rate_cmp,
        "fast_compare_status": fast.status_name,
        "energy_drift": fast_drift,
        "jz_drift_compare": fast.jz_drift,
        "scipy_scan": scans,
        "scipy_matched": matched is not None,
        "scipy_rtol": baseline["rtol"],
        "scipy_energy_drift": baseline["energy_drift"],
        "scipy_sim_time_per_wall_s": baseline["sim_time_per_wall_s"],
        "scipy_us_per_rhs": 1e6 * baseline["wall_s"] / baseline["nfev"],
        "speedup_vs_scipy": fast_rate_cmp / baseline["sim_time_per_wall_s"],
        **strong,
        "t_long": args.t_long,
        "long_wall_s": long_wall,
        "sim_time_per_wall_s": args.t_long / long_wall,
        "long_status": long_flight.status_name,
        "long_energy_drift": long_flight.energy_drift,
        "long_jz_drift": long_flight.jz_drift,
        "ns_per_field_evaluation": 1e9
        * long_wall
        / (long_flight.steps * scheme.evaluations + long_flight.t.size),
    }


def batch(args: argparse.Namespace) -> dict[str, Any]:
    """Part 2: fly_batch on all threads, then on one."""
    system, top = paper_system()
    y0s = batch_launches(top, args.n_flights)
    fly_batch(system, y0s[:2], 0.1)  # compile, or load the cached kernel
    threads = int(numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]
    wall_all, result = best_time(
        lambda: fly_batch(system, y0s, args.t_batch, threads=threads), args.batch_repeats
    )
    wall_one, _ = best_time(
        lambda: fly_batch(system, y0s, args.t_batch, threads=1), args.batch_repeats
    )
    return {
        "n_flights": args.n_flights,
        "t_batch": args.t_batch,
        "batch_threads": threads,
        "batch_wall_s": wall_all,
        "batch_flights_per_s": args.n_flights / wall_all,
        "batch_flights_per_s_one_thread": args.n_flights / wall_one,
        "batch_parallel_speedup": wall_one / wall_all,
        "batch_dt": result.dt,
        "batch_status_counts": result.counts(),
        # relative energy drift, absolute J_z drift (units of m0 sqrt(g R^3)), as before
        "batch_max_abs_energy_drift": float(np.max(result.energy_drift)),
        "batch_max_abs_jz_drift": float(np.max(result.jz_drift_absolute)),
    }


def machine_info() -> dict[str, Any]:
    """Platform and library versions for the record."""
    return _common.machine_info(numba=numba.__version__, llvmlite=llvmlite.__version__)


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    """Command line; ``--quick`` changes the defaults, explicit options still win."""
    parser = argparse.ArgumentParser(
        description="hovertop fast path vs scipy DOP853 at equal energy drift; batch API."
    )
    parser.add_argument(
        "--t-compare",
        type=_common.positive_float,
        default=None,
        help=f"flight for the scipy comparison, sqrt(R/g) (default {DEFAULTS['t_compare']:g})",
    )
    parser.add_argument(
        "--t-long",
        type=_common.positive_float,
        default=None,
        help=f"long fast-path flight, sqrt(R/g) (default {DEFAULTS['t_long']:g})",
    )
    parser.add_argument(
        "--n-flights",
        type=_common.positive_int,
        default=None,
        help=f"flights in the batch (default {DEFAULTS['n_flights']})",
    )
    parser.add_argument(
        "--t-batch",
        type=_common.positive_float,
        default=None,
        help=f"length of each batch flight, sqrt(R/g) (default {DEFAULTS['t_batch']:g})",
    )
    parser.add_argument(
        "--ring-t-compare",
        type=_common.positive_float,
        default=None,
        help="ring flight for the DOP853 comparisons, the example's time unit "
        f"(default {DEFAULTS['ring_t_compare']:g})",
    )
    parser.add_argument(
        "--ring-t-long",
        type=_common.positive_float,
        default=None,
        help=f"long ring flight (default {DEFAULTS['ring_t_long']:g})",
    )
    parser.add_argument(
        "--bisection-steps",
        type=_common.positive_int,
        default=None,
        help="bisection steps over log10(rtol) for the compiled-rhs DOP853 baseline "
        f"(default {DEFAULTS['bisection_steps']})",
    )
    parser.add_argument(
        "--repeats",
        type=_common.positive_int,
        default=3,
        help="timed runs of each fast-path flight",
    )
    parser.add_argument(
        "--batch-repeats", type=_common.positive_int, default=2, help="timed runs of each batch"
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="smoke run: t-compare 4, t-long 500, 200 batch flights of 10",
    )
    parser.add_argument("--json", action="store_true", help="print only a JSON object")
    args = parser.parse_args(argv)
    preset = QUICK if args.quick else DEFAULTS
    for key, value in preset.items():
        if getattr(args, key) is None:
            setattr(args, key, value)
    return args


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Both parts; the record of the run."""
    previous_threads = numba.get_num_threads()
    previous_affinity = _common.pin_one_cpu()
    numba.set_num_threads(1)
    try:
        single = single_core(args)
        ring_part = ring(args)
        levitron_part = levitron(args)
    finally:
        numba.set_num_threads(previous_threads)
        if previous_affinity is not None:
            os.sched_setaffinity(0, previous_affinity)
    parallel = batch(args)
    return {
        "sim_time_per_wall_s": single["sim_time_per_wall_s"],
        "speedup_vs_scipy": single["speedup_vs_scipy"],
        "energy_drift": single["energy_drift"],
        "batch_flights_per_s": parallel["batch_flights_per_s"],
        "speedup_vs_compiled_dop853": single["speedup_vs_compiled_dop853"],
        "speedup_vs_compiled_dop853_equal_error": single["speedup_vs_compiled_dop853_equal_error"],
        **ring_part,
        **levitron_part,
        "time_unit": "sqrt(R/g)",
        "problem": {
            "height": HEIGHT,
            "disk_radius": DISK_RADIUS,
            "spin": SPIN,
            "launch": list(LAUNCH),
        },
        **{k: v for k, v in single.items() if k not in ("sim_time_per_wall_s",)},
        **parallel,
        "meets_target_sim_time_per_wall_s": single["sim_time_per_wall_s"]
        >= TARGET_SIM_TIME_PER_WALL_S,
        "meets_target_speedup": single["speedup_vs_scipy"] >= TARGET_SPEEDUP,
        "meets_target_speedup_vs_compiled_dop853": single["speedup_vs_compiled_dop853"]
        >= TARGET_SPEEDUP_COMPILED,
        "meets_target_ring_sim_time_per_wall_s": _at_least(
            ring_part["ring_sim_time_per_wall_s"], TARGET_RING_SIM_TIME_PER_WALL_S
        ),
        "meets_target_levitron_2min_wall_s": None
        if levitron_part["levitron_2min_wall_s"] is None
        else levitron_part["levitron_2min_wall_s"] < TARGET_LEVITRON_WALL_S,
        "loadavg": list(os.getloadavg()),
        "single_core": {
            "pinned": previous_affinity is not None,
            "numba_threads": 1,
            **{v: os.environ.get(v) for v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS")},
        },
        "threading_layer": numba.threading_layer(),  # type: ignore[attr-defined]
        "quick": args.quick,
        "versions": machine_info(),
    }


def report(r: dict[str, Any]) -> str:
    """Human-readable summary."""
    v = r["versions"]
    lines = [
        "hovertop fast path (numba splitting) vs scipy DOP853 + numpy rhs",
        f"  platform  {v['platform']} ({v['processor']}, {v['cpu_count']} CPUs)",
        f"  versions  python {v['python']}, numpy {v['numpy']}, scipy {v['scipy']}, "
        f"numba {v['numba']} (llvmlite {v['llvmlite']}), hovertop {v['hovertop']}",
        f"  problem   disk top a = {DISK_RADIUS} R at h = {HEIGHT} R, spin {SPIN:g}; "
        f"times in sqrt(R/g)",
        f"  fast path {r['scheme']} (order {r['order']}, {r['field_evaluations_per_step']} "
        f"field evaluations/step), dt = {r['dt']:.5g}; first call {r['first_call_s']:.2f} s",
        "",
        f"Same flight, T = {r['t_compare']:g} (one core):",
        f"  fast path     {r['fast_compare_sim_time_per_wall_s']:12.1f} time units/s, "
        f"energy drift {r['energy_drift']:.2e}",
    ]
    for rec in r["scipy_scan"]:
        lines.append(
            f"  DOP853 rtol {rec['rtol']:.0e} {rec['sim_time_per_wall_s']:10.2f} time units/s, "
            f"energy drift {rec['energy_drift']:.2e} ({rec['nfev']} rhs calls)"
        )
    matched = "matched" if r["scipy_matched"] else "NOT matched (tightest rtol used)"
    lines += [
        f"  drift {matched}: DOP853 at rtol {r['scipy_rtol']:.0e}, "
        f"{r['scipy_us_per_rhs']:.0f} us per rhs call",
        f"  speedup_vs_scipy      {r['speedup_vs_scipy']:.0f}x (target >= {TARGET_SPEEDUP:g})",
        "",
        "Strong baseline: DOP853 + numba-compiled rhs (same equations), rtol bisected:",
        _compiled_lines(r, ""),
        "",
        f"Long flight, T = {r['t_long']:g} (one core): {r['long_status']}",
        f"  sim_time_per_wall_s   {r['sim_time_per_wall_s']:.0f} "
        f"(target >= {TARGET_SIM_TIME_PER_WALL_S:g}); {r['ns_per_field_evaluation']:.0f} ns "
        "per field evaluation and step stage",
        f"  energy drift {r['long_energy_drift']:.2e}, J_z drift {r['long_jz_drift']:.1e}",
        "",
        f"Batch: {r['n_flights']} flights of T = {r['t_batch']:g}, dt = {r['batch_dt']:.4g}",
        f"  batch_flights_per_s   {r['batch_flights_per_s']:.1f} on {r['batch_threads']} "
        f"threads ({r['threading_layer']}); {r['batch_flights_per_s_one_thread']:.1f} on 1 "
        f"(parallel speedup {r['batch_parallel_speedup']:.2f}x)",
        f"  statuses {r['batch_status_counts']}; max energy drift (relative) "
        f"{r['batch_max_abs_energy_drift']:.1e}, max J_z drift (absolute) "
        f"{r['batch_max_abs_jz_drift']:.1e}",
    ]
    lines += ["", "Ferrite ring base (examples/ferrite_ring.toml):"]
    if r["ring_reason"] is not None:
        lines.append(f"  not measured: {r['ring_reason']}")
    else:
        d = r["ring_details"]
        lines += [
            _compiled_lines(
                {
                    "speedup_vs_compiled_dop853": r["ring_speedup_vs_compiled_dop853"],
                    "speedup_vs_compiled_dop853_equal_error": r[
                        "ring_speedup_vs_compiled_dop853_equal_error"
                    ],
                    "compiled_dop853": d["compiled_dop853"],
                },
                "ring_",
            ),
            f"  ring_speedup_vs_scipy {r['ring_speedup_vs_scipy']:.0f}x (numpy rhs, T = "
            f"{d['t_compare']:g})",
            f"  ring_sim_time_per_wall_s {r['ring_sim_time_per_wall_s']:.0f} (target >= "
            f"{TARGET_RING_SIM_TIME_PER_WALL_S:g}), ring_energy_drift "
            f"{r['ring_energy_drift']:.2e} over T = {d['t_long']:g} ({d['long_status']})",
        ]
    lines += ["", "Two-minute damped Levitron flight (examples/levitron_simon.toml):"]
    if r["levitron_reason"] is not None:
        lines.append(f"  not measured: {r['levitron_reason']}")
    else:
        p = r["levitron_problem"]
        lines.append(
            f"  levitron_2min_wall_s {r['levitron_2min_wall_s']:.3f} (target < "
            f"{TARGET_LEVITRON_WALL_S:g}); T = {p['t_end']:.0f}, {p['status']}, spin "
            f"{p['spin']:.4g} -> {p['end_spin']:.4g} (closed form {p['end_spin_closed_form']:.4g})"
        )
    lines.append(f"\nload average during the run: {r['loadavg']}")
    return "\n".join(lines)


def _compiled_lines(r: dict[str, Any], prefix: str) -> str:
    """Text lines of one strong-baseline comparison."""
    c = r["compiled_dop853"]
    d, e = c["equal_drift"], c["equal_error"]
    return "\n".join(
        [
            f"  fast path {c['fast_sim_time_per_wall_s']:.0f} time units/s, energy drift "
            f"{c['fast_energy_drift']:.2e}, position error {c['fast_position_error']:.2e} R "
            f"(baseline field vs source {c['field_rel_err']:.1e})",
            f"  equal drift: DOP853 rtol {d['rtol']:.3g}, {d['sim_time_per_wall_s']:.1f} "
            f"time units/s, drift {d['energy_drift']:.2e}, "
            f"{c['equal_drift_us_per_rhs']:.1f} us per rhs call",
            f"  {prefix}speedup_vs_compiled_dop853              "
            f"{r['speedup_vs_compiled_dop853']:.0f}x (target >= {TARGET_SPEEDUP_COMPILED:g}; "
            f"CPU time {c['cpu_speedup_equal_drift']:.0f}x)",
            f"  equal error: DOP853 rtol {e['rtol']:.3g}, {e['sim_time_per_wall_s']:.1f} "
            f"time units/s, position error {e['position_error']:.2e} R (reference rtol "
            f"{c['reference']['rtol']:g}; vs order 6 at dt/4: "
            f"{c['reference']['check_position_diff']:.1e} R)",
            f"  {prefix}speedup_vs_compiled_dop853_equal_error  "
            f"{r['speedup_vs_compiled_dop853_equal_error']:.0f}x (CPU time "
            f"{c['cpu_speedup_equal_error']:.0f}x)",
        ]
    )


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns 0 when DOP853 reached the fast path's drift (a valid comparison)."""
    args = parse_args(argv)
    result = run(args)
    if args.json:
        print(json.dumps(_common.strict_json(result), allow_nan=False))
    else:
        print(report(result))
    return 0 if result["scipy_matched"] else 1


if __name__ == "__main__":
    sys.exit(main())
