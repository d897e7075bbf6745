"""Mutation check: do the tests notice a 1-2 % error in the physics?

Usage::

    python tools/mutate.py [--json] [--only NAME ...] [--jobs N] [--list]

Each mutation below changes one physics constant, sign or unit conversion in ``src/hovertop``
by 1-2 % (a (name, file, old text, new text, test files) entry). For each, a scratch copy of
the repository (``src/``, ``tests/``, ``examples/`` and ``pyproject.toml`` in a temporary
folder) gets that one change, and ``pytest -x -q -p no:cacheprovider`` runs the mutation's test
files with ``PYTHONPATH`` pointing at the scratch ``src``. A mutation "survives" when those tests
still pass: a gap in the tests. At most two mutations run at a time (``--jobs``, default 2).

Before anything runs, every old text is checked to occur exactly once in its file, so that a
refactoring which moves the code makes this tool fail loudly instead of testing nothing. Then
the chosen mutations' test files run once on an unmutated copy: tests that already fail there
(e.g. a test written ahead of a fix on another branch) are reported and deselected in every
mutant run, so that they cannot "kill" a mutation.

Output: one line per mutation and a summary, or with ``--json``
``{"mutations": [{"name": ..., "file": ..., "survived": ...}], "survived": N}``. The exit
status is 0 when the run completed (whatever survived), 2 on a stale mutation entry.
Not part of the default test run: it takes tens of minutes on two cores.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Mutation:
    name: str
    file: str  # relative to src/hovertop
    old: str
    new: str
    tests: tuple[str, ...]  # test files, relative to tests/


MUTATIONS: tuple[Mutation, ...] = (
    Mutation(
        "tilted-base sideways gravity +2 %",
        "dynamics.py",
        "return np.array([-math.sin(t), 0.0, -math.cos(t)])",
        "return np.array([-1.02 * math.sin(t), 0.0, -math.cos(t)])",
        ("test_linearize.py",),
    ),
    Mutation(
        "design report grams +2 %",
        "design.py",
        "return s.to_si(Quantity.MASS, 1.0) * 1e3",
        "return s.to_si(Quantity.MASS, 1.0) * 1.02e3",
        ("test_design_by_hand.py", "test_design.py"),
    ),
    Mutation(
        "disk I1 = m a^2/4.08 (-2 %)",
        "top.py",
        "return cls(mass=m, I1=m * a * a / 4.0, I3=m * a * a / 2.0, moment=moment)",
        "return cls(mass=m, I1=m * a * a / 4.08, I3=m * a * a / 2.0, moment=moment)",
        (
            "test_top.py",
            "test_stability.py",
            "test_paper.py",
            "test_linearize.py",
            "test_flights_at_edges.py",
        ),
    ),
    Mutation(
        "disk I1 -2 %, as seen by the linearisation and the flights",
        "top.py",
        "return cls(mass=m, I1=m * a * a / 4.0, I3=m * a * a / 2.0, moment=moment)",
        "return cls(mass=m, I1=m * a * a / 4.08, I3=m * a * a / 2.0, moment=moment)",
        ("test_linearize.py", "test_flights_at_edges.py"),
    ),
    Mutation(
        "loop H'' +2 %",
        "fields/loop.py",
        "out[n + 1] = -((2 * n + 3) * zz * out[n] + n * (n + 2) * previous) / one_plus",
        "out[n + 1] = (1.02 if n == 1 else 1.0) * -((2 * n + 3) * zz * out[n] "
        "+ n * (n + 2) * previous) / one_plus",
        ("test_fields.py", "test_equilibrium.py", "test_stability.py", "test_paper.py"),
    ),
    Mutation(
        "Eq. 16 omega^2 term 2 m H -> 2.02 m H",
        "stability.py",
        "A2=-mu * (i1 * h2 + 2.0 * m * h0),",
        "A2=-mu * (i1 * h2 + 2.02 * m * h0),",
        ("test_stability.py", "test_paper.py"),
    ),
    Mutation(
        "Eq. 16 constant term H'^2/2 -> 0.51 H'^2",
        "stability.py",
        "A0=-(mu**2) * (0.5 * h1 * h1 - h0 * h2),",
        "A0=-(mu**2) * (0.51 * h1 * h1 - h0 * h2),",
        ("test_stability.py", "test_paper.py"),
    ),
    Mutation(
        "Eq. 8 lift +1 %",
        "equilibrium.py",
        "return -moment * np.sign(H) * dH",
        "return -1.01 * moment * np.sign(H) * dH",
        ("test_equilibrium.py", "test_region.py", "test_paper.py"),
    ),
    Mutation(
        "adiabatic lateral stiffness -1 %",
        "adiabatic.py",
        "lateral=mu * (dH * dH - 2.0 * H * d2H) / (4.0 * abs(H))",
        "lateral=mu * (dH * dH - 2.0 * H * d2H) / (4.04 * abs(H))",
        ("test_adiabatic.py", "test_design_by_hand.py"),
    ),
    Mutation(
        "Eq. 19 tolerance percent +1 %",
        "region.py",
        "return 100.0 * (self.upper - self.lower) / self.upper",
        "return 101.0 * (self.upper - self.lower) / self.upper",
        ("test_region.py", "test_paper.py"),
    ),
    Mutation(
        "standard gravity +1 %",
        "units.py",
        "STANDARD_GRAVITY: float = constants.g",
        "STANDARD_GRAVITY: float = constants.g * 1.01",
        ("test_units.py", "test_si.py", "test_design_by_hand.py"),
    ),
    Mutation(
        "mass unit m0 +1 %",
        "units.py",
        "return self.moment_Am2 * self.field_T / (self.gravity_m_s2 * self.length_m)",
        "return 1.01 * self.moment_Am2 * self.field_T / (self.gravity_m_s2 * self.length_m)",
        ("test_units.py", "test_si.py", "test_design_by_hand.py"),
    ),
    Mutation(
        "frequency unit sqrt(g/R) +1 %",
        "units.py",
        "return math.sqrt(self.gravity_m_s2 / self.length_m)",
        "return 1.01 * math.sqrt(self.gravity_m_s2 / self.length_m)",
        ("test_units.py", "test_si.py", "test_design_by_hand.py"),
    ),
    Mutation(
        "rad/s -> rpm +1 %",
        "units.py",
        "return omega * 60.0 / (2.0 * math.pi)",
        "return omega * 60.6 / (2.0 * math.pi)",
        ("test_units.py", "test_design_by_hand.py"),
    ),
    Mutation(
        "vacuum permeability +1 % (SI magnets)",
        "fields/magnets.py",
        "MU_0: float = mu_0",
        "MU_0: float = mu_0 * 1.01",
        ("test_magnets.py", "test_design_by_hand.py"),
    ),
    Mutation(
        "cylinder magnet on-axis B_z +1 %",
        "fields/magnets.py",
        "out[0] = 0.5 * np.where(outside, stable, ub / sb - ut / st)",
        "out[0] = 0.505 * np.where(outside, stable, ub / sb - ut / st)",
        ("test_magnets.py", "test_design_by_hand.py"),
    ),
    Mutation(
        "point dipole field -1 %",
        "fields/dipole.py",
        "return out / (4.0 * np.pi * r[:, None] ** 3)",
        "return out / (4.04 * np.pi * r[:, None] ** 3)",
        ("test_fields.py", "test_equilibrium.py"),
    ),
    Mutation(
        "top moment B_r V / mu0 +1 % (parts)",
        "presets.py",
        'moment_Am2=require_real("remanence_T", remanence_T, "T") * volume / mu_0,',
        'moment_Am2=require_real("remanence_T", remanence_T, "T") * 1.01 * volume / mu_0,',
        ("test_design_by_hand.py", "test_design.py"),
    ),
    Mutation(
        "base temperature coefficient +2 %",
        "design.py",
        "factor_b = 1.0 + design.base_coefficient_per_K",
        "factor_b = 1.0 + 1.02 * design.base_coefficient_per_K",
        ("test_design_by_hand.py", "test_design.py"),
    ),
    Mutation(
        "full-model magnetic force +1 % (linearisation; hovertop.model, shared by all paths)",
        "model.py",
        "    ft[1] = mu * f1 + mass * p[5]\n",
        "    ft[1] = 1.01 * mu * f1 + mass * p[5]\n",
        ("test_linearize.py", "test_tilt.py"),
    ),
    Mutation(
        "finite magnet: lever-arm torque +1 %",
        "finite_magnet.py",
        "torque = (np.cross(lever, dF) + np.cross(m_q, H)).sum(axis=1)",
        "torque = (1.01 * np.cross(lever, dF) + np.cross(m_q, H)).sum(axis=1)",
        ("test_finite_magnet.py",),
    ),
    Mutation(
        "finite magnet: force (M . grad) B +1 %",
        "finite_magnet.py",
        "    force = dF.sum(axis=1)\n",
        "    force = 1.01 * dF.sum(axis=1)\n",
        ("test_finite_magnet.py",),
    ),
    Mutation(
        "magnetic force F_z +1 % (flights; hovertop.model, shared by all paths)",
        "model.py",
        "    ft[2] = mu * f2 + mass * p[6]\n",
        "    ft[2] = 1.01 * mu * f2 + mass * p[6]\n",
        ("test_flights_at_edges.py", "test_fastpath.py"),
    ),
    Mutation(
        "torque mu n x H +1 % (flights; hovertop.model)",
        "model.py",
        "    ft[4] = mu * t1\n",
        "    ft[4] = 1.01 * mu * t1\n",
        ("test_flights_at_edges.py", "test_fastpath.py"),
    ),
    Mutation(
        "magnetic force F_x +1 % (hovertop.model, shared by all paths)",
        "model.py",
        "    ft[0] = mu * f0 + mass * p[4]\n",
        "    ft[0] = 1.01 * mu * f0 + mass * p[4]\n",
        ("test_fastpath.py",),
    ),
    Mutation(
        "translational drag +2 % (hovertop.model friction)",
        "model.py",
        "    out[2] = -mass * c * vz\n",
        "    out[2] = -1.02 * mass * c * vz\n",
        ("test_eom.py",),
    ),
    Mutation(
        "spin-down sub-flow rate +2 % (hovertop.model.spin_decay)",
        "model.py",
        "    rate = k / I3\n",
        "    rate = 1.02 * k / I3\n",
        ("test_eom.py",),
    ),
    Mutation(
        "intrinsic s in the body's rate about n +2 % (hovertop.model.axial_rate)",
        "model.py",
        "    return (1.0 / I3 - 1.0 / I1) * L_n - params[11] / I3\n",
        "    return (1.0 / I3 - 1.0 / I1) * L_n - 1.02 * params[11] / I3\n",
        ("test_intrinsic.py",),
    ),
    Mutation(
        "linearisation: ell = I3 Omega_s + s with s +2 % (hovertop.linearize)",
        "linearize.py",
        "    ell = (lin.I3 * spin + lin.intrinsic)[:, None, None]",
        "    ell = (lin.I3 * spin + 1.02 * lin.intrinsic)[:, None, None]",
        ("test_intrinsic.py",),
    ),
    Mutation(
        "SI local-field mode: I1 +2 %",
        "si.py",
        "I1=s.from_si(Quantity.INERTIA, self.I1_kgm2),",
        "I1=1.02 * s.from_si(Quantity.INERTIA, self.I1_kgm2),",
        ("test_si.py",),
    ),
    Mutation(
        "SI superposition of magnets: on-axis sum +1 %",
        "fields/composite.py",
        "self.sources[0].axial_derivatives_si(z, order),\n        )",
        "self.sources[0].axial_derivatives_si(z, order),\n        ) * 1.01",
        ("test_magnets.py",),
    ),
    Mutation(
        "near-axis series: rho^2 terms of H_z +1 %",
        "fields/base.py",
        "c_even = (-1.0) ** k / fact[:K] ** 2  # (-1)^k / (k!)^2",
        "c_even = (-1.0) ** k / fact[:K] ** 2 * (1.0 + 0.01 * (k > 0))",
        ("test_fields.py", "test_magnets.py"),
    ),
    Mutation(
        "measured profile: derivatives d^k/dz^k x (1.01)^k",
        "fields/profile.py",
        "out[k] = cheb.chebval(x, ck) / self._half_width**k",
        "out[k] = cheb.chebval(x, ck) / (0.99 * self._half_width) ** k",
        ("test_magnets.py", "test_design.py"),
    ),
    Mutation(
        "Levitron height for Sec. 1.2's frequencies +1 %",
        "paper.py",
        "LEVITRON_HEIGHT_M = 0.03",
        "LEVITRON_HEIGHT_M = 0.0303",
        ("test_paper.py",),
    ),
)


def check_entries(mutations: tuple[Mutation, ...]) -> list[str]:
    """Problems with the list: an old text that is not found exactly once, a missing test."""
    problems = []
    for m in mutations:
        path = ROOT / "src" / "hovertop" / m.file
        count = path.read_text().count(m.old) if path.exists() else -1
        if count != 1:
            problems.append(f"{m.name}: the old text occurs {count} times in {m.file} (need 1)")
        for t in m.tests:
            if not (ROOT / "tests" / t).exists():
                problems.append(f"{m.name}: test file tests/{t} does not exist")
    return problems


def _pytest_in_copy(
    mutation: Mutation | None, tests: list[str], extra: list[str]
) -> tuple[int, list[str]]:
    """Run pytest on ``tests`` in a scratch copy (with ``mutation`` applied, if any)."""
    with tempfile.TemporaryDirectory(prefix="hovertop-mutant-") as tmp:
        scratch = Path(tmp)
        for item in ("src", "tests", "examples"):
            shutil.copytree(
                ROOT / item,
                scratch / item,
                ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.nbi", "*.nbc"),
            )
        shutil.copy2(ROOT / "pyproject.toml", scratch / "pyproject.toml")
        if mutation is not None:
            target = scratch / "src" / "hovertop" / mutation.file
            text = target.read_text()
            assert text.count(mutation.old) == 1, mutation.name
            target.write_text(text.replace(mutation.old, mutation.new))
        env = dict(os.environ)
        env["PYTHONPATH"] = str(scratch / "src")
        env["NUMBA_CACHE_DIR"] = str(scratch / ".numba-cache")  # never reuse unmutated kernels
        cmd = [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *extra]
        cmd += [f"tests/{t}" for t in tests]
        proc = subprocess.run(cmd, cwd=scratch, env=env, capture_output=True, text=True)
    return proc.returncode, (proc.stdout + proc.stderr).strip().splitlines()


def _failed_ids(lines: list[str]) -> list[str]:
    return [ln.split()[1] for ln in lines if ln.startswith(("FAILED ", "ERROR ")) and " " in ln]


def baseline_failures(mutations: list[Mutation]) -> list[str]:
    """Tests that fail without any mutation (they are deselected in the mutant runs)."""
    files = sorted({t for m in mutations for t in m.tests})
    _, lines = _pytest_in_copy(None, files, [])
    return _failed_ids(lines)


def run_one(m: Mutation, deselect: tuple[str, ...] = ()) -> dict[str, object]:
    """Apply ``m`` to a scratch copy and run its tests; survived = the tests still pass."""
    start = time.monotonic()
    extra = ["-x"] + [f"--deselect={d}" for d in deselect if d.split("::")[0][6:] in m.tests]
    code, lines = _pytest_in_copy(m, list(m.tests), extra)
    failed = _failed_ids(lines)
    return {
        "name": m.name,
        "file": f"src/hovertop/{m.file}",
        "survived": code == 0,
        "killed_by": failed[0] if failed else None,
        "tests": list(m.tests),
        "summary": lines[-1] if lines else "",
        "seconds": round(time.monotonic() - start, 1),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", action="store_true", help="print the JSON document only")
    parser.add_argument("--jobs", type=int, default=2, help="mutations run at once (<= 2)")
    parser.add_argument("--only", nargs="*", default=None, help="run only these names")
    parser.add_argument("--list", action="store_true", help="list the mutations and exit")
    args = parser.parse_args(argv)
    problems = check_entries(MUTATIONS)
    if problems:
        for p in problems:
            print(f"mutate.py: stale entry: {p}", file=sys.stderr)
        return 2
    chosen = [m for m in MUTATIONS if args.only is None or m.name in args.only]
    if args.list:
        for m in chosen:
            print(f"{m.name:50s} {m.file:22s} {' '.join(m.tests)}")
        return 0
    jobs = max(1, min(2, args.jobs))
    known = tuple(baseline_failures(chosen))
    if not args.json:
        print(f"failing before any mutation (deselected): {', '.join(known) or 'none'}")
    results: list[dict[str, object]] = []
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        for res in pool.map(lambda m: run_one(m, known), chosen):
            results.append(res)
            if not args.json:
                verdict = "SURVIVED" if res["survived"] else "killed  "
                by = res["killed_by"] or res["summary"]
                print(f"{verdict} {res['name']:50s} {res['seconds']:6.1f} s  {by}")
    survived = sum(bool(r["survived"]) for r in results)
    if args.json:
        doc = {"mutations": results, "survived": survived, "failing_before": list(known)}
        print(json.dumps(doc, indent=2))
    else:
        print(f"{survived} of {len(results)} mutations survived")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
