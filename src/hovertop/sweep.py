"""Sweeps at scale: one command of hovertop evaluated over many parameter points.

A sweep is described by a TOML file (the *spec*)::

    [sweep]
    command = "window"          # a command of SWEEP_COMMANDS: window, design, simulate, ...
    [sweep.fixed]               # the same value at every point
    top_radius = 0.25
    [sweep.grid]                # the Cartesian product of these axes
    height = { start = 0.501, stop = 0.66, num = 4000 }   # evenly spaced, ends included
    # spin = { values = [10.0, 12.0, 15.0] }              # or an explicit list
    # I1 = { start = 1e-3, stop = 1e-1, num = 5, log = true }   # or evenly spaced in log
    [sweep.lhs]                 # a Latin-hypercube sample (or [sweep.random]: uniform)
    n = 64
    seed = 1
    spin = { start = 5.0, stop = 25.0 }                   # a range per sampled parameter

Each parameter is a flag of the command's command line without the dashes, with underscores
for hyphens (``--top-radius`` is ``top_radius``, ``--mass-kg`` is ``mass_kg``; design's FILE is
``file``), in the units that flag takes. For ``design``, a dotted name sets a key of the design
file (``"top.mass_g"``, ``"base.magnet.0.radius_m"``: arrays of tables by index from 0). The
points are the grid's product times the sample (grid outer, sample inner), plus the fixed
values; ``point_id`` numbers them in that order, so the same spec always gives the same ids.

Each point is evaluated by the code the command line runs (the command's own parser and
function, with ``--json``), in a worker of a :class:`concurrent.futures.Executor`. Its results
go to a Parquet dataset in the output folder, one file per finished chunk of points
(``part-<first point id>.parquet``, written to a temporary file and renamed, so a file is either
complete or absent). One row per point: ``point_id``, the parameters, ``status`` (``"ok"`` or
``"error"``), ``error`` (the message, or null), ``elapsed_s`` (seconds for the point) and the
command's JSON output flattened into columns (nested objects as ``outer_inner``, lists of
numbers as list columns, deeper structures as JSON text). ``window`` adds ``window_low``,
``window_high`` (the first spin window, in the command's unit, null where there is none) and
``n_windows``. An output whose name clashes with these columns is prefixed by the command
(simulate's flight ``status`` is ``simulate_status``).

The folder also holds ``_spec.json`` (the spec as parsed) and ``_spec.toml`` (as written).
Running a spec again in the same folder computes only the points that no finished chunk holds,
so a sweep that was killed resumes where it stopped; a different spec there is refused. Files
whose names start with ``_`` or ``.`` are skipped by ``pyarrow.dataset``; read the results with
:func:`read_results`, which also reconciles the chunks' column types.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import difflib
import fcntl
import functools
import io
import itertools
import json
import math
import os
import sys
import threading
import time
import tomllib
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hovertop.errors import HovertopError, InvalidParameterError

__all__ = [
    "SWEEP_COMMANDS",
    "Sample",
    "SweepResult",
    "SweepSpec",
    "cli_point",
    "design_point",
    "load_spec",
    "parse_spec",
    "read_results",
    "run_sweep",
    "simulate_point",
    "window_point",
]

#: A value a parameter takes: what its command-line flag accepts.
Value = float | int | str | bool

#: A point function: the parameters of one point -> its outputs (flat, JSON-like values).
PointFunction = Callable[[dict[str, Value]], dict[str, Any]]

#: Columns every row has (an output of the same name is prefixed by the command).
RESERVED = ("point_id", "status", "error", "elapsed_s")

_SPEC_JSON = "_spec.json"
_SPEC_TOML = "_spec.toml"
_LOCK = "_lock"
_PART = "part-{:09d}.parquet"
_MAX_MESSAGE = 400


# --------------------------------------------------------------------------------------------
# Point functions: one per sweepable command (module level, so that they travel by reference)
# --------------------------------------------------------------------------------------------


def window_point(params: dict[str, Value]) -> dict[str, Any]:
    """``hovertop window --json`` at one point, plus ``window_low``/``window_high``/``n_windows``.

    The edges are those of the first spin window, in the command's ``unit`` (sqrt(g/R) in the
    loop mode, rad/s in the SI mode); null where no spin is stable.
    """
    doc = cli_point("window", params)
    windows = doc.get("windows") or []
    first = windows[0] if windows else [None, None]
    return {"window_low": first[0], "window_high": first[1], "n_windows": len(windows)} | doc


def simulate_point(params: dict[str, Value]) -> dict[str, Any]:
    """``hovertop simulate --json`` at one point (the flight's status: ``simulate_status``)."""
    return cli_point("simulate", params)


def design_point(params: dict[str, Value]) -> dict[str, Any]:
    """``hovertop design FILE --json`` for the design file ``params["file"]``.

    A parameter with a dotted name sets that key of the file first (``"top.mass_g"``,
    ``"base.magnet.0.radius_m"``: tables by name, arrays of tables by index from 0); the
    changed design is written to a temporary file of the same name, which the command reads.
    """
    overrides = {k: v for k, v in params.items() if "." in k}
    if not overrides:
        return cli_point("design", params)
    import tempfile

    source = Path(str(params.get("file")))
    with tempfile.TemporaryDirectory(prefix="hovertop-sweep-") as tmp:
        changed = Path(tmp) / source.name
        changed.write_text(_design_text(source, overrides))
        rest = {k: v for k, v in params.items() if k not in overrides} | {"file": str(changed)}
        return cli_point("design", rest)


def _design_text(source: Path, overrides: Mapping[str, Value]) -> str:
    """The TOML text of the design file ``source`` with the dotted keys set."""
    try:
        with source.open("rb") as fh:
            doc: dict[str, Any] = tomllib.load(fh)
    except (OSError, tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise InvalidParameterError(
            f"file must be a readable TOML design file; got {str(source)!r} ({exc})."
        ) from None
    for path, value in overrides.items():
        *parents, last = path.split(".")
        node: Any = doc
        for i, part in enumerate(parents):
            where = ".".join(parents[: i + 1])
            if isinstance(node, list):
                if not part.isdigit() or int(part) >= len(node):
                    raise InvalidParameterError(
                        f"{path}: {where} must be an index 0 to {len(node) - 1} of that array "
                        f"of tables; got {part!r}."
                    )
                node = node[int(part)]
            elif isinstance(node, dict) and isinstance(node.get(part), dict | list):
                node = node[part]
            else:
                raise InvalidParameterError(
                    f"{path}: the design file {str(source)!r} has no table {where}."
                )
        if not isinstance(node, dict):
            raise InvalidParameterError(f"{path}: {'.'.join(parents)} is not a table.")
        node[last] = value
    return _toml(doc)


def _toml(doc: Mapping[str, Any], prefix: str = "") -> str:
    """A TOML document (tables, arrays of tables, scalars and arrays of scalars)."""
    lines = []
    tables: list[tuple[str, Any, bool]] = []
    for key, value in doc.items():
        if isinstance(value, Mapping):
            tables.append((key, value, False))
        elif isinstance(value, list) and value and all(isinstance(v, Mapping) for v in value):
            tables.append((key, value, True))
        else:
            lines.append(f"{json.dumps(key)} = {_toml_value(value)}")
    text = "\n".join(lines) + "\n"
    for key, value, many in tables:
        name = f"{prefix}{json.dumps(key)}"
        for table in value if many else [value]:
            text += f"\n[[{name}]]\n" if many else f"\n[{name}]\n"
            text += _toml(table, name + ".")
    return text


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float) and not math.isfinite(value):
        return "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
    if isinstance(value, int | float):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)  # a TOML basic string
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise InvalidParameterError(f"a design value must be TOML data; got {value!r}.")


def capture_point(params: dict[str, Value]) -> dict[str, Any]:
    """One point of ``hovertop capture`` (the launch Monte Carlo, issue 9): its JSON as it is."""
    return cli_point("capture", params)


#: The sweepable commands: name -> point function. One more command is one more line here:
#: a module-level function ``point(params) -> dict`` (see :func:`window_point`), or for a CLI
#: command whose JSON is used as it is, ``"name": functools.partial(cli_point, "name")``.
SWEEP_COMMANDS: dict[str, PointFunction] = {
    "window": window_point,
    "design": design_point,
    "simulate": simulate_point,
    "capture": capture_point,
}

#: Flags that are not parameters of a point (the sweep decides them).
_NOT_SWEPT = {"json": "every point runs with --json", "out": "each point's results go to DIR"}

#: Command-line output is captured one point at a time per process (stdout is process-wide).
_CAPTURE = threading.Lock()


class _PointFailedError(Exception):
    """A command that ran but reported a failure: its message and what it printed."""

    def __init__(self, message: str, outputs: dict[str, Any]) -> None:
        super().__init__(message)
        self.outputs = outputs


@functools.cache
def _root_parser() -> Any:
    from hovertop.cli import build_parser

    return build_parser()


@functools.cache
def _command_flags(command: str) -> dict[str, Any]:
    """name -> argparse action, for each parameter of ``command`` (a CLI subcommand)."""
    import argparse

    root = _root_parser()
    subparsers = next(a for a in root._actions if isinstance(a, argparse._SubParsersAction))
    parser = subparsers.choices.get(command)
    if parser is None:
        return {}
    flags = {}
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction) or action.dest in _NOT_SWEPT:
            continue
        long = [s for s in action.option_strings if s.startswith("--")]
        name = long[0][2:].replace("-", "_") if long else action.dest
        flags[name] = action
    return flags


def _argv(command: str, params: Mapping[str, Value]) -> list[str]:
    flags = _command_flags(command)
    positional: list[str] = []
    argv = [command]
    for name, value in params.items():
        action = flags.get(name)
        if action is None:
            raise InvalidParameterError(f"{command} has no flag --{name.replace('_', '-')}.")
        text = repr(value) if isinstance(value, float) else str(value)
        if not action.option_strings:
            positional.append(text)
        elif action.nargs == 0:  # a switch: on for true
            if value is True:
                argv.append(action.option_strings[-1])
        else:
            argv.append(f"{action.option_strings[-1]}={text}")  # also for "-0.3"
    return argv + positional + ["--json"]


def cli_point(command: str, params: Mapping[str, Value]) -> dict[str, Any]:
    """Run ``hovertop COMMAND --json`` with ``params`` as flags; its JSON, or raise.

    The command's own parser checks the values and its own function computes the point (what
    :func:`hovertop.cli.main` runs), in this process; stdout and stderr are captured. A CLI
    command whose JSON needs nothing added sweeps with
    ``SWEEP_COMMANDS["name"] = functools.partial(cli_point, "name")``.
    """
    argv = _argv(command, params)
    try:
        args = _root_parser().parse_args(argv)
    except SystemExit:  # pragma: no cover - --help/--version are never swept
        raise InvalidParameterError(f"the command line {' '.join(argv)} was refused.") from None
    except Exception as exc:  # cli._UsageError: one line naming the flag and the range
        raise InvalidParameterError(str(exc)) from None
    out, err = io.StringIO(), io.StringIO()
    with (
        _CAPTURE,
        contextlib.redirect_stdout(out),
        contextlib.redirect_stderr(err),
        warnings.catch_warnings(),
    ):
        warnings.simplefilter("ignore", RuntimeWarning)  # the numerics report via results
        status = int(args.func(args))
    text = out.getvalue()
    doc = json.loads(text) if text.strip() else {}
    if not isinstance(doc, dict):
        doc = {"output": doc}
    lines = err.getvalue().splitlines()  # the command's warnings: "hovertop X: warning: ..."
    said = [line.split("warning:", 1)[1].strip() for line in lines if "warning:" in line]
    if said:
        doc["warnings"] = "; ".join(said)
    from hovertop import cli

    aliases = getattr(cli, "_JSON_ALIASES", {}).get(command)
    if aliases:  # the unit-suffixed names that main() adds to the printed JSON
        doc = cli._with_aliases(doc, aliases)
    if status != 0:
        message = doc.pop("error", None) or f"{command} exited with status {status}"
        raise _PointFailedError(str(message), doc)
    return doc


def _one_line(text: str) -> str:
    flat = " ".join(str(text).split())
    return flat if len(flat) <= _MAX_MESSAGE else flat[: _MAX_MESSAGE - 1] + "…"


def _evaluate(
    point: PointFunction, command: str, point_id: int, params: dict[str, Value]
) -> dict[str, Any]:
    """One row: the point's id, parameters, status, error, time and flattened outputs."""
    start = time.perf_counter()
    error: str | None = None
    try:
        outputs = point(dict(params))
    except _PointFailedError as exc:
        error, outputs = _one_line(str(exc)), exc.outputs
    except HovertopError as exc:
        error, outputs = _one_line(str(exc)), {}
    except Exception as exc:
        error, outputs = _one_line(f"{type(exc).__name__}: {exc}"), {}
    row: dict[str, Any] = {"point_id": point_id, **params}
    row |= {"status": "ok" if error is None else "error", "error": error}
    row["elapsed_s"] = time.perf_counter() - start
    for key, value in _flatten(outputs):
        if key in params:
            continue  # the command echoes its input: the parameter's column holds it
        if key in RESERVED or key in row:
            key = f"{command}_{key}"
        row[key] = value
    return row


def _evaluate_chunk(
    point: PointFunction, command: str, chunk: Sequence[tuple[int, dict[str, Value]]]
) -> list[dict[str, Any]]:
    """The rows of a chunk of points (what a worker runs: module-level, picklable)."""
    return [_evaluate(point, command, i, params) for i, params in chunk]


def _scalar(value: Any) -> bool:
    return value is None or isinstance(value, bool | int | float | str)


def _finite(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def _nested_scalars(value: Any) -> bool:
    """Whether ``value`` is a list (of lists ...) of scalars: a Parquet list column."""
    if isinstance(value, list | tuple):
        return all(_nested_scalars(v) for v in value)
    return _scalar(value)


def _flatten(doc: Mapping[str, Any], prefix: str = "") -> Iterator[tuple[str, Any]]:
    """Columns of a JSON document: scalars, lists (of lists) of scalars, the rest JSON text."""
    for key, value in doc.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            yield from _flatten(value, name + "_")
        elif _scalar(value):
            yield name, _finite(value)
        elif _nested_scalars(value):
            yield name, _json_safe(value)
        else:
            yield name, json.dumps(_json_safe(value), allow_nan=False)


def _json_safe(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_safe(v) for v in value]
    return _finite(value)


# --------------------------------------------------------------------------------------------
# The spec
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Sample:
    """A random or Latin-hypercube sample: ``n`` points, ``seed``, a range per parameter.

    ``ranges`` holds ``(name, start, stop, log)``: uniform in [start, stop], or uniform in
    log(value) for ``log``.
    """

    kind: str
    n: int
    seed: int
    ranges: tuple[tuple[str, float, float, bool], ...]

    def values(self) -> list[dict[str, Value]]:
        """The sampled points, in order (the same for the same seed)."""
        import numpy as np

        d = len(self.ranges)
        if d == 0:
            return [{} for _ in range(self.n)]
        if self.kind == "lhs":
            from scipy.stats import qmc

            rng = np.random.default_rng(self.seed)
            try:
                engine = qmc.LatinHypercube(d=d, rng=rng)
            except TypeError:  # pragma: no cover - scipy < 1.15 names it seed
                engine = qmc.LatinHypercube(d=d, seed=rng)
            unit = engine.random(self.n)
        else:
            unit = np.random.default_rng(self.seed).random((self.n, d))
        columns = {}
        for j, (name, start, stop, log) in enumerate(self.ranges):
            if log:
                lo, hi = math.log(start), math.log(stop)
                columns[name] = np.exp(lo + (hi - lo) * unit[:, j])
            else:
                columns[name] = start + (stop - start) * unit[:, j]
        return [{k: float(v[i]) for k, v in columns.items()} for i in range(self.n)]


@dataclass(frozen=True, slots=True)
class SweepSpec:
    """A parsed sweep: the command, fixed values, grid axes and an optional sample.

    Build it with :func:`load_spec` (a TOML file) or :func:`parse_spec` (a dict).
    """

    command: str
    fixed: tuple[tuple[str, Value], ...] = ()
    grid: tuple[tuple[str, tuple[Value, ...]], ...] = ()
    sample: Sample | None = None

    @property
    def parameters(self) -> tuple[str, ...]:
        """The parameters of every point, in column order."""
        sampled = tuple(r[0] for r in self.sample.ranges) if self.sample else ()
        return (*(k for k, _ in self.fixed), *(k for k, _ in self.grid), *sampled)

    @property
    def n_points(self) -> int:
        """The number of points: the grid's product times the sample's size."""
        return math.prod(len(v) for _, v in self.grid) * (self.sample.n if self.sample else 1)

    def points(self) -> list[dict[str, Value]]:
        """Every point's parameters, in ``point_id`` order."""
        fixed = dict(self.fixed)
        names = [k for k, _ in self.grid]
        sampled = self.sample.values() if self.sample else [{}]
        return [
            fixed | dict(zip(names, combo, strict=True)) | extra
            for combo in itertools.product(*(v for _, v in self.grid))
            for extra in sampled
        ]

    def as_dict(self) -> dict[str, Any]:
        """The spec as plain JSON values (stored in the output folder, compared on resume)."""
        doc: dict[str, Any] = {
            "command": self.command,
            "fixed": dict(self.fixed),
            "grid": {k: list(v) for k, v in self.grid},
        }
        if self.sample is not None:
            doc[self.sample.kind] = {
                "n": self.sample.n,
                "seed": self.sample.seed,
                "ranges": {k: [a, b, log] for k, a, b, log in self.sample.ranges},
            }
        return doc


_SECTIONS = ("command", "fixed", "grid", "random", "lhs")


def _spec_error(message: str) -> InvalidParameterError:
    return InvalidParameterError(f"sweep spec: {message}")


def _nearest(word: str, options: Sequence[str]) -> str:
    close = difflib.get_close_matches(word, options, n=1)
    return f" (did you mean {close[0]!r}?)" if close else ""


def load_spec(path: str | Path) -> SweepSpec:
    """Read and check a sweep spec (TOML; layout in the module docstring).

    Raises
    ------
    InvalidParameterError
        One line naming the file or the key, the value and what is valid.
    """
    p = Path(path)
    try:
        with p.open("rb") as fh:
            doc = tomllib.load(fh)
    except OSError as exc:
        raise _spec_error(
            f"SPEC must be a readable TOML file; got {str(p)!r} ({exc.strerror})."
        ) from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise _spec_error(f"SPEC {str(p)!r} is not valid TOML: {exc}.") from None
    return parse_spec(doc)


def parse_spec(doc: Mapping[str, Any]) -> SweepSpec:
    """Check a spec given as a dict (``{"sweep": {...}}``, as TOML reads it)."""
    extra = [k for k in doc if k != "sweep"]
    if extra or not isinstance(doc.get("sweep"), Mapping):
        what = f"got top-level key {extra[0]!r}" if extra else "there is none"
        raise _spec_error(f"the file must hold one [sweep] table; {what}.")
    sweep = doc["sweep"]
    for key in sweep:
        if key not in _SECTIONS:
            raise _spec_error(
                f"unknown key sweep.{key}{_nearest(key, _SECTIONS)}; valid: {', '.join(_SECTIONS)}."
            )
    command = sweep.get("command")
    if command not in SWEEP_COMMANDS:
        hint = _nearest(command, list(SWEEP_COMMANDS)) if isinstance(command, str) else ""
        raise _spec_error(
            f"sweep.command must be one of {', '.join(map(repr, SWEEP_COMMANDS))}; got "
            f"{command!r}{hint}."
        )
    flags = _command_flags(command)
    seen: dict[str, str] = {}

    def parameter(section: str, name: str) -> Any:
        if name in _NOT_SWEPT:
            raise _spec_error(
                f"sweep.{section}.{name}: --{name} is not a parameter of a point "
                f"({_NOT_SWEPT[name]})."
            )
        if command == "design" and "." in name:
            seen[name] = section
            return None  # a key of the design file: checked by design's own reader
        if flags and name not in flags:
            raise _spec_error(
                f"sweep.{section}.{name}: {command} has no flag --{name.replace('_', '-')}"
                f"{_nearest(name, list(flags))}; its parameters: {', '.join(flags)}."
            )
        if name in seen:
            raise _spec_error(
                f"sweep.{section}.{name}: {name} is already given in sweep.{seen[name]}."
            )
        seen[name] = section
        return flags.get(name)

    fixed = []
    for name, value in _table(sweep, "fixed").items():
        action = parameter("fixed", name)
        fixed.append((name, _value(f"sweep.fixed.{name}", value, action)))
    grid = []
    for name, axis in _table(sweep, "grid").items():
        action = parameter("grid", name)
        grid.append((name, _axis(f"sweep.grid.{name}", axis, action)))
    samples = [k for k in ("random", "lhs") if k in sweep]
    if len(samples) > 1:
        raise _spec_error("give one of sweep.random and sweep.lhs, not both.")
    sample = None
    if samples:
        kind = samples[0]
        table = _table(sweep, kind)
        n = _integer(f"sweep.{kind}.n", table.get("n"), 1)
        seed = _integer(f"sweep.{kind}.seed", table.get("seed", 0), 0)
        ranges = []
        for name, spec in table.items():
            if name in ("n", "seed"):
                continue
            action = parameter(kind, name)
            start, stop, log = _range(f"sweep.{kind}.{name}", spec, action)
            ranges.append((name, start, stop, log))
        sample = Sample(kind, n, seed, tuple(ranges))
    spec = SweepSpec(command, tuple(fixed), tuple(grid), sample)
    if command == "design":
        _check_design(spec)
    if spec.n_points > 10**7:
        raise _spec_error(
            f"at most 10^7 points (split a larger sweep into several specs); this spec has "
            f"{spec.n_points}."
        )
    return spec


def _check_design(spec: SweepSpec) -> None:
    """A design sweep names its file; with a fixed file, its dotted keys are checked now."""
    if "file" not in spec.parameters:
        raise _spec_error("a design sweep needs file (the design's TOML file) in sweep.fixed.")
    fixed = dict(spec.fixed)
    dotted = [k for k in spec.parameters if "." in k]
    if not dotted or "file" not in fixed:
        return
    import tempfile

    from hovertop.design import load_design

    first = spec.points()[0] if spec.n_points <= 10**6 else None
    if first is None:
        return
    source = Path(str(fixed["file"]))
    overrides = {k: first[k] for k in dotted}
    try:
        with tempfile.TemporaryDirectory(prefix="hovertop-sweep-") as tmp:
            changed = Path(tmp) / source.name
            changed.write_text(_design_text(source, overrides))
            load_design(changed)
    except InvalidParameterError as exc:
        message = str(exc)
        named = any(k in message for k in dotted)
        raise _spec_error(message if named else f"{', '.join(dotted)}: {message}") from None


def _table(sweep: Mapping[str, Any], key: str) -> Mapping[str, Any]:
    value = sweep.get(key, {})
    if not isinstance(value, Mapping):
        raise _spec_error(f"sweep.{key} must be a table; got {value!r}.")
    return value


def _integer(where: str, value: Any, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise _spec_error(f"{where} must be an integer >= {low}; got {value!r}.")
    return value


def _value(where: str, value: Any, action: Any) -> Value:
    """A parameter's value, checked by its flag's own type (the message names the range)."""
    import argparse

    if isinstance(value, bool):
        if action is not None and action.nargs != 0:
            raise _spec_error(f"{where} takes a number or text, not {value!r}.")
        return value
    if action is not None and action.nargs == 0:
        raise _spec_error(f"{where} is a switch: true or false; got {value!r}.")
    if not isinstance(value, int | float | str):
        raise _spec_error(f"{where} must be a number or text; got {value!r}.")
    if action is None:
        return value
    text = repr(value) if isinstance(value, float) else str(value)
    if action.choices is not None and value not in action.choices:
        raise _spec_error(
            f"{where} must be one of {', '.join(map(repr, action.choices))}; got {value!r}."
        )
    if callable(action.type):
        try:
            converted = action.type(text)
        except (argparse.ArgumentTypeError, TypeError, ValueError) as exc:
            message = str(exc) or "is refused"
            if "got" not in message:
                message += f"; got {value!r}"
            raise _spec_error(f"{where} {message}.") from None
        if isinstance(converted, int | float) and not isinstance(converted, bool):
            if not math.isfinite(float(converted)):
                raise _spec_error(f"{where} must be finite; got {value!r}.")
            return converted
    return value


def _range(where: str, spec: Any, action: Any) -> tuple[float, float, bool]:
    if not isinstance(spec, Mapping):
        raise _spec_error(f"{where} must be a table {{ start = A, stop = B }}; got {spec!r}.")
    allowed = {"start", "stop", "log"}
    for key in spec:
        if key not in allowed:
            raise _spec_error(
                f"unknown key {where}.{key}{_nearest(key, sorted(allowed))}; valid: start, stop, "
                "log."
            )
    if "start" not in spec or "stop" not in spec:
        raise _spec_error(f"{where} needs both start and stop; got {dict(spec)!r}.")
    values = []
    for key in ("start", "stop"):
        v = spec[key]
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise _spec_error(f"{where}.{key} must be a finite number; got {v!r}.")
        values.append(float(_value(f"{where}.{key}", float(v), action)))
    log = spec.get("log", False)
    if not isinstance(log, bool):
        raise _spec_error(f"{where}.log must be true or false; got {log!r}.")
    start, stop = values
    if log and (start <= 0 or stop <= 0):
        raise _spec_error(f"{where}: log = true needs start > 0 and stop > 0; got {start}, {stop}.")
    return start, stop, log


def _axis(where: str, spec: Any, action: Any) -> tuple[Value, ...]:
    if not isinstance(spec, Mapping):
        raise _spec_error(
            f"{where} must be {{ start = A, stop = B, num = N }} or {{ values = [...] }}; "
            f"got {spec!r}."
        )
    if "values" in spec:
        if set(spec) != {"values"}:
            raise _spec_error(f"{where}: give values = [...] alone; got keys {sorted(spec)}.")
        values = spec["values"]
        if not isinstance(values, list) or not values:
            raise _spec_error(f"{where}.values must be a non-empty list; got {values!r}.")
        if all(isinstance(v, int | float) and not isinstance(v, bool) for v in values) and any(
            isinstance(v, float) for v in values
        ):
            values = [float(v) for v in values]  # one type per column
        checked = tuple(_value(f"{where}.values[{i}]", v, action) for i, v in enumerate(values))
        if len(set(checked)) != len(checked):
            raise _spec_error(f"{where}.values holds a value twice; got {values!r}.")
        return checked
    allowed = {"start", "stop", "num", "log"}
    for key in spec:
        if key not in allowed:
            raise _spec_error(
                f"unknown key {where}.{key}{_nearest(key, sorted(allowed))}; valid: start, stop, "
                "num, log (or values)."
            )
    num = _integer(f"{where}.num", spec.get("num"), 1)
    start, stop, log = _range(where, {k: v for k, v in spec.items() if k != "num"}, action)
    if num == 1 and start != stop:
        raise _spec_error(f"{where}: num = 1 needs start == stop; got {start} and {stop}.")
    if num > 1 and start == stop:
        raise _spec_error(f"{where}: start and stop must differ for num = {num}; got {start}.")
    import numpy as np

    grid = np.geomspace(start, stop, num) if log else np.linspace(start, stop, num)
    grid[0], grid[-1] = start, stop  # the ends exactly as written
    return tuple(float(_value(where, float(v), action)) for v in grid)


# --------------------------------------------------------------------------------------------
# Running a sweep
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class SweepResult:
    """What a run of :func:`run_sweep` did.

    Attributes
    ----------
    out : Path
        The dataset's folder.
    n_points : int
        Points of the spec.
    n_done_before : int
        Points that earlier runs had finished (skipped by this run).
    n_computed : int
        Points this run computed and wrote.
    n_errors : int
        Of those, the points whose status is "error".
    elapsed_s : float
        Wall-clock time of this run, s.
    """

    out: Path
    n_points: int
    n_done_before: int
    n_computed: int
    n_errors: int
    elapsed_s: float

    @property
    def complete(self) -> bool:
        """Whether every point of the spec is in the dataset."""
        return self.n_done_before + self.n_computed == self.n_points


def _parts(out: Path) -> list[Path]:
    return sorted(out.glob("part-*.parquet"))


def _finished_ids(out: Path) -> set[int]:
    import pyarrow.parquet as pq

    done: set[int] = set()
    for path in _parts(out):
        try:
            ids = pq.read_table(path, columns=["point_id"]).column("point_id").to_pylist()
        except (OSError, ValueError, KeyError):  # damaged (e.g. by a crash of the machine)
            path.rename(path.with_name(f"_damaged-{path.name}"))  # its points are redone
            continue
        done.update(ids)
    return done


def _check_folder(out: Path, spec: SweepSpec, text: str | None) -> None:
    """Store the spec in a new folder; in a used one, require the same spec."""
    stored = out / _SPEC_JSON
    doc = spec.as_dict()
    if stored.exists():
        try:
            previous = json.loads(stored.read_text())
        except (OSError, ValueError) as exc:
            raise InvalidParameterError(
                f"--out {str(out)!r} holds an unreadable {_SPEC_JSON} ({exc}); use another folder."
            ) from None
        if previous.get("spec") != json.loads(json.dumps(doc)):
            raise InvalidParameterError(
                f"--out {str(out)!r} holds a sweep of another spec (see {out / _SPEC_TOML}); "
                "give a new folder, or the same spec to resume it."
            )
        return
    if _parts(out):
        raise InvalidParameterError(
            f"--out {str(out)!r} holds part files but no {_SPEC_JSON}; give an empty folder."
        )
    from hovertop import __version__

    record = {"spec": doc, "n_points": spec.n_points, "hovertop": __version__}
    _write_atomic(out / _SPEC_TOML, text if text is not None else _as_toml(doc))
    _write_atomic(stored, json.dumps(record, indent=2))


def _as_toml(doc: Mapping[str, Any]) -> str:
    return "# written by hovertop.sweep from an API call; the spec as JSON:\n# " + json.dumps(doc)


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, path)


@contextlib.contextmanager
def _locked(out: Path) -> Iterator[None]:
    """One sweep at a time in a folder (the lock goes with the process, also on SIGKILL)."""
    with (out / _LOCK).open("a") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise InvalidParameterError(
                f"--out {str(out)!r} is in use by another running sweep; wait for it or give "
                "another folder."
            ) from None
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def _write_part(out: Path, rows: list[dict[str, Any]], parameters: Sequence[str]) -> int:
    """Write a chunk's rows as one Parquet file (temporary name, then renamed); its errors."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    rows = sorted(rows, key=lambda r: int(r["point_id"]))
    names: dict[str, None] = dict.fromkeys([RESERVED[0], *parameters, *RESERVED[1:]])
    for row in rows:
        names.update(dict.fromkeys(row))
    known = {"point_id": pa.int64(), "status": pa.string(), "error": pa.string()}
    known |= {"elapsed_s": pa.float64(), "window_low": pa.float64(), "window_high": pa.float64()}
    columns = {}
    for name in names:
        values = [row.get(name) for row in rows]
        try:
            columns[name] = pa.array(values, type=known.get(name))
        except (pa.ArrowInvalid, pa.ArrowTypeError):  # mixed kinds: keep them as JSON text
            columns[name] = pa.array(
                [None if v is None else json.dumps(_json_safe(v)) for v in values], pa.string()
            )
    table = pa.table(columns)
    final = out / _PART.format(int(rows[0]["point_id"]))
    tmp = out / f".{final.name}.tmp-{os.getpid()}"
    pq.write_table(table, tmp)
    with tmp.open("rb") as fh:
        os.fsync(fh.fileno())
    os.replace(tmp, final)
    return sum(row["status"] == "error" for row in rows)


def _workers_hint(executor: concurrent.futures.Executor, workers: int | None) -> int:
    hint = getattr(executor, "_max_workers", None)
    if isinstance(hint, int) and hint > 0:
        return hint
    return workers or 8


def run_sweep(
    spec: SweepSpec | str | Path,
    out: str | Path,
    *,
    executor: concurrent.futures.Executor | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    chunk_size: int | None = None,
    progress: bool = False,
) -> SweepResult:
    """Evaluate every point of ``spec`` not yet in the dataset at ``out``; write its chunks.

    Parameters
    ----------
    spec : SweepSpec or path
        The sweep (a spec file is read with :func:`load_spec` and copied into ``out``).
    out : path
        The dataset's folder (created if missing). A folder of an earlier run of the same spec
        is resumed: only the points no finished chunk holds are computed.
    executor : concurrent.futures.Executor, optional
        Where the chunks run (any executor: process or thread pool, a Dask client's
        ``get_executor()``). Default: :func:`hovertop.executors.open_executor` with
        ``workers`` and ``scheduler``.
    workers : int, optional
        Local worker processes (default: the usable cores; 1 runs in this process).
    scheduler : str, optional
        Address of a ``dask.distributed`` scheduler to run on instead.
    chunk_size : int, optional
        Points per task and per Parquet file (default: about 32 chunks per worker, at most 500
        points).
    progress : bool
        Show a progress bar with rate and ETA on stderr.

    Returns
    -------
    SweepResult
    """
    from tqdm import tqdm

    from hovertop.executors import open_executor

    text = None
    if not isinstance(spec, SweepSpec):
        with contextlib.suppress(OSError, UnicodeDecodeError):
            text = Path(spec).read_text()
        spec = load_spec(spec)
    if chunk_size is not None and (
        isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size < 1
    ):
        raise InvalidParameterError(f"chunk_size must be an integer >= 1; got {chunk_size!r}.")
    folder = Path(out)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InvalidParameterError(
            f"--out must be a folder that can be created; got {str(out)!r} ({exc.strerror})."
        ) from None
    start = time.perf_counter()
    point = SWEEP_COMMANDS[spec.command]
    with _locked(folder):
        _check_folder(folder, spec, text)
        for stale in folder.glob(".part-*.tmp-*"):  # left by a run that was killed
            stale.unlink(missing_ok=True)
        done = _finished_ids(folder)
        todo = [(i, p) for i, p in enumerate(spec.points()) if i not in done]
        n_before = spec.n_points - len(todo)
        computed = errors = 0
        bar = tqdm(
            total=spec.n_points,
            initial=n_before,
            unit="point",
            file=sys.stderr,
            disable=not progress,
            dynamic_ncols=True,
            mininterval=0.5,
            desc=f"hovertop sweep {spec.command}",
        )
        with contextlib.ExitStack() as stack:
            stack.enter_context(bar)
            serial = executor is None and workers == 1 and scheduler is None
            if executor is None:
                executor = stack.enter_context(open_executor(workers, scheduler))
            hint = _workers_hint(executor, workers)
            limit = 1 if serial else 4 * hint  # in this process: write each chunk at once
            size = chunk_size or max(1, min(500, math.ceil(len(todo) / (32 * hint))))
            chunks = iter([todo[k : k + size] for k in range(0, len(todo), size)])
            pending: set[concurrent.futures.Future[list[dict[str, Any]]]] = set()
            try:
                while True:
                    while len(pending) < limit:
                        chunk = next(chunks, None)
                        if chunk is None:
                            break
                        pending.add(executor.submit(_evaluate_chunk, point, spec.command, chunk))
                    if not pending:
                        break
                    finished, pending = concurrent.futures.wait(
                        pending, return_when=concurrent.futures.FIRST_COMPLETED
                    )
                    failure = None
                    for future in finished:
                        if future.exception() is not None:  # the executor's, not a point's
                            failure = failure or future.exception()
                            continue
                        rows = future.result()
                        errors += _write_part(folder, rows, spec.parameters)
                        computed += len(rows)
                        bar.update(len(rows))
                    if failure is not None:  # the finished chunks are kept: a rerun resumes
                        raise failure
            finally:
                for future in pending:
                    future.cancel()
    return SweepResult(
        folder, spec.n_points, n_before, computed, errors, time.perf_counter() - start
    )


def read_results(out: str | Path) -> Any:
    """The dataset at ``out`` as one ``pyarrow.Table``, sorted by ``point_id``.

    Chunks whose columns differ in type (a column that is null throughout one chunk) or in
    presence (an output only some points have) are reconciled: the missing values are null.
    """
    import pyarrow as pa
    import pyarrow.compute as pc
    import pyarrow.parquet as pq

    folder = Path(out)
    parts = _parts(folder)
    if not parts:
        if not (folder / _SPEC_JSON).exists():
            raise InvalidParameterError(f"{str(out)!r} holds no sweep (no {_SPEC_JSON}).")
        return pa.table({"point_id": pa.array([], pa.int64())})
    tables = [pq.read_table(p) for p in parts]
    try:
        table = pa.concat_tables(tables, promote_options="permissive")
    except (pa.ArrowInvalid, pa.ArrowTypeError):  # e.g. [] in one chunk, JSON text in another
        table = pa.concat_tables(_as_text_where_types_clash(tables), promote_options="permissive")
    return table.take(pc.sort_indices(table, sort_keys=[("point_id", "ascending")]))


def _as_text_where_types_clash(tables: list[Any]) -> list[Any]:
    """The tables with each column whose types cannot be unified turned into JSON text."""
    import pyarrow as pa

    types: dict[str, set[Any]] = {}
    for table in tables:
        for f in table.schema:
            types.setdefault(f.name, set()).add(f.type)
    clash = set()
    for name, kinds in types.items():
        try:
            pa.unify_schemas([pa.schema([(name, t)]) for t in kinds], promote_options="permissive")
        except (pa.ArrowInvalid, pa.ArrowTypeError):
            clash.add(name)
    out = []
    for table in tables:
        for name in clash & set(table.column_names):
            column = table.column(name)
            if pa.types.is_string(column.type):
                continue
            text = [None if v is None else json.dumps(v) for v in column.to_pylist()]
            i = table.column_names.index(name)
            table = table.set_column(i, name, pa.array(text, pa.string()))
        out.append(table)
    return out
