"""Benchmark: whole commands a user waits for, as a user runs them (a fresh process each time).

Each command is started with ``python -m hovertop ...`` in a subprocess, in a temporary
folder (so the figures it writes do not land in the checkout), and its wall time is measured
from start to exit; the median of ``--repeats`` runs is reported. Numba's on-disk cache is
whatever the environment has: run once beforehand (or look at the first of the runs) to see
the compile time of a cold cache, or keep ``--warmup 1`` (the default): one untimed run of
each command first, so that a kernel changed since the last run is compiled before timing.

Bytecode: ``pip install`` byte-compiles the package, so a user's commands read ``.pyc`` files;
a source checkout in an environment with ``PYTHONDONTWRITEBYTECODE=1`` (as on the project's
machine) never gets them and recompiles hovertop's sources in every process (0.3-0.8 s per
command here). The benchmark therefore byte-compiles ``src/hovertop`` first
(``compileall``, into the git-ignored ``__pycache__``) unless ``--no-bytecode`` is given;
``bytecode_compiled`` in the JSON says which.

Commands (``--quick``: one run each of the first two):

- ``tilt --spin 10 --top-radius 0.25`` (the paper's mass window against base tilt, Sec. 5);
- ``paper`` (every number and figure of the paper);
- ``design examples/X.toml`` for every example file.

The targets of issue 8 on the project's 2-core machine: tilt < 3 s, paper < 5 s, every
design < 3 s. The machine's load average at the start is recorded (``load_average``): wall
times on a shared machine are only comparable at similar load, so the median CPU time of the
command (user + system, ``cpu_s``, its worker processes included) is reported beside it.
``paper``, ``tilt`` and the designs with a launch or tilt study hand independent parts to
forked worker processes when a second core is free (:mod:`hovertop.forked`), so on an idle
two-core machine their wall time is below their CPU time; on a loaded one the two approach.

Run ``python benchmarks/bench_commands.py`` (text) or ``--json`` (one JSON object,
``{"commands": [{"argv": [...], "wall_s": ...}, ...], ...}``).
"""

from __future__ import annotations

import os
import resource

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"  # one core: set before numpy (and its BLAS) is first imported

import argparse  # noqa: E402
import compileall  # noqa: E402
import json  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from collections.abc import Sequence  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import _common  # noqa: E402  (benchmarks/_common.py, beside this script)

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"


def commands(quick: bool) -> list[list[str]]:
    """The argv lists (after ``hovertop``) to time."""
    base = [["tilt", "--spin", "10", "--top-radius", "0.25"], ["paper"]]
    designs = [
        ["design", str(p)]
        for p in sorted(EXAMPLES.glob("*.toml"))
        if not p.stem.startswith("optimise_")  # studies for hovertop optimise, not designs
    ]
    if quick:
        return [designs[0]] if designs else base[:1]
    return base + designs


def time_command(argv: list[str], repeats: int, warmup: int = 0) -> dict[str, Any]:
    """Median wall time (s) of ``python -m hovertop argv`` over ``repeats`` fresh processes,
    after ``warmup`` untimed runs."""
    times: list[float] = []
    cpu: list[float] = []
    codes: list[int] = []
    env = dict(os.environ)
    src = str(ROOT / "src")
    env["PYTHONPATH"] = src + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    for _ in range(warmup):
        with tempfile.TemporaryDirectory() as tmp:
            subprocess.run(
                [sys.executable, "-m", "hovertop", *argv],
                cwd=tmp,
                env=env,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                check=False,
            )
    for _ in range(repeats):
        with tempfile.TemporaryDirectory() as tmp:
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            start = time.perf_counter()
            done = subprocess.run(
                [sys.executable, "-m", "hovertop", *argv],
                cwd=tmp,
                env=env,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                check=False,
            )
            times.append(time.perf_counter() - start)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu.append((after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime))
            codes.append(done.returncode)
    shown = [a.replace(str(ROOT) + os.sep, "") for a in argv]
    return {
        "argv": ["hovertop", *shown],
        "wall_s": statistics.median(times),
        "runs_s": times,
        "cpu_s": statistics.median(cpu),
        "exit_codes": codes,
    }


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--repeats",
        type=_common.positive_int,
        default=3,
        help="runs of each command; the median is reported (default 3)",
    )
    parser.add_argument(
        "--warmup",
        type=_common.nonnegative_int,
        default=1,
        help="untimed runs of each command first (numba compiles changed kernels; default 1)",
    )
    parser.add_argument(
        "--no-bytecode",
        action="store_true",
        help="do not byte-compile src/hovertop first (time the source as it is)",
    )
    parser.add_argument("--quick", action="store_true", help="smoke run: one run of one command")
    parser.add_argument("--json", action="store_true", help="print only a JSON object")
    return parser.parse_args(argv)


def run(args: argparse.Namespace) -> dict[str, Any]:
    repeats = 1 if args.quick else args.repeats
    warmup = 0 if args.quick else args.warmup
    bytecode = not args.no_bytecode
    if bytecode:  # as pip install leaves the package (see the module notes)
        compileall.compile_dir(str(ROOT / "src" / "hovertop"), quiet=1)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    rows = [time_command(c, repeats, warmup) for c in commands(args.quick)]
    return {
        "commands": rows,
        "repeats": repeats,
        "warmup": warmup,
        "bytecode_compiled": bytecode,
        "load_average": load,
        "all_succeeded": all(code == 0 for r in rows for code in r["exit_codes"]),
        "versions": _common.machine_info(),
    }


def main(argv: Sequence[str] | None = None) -> int:
    args = parse_args(argv)
    result = run(args)
    if args.json:
        print(json.dumps(_common.strict_json(result), allow_nan=False))
    else:
        print(f"load average at start: {result['load_average']:.2f}; median of {result['repeats']}")
        for row in result["commands"]:
            print(f"{row['wall_s']:8.2f} s wall {row['cpu_s']:8.2f} s cpu  {' '.join(row['argv'])}")
    return 0 if result["all_succeeded"] else 1


if __name__ == "__main__":
    sys.exit(main())
