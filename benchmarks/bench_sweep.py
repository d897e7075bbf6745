"""Benchmark: flights per second through ``hovertop.sweep`` on one and two workers (issue 9).

The flight (``FLIGHT`` below, one line to swap for the launch helper's capture flight): the
paper's disk top (Sec. 3: a = 0.25 R, the mass that hovers at h = 0.55 R above the current
loop) flown by the compiled fast path (:func:`hovertop.fastpath.fly`, default order-4 scheme)
for ``--t-flight`` sqrt(R/g) from a perturbed hover: a lateral offset dx in [0, 0.02] R and a
spin in [10, 16] sqrt(g/R) (inside the window 7.09 < Omega_s < 19.32), drawn as a
Latin-hypercube sample of ``--flights`` points. Each point's row holds the flight's status,
end time and relative energy drift.

Measured, all on the same points:

1. ``bare_flights_per_s``: the flight function called in a plain loop in this process.
2. ``inprocess_flights_per_s``: the same points through :func:`hovertop.sweep.run_sweep` on the
   in-process executor (``workers=1``): rows, Parquet chunks, bookkeeping. ``overhead_per_task_s``
   = (sweep CPU time - bare CPU time) / flights, CPU time of this process (``time.process_time``,
   so that other programs on a shared machine do not count): what the sweep machinery adds to
   each flight. ``overhead_per_task_wall_s`` is the same in wall-clock time (it adds the fsync
   of each chunk file and any contention).
3. ``flights_per_s_1`` and ``flights_per_s_2``: ``run_sweep`` on a ``ProcessPoolExecutor`` with
   one and two processes (started and warmed before the clock starts); ``scaling_2_workers``
   = their ratio (target >= 1.8 on two free cores). ``process_overhead_per_task_s`` = (one-process
   pool time - bare time) / flights (adds pickling and the pipe).
4. ``dask_flights_per_s_2``: ``run_sweep`` on a ``distributed.LocalCluster`` of two worker
   processes with one thread each, on 127.0.0.1 (no dashboard), through ``Client.get_executor()``.

Chunks: ``--chunk-size`` flights per task and per Parquet file (default flights / 16). BLAS
and numba threads are set to 1 (each worker uses one core). The ``capture_study_10k_s`` estimate
is 10^4 / ``flights_per_s_2``: the time of a 10^4-flight study of this flight on two workers;
``capture_study_10k_cpu_s`` its CPU time (flight and sweep machinery), which does not depend on
what else the machine runs. ``load_average_1min`` is recorded: on a machine busy with other
work, the second worker finds no free core and ``scaling_2_workers`` says nothing about the
sweep.

Run ``python benchmarks/bench_sweep.py`` (text), ``--json`` (one JSON object) or ``--quick``
(a smoke run of 32 short flights, 10-30 s, mostly starting the cluster; the first run of the
fast path compiles its kernels, 30-70 s, cached afterwards).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ[_var] = "1"  # one core per worker: set before numpy is first imported

import argparse  # noqa: E402
import concurrent.futures  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from collections.abc import Sequence  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import _common  # noqa: E402  (benchmarks/_common.py, beside this script)
from hovertop import CurrentLoop, Top, equilibrium_mass, sweep  # noqa: E402
from hovertop.dynamics import System, initial_state  # noqa: E402
from hovertop.fastpath import fly  # noqa: E402

HEIGHT = 0.55
DISK_RADIUS = 0.25
#: Flight length, sqrt(R/g) (a module constant so that worker processes see the same value).
T_FLIGHT = 50.0


def paper_disk_flight(params: dict[str, Any]) -> dict[str, Any]:
    """A fast-path flight of the paper's disk top from the hover at h = 0.55 R, perturbed by
    ``params["dx"]`` (R) with spin ``params["spin"]`` (sqrt(g/R)), for ``t_flight`` (sqrt(R/g))."""
    loop = CurrentLoop()
    top = Top.disk(mass=equilibrium_mass(loop, HEIGHT), radius=DISK_RADIUS)
    y0 = initial_state(top, [params["dx"], 0.0, HEIGHT], spin=params["spin"])
    t_flight = float(params.get("t_flight", T_FLIGHT))
    flight = fly(System(loop, top), y0, t_flight, sample_dt=t_flight / 10)
    return {
        "flight_status": flight.status_name,
        "t_final_sqrt_R_over_g": flight.t_final,
        "energy_drift": flight.energy_drift,
    }


def capture_flight(params: dict[str, Any]) -> dict[str, Any]:
    """One launch of the paper's disk top from a gentle plate (``hovertop.launch.capture_point``),
    the top of the mass that hovers at h = 0.55 R, offset ``params["dx"]`` (R), spin
    ``params["spin"]`` (sqrt(g/R)), flown for ``t_flight`` (sqrt(R/g)) after release."""
    from hovertop.launch import capture_point

    # the plate keeps rising for its reaction time (2 sqrt(R/g)) and then holds: fly past that
    t_flight = max(float(params.get("t_flight", T_FLIGHT)), 4.0)
    mass = equilibrium_mass(CurrentLoop(), HEIGHT)
    out = capture_point(
        {
            "mass": mass,
            "spin": params["spin"],
            "offset": params["dx"],
            "top_radius": DISK_RADIUS,
            "t_end": t_flight,
            "hold_time": min(60.0, 0.25 * t_flight),
        }
    )
    return {"outcome": out["outcome"], "t_end": out["t_end"], "energy_drift": out["energy_drift"]}


#: The flight every task runs: a capture flight (launch from the plate, issue 9).
FLIGHT = capture_flight
FLIGHT_NAME = (
    "hovertop.launch.capture_point: a gentle-plate launch of the paper's disk top (a = 0.25 R, "
    "mass of the hover at h = 0.55 R) and its fast-path flight"
)


def _warm(_: int = 0) -> int:
    """Load the compiled kernels in a worker (from numba's cache) before the clock starts."""
    FLIGHT({"dx": 0.01, "spin": 12.0, "t_flight": 5.0})
    return os.getpid()


def _spec(n: int, t_flight: float) -> sweep.SweepSpec:
    return sweep.parse_spec(
        {
            "sweep": {
                "command": "bench_flight",
                "fixed": {"t_flight": t_flight},
                "lhs": {
                    "n": n,
                    "seed": 1,
                    "dx": {"start": 0.0, "stop": 0.02},
                    "spin": {"start": 10.0, "stop": 16.0},
                },
            }
        }
    )


def _timed_sweep(
    spec: sweep.SweepSpec,
    out: Path,
    executor: concurrent.futures.Executor | None,
    chunk: int,
    workers: int | None = None,
) -> float:
    start = time.perf_counter()
    result = sweep.run_sweep(spec, out, executor=executor, workers=workers, chunk_size=chunk)
    wall = time.perf_counter() - start
    if not result.complete or result.n_errors:
        raise RuntimeError(f"the sweep in {out} failed: {result}")
    return wall


def run(n: int, t_flight: float, chunk: int | None) -> dict[str, Any]:
    """Every measurement of the module docstring, as one JSON-ready dict."""
    from distributed import Client, LocalCluster

    sweep.SWEEP_COMMANDS["bench_flight"] = FLIGHT  # travels to workers by reference
    spec = _spec(n, t_flight)
    points = spec.points()
    size = chunk or max(1, n // 16)
    _warm()
    start, cpu = time.perf_counter(), time.process_time()
    for p in points:
        FLIGHT(p)
    bare, bare_cpu = time.perf_counter() - start, time.process_time() - cpu
    doc: dict[str, Any] = {"flight": FLIGHT_NAME, "t_flight_sqrt_R_over_g": t_flight}
    doc |= {"flights": n, "chunk_size": size, "bare_flights_per_s": n / bare}
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        _timed_sweep(_spec(2, 1.0), root / "warm", None, 1, workers=1)  # imports, first write
        cpu = time.process_time()
        inproc = _timed_sweep(spec, root / "inprocess", None, size, workers=1)
        inproc_cpu = time.process_time() - cpu
        doc["inprocess_flights_per_s"] = n / inproc
        # CPU time of this process: what other programs on a shared machine take is left out
        doc["overhead_per_task_s"] = (inproc_cpu - bare_cpu) / n
        doc["overhead_per_task_wall_s"] = (inproc - bare) / n
        doc["bare_cpu_s_per_flight"] = bare_cpu / n
        walls = {}
        for k in (1, 2):
            with concurrent.futures.ProcessPoolExecutor(max_workers=k) as pool:
                list(pool.map(_warm, range(4 * k)))
                walls[k] = _timed_sweep(spec, root / f"pool{k}", pool, size)
        doc["flights_per_s_1"] = n / walls[1]
        doc["flights_per_s_2"] = n / walls[2]
        doc["scaling_2_workers"] = walls[1] / walls[2]
        doc["process_overhead_per_task_s"] = (walls[1] - bare) / n
        with (
            LocalCluster(  # type: ignore[no-untyped-call, unused-ignore]
                n_workers=2,
                threads_per_worker=1,
                processes=True,
                host="127.0.0.1",
                dashboard_address=None,
                scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
            ) as cluster,
            Client(cluster) as client,  # type: ignore[no-untyped-call, unused-ignore]
        ):
            client.run(_warm)  # type: ignore[no-untyped-call, unused-ignore]
            executor = client.get_executor()  # type: ignore[no-untyped-call, unused-ignore]
            doc["dask_flights_per_s_2"] = n / _timed_sweep(spec, root / "dask", executor, size)
    doc["scaling_target"] = 1.8
    doc["meets_scaling_target"] = doc["scaling_2_workers"] >= 1.8
    doc["capture_study_10k_s"] = 1e4 / doc["flights_per_s_2"]
    # CPU seconds of a 10^4-flight study (flight + sweep machinery), whatever else the machine
    # runs: on two free cores its wall time is about half of this
    doc["capture_study_10k_cpu_s"] = 1e4 * (
        doc["bare_cpu_s_per_flight"] + doc["overhead_per_task_s"]
    )
    doc["usable_cores"] = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None
    doc["load_average_1min"] = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    import dask
    import pyarrow

    doc["machine"] = _common.machine_info(
        dask=str(getattr(dask, "__version__", "?")), pyarrow=pyarrow.__version__
    )
    return doc


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--flights", type=_common.positive_int, default=400)
    parser.add_argument("--t-flight", type=_common.positive_float, default=T_FLIGHT)
    parser.add_argument("--chunk-size", type=_common.positive_int, default=None)
    parser.add_argument("--quick", action="store_true", help="smoke run: 32 short flights")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    args = parser.parse_args(argv)
    n, t_flight = (32, 5.0) if args.quick else (args.flights, args.t_flight)
    doc = run(n, t_flight, args.chunk_size)
    doc["quick"] = args.quick
    doc = _common.strict_json(doc)
    if args.json:
        print(json.dumps(doc, indent=2, allow_nan=False))
        return 0
    print(
        f"Flight: {doc['flight']}, {t_flight:g} sqrt(R/g), {n} flights, "
        f"chunks of {doc['chunk_size']}"
    )
    print(f"  bare loop:            {doc['bare_flights_per_s']:9.1f} flights/s")
    print(
        f"  sweep, in process:    {doc['inprocess_flights_per_s']:9.1f} flights/s "
        f"(overhead {1e3 * doc['overhead_per_task_s']:.3f} ms per flight)"
    )
    print(f"  process pool, 1:      {doc['flights_per_s_1']:9.1f} flights/s")
    print(
        f"  process pool, 2:      {doc['flights_per_s_2']:9.1f} flights/s "
        f"(scaling {doc['scaling_2_workers']:.2f}x, target 1.8x)"
    )
    print(f"  LocalCluster, 2:      {doc['dask_flights_per_s_2']:9.1f} flights/s")
    print(f"  10^4 flights on 2 workers: {doc['capture_study_10k_s']:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
