"""Benchmark: field and gradient per point, hovertop's closed forms against magpylib.

For each source (a current loop, a magnetised disk, a ring magnet and a rectangular plate) the
script draws ``--n-points`` random points in the hover region above it and times, best of
``--repeats``:

* **hovertop**: ``field_and_gradient_si(points)``, one vectorised call that returns B (n, 3)
  and the closed-form gradient dB_i/dx_j (n, 3, 3);
* **magpylib**, the same source built from the same numbers in magpylib 6
  (``current.Circle``, ``magnet.Cylinder``, ``magnet.CylinderSegment``, ``magnet.Cuboid``):
  magpylib gives no gradient, so B and its gradient by central differences take 7 field
  evaluations (the point and +-h along x, y, z), done as **one** vectorised ``getB`` call on
  the 7 n stacked points (its fastest use). Step h = 1e-5 of the source's size.

``speedup_vs_magpylib`` is the ratio of the two times. The central differences are less
accurate (~1e-9 relative) than the closed form (~1e-13, see ``tests/test_magnets.py``), so
this comparison favours magpylib; ``speedup_vs_magpylib_richardson`` is the ratio against a
magpylib gradient as accurate as hovertop's (Richardson extrapolation over 3 steps, 19 field
evaluations, again one call). Field-only ratios (``field_speedup``, ``field_only`` timings)
are reported too, as is magpylib's bare cylindrical core kernel (``magpylib.core``, no input
checks, field only) for the loop and the disk, and the paper-units
``CurrentLoop.field_and_gradient`` for the loop.

Equal accuracy is checked, not assumed: hovertop's B must agree with magpylib's to 1e-10
(``FIELD_RTOL``) and magpylib's central-difference gradient must agree with hovertop's to its
own truncation level, 1e-6 (``GRADIENT_RTOL``); the exit status is 1 otherwise.

Units: SI (metres, tesla). One core: thread counts are set to 1 before numpy is imported, and
``main`` pins the process to one CPU where the platform allows (restored on return).

Run ``python benchmarks/bench_fields.py`` (text), ``--json`` (one JSON object) or ``--quick``
(a smoke run of a few seconds).
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"  # one core: set before numpy (and its BLAS) is first imported

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Callable, Sequence  # noqa: E402
from dataclasses import dataclass  # noqa: E402
from typing import Any  # noqa: E402

import magpylib  # noqa: E402
import numpy as np  # noqa: E402
import numpy.typing as npt  # noqa: E402

import _common  # noqa: E402  (benchmarks/_common.py, beside this script)
from hovertop.fields import CurrentLoop  # noqa: E402
from hovertop.fields.magnets import CircularCoil, CuboidMagnet, CylinderMagnet  # noqa: E402

FloatArray = npt.NDArray[np.float64]
magpy: Any = magpylib

#: hovertop's B vs magpylib's: two closed forms in float64 (tests measure <= 3e-13).
FIELD_RTOL = 1e-10
#: magpylib's central-difference gradient (h = 1e-5 size) vs hovertop's closed form:
#: truncation (h/d)^2 and rounding eps d/h, both below ~1e-8 in the hover region.
GRADIENT_RTOL = 1e-6
#: Central-difference step, relative to the source's size.
RELATIVE_STEP = 1e-5
#: The issue's target: at least 5x magpylib's vectorised call for the loop and the disk.
TARGET_SPEEDUP = 5.0
TARGETED = ("loop", "disk")

DEFAULTS = {"n_points": 100_000, "repeats": 3}
QUICK = {"n_points": 10_000, "repeats": 2}


@dataclass(frozen=True)
class Case:
    """One source in hovertop and in magpylib, and where its hover region is."""

    name: str
    source: Any
    magpylib: Any
    size_m: float
    radius_m: float  # lateral extent of the hover region's box is 0.3 of this
    top_m: float  # hover region: top + (0.3 .. 1.2) radius
    core: Callable[[FloatArray], FloatArray] | None = None


def make_cases() -> list[Case]:
    """The benchmarked sources: the paper's loop and three real bases, in SI units."""
    a = 0.05
    coil = CircularCoil(radius_m=a, current_A=-250.0)
    disk = CylinderMagnet(radius_m=a, thickness_m=0.01, polarization_T=-1.2, z_center_m=-0.005)
    ring = CylinderMagnet(
        radius_m=a, thickness_m=0.015, polarization_T=-0.38, inner_radius_m=0.02, z_center_m=-0.0075
    )
    plate = CuboidMagnet(
        length_m=0.1, width_m=0.1, thickness_m=0.02, polarization_T=-0.4, z_center_m=-0.01
    )

    def loop_core(pts: FloatArray) -> FloatArray:
        n = pts.shape[0]
        r = np.hypot(pts[:, 0], pts[:, 1])
        return np.asarray(
            magpy.core.current_circle_Hfield(np.full(n, a), r, pts[:, 2], np.full(n, -250.0))
        )

    def disk_core(pts: FloatArray) -> FloatArray:
        n = pts.shape[0]
        r = np.hypot(pts[:, 0], pts[:, 1]) / a
        z = (pts[:, 2] + 0.005) / a
        return np.asarray(magpy.core.magnet_cylinder_axial_Bfield(np.full(n, 0.1), r, z))

    return [
        Case(
            "loop",
            coil,
            magpy.current.Circle(diameter=2 * a, current=-250.0),
            2 * a,
            a,
            0.0,
            loop_core,
        ),
        Case(
            "disk",
            disk,
            magpy.magnet.Cylinder(
                dimension=(2 * a, 0.01), polarization=(0, 0, -1.2), position=(0, 0, -0.005)
            ),
            2 * a,
            a,
            0.0,
            disk_core,
        ),
        Case(
            "ring",
            ring,
            magpy.magnet.CylinderSegment(
                dimension=(0.02, a, 0.015, 0, 360),
                polarization=(0, 0, -0.38),
                position=(0, 0, -0.0075),
            ),
            2 * a,
            a,
            0.0,
        ),
        Case(
            "plate",
            plate,
            magpy.magnet.Cuboid(
                dimension=(0.1, 0.1, 0.02), polarization=(0, 0, -0.4), position=(0, 0, -0.01)
            ),
            0.1,
            0.05,
            0.0,
        ),
    ]


def hover_points(case: Case, n: int, seed: int = 0) -> FloatArray:
    """n random points, |x|, |y| <= 0.3 a and 0.3 a <= z - top <= 1.2 a."""
    rng = np.random.default_rng(seed)
    a = case.radius_m
    pts = np.empty((n, 3))
    pts[:, :2] = rng.uniform(-0.3 * a, 0.3 * a, (n, 2))
    pts[:, 2] = case.top_m + rng.uniform(0.3 * a, 1.2 * a, n)
    return pts


def magpylib_field_and_gradient(
    source: Any, pts: FloatArray, step: float, levels: int = 1
) -> tuple[FloatArray, FloatArray]:
    """B from magpylib and its gradient by central differences, in one getB call.

    ``levels = 1`` is the plain central difference (7 field evaluations per point);
    ``levels = 3`` adds steps h/2 and h/4 and Richardson's extrapolation (19 evaluations).
    """
    n = pts.shape[0]
    offsets = [np.zeros(3)]
    steps = [step / 2**k for k in range(levels)]
    for h in steps:
        for j in range(3):
            e = np.zeros(3)
            e[j] = h
            offsets.extend([e, -e])
    stacked = (pts[None, :, :] + np.array(offsets)[:, None, :]).reshape(-1, 3)
    B_all = np.asarray(source.getB(stacked)).reshape(len(offsets), n, 3)
    estimates = []
    for k, h in enumerate(steps):
        G = np.empty((n, 3, 3))
        for j in range(3):
            plus, minus = B_all[1 + 6 * k + 2 * j], B_all[2 + 6 * k + 2 * j]
            G[:, :, j] = (plus - minus) / (2.0 * h)
        estimates.append(G)
    factor = 4.0
    while len(estimates) > 1:
        estimates = [
            estimates[i + 1] + (estimates[i + 1] - estimates[i]) / (factor - 1.0)
            for i in range(len(estimates) - 1)
        ]
        factor *= 4.0
    return B_all[0], estimates[0]


def best_time(fn: Callable[[], object], repeats: int) -> float:
    """Best wall time of ``repeats`` calls, seconds (one warm-up call first)."""
    fn()
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return float(best)


def rel_err(a: FloatArray, b: FloatArray) -> float:
    """max over points of |a - b| / |b| (vector or matrix norm)."""
    axes = tuple(range(1, a.ndim))
    return float(np.max(np.sqrt(np.sum((a - b) ** 2, axis=axes) / np.sum(b**2, axis=axes))))


def bench_case(case: Case, n: int, repeats: int) -> dict[str, Any]:
    """Timings, ratios and accuracy of one source."""
    pts = hover_points(case, n)
    step = RELATIVE_STEP * case.size_m
    B, G = case.source.field_and_gradient_si(pts)
    B_m, G_m = magpylib_field_and_gradient(case.magpylib, pts, step)
    field_err = rel_err(B, B_m)
    gradient_err = rel_err(G_m, G)

    t_ours = best_time(lambda: case.source.field_and_gradient_si(pts), repeats)
    t_ours_field = best_time(lambda: case.source.field_si(pts), repeats)
    t_magpy = best_time(lambda: magpylib_field_and_gradient(case.magpylib, pts, step), repeats)
    t_magpy_field = best_time(lambda: case.magpylib.getB(pts), repeats)
    t_magpy_rich = best_time(
        lambda: magpylib_field_and_gradient(case.magpylib, pts, step, levels=3), repeats
    )
    out: dict[str, Any] = {
        "points_per_s": n / t_ours,
        "speedup_vs_magpylib": t_magpy / t_ours,
        "speedup_vs_magpylib_richardson": t_magpy_rich / t_ours,
        "field_speedup": t_magpy_field / t_ours_field,
        "hovertop_s": t_ours,
        "hovertop_field_only_s": t_ours_field,
        "magpylib_s": t_magpy,
        "magpylib_richardson_s": t_magpy_rich,
        "magpylib_field_only_s": t_magpy_field,
        "field_rel_err": field_err,
        "magpylib_fd_gradient_rel_err": gradient_err,
        "accuracy_ok": field_err <= FIELD_RTOL and gradient_err <= GRADIENT_RTOL,
    }
    if case.core is not None:
        core = case.core
        t_core = best_time(lambda: core(pts), repeats)
        out["magpylib_core_field_only_s"] = t_core
        out["speedup_vs_7_core_calls"] = 7.0 * t_core / t_ours
    if case.name == "loop":
        # the dimensionless paper API, CurrentLoop.field_and_gradient (one kernel pass)
        loop = CurrentLoop(radius=1.0, center_field=-1.0)
        x = pts / case.radius_m
        out["paper_api_field_and_gradient_s"] = best_time(
            lambda: loop.field_and_gradient(x), repeats
        )
        out["paper_api_speedup_vs_magpylib"] = t_magpy / out["paper_api_field_and_gradient_s"]
    return out


def machine_info() -> dict[str, Any]:
    """Platform and library versions for the record."""
    return _common.machine_info(magpylib=magpy.__version__)


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    """Command line; ``--quick`` changes the defaults, explicit options still win."""
    parser = argparse.ArgumentParser(
        description="Field + gradient per point: hovertop's closed forms vs magpylib."
    )
    parser.add_argument("--n-points", type=_common.positive_int, default=None, help="points (1e5)")
    parser.add_argument("--repeats", type=_common.positive_int, default=None, help="best of (3)")
    parser.add_argument("--quick", action="store_true", help="smoke run: 1e4 points, best of 2")
    parser.add_argument("--json", action="store_true", help="print only a JSON object")
    args = parser.parse_args(argv)
    defaults = QUICK if args.quick else DEFAULTS
    for key, value in defaults.items():
        if getattr(args, key) is None:
            setattr(args, key, value)
    return args


def run(args: argparse.Namespace) -> dict[str, Any]:
    """All sources; the overall numbers are the minimum over them."""
    per_source = {case.name: bench_case(case, args.n_points, args.repeats) for case in make_cases()}
    targeted = [per_source[name] for name in TARGETED]
    return {
        "points_per_s": min(r["points_per_s"] for r in per_source.values()),
        "speedup_vs_magpylib": min(r["speedup_vs_magpylib"] for r in per_source.values()),
        "speedup_vs_magpylib_targeted": min(r["speedup_vs_magpylib"] for r in targeted),
        "meets_target_speedup": all(r["speedup_vs_magpylib"] >= TARGET_SPEEDUP for r in targeted),
        "target_speedup": TARGET_SPEEDUP,
        "accuracy_ok": all(r["accuracy_ok"] for r in per_source.values()),
        "n_points": args.n_points,
        "repeats": args.repeats,
        "relative_step": RELATIVE_STEP,
        "sources": per_source,
        "versions": machine_info(),
    }


def report(r: dict[str, Any]) -> str:
    """Human-readable summary."""
    v = r["versions"]
    lines = [
        "bench_fields: B and dB/dx per point, hovertop closed forms vs magpylib (SI units)",
        f"  platform  {v['platform']} ({v['processor']}, {v['cpu_count']} CPUs; run on 1)",
        f"  versions  python {v['python']}, numpy {v['numpy']}, scipy {v['scipy']}, "
        f"magpylib {v['magpylib']}, hovertop {v['hovertop']}",
        f"  {r['n_points']} points in the hover region, best of {r['repeats']}",
        "",
        f"  {'source':6} {'hovertop':>10} {'magpylib':>10} {'speedup':>8} {'rich.':>7} "
        f"{'field x':>8} {'pts/s':>9} {'B err':>8} {'FD G err':>9}",
    ]
    for name, s in r["sources"].items():
        lines.append(
            f"  {name:6} {1e3 * s['hovertop_s']:8.1f}ms {1e3 * s['magpylib_s']:8.1f}ms "
            f"{s['speedup_vs_magpylib']:7.1f}x {s['speedup_vs_magpylib_richardson']:6.1f}x "
            f"{s['field_speedup']:7.2f}x {s['points_per_s']:9.3g} {s['field_rel_err']:8.1e} "
            f"{s['magpylib_fd_gradient_rel_err']:9.1e}"
        )
    for name, s in r["sources"].items():
        if "magpylib_core_field_only_s" in s:
            lines.append(
                f"  {name}: magpylib core kernel (field only, cylindrical) "
                f"{1e3 * s['magpylib_core_field_only_s']:.1f} ms; 7 such calls are "
                f"{s['speedup_vs_7_core_calls']:.1f}x hovertop's field + gradient"
            )
    loop = r["sources"].get("loop", {})
    if "paper_api_field_and_gradient_s" in loop:
        lines.append(
            "  loop: paper-units CurrentLoop.field_and_gradient (loop.py's series switch) "
            f"{1e3 * loop['paper_api_field_and_gradient_s']:.1f} ms, "
            f"{loop['paper_api_speedup_vs_magpylib']:.1f}x magpylib"
        )
    lines += [
        "",
        f"  overall: {r['points_per_s']:.3g} points/s, speedup {r['speedup_vs_magpylib']:.1f}x "
        f"(target >= {r['target_speedup']:g}x for {', '.join(TARGETED)}: "
        f"{'met' if r['meets_target_speedup'] else 'NOT met'}); accuracy "
        f"{'OK' if r['accuracy_ok'] else 'FAILED'}",
    ]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns 0 when every source agrees with magpylib, 1 otherwise."""
    args = parse_args(argv)
    previous = _common.pin_one_cpu()
    try:
        result = run(args)
    finally:
        if previous is not None:
            os.sched_setaffinity(0, previous)
    if args.json:
        print(json.dumps(_common.strict_json(result), allow_nan=False))
    else:
        print(report(result))
    return 0 if result["accuracy_ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
