"""Benchmark: exact spin windows for many hover heights, against a spin scan with numpy.roots.

The vectorised path computes, for ``--n-heights`` heights above the paper's current loop (Sec. 3),
the on-axis field H, H', H'' (Eq. 18), the equilibrium mass m = mu H' (Eq. 8), the disk top's
moments of inertia (a = 0.25 R: I3 = m a^2/2, I1 = m a^2/4), the coefficients of the secular
quartic (Eq. 16) and the exact spin windows (:func:`hovertop.stability.spin_window_kernel`), all
as whole-array operations. The whole pipeline is timed, best of ``--repeats``.

The baseline is the obvious approach: for a few heights, step the spin from ``--scan-step`` to
``--scan-max-spin`` and call ``numpy.roots`` on the quartic at every spin; a spin is stable when
all roots are real (|Im| <= 1e-9 max|root|) and H'' < 0. The window edges are the midpoints of
the stable/unstable transitions, so the scan is accurate to ``step/2``. The exact windows at the
same heights must agree with it to that accuracy (``accuracy_ok``).

Units: g = R = 1, mu = 1; heights in R, spins in sqrt(g/R).

One core: the BLAS/OpenMP thread counts are set to 1 below, *before* numpy is imported (so this
only takes effect when the script is run, or imported, before anything else imports numpy), and
``main`` also restricts the process to one CPU with ``os.sched_setaffinity`` where the platform
has it (restored on return).

Run ``python benchmarks/bench_windows.py`` (text) or ``--json`` (one JSON object); ``--quick``
is a smoke run of a second or two.
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"  # one core: set before numpy (and its BLAS) is first imported

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from collections.abc import Sequence  # noqa: E402
from dataclasses import dataclass  # noqa: E402
from typing import Any  # noqa: E402

import numpy as np  # noqa: E402
import numpy.typing as npt  # noqa: E402

import _common  # noqa: E402  (benchmarks/_common.py, beside this script)
from hovertop.fields.loop import CurrentLoop  # noqa: E402
from hovertop.stability import (  # noqa: E402
    SecularCoefficients,
    coefficients_from_arrays,
    spin_window_kernel,
)

FloatArray = npt.NDArray[np.float64]

#: The paper's disk top (Sec. 3): radius a = 0.25 R, moment mu = 1.
DISK_RADIUS = 0.25
MOMENT = 1.0
#: Heights of the vectorised sweep, units of R: just above h_min = R/2 (vertical stability)
#: to beyond the top of the stable range (no window there).
HEIGHT_RANGE = (0.5001, 0.66)
#: Scan heights, in order of preference: the paper's h = 0.55 (window (7.0853, 19.3162)), one
#: above h_c1 = 0.6325 (lower edge from the second minimum), then more spread over the range.
SCAN_HEIGHTS = (0.55, 0.64, 0.52, 0.60, 0.58, 0.62, 0.505, 0.65)
#: Relative size of an imaginary part that still counts as a real root in the scan.
IMAG_TOL = 1e-9

#: Accuracy of the window edges asked of the eigvals baseline (absolute, sqrt(g/R)).
EIGVALS_TOL = 1e-10

DEFAULTS = {"n_heights": 100_000, "n_scan": 4, "scan_step": 1e-3, "n_eigvals": 100}
QUICK = {"n_heights": 10_000, "n_scan": 2, "scan_step": 1e-2, "n_eigvals": 10}

TARGET_HEIGHTS_PER_S = 1e6
TARGET_SPEEDUP = 1e3
TARGET_SPEEDUP_EIGVALS = 1e3


# --------------------------------------------------------------------------------------------
# The two methods
# --------------------------------------------------------------------------------------------


def disk_coefficients(heights: FloatArray) -> tuple[SecularCoefficients, dict[str, float]]:
    """Eq. (16) coefficients of the paper's disk hovering at ``heights``; with stage timings."""
    t0 = time.perf_counter()
    H, dH, d2H = CurrentLoop().axial_derivatives(heights, 2)
    t1 = time.perf_counter()
    sign = np.where(H > 0.0, -1.0, 1.0)  # paper convention H < 0 (the loop already has it)
    H, dH, d2H = sign * H, sign * dH, sign * d2H
    mass = MOMENT * dH  # Eq. (8) with g = 1: m g = mu H'
    a2 = DISK_RADIUS * DISK_RADIUS
    coeffs = coefficients_from_arrays(mass, MOMENT, mass * a2 / 4.0, mass * a2 / 2.0, H, dH, d2H)
    t2 = time.perf_counter()
    return coeffs, {"field_s": t1 - t0, "coefficients_s": t2 - t1}


def exact_windows(heights: FloatArray) -> tuple[FloatArray, dict[str, float]]:
    """Vectorised pipeline: windows, shape (n, 2, 2) NaN-padded, and stage timings (s)."""
    coeffs, stages = disk_coefficients(heights)
    t0 = time.perf_counter()
    windows = spin_window_kernel(coeffs).windows
    stages["kernel_s"] = time.perf_counter() - t0
    return windows, stages


def scan_windows(height: float, step: float, max_spin: float) -> list[tuple[float, float]]:
    """Baseline: windows at one height from a spin scan with ``numpy.roots`` at every spin.

    Edges are midpoints of stable/unstable transitions (error <= step/2). A window still open
    at the last spin gets ``upper = inf``; one already open at the first spin gets ``step/2``.
    """
    coeffs, _ = disk_coefficients(np.array([height]))
    # Python floats (not 0-d arrays): SecularCoefficients.polynomial is cheapest with them
    values: list[Any] = [float(np.asarray(v).ravel()[0]) for v in _fields(coeffs)]
    scalar = SecularCoefficients(*values)
    vertical = scalar.B1 < 0.0  # H'' < 0 (Eq. 11)
    spins = step * np.arange(1, int(np.floor(max_spin / step + 1e-9)) + 1)
    stable = np.zeros(spins.size, dtype=bool)
    if vertical:
        for i, spin in enumerate(spins.tolist()):
            roots = np.roots(scalar.polynomial(spin))
            scale = float(np.max(np.abs(roots)))
            stable[i] = bool(np.all(np.abs(roots.imag) <= IMAG_TOL * scale))
    windows: list[tuple[float, float]] = []
    lower: float | None = 0.5 * step if stable[0] else None
    for i in np.nonzero(stable[1:] != stable[:-1])[0].tolist():
        edge = 0.5 * float(spins[i] + spins[i + 1])
        if stable[i + 1]:
            lower = edge
        else:
            assert lower is not None
            windows.append((lower, edge))
            lower = None
    if lower is not None:
        windows.append((lower, float("inf")))
    return windows


def _companions(scalar: SecularCoefficients, spins: FloatArray) -> FloatArray:
    """Companion matrices (k, 4, 4) of the monic quartic (Eq. 16) at each of ``spins``."""
    a4 = float(scalar.A4)
    k = spins.size
    mats = np.zeros((k, 4, 4))
    mats[:, 0, 0] = -float(scalar.B3) * spins / a4
    mats[:, 0, 1] = -float(scalar.A2) / a4
    mats[:, 0, 2] = -float(scalar.B1) * spins / a4
    mats[:, 0, 3] = -float(scalar.A0) / a4
    mats[:, 1, 0] = mats[:, 2, 1] = mats[:, 3, 2] = 1.0
    return mats


def _stable_eigvals(scalar: SecularCoefficients, spins: FloatArray) -> Any:
    """All four roots real (|Im| <= IMAG_TOL max|root|) at each spin: one eigvals call."""
    roots = np.linalg.eigvals(_companions(scalar, spins))
    scale = np.max(np.abs(roots), axis=1)
    return np.all(np.abs(roots.imag) <= IMAG_TOL * scale[:, None], axis=1)


def eigvals_windows(
    height: float, grid_points: int, max_spin: float, tol: float
) -> tuple[list[tuple[float, float]], int]:
    """Strong baseline: windows at one height to +-``tol`` with batched ``np.linalg.eigvals``.

    One eigvals call over the stacked companion matrices of the quartic at ``grid_points``
    spins in (0, max_spin], then bisection of every stable/unstable bracket at once (one
    eigvals call per halving, all brackets stacked) until each is shorter than 2 tol; the edge
    is the bracket's midpoint. Returns the windows and the number of eigvals calls.
    """
    coeffs, _ = disk_coefficients(np.array([height]))
    values: list[Any] = [float(np.asarray(v).ravel()[0]) for v in _fields(coeffs)]
    scalar = SecularCoefficients(*values)
    if not scalar.B1 < 0.0:  # H'' >= 0: vertically unstable at every spin (Eq. 11)
        return [], 0
    spins = np.linspace(max_spin / grid_points, max_spin, grid_points)
    stable = _stable_eigvals(scalar, spins)
    calls = 1
    idx = np.nonzero(stable[1:] != stable[:-1])[0]
    lo, hi = spins[idx], spins[idx + 1]
    lo_stable = stable[idx]
    while lo.size and np.max(hi - lo) > 2.0 * tol:
        mid = 0.5 * (lo + hi)
        mid_stable = _stable_eigvals(scalar, mid)
        calls += 1
        same = mid_stable == lo_stable
        lo = np.where(same, mid, lo)
        hi = np.where(same, hi, mid)
    edges = 0.5 * (lo + hi)
    windows: list[tuple[float, float]] = []
    lower: float | None = 0.0 if stable[0] else None  # stable down to the first grid spin
    for edge, was_stable in zip(edges.tolist(), lo_stable.tolist(), strict=True):
        if not was_stable:
            lower = edge
        else:
            windows.append((0.0 if lower is None else lower, edge))
            lower = None
    if lower is not None:
        windows.append((lower, float("inf")))
    return windows, calls


def compare_eigvals(
    heights: FloatArray,
    exact: FloatArray,
    found: list[list[tuple[float, float]]],
    spacing: float,
    max_spin: float,
) -> dict[str, Any]:
    """Exact windows against the eigvals baseline's, edge by edge.

    A height counts only where every exact window is wider than the grid spacing (narrower
    ones can fall between grid spins: the baseline cannot see them, by construction) and
    below ``max_spin``; ``eigvals_max_abs_diff`` is over those.
    """
    max_abs = 0.0
    counts_match = True
    skipped = 0
    for ex, ev in zip(exact, found, strict=True):
        ex_list = [(float(lo), float(hi)) for lo, hi in ex if not np.isnan(lo)]
        if any(hi - lo <= spacing or hi >= max_spin for lo, hi in ex_list):
            skipped += 1
            continue
        if len(ex_list) != len(ev):
            counts_match = False
            continue
        for (elo, ehi), (blo, bhi) in zip(ex_list, ev, strict=True):
            max_abs = max(max_abs, abs(elo - blo), abs(ehi - bhi))
    return {
        "eigvals_max_abs_diff": max_abs,
        "eigvals_window_counts_match": counts_match,
        "eigvals_heights_compared": len(found) - skipped,
        "eigvals_heights_unresolved": skipped,
    }


def _fields(c: SecularCoefficients) -> tuple[Any, ...]:
    return (c.A4, c.A2, c.A0, c.B3, c.B1)


def scan_heights(n: int) -> FloatArray:
    """``n`` scan heights: the preferred ones first, then evenly spread over the range."""
    base = list(SCAN_HEIGHTS[:n])
    if n > len(SCAN_HEIGHTS):
        base += np.linspace(0.51, 0.655, n - len(SCAN_HEIGHTS)).tolist()
    return np.array(sorted(base))


# --------------------------------------------------------------------------------------------
# Comparison and reporting
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Comparison:
    """Exact windows against scanned ones at the scan heights."""

    max_abs_diff: float
    max_rel_diff: float
    counts_match: bool
    accuracy_ok: bool
    rows: list[dict[str, Any]]


def compare(
    heights: FloatArray,
    exact: FloatArray,
    scanned: list[list[tuple[float, float]]],
    step: float,
    max_spin: float,
) -> Comparison:
    """Edge-by-edge differences; ok when the window counts match and |diff| <= step/2."""
    max_abs = 0.0
    max_rel = 0.0
    counts_match = True
    rows = []
    for h, ex, sc in zip(heights.tolist(), exact, scanned, strict=True):
        ex_list = [(float(lo), float(hi)) for lo, hi in ex if not np.isnan(lo)]
        rows.append({"height": h, "exact": ex_list, "scan": sc})
        if len(ex_list) != len(sc):
            counts_match = False
            continue
        for (elo, ehi), (slo, shi) in zip(ex_list, sc, strict=True):
            for e, s in ((elo, slo), (ehi, shi)):
                if np.isinf(s):  # scan ran out of spins: the exact edge must lie beyond them
                    d = 0.0 if e > max_spin - step else float("inf")
                elif np.isinf(e):
                    d = float("inf")
                else:
                    d = abs(e - s)
                max_abs = max(max_abs, d)
                if d > 0.0:
                    max_rel = max(max_rel, d / abs(e) if e != 0.0 else float("inf"))
    tolerance = 0.5 * step * (1.0 + 1e-6) + 1e-12
    ok = counts_match and max_abs <= tolerance
    return Comparison(max_abs, max_rel, counts_match, ok, rows)


def machine_info() -> dict[str, Any]:
    """Platform and library versions for the record."""
    return _common.machine_info()


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    """Command line; ``--quick`` changes the defaults, explicit options still win."""
    parser = argparse.ArgumentParser(
        description="Exact vectorised spin windows vs a numpy.roots spin scan (hovertop)."
    )
    parser.add_argument(
        "--n-heights",
        type=_common.positive_int,
        default=None,
        help=f"heights in the vectorised sweep (default {DEFAULTS['n_heights']})",
    )
    parser.add_argument(
        "--n-scan",
        type=_common.positive_int,
        default=None,
        help=f"heights scanned by the baseline (default {DEFAULTS['n_scan']})",
    )
    parser.add_argument(
        "--scan-step",
        type=_common.positive_float,
        default=None,
        help=f"spin step of the scan, sqrt(g/R) (default {DEFAULTS['scan_step']:g})",
    )
    parser.add_argument(
        "--scan-max-spin",
        type=_common.positive_float,
        default=30.0,
        help="largest spin scanned, sqrt(g/R) (default 30)",
    )
    parser.add_argument(
        "--n-eigvals",
        type=_common.positive_int,
        default=None,
        help="heights solved by the batched-eigvals baseline, evenly spread over the sweep's "
        f"range (default {DEFAULTS['n_eigvals']})",
    )
    parser.add_argument(
        "--eigvals-grid",
        type=_common.positive_int,
        default=64,
        help="spins in (0, scan-max-spin] of the eigvals baseline's first pass (default 64)",
    )
    parser.add_argument(
        "--repeats", type=_common.positive_int, default=3, help="timed runs of the vectorised path"
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="smoke run: n-heights 1e4, n-scan 2, scan-step 1e-2",
    )
    parser.add_argument("--json", action="store_true", help="print only a JSON object")
    args = parser.parse_args(argv)
    preset = QUICK if args.quick else DEFAULTS
    for key, value in preset.items():
        if getattr(args, key) is None:
            setattr(args, key, value)
    if args.scan_step >= args.scan_max_spin:
        parser.error("--scan-step must be smaller than --scan-max-spin")
    return args


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Run both methods and return the result record."""
    heights = np.linspace(*HEIGHT_RANGE, args.n_heights)
    best = float("inf")
    best_stages: dict[str, float] = {}
    windows = np.empty((0, 2, 2))
    best_cpu = float("inf")
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        c0 = time.process_time()
        windows, stages = exact_windows(heights)
        best_cpu = min(best_cpu, time.process_time() - c0)
        elapsed = time.perf_counter() - t0
        if elapsed < best:
            best, best_stages = elapsed, stages
    heights_per_s = args.n_heights / best

    subset = scan_heights(args.n_scan)
    t0 = time.perf_counter()
    scanned = [scan_windows(h, args.scan_step, args.scan_max_spin) for h in subset.tolist()]
    scan_time = time.perf_counter() - t0
    scan_rate = args.n_scan / scan_time

    exact_subset, _ = exact_windows(subset)
    cmp = compare(subset, exact_subset, scanned, args.scan_step, args.scan_max_spin)
    speedup = heights_per_s / scan_rate

    # strong baseline: one batched eigvals per height over a spin grid, then bisection
    eig_heights = np.linspace(*HEIGHT_RANGE, args.n_eigvals)
    eigvals_windows(float(eig_heights[0]), args.eigvals_grid, args.scan_max_spin, EIGVALS_TOL)
    t0 = time.perf_counter()
    c0 = time.process_time()
    eig = [
        eigvals_windows(h, args.eigvals_grid, args.scan_max_spin, EIGVALS_TOL)
        for h in eig_heights.tolist()
    ]
    eig_time = time.perf_counter() - t0
    eig_cpu = time.process_time() - c0
    eig_rate = args.n_eigvals / eig_time
    exact_eig, _ = exact_windows(eig_heights)
    eig_cmp = compare_eigvals(
        eig_heights,
        exact_eig,
        [w for w, _ in eig],
        args.scan_max_spin / args.eigvals_grid,
        args.scan_max_spin,
    )
    eig_ok = (
        eig_cmp["eigvals_window_counts_match"]
        and eig_cmp["eigvals_max_abs_diff"] <= EIGVALS_TOL * (1.0 + 1e-6)
        and eig_cmp["eigvals_heights_compared"] > 0
    )
    speedup_eig = heights_per_s / eig_rate
    return {
        "heights_per_s": heights_per_s,
        "speedup_vs_scan": speedup,
        "speedup_vs_eigvals_scan": speedup_eig,
        "kernel_heights_per_s": args.n_heights / best_stages["kernel_s"],
        "heights_per_cpu_s": args.n_heights / best_cpu if best_cpu > 0 else float("inf"),
        "eigvals_heights_per_s": eig_rate,
        "eigvals_time_s": eig_time,
        "eigvals_heights_per_cpu_s": args.n_eigvals / eig_cpu if eig_cpu > 0 else float("inf"),
        "n_eigvals": args.n_eigvals,
        "eigvals_grid": args.eigvals_grid,
        "eigvals_tol": EIGVALS_TOL,
        "eigvals_calls_per_height": float(np.mean([c for _, c in eig])),
        **eig_cmp,
        "eigvals_accuracy_ok": eig_ok,
        "meets_target_speedup_vs_eigvals": speedup_eig >= TARGET_SPEEDUP_EIGVALS,
        "max_rel_diff": cmp.max_rel_diff,
        "max_abs_diff": cmp.max_abs_diff,
        "accuracy_ok": cmp.accuracy_ok,
        "window_counts_match": cmp.counts_match,
        "n_heights": args.n_heights,
        "height_range": list(HEIGHT_RANGE),
        "heights_with_window": int(np.sum(~np.isnan(windows[:, 0, 0]))),
        "repeats": args.repeats,
        "best_time_s": best,
        "stage_times_s": best_stages,
        "n_scan": args.n_scan,
        "scan_step": args.scan_step,
        "scan_max_spin": args.scan_max_spin,
        "scan_roots_calls": int(args.n_scan * np.floor(args.scan_max_spin / args.scan_step)),
        "scan_time_s": scan_time,
        "scan_heights_per_s": scan_rate,
        "scan_windows": cmp.rows,
        "meets_target_heights_per_s": heights_per_s >= TARGET_HEIGHTS_PER_S,
        "meets_target_speedup": speedup >= TARGET_SPEEDUP,
        "threads": {v: os.environ.get(v) for v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS")},
        "loadavg": list(os.getloadavg()),
        "versions": machine_info(),
    }


def _fmt_windows(windows: list[tuple[float, float]]) -> str:
    return ", ".join(f"({lo:.6f}, {hi:.6f})" for lo, hi in windows) or "none"


def report(r: dict[str, Any]) -> str:
    """Human-readable summary of a result record."""
    v = r["versions"]
    st = r["stage_times_s"]
    lines = [
        "hovertop spin-window benchmark (paper's disk a = 0.25 R over the current loop)",
        f"  platform  {v['platform']} ({v['processor']}, {v['cpu_count']} CPUs; run on 1)",
        f"  versions  python {v['python']}, numpy {v['numpy']}, scipy {v['scipy']}, "
        f"hovertop {v['hovertop']}",
        "",
        f"vectorised exact windows: {r['n_heights']} heights in "
        f"[{r['height_range'][0]}, {r['height_range'][1]}] R, best of {r['repeats']}",
        f"  time      {r['best_time_s'] * 1e3:.2f} ms  (field {st['field_s'] * 1e3:.2f}, "
        f"coefficients {st['coefficients_s'] * 1e3:.2f}, kernel {st['kernel_s'] * 1e3:.2f})",
        f"  rate      {r['heights_per_s']:.4g} heights/s  (target >= {TARGET_HEIGHTS_PER_S:.0e}: "
        f"{'met' if r['meets_target_heights_per_s'] else 'MISSED'})",
        f"  windows   {r['heights_with_window']} heights have a stable spin window; the "
        f"kernel alone {r['kernel_heights_per_s']:.4g} heights/s",
        "",
        f"baseline scan: {r['n_scan']} heights, spin {r['scan_step']:g}..{r['scan_max_spin']:g} "
        f"step {r['scan_step']:g}, numpy.roots per spin ({r['scan_roots_calls']} calls)",
        f"  time      {r['scan_time_s']:.3f} s  ({r['scan_heights_per_s']:.4g} heights/s)",
        f"  speedup   {r['speedup_vs_scan']:.4g}x  (target >= {TARGET_SPEEDUP:.0f}x: "
        f"{'met' if r['meets_target_speedup'] else 'MISSED'})",
        "",
        f"strong baseline: {r['n_eigvals']} heights, one batched np.linalg.eigvals over "
        f"{r['eigvals_grid']} companion matrices, then bisection to {r['eigvals_tol']:g} "
        f"({r['eigvals_calls_per_height']:.1f} eigvals calls per height)",
        f"  time      {r['eigvals_time_s']:.3f} s  ({r['eigvals_heights_per_s']:.4g} heights/s)",
        f"  speedup   {r['speedup_vs_eigvals_scan']:.4g}x  (target >= "
        f"{TARGET_SPEEDUP_EIGVALS:.0f}x: "
        f"{'met' if r['meets_target_speedup_vs_eigvals'] else 'MISSED'})",
        f"  accuracy  max |exact - eigvals| {r['eigvals_max_abs_diff']:.3g} over "
        f"{r['eigvals_heights_compared']} heights ({r['eigvals_heights_unresolved']} with a "
        f"window narrower than the grid), counts "
        f"{'match' if r['eigvals_window_counts_match'] else 'DIFFER'}: "
        f"{'OK' if r['eigvals_accuracy_ok'] else 'FAILED'}",
        "",
        "accuracy (exact vs scan, allowed |diff| <= step/2):",
    ]
    for row in r["scan_windows"]:
        lines.append(
            f"  h = {row['height']:.4f}  exact {_fmt_windows(row['exact'])}"
            f"  scan {_fmt_windows(row['scan'])}"
        )
    lines.append(
        f"  max |diff| {r['max_abs_diff']:.3g}, max rel diff {r['max_rel_diff']:.3g}, "
        f"window counts {'match' if r['window_counts_match'] else 'DIFFER'}: "
        f"{'OK' if r['accuracy_ok'] else 'FAILED'}"
    )
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; 0 when the exact windows agree with both baselines' (scan, eigvals)."""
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
    return 0 if result["accuracy_ok"] and result["eigvals_accuracy_ok"] else 1


if __name__ == "__main__":
    sys.exit(main())
