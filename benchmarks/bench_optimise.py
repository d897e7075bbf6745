"""Benchmark: trials per second of ``hovertop optimise`` on one worker and on two.

The study is ``examples/optimise_ferrite_ring.toml`` (a ferrite ring base, a top of parts,
mass tolerance by the on-axis theory, the ballast solved for the middle of the mass window at
every trial) or, with ``--study paper``, ``examples/optimise_paper_loop.toml`` (the current
loop, a disk top whose mass is fixed by the hover; about 50 times cheaper per trial). The
same seeded trials run with ``workers=1`` (in this process) and ``workers=2`` (a pool of two
processes, :func:`hovertop.executors.open_executor`); no confirmation, no sensitivities, no
storage. ``trials_per_s`` = trials / wall time of :func:`hovertop.optimise.run_study` (the
pool's start-up included), ``speedup_2_vs_1`` their ratio (ideal 2 on two free cores; the
samplers' ask/tell run in the parent between rounds, so the ratio is below 2). The baseline is
the one-worker run in the same process.

``same_trials`` checks that both runs evaluated the same parameters (the rounds of ``batch``
trials do not depend on the number of workers); the exit status is 1 when they differ.

Run ``python benchmarks/bench_optimise.py`` (text) or ``--json``; ``--quick`` is a smoke run
of a few seconds (the paper study, 8 trials).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"  # one core per worker: set before numpy is first imported

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
from collections.abc import Sequence  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

import optuna  # noqa: E402

from _common import machine_info, positive_int, strict_json  # noqa: E402
from hovertop.optimise import load_study, run_study  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
STUDIES = {
    "ferrite": EXAMPLES / "optimise_ferrite_ring.toml",
    "paper": EXAMPLES / "optimise_paper_loop.toml",
}


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    """Command line; ``--quick`` changes the defaults, explicit options still win."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--study", choices=sorted(STUDIES), default=None)
    parser.add_argument("--trials", type=positive_int, default=None, help="trials per run")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--quick", action="store_true", help="smoke run (a few seconds)")
    args = parser.parse_args(argv)
    if args.study is None:
        args.study = "paper" if args.quick else "ferrite"
    if args.trials is None:
        args.trials = 8 if args.quick else 32
    return args


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Both runs and the record."""
    study = load_study(STUDIES[args.study])
    out: dict[str, Any] = {"study": str(STUDIES[args.study].name), "trials": args.trials}
    params = []
    for workers in (1, 2):
        result = run_study(
            study, trials=args.trials, workers=workers, confirm=False, sensitivity=False
        )
        out[f"wall_s_{workers}_worker"] = result.wall_s
        out[f"trials_per_s_{workers}_worker"] = args.trials / result.wall_s
        out[f"failed_trials_{workers}_worker"] = result.trials_failed
        params.append([h["parameters"] for h in result.history])
    out["speedup_2_vs_1"] = out["trials_per_s_2_worker"] / out["trials_per_s_1_worker"]
    out["same_trials"] = params[0] == params[1]
    out["usable_cpus"] = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None
    out["machine"] = machine_info(optuna=optuna.__version__)
    return out


def main(argv: Sequence[str] | None = None) -> int:
    """Run the benchmark; 0 when both runs evaluated the same trials."""
    args = parse_args(argv)
    out = run(args)
    if args.json:
        print(json.dumps(strict_json(out), indent=2))
    else:
        print(f"study {out['study']}, {out['trials']} trials per run")
        for w in (1, 2):
            print(
                f"  {w} worker{'s' if w > 1 else ''}: {out[f'trials_per_s_{w}_worker']:.3g} "
                f"trials/s ({out[f'wall_s_{w}_worker']:.3g} s)"
            )
        print(f"  speed-up 2 vs 1: {out['speedup_2_vs_1']:.3g}; same trials: {out['same_trials']}")
    return 0 if out["same_trials"] else 1


if __name__ == "__main__":
    sys.exit(main())
