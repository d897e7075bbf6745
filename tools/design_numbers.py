"""Did a change move the numbers of ``hovertop design``? Save them, change the code, compare.

Usage::

    python tools/design_numbers.py save DIR      # before the change
    python tools/design_numbers.py compare DIR   # after it (exit status 1 if anything moved)

For every design in ``examples/`` (the ``optimise_*`` studies left out) ``save`` writes the
text report (stdout and the progress lines on stderr) to ``DIR/NAME.txt`` and the JSON report
to ``DIR/NAME.json``. ``compare`` runs them again and reports, per example, the CPU time
(user + system, s) of the JSON run, whether the text is the same character for character
(every printed number at its printed precision), and for the JSON (full double precision)
whether its keys and structure are the same and how far the numbers moved (the largest
relative change and its key). Any text difference or key change fails, and so does a number
that moved by more than ``--rtol`` (default 1e-6: a speed change may round differently, a
wrong one moves the physics).
"""

from __future__ import annotations

import argparse
import difflib
import json
import os
import resource
import subprocess
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent


def _examples() -> list[Path]:
    return [
        p for p in sorted((ROOT / "examples").glob("*.toml")) if not p.stem.startswith("optimise_")
    ]


def _run(path: Path, *extra: str) -> tuple[str, float]:
    """Output of ``hovertop design path extra`` (stderr folded in for text) and its CPU s."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT / "src") + (
        os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else ""
    )
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    done = subprocess.run(
        [sys.executable, "-m", "hovertop", "design", str(path), *extra],
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL if extra else subprocess.STDOUT,
        text=True,
        check=True,
    )
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
    return done.stdout, cpu


def _walk(a: Any, b: Any, key: str, moved: list[tuple[str, float]], broken: list[str]) -> None:
    if isinstance(a, dict):
        if not isinstance(b, dict) or list(a) != list(b):
            broken.append(f"{key or '.'}: keys differ")
            return
        for k in a:
            _walk(a[k], b[k], f"{key}.{k}", moved, broken)
    elif isinstance(a, list):
        if not isinstance(b, list) or len(a) != len(b):
            broken.append(f"{key}: length differs")
            return
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _walk(x, y, f"{key}[{i}]", moved, broken)
    elif isinstance(a, bool) or a is None or isinstance(a, str):
        if a != b:
            broken.append(f"{key}: {a!r} -> {b!r}")
    elif isinstance(b, bool) or not isinstance(b, (int, float)):
        broken.append(f"{key}: {a!r} -> {b!r}")
    elif a != b:
        moved.append((key, abs(a - b) / max(abs(a), abs(b))))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("action", choices=("save", "compare"))
    parser.add_argument("folder", type=Path)
    parser.add_argument("--rtol", type=float, default=1e-6, help="largest relative move allowed")
    args = parser.parse_args(argv)
    args.folder.mkdir(parents=True, exist_ok=True)
    failed = False
    for path in _examples():
        doc, cpu = _run(path, "--json")
        text, _ = _run(path)
        name = path.stem
        if args.action == "save":
            (args.folder / f"{name}.json").write_text(doc)
            (args.folder / f"{name}.txt").write_text(text)
            print(f"{name:22s} saved (cpu {cpu:.2f} s)")
            continue
        old_text = (args.folder / f"{name}.txt").read_text()
        moved: list[tuple[str, float]] = []
        broken: list[str] = []
        _walk(
            json.loads((args.folder / f"{name}.json").read_text()),
            json.loads(doc),
            "",
            moved,
            broken,
        )
        worst = max(moved, key=lambda m: m[1]) if moved else None
        big = [m for m in moved if m[1] > args.rtol]
        line = (
            f"{name:22s} cpu {cpu:5.2f} s  text {'same' if text == old_text else 'DIFFERS'}  json "
        )
        line += (
            f"{len(moved)} numbers moved, largest {worst[1]:.1e} at {worst[0]}"
            if worst
            else "identical"
        )
        print(line)
        for b in broken + [f"{k}: moved {r:.2e}" for k, r in big]:
            print(f"    {b}")
        if text != old_text:
            sys.stdout.writelines(
                "    " + d
                for d in difflib.unified_diff(old_text.splitlines(True), text.splitlines(True), n=0)
            )
        failed |= text != old_text or bool(broken) or bool(big)
    if args.action == "compare":
        print(f"load average {os.getloadavg()[0]:.2f}")
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
