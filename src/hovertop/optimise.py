"""`hovertop optimise`: the best base and top for a maker's constraints (issue 11).

A study file is a design file (:mod:`hovertop.design`) in which some numbers are ranges, plus an
``[optimise]`` section with the objectives and constraints::

    [[base.magnet]]
    type = "ring"
    radius_m = { min = 0.035, max = 0.05, value = 0.05 }   # a range; value: the baseline's
    inner_radius_m = { choices = [0.01, 0.015, 0.02] }       # sizes available
    ...
    [optimise]
    objectives = ["mass_tolerance_percent"]   # or tables {name = "...", direction = "minimize"}
    trials = 120                              # default trial count (--trials overrides)
    seed = 1
    sampler = "tpe"                           # "tpe" | "nsga2" (default: tpe for one objective)
    batch = 8                                 # trials asked per round (independent of workers)
    mass = "window_middle"                    # "as_built" | "hover" | "window_middle"
    ballast_part = "brass washer"             # the part whose thickness carries the ballast
    hover_height_m = 0.0275                   # mass = "hover": the clearance (number or range)
    max_top_mass_g = 60.0                     # constraints (optional)
    confirm = 3                               # Pareto designs confirmed by the full model

Every trial evaluates the fast on-axis theory of :mod:`hovertop.design` (hover height, spin
window, the mass window of Eq. 19 at fixed inertia, temperature margins; the closing tilt where
asked). The best designs are then confirmed with the full model: the six-degree-of-freedom
linearisation of :mod:`hovertop.linearize` (spin window and mass window at fixed inertia), and,
for a top built of parts, the finite-magnet model of :mod:`hovertop.finite_magnet`.

Trials run through :func:`hovertop.executors.open_executor` in rounds of ``batch``: ask ->
``executor.map(evaluate_trial, tasks)`` -> tell; the rounds do not depend on the number of
workers, so a seeded study gives the same trials on one worker, two, or a dask cluster. The
study lives in Optuna's RDB storage (SQLite, ``DIR/study.db``): an interrupted run resumes
where it stopped (trials left running are evaluated again and told).
"""

from __future__ import annotations

import copy
import math
import tomllib
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hovertop.errors import HovertopError, InvalidParameterError

__all__ = [
    "OBJECTIVES",
    "Objective",
    "Parameter",
    "Study",
    "StudyResult",
    "evaluate_trial",
    "load_study",
    "run_study",
    "to_toml",
]


@dataclass(frozen=True, slots=True)
class Objective:
    """One objective: its name (the JSON key), default direction, unit and meaning."""

    name: str
    direction: str  # "maximize" | "minimize"
    unit: str
    meaning: str


OBJECTIVES: dict[str, Objective] = {
    o.name: o
    for o in (
        Objective("mass_tolerance_percent", "maximize", "%", "100 (m_max - m_min)/m_max, Eq. 19"),
        Objective("mass_tolerance_g", "maximize", "g", "width of the mass window"),
        Objective("spin_window_width_rpm", "maximize", "rpm", "upper - lower spin limit"),
        Objective("spin_window_centre_rpm", "minimize", "rpm", "middle of the spin window"),
        Objective("spin_window_lower_rpm", "minimize", "rpm", "lowest stable spin"),
        Objective("spin_window_ratio", "maximize", "1", "Omega_max / Omega_min"),
        Objective("temperature_margin_K", "maximize", "K", "min(warmer, cooler) margin"),
        Objective("temperature_margin_warmer_K", "maximize", "K", "warming before it falls"),
        Objective("temperature_margin_cooler_K", "maximize", "K", "cooling before it falls"),
        Objective("closing_tilt_deg", "maximize", "deg", "base tilt that closes the window"),
        Objective("hover_time_s", "maximize", "s", "hover time from the launch spin (air)"),
        Objective("capture_probability", "maximize", "1", "capture of a gentle launch"),
    )
}

#: Objectives that need a module other helpers add; without it the study stops with this.
_NEEDS_MODULE = {"capture_probability": "hovertop.launch"}
_MARGIN_CAP_K = 200.0  # design.temperature_margin reports None beyond 200 K: counted as 200

_OPTIMISE_KEYS = (
    "objectives",
    "trials",
    "seed",
    "sampler",
    "batch",
    "population",
    "mass",
    "ballast_part",
    "hover_height_m",
    "max_top_mass_g",
    "min_top_mass_g",
    "min_hover_height_m",
    "max_hover_height_m",
    "confirm",
)
_MASS_MODES = ("as_built", "hover", "window_middle")
_CONSTRAINT_KEYS = ("max_top_mass_g", "min_top_mass_g", "max_hover_height_m", "min_hover_height_m")
_SAMPLERS = ("tpe", "nsga2")


def _fail(message: str) -> InvalidParameterError:
    return InvalidParameterError(message)


# --------------------------------------------------------------------------------------------
# The study file
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Parameter:
    """A number of the design that the optimiser varies.

    ``path`` locates it in the TOML document (keys and list indices); ``name`` is the dotted
    form shown in tables (``base.magnet[0].radius_m``), its unit the key's suffix. Either
    ``low``/``high`` (with ``log``, ``step``) or ``choices``; ``value`` is the baseline's.
    """

    name: str
    path: tuple[str | int, ...]
    low: float | None = None
    high: float | None = None
    log: bool = False
    step: float | None = None
    choices: tuple[float, ...] | None = None
    value: float | None = None

    @property
    def unit(self) -> str:
        """The unit, from the key's suffix (``_m`` -> m, ``_g`` -> g, ``_T`` -> T)."""
        key = str(self.path[-1])
        for suffix, unit in (
            ("_kg_m3", "kg/m^3"),
            ("_m", "m"),
            ("_g", "g"),
            ("_T", "T"),
            ("_A", "A"),
            ("_Am2", "A m^2"),
        ):
            if key.endswith(suffix):
                return unit
        return "1"

    def distribution(self) -> Any:
        """The Optuna distribution of this parameter."""
        import optuna

        if self.choices is not None:
            return optuna.distributions.CategoricalDistribution(list(self.choices))
        assert self.low is not None
        assert self.high is not None
        return optuna.distributions.FloatDistribution(
            self.low, self.high, log=self.log, step=self.step
        )


@dataclass(frozen=True)
class Study:
    """A parsed study file: the design document with ranges, parameters, objectives, options."""

    name: str
    doc: dict[str, Any]
    parameters: tuple[Parameter, ...]
    objectives: tuple[str, ...]
    directions: tuple[str, ...]
    trials: int
    seed: int
    sampler: str
    batch: int
    population: int
    mass: str
    ballast_part: str | None
    hover_height_m: float | None
    constraints: dict[str, float] = field(default_factory=dict)
    confirm: int = 3
    path: str = ""

    @property
    def has_baseline(self) -> bool:
        """Whether every range gives the baseline's ``value``."""
        return all(p.value is not None for p in self.parameters)


_RANGE_KEYS = ("min", "max", "log", "step", "value")


def _is_range(value: Any) -> bool:
    return isinstance(value, dict) and ("choices" in value or ("min" in value and "max" in value))


def _real(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise _fail(f"{where} must be a finite number; got {value!r}.")
    return float(value)


def _parameter(spec: dict[str, Any], path: tuple[str | int, ...]) -> Parameter:
    name = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in path).lstrip(".")
    if "choices" in spec:
        extra = sorted(set(spec) - {"choices", "value"})
        if extra:
            raise _fail(f"{name}: a choices range takes only value besides; remove {extra}.")
        raw = spec["choices"]
        if not isinstance(raw, list) or not raw:
            raise _fail(f"{name}.choices must be a non-empty list of numbers; got {raw!r}.")
        choices = tuple(_real(c, f"{name}.choices") for c in raw)
        value = _real(spec["value"], f"{name}.value") if "value" in spec else None
        return Parameter(name=name, path=path, choices=choices, value=value)
    extra = sorted(set(spec) - set(_RANGE_KEYS))
    if extra:
        raise _fail(f"{name}: a range takes {', '.join(_RANGE_KEYS)}; unknown {extra}.")
    low, high = _real(spec["min"], f"{name}.min"), _real(spec["max"], f"{name}.max")
    if not low < high:
        raise _fail(f"{name} must have min < max; got min = {low!r}, max = {high!r}.")
    log = spec.get("log", False)
    if not isinstance(log, bool):
        raise _fail(f"{name}.log must be true or false; got {log!r}.")
    if log and low <= 0:
        raise _fail(f"{name}: a log range needs min > 0; got {low!r}.")
    step = _real(spec["step"], f"{name}.step") if "step" in spec else None
    value = _real(spec["value"], f"{name}.value") if "value" in spec else None
    if value is not None and not low <= value <= high:
        raise _fail(f"{name}.value must lie in [{low!r}, {high!r}]; got {value!r}.")
    return Parameter(name=name, path=path, low=low, high=high, log=log, step=step, value=value)


def _find_ranges(node: Any, path: tuple[str | int, ...]) -> list[Parameter]:
    out: list[Parameter] = []
    if _is_range(node):
        return [_parameter(node, path)]
    if isinstance(node, dict):
        for key, value in node.items():
            out += _find_ranges(value, (*path, key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            out += _find_ranges(value, (*path, i))
    return out


def _int_option(table: dict[str, Any], key: str, default: int, low: int, high: int) -> int:
    value = table.get(key, default)
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise _fail(f"optimise.{key} must be an integer in [{low}, {high}]; got {value!r}.")
    return value


def load_study(path: str | Path) -> Study:
    """Read and validate a study file (layout: the module docstring).

    Raises
    ------
    InvalidParameterError
        One line naming the key and the value for anything the study cannot use.
    """
    p = Path(path)
    try:
        with p.open("rb") as fh:
            doc = tomllib.load(fh)
    except OSError as exc:
        raise _fail(
            f"SPEC must be a readable TOML file; got {str(p)!r} ({exc.strerror})."
        ) from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise _fail(f"SPEC {str(p)!r} is not valid UTF-8 TOML: {exc}.") from None
    opt = doc.pop("optimise", None)
    if not isinstance(opt, dict):
        raise _fail(f"SPEC {str(p)!r} needs an [optimise] section (objectives, trials, ...).")
    unknown = sorted(set(opt) - set(_OPTIMISE_KEYS))
    if unknown:
        raise _fail(f"optimise has no key {unknown[0]!r}; valid keys: {', '.join(_OPTIMISE_KEYS)}.")
    raw = opt.get("objectives")
    if not isinstance(raw, list) or not raw:
        raise _fail(
            "optimise.objectives must be a non-empty list of names from "
            f"{', '.join(OBJECTIVES)}; got {raw!r}."
        )
    names, directions = [], []
    for item in raw:
        name, direction = item, None
        if isinstance(item, dict):
            name, direction = item.get("name"), item.get("direction")
        if name not in OBJECTIVES:
            raise _fail(
                f"optimise.objectives: unknown objective {name!r}; valid: {', '.join(OBJECTIVES)}."
            )
        direction = direction or OBJECTIVES[name].direction
        if direction not in ("maximize", "minimize"):
            raise _fail(
                f"optimise.objectives: direction of {name} must be 'maximize' or 'minimize'; "
                f"got {direction!r}."
            )
        if name in names:
            raise _fail(f"optimise.objectives: {name} is given twice.")
        names.append(name)
        directions.append(direction)
    for name in names:
        _require_module(name)
    parameters = _find_ranges(doc, ())
    hover_height: float | None = None
    hh = opt.get("hover_height_m")
    if isinstance(hh, dict) and _is_range(hh):
        parameters.append(_parameter(hh, ("optimise", "hover_height_m")))
    elif hh is not None:
        hover_height = _real(hh, "optimise.hover_height_m")
    if not parameters:
        raise _fail(
            "the study varies nothing: give at least one number as a range, e.g. "
            "radius_m = { min = 0.03, max = 0.05 }."
        )
    mass = opt.get("mass", "hover" if hh is not None else "as_built")
    if mass not in _MASS_MODES:
        raise _fail(f"optimise.mass must be one of {', '.join(_MASS_MODES)}; got {mass!r}.")
    if mass == "hover" and hh is None:
        raise _fail("optimise.mass = 'hover' needs optimise.hover_height_m (m, or a range).")
    ballast = opt.get("ballast_part")
    parts = doc.get("top", {}).get("part") if isinstance(doc.get("top"), dict) else None
    if mass != "as_built" and parts is not None:
        names_of = [q.get("name") for q in parts if isinstance(q, dict)]
        if ballast not in names_of:
            raise _fail(
                f"optimise.ballast_part must name the [[top.part]] that carries the ballast "
                f"(mass = {mass!r}); got {ballast!r}; parts: {names_of}."
            )
    elif mass != "as_built" and not (isinstance(doc.get("top"), dict) and "mass_g" in doc["top"]):
        raise _fail(f"optimise.mass = {mass!r} needs a top with mass_g or [[top.part]] entries.")
    constraints = {}
    for key in _CONSTRAINT_KEYS:
        if key in opt:
            constraints[key] = _real(opt[key], f"optimise.{key}")
    sampler = opt.get("sampler", "tpe" if len(names) == 1 else "nsga2")
    if sampler not in _SAMPLERS:
        raise _fail(f"optimise.sampler must be one of {', '.join(_SAMPLERS)}; got {sampler!r}.")
    name = doc.get("name", p.stem)
    return Study(
        name=str(name),
        doc=doc,
        parameters=tuple(parameters),
        objectives=tuple(names),
        directions=tuple(directions),
        trials=_int_option(opt, "trials", 100, 1, 1_000_000),
        seed=_int_option(opt, "seed", 1, 0, 2**31 - 1),
        sampler=sampler,
        batch=_int_option(opt, "batch", 8, 1, 10_000),
        population=_int_option(opt, "population", 16, 2, 10_000),
        mass=mass,
        ballast_part=ballast if isinstance(ballast, str) else None,
        hover_height_m=hover_height,
        constraints=constraints,
        confirm=_int_option(opt, "confirm", 3, 0, 100),
        path=str(p),
    )


def _require_module(objective: str) -> None:
    """Refuse, in one line, an objective whose module is missing or not yet wired in."""
    import importlib.util

    module = _NEEDS_MODULE.get(objective)
    if module is None:
        return
    if importlib.util.find_spec(module) is None:
        raise _fail(
            f"objective {objective} needs {module}, which this installation of hovertop does "
            "not have yet; remove it from optimise.objectives."
        )
    raise _fail(  # pragma: no cover - the modules are added on other branches
        f"objective {objective}: {module} exists, but hovertop.optimise does not call it yet "
        "(issue 11, left for the merge); remove it from optimise.objectives."
    )


# --------------------------------------------------------------------------------------------
# One trial (runs on a worker: module-level, small picklable values in and out)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TrialTask:
    """What travels to a worker: the design document with ranges, the values, the rules."""

    doc: dict[str, Any]
    params: dict[str, float]
    paths: dict[str, tuple[str | int, ...]]
    objectives: tuple[str, ...]
    mass: str
    ballast_part: str | None
    hover_height_m: float | None
    constraints: dict[str, float]


def _set(doc: dict[str, Any], path: tuple[str | int, ...], value: float) -> None:
    node: Any = doc
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value


def _load(doc: dict[str, Any]) -> Any:
    from hovertop.design import design_from_table

    return design_from_table(doc, Path("study.toml"))


def _paper_top(design: Any) -> tuple[Any, Any, Any]:
    """(scales, source, top) of a design in the paper's units."""
    from hovertop.design import design_scales, dimensionless_top

    s = design_scales(design)
    return s, design.base.in_paper_units(s), dimensionless_top(design.top, s)


def _ballast(doc: dict[str, Any], part_name: str | None) -> dict[str, Any] | None:
    for part in doc.get("top", {}).get("part", []) or []:
        if part.get("name") == part_name:
            return part  # the part itself, edited in place by the caller
    return None


def _set_mass(doc: dict[str, Any], task: TrialTask, target_g: float, design: Any) -> None:
    """Give the top ``target_g`` grams: the disk's mass_g, or the ballast part's thickness.

    The ballast part keeps its top face where it was (it hangs below the magnet)."""
    top = doc["top"]
    if "part" not in top:
        top["mass_g"] = target_g
        return
    part = _ballast(doc, task.ballast_part)
    assert part is not None
    area = math.pi * (part["outer_radius_m"] ** 2 - part.get("inner_radius_m", 0.0) ** 2)
    per_m = part["density_kg_m3"] * area * 1e3  # grams per metre of thickness
    rest = design.top.mass_kg * 1e3 - per_m * part["thickness_m"]
    thickness = (target_g - rest) / per_m
    if not thickness > 1e-5:
        raise NoBallastError(
            f"the top needs {target_g:.4g} g but weighs {rest:.4g} g without its ballast part "
            f"{task.ballast_part!r}: no ballast thickness gives that"
        )
    face = part.get("center_m", 0.0) + 0.5 * part["thickness_m"]
    part["thickness_m"] = thickness
    part["center_m"] = face - 0.5 * thickness


class NoBallastError(HovertopError, ValueError):
    """The mass rule asks for less than the top weighs without its ballast."""


def _apply_mass_rule(doc: dict[str, Any], task: TrialTask) -> tuple[Any, Any]:
    """The design with the study's mass rule applied (``doc`` edited in place), and the mass
    window (m0, at the final inertia to 0.1 % of its width) where the rule computed one."""
    from hovertop.design import grams_per_m0, mass_window_near
    from hovertop.equilibrium import equilibrium_mass
    from hovertop.region import FixedInertia
    from hovertop.units import Quantity

    design = _load(doc)
    if task.mass == "hover":
        h_m = task.params.get("optimise.hover_height_m", task.hover_height_m)
        assert h_m is not None
        s, source, t = _paper_top(design)
        h = s.from_si(Quantity.LENGTH, h_m)
        target = equilibrium_mass(source, h, t.moment) * grams_per_m0(s)
        if not target > 0:
            raise NoBallastError(f"the base lifts nothing at {h_m * 1e3:.4g} mm")
        _set_mass(doc, task, target, design)
        return _load(doc), None
    window = None
    if task.mass == "window_middle":
        previous = None
        for _ in range(4):  # the ballast changes the inertia, the inertia the window: iterate
            s, source, t = _paper_top(design)
            window = mass_window_near(source, FixedInertia(t), t.mass)
            middle = 0.5 * (window.lower + window.upper)
            if previous is not None and abs(middle - previous) < 1e-3 * (
                window.upper - window.lower
            ):
                break  # the inertia's change no longer moves the window
            previous = middle
            _set_mass(doc, task, middle * grams_per_m0(s), design)
            design = _load(doc)
    return design, window


def _objective_values(design: Any, objectives: Sequence[str], window: Any = None) -> dict[str, Any]:
    """Every objective of ``design`` from the on-axis theory (SI units), plus hover facts."""
    from hovertop.design import grams_per_m0, hover_analysis, mass_window_near, temperature_margin
    from hovertop.region import FixedInertia
    from hovertop.units import Quantity, rad_per_s_to_rpm

    hover = hover_analysis(design, design.base, design.top)
    s = hover["scales"]
    out: dict[str, Any] = {
        "top_mass_g": design.top.mass_kg * 1e3,
        "hover_height_m": s.to_si(Quantity.LENGTH, hover["height"]),
        "spin_window_rpm": [
            [rad_per_s_to_rpm(lo), rad_per_s_to_rpm(hi)] for lo, hi in hover["windows_rad_s"]
        ],
    }
    windows = out["spin_window_rpm"]
    needs_window = {
        "spin_window_width_rpm",
        "spin_window_centre_rpm",
        "spin_window_lower_rpm",
        "spin_window_ratio",
        "closing_tilt_deg",
        "temperature_margin_K",
        "temperature_margin_warmer_K",
        "temperature_margin_cooler_K",
        "hover_time_s",
        "capture_probability",
    }
    if not windows and needs_window & set(objectives):
        raise NoWindowError(
            f"no spin is stable at {out['hover_height_m'] * 1e3:.4g} mm with "
            f"{out['top_mass_g']:.4g} g"
        )
    if windows:
        lo, hi = windows[0]
        out["spin_window_width_rpm"] = hi - lo
        out["spin_window_centre_rpm"] = 0.5 * (lo + hi)
        out["spin_window_lower_rpm"] = lo
        out["spin_window_ratio"] = hi / lo
    if {"mass_tolerance_percent", "mass_tolerance_g"} & set(objectives):
        t = hover["top"]
        mw = window or mass_window_near(hover["source"], FixedInertia(t), t.mass)
        out["mass_tolerance_percent"] = mw.tolerance_percent
        out["mass_tolerance_g"] = (mw.upper - mw.lower) * grams_per_m0(s)
        out["mass_window_g"] = [mw.lower * grams_per_m0(s), mw.upper * grams_per_m0(s)]
    if {"temperature_margin_K", "temperature_margin_warmer_K", "temperature_margin_cooler_K"} & set(
        objectives
    ):
        warm = temperature_margin(design, +1.0)
        cool = temperature_margin(design, -1.0)
        out["temperature_margin_warmer_K"] = _MARGIN_CAP_K if warm is None else warm
        out["temperature_margin_cooler_K"] = _MARGIN_CAP_K if cool is None else cool
        out["temperature_margin_K"] = min(
            out["temperature_margin_warmer_K"], out["temperature_margin_cooler_K"]
        )
    if "closing_tilt_deg" in objectives:
        from hovertop.linearize import closing_tilt_analysis, default_search_region

        region = default_search_region(
            hover["source"], hover["top"], fixed_inertia=True, height=hover["height"]
        )
        closing = closing_tilt_analysis(
            hover["source"],
            hover["top"],
            s.from_si(Quantity.FREQUENCY, hover["middle_rad_s"]),
            tilt_step=0.2,
            n_scan=16,
            fixed_inertia=True,
            region=region,
        )
        out["closing_tilt_deg"] = (
            closing.tilt_max if closing.tilt_deg is None else float(closing.tilt_deg)
        )
    if "hover_time_s" in objectives:  # quasi-static spin-down through the window (hovertop.air)
        from hovertop.design import hover_time_report

        hover_time = hover_time_report(design)["hover_time_s"]
        out["hover_time_s"] = 0.0 if hover_time is None else float(hover_time)
    if "capture_probability" in objectives:  # pragma: no cover - refused by load_study
        _require_module("capture_probability")
    return out


class NoWindowError(HovertopError, ValueError):
    """The design hovers, but no spin is stable at its mass."""


def evaluate_trial(task: TrialTask) -> dict[str, Any]:
    """Evaluate one trial with the fast on-axis theory (runs on a worker).

    Returns
    -------
    dict
        ``values`` (objective name -> value, SI units as in :data:`OBJECTIVES`), ``facts``
        (top mass g, hover height m, spin window rpm, ...), ``constraints`` (Optuna's
        convention: <= 0 is feasible), ``doc`` (the concrete design document) and ``error``
        (one line, or None).
    """
    doc = copy.deepcopy(task.doc)
    for name, value in task.params.items():
        if task.paths[name][0] != "optimise":
            _set(doc, task.paths[name], value)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            design, window = _apply_mass_rule(doc, task)
            facts = _objective_values(design, task.objectives, window)
    except (HovertopError, ValueError, ArithmeticError) as exc:
        return {"values": None, "facts": None, "constraints": None, "doc": doc, "error": _line(exc)}
    c = task.constraints
    constraints = []
    if "max_top_mass_g" in c:
        constraints.append(facts["top_mass_g"] - c["max_top_mass_g"])
    if "min_top_mass_g" in c:
        constraints.append(c["min_top_mass_g"] - facts["top_mass_g"])
    if "max_hover_height_m" in c:
        constraints.append(facts["hover_height_m"] - c["max_hover_height_m"])
    if "min_hover_height_m" in c:
        constraints.append(c["min_hover_height_m"] - facts["hover_height_m"])
    values = {k: float(facts[k]) for k in task.objectives}
    return {
        "values": values,
        "facts": facts,
        "constraints": constraints,
        "constraint_names": [k for k in _CONSTRAINT_KEYS if k in c],
        "doc": doc,
        "error": None,
    }


def _line(exc: BaseException) -> str:
    return " ".join(str(exc).split())[:400] or type(exc).__name__


# --------------------------------------------------------------------------------------------
# The full model: confirmation of the best designs
# --------------------------------------------------------------------------------------------


def _full_stable(source: Any, top: Any, spins: Sequence[float], height: float) -> bool:
    from hovertop.dynamics import System
    from hovertop.linearize import full_equilibrium, linear_modes

    system = System(source, top)
    try:
        eq = full_equilibrium(system, [0.0, 0.0, height])
    except HovertopError:
        return False
    return any(linear_modes(system, w, eq).stable for w in spins)


def confirm_design(doc: dict[str, Any], objectives: Sequence[str]) -> dict[str, Any]:
    """The full model's numbers for one design (SI units).

    ``full_model``: the six-degree-of-freedom linearisation (:mod:`hovertop.linearize`) of the
    point dipole in the base's full 3-D field: its spin window at the top's mass (rpm), and,
    where a mass objective is asked, its mass window at fixed inertia: each mass is judged
    stable if some spin across the on-axis window at that mass is linearly stable, and both
    edges are bisected to 0.02 % of the mass. ``finite_magnet``: for a top of parts, the
    finite-magnet model's hover, window and mass tolerance
    (:func:`hovertop.design.finite_size_report`).
    """
    from dataclasses import replace

    from hovertop.design import finite_size_report, grams_per_m0, hover_analysis, mass_window_near
    from hovertop.dynamics import System
    from hovertop.equilibrium import equilibrium_heights
    from hovertop.linearize import full_equilibrium, numerical_spin_windows
    from hovertop.region import FixedInertia
    from hovertop.scan import bisect_edge
    from hovertop.stability import spin_windows
    from hovertop.units import Quantity, rad_per_s_to_rpm

    design = _load(copy.deepcopy(doc))
    hover = hover_analysis(design, design.base, design.top)
    s, source, t = hover["scales"], hover["source"], hover["top"]
    w0 = s.factor(Quantity.FREQUENCY)
    out: dict[str, Any] = {"model": "six-degree-of-freedom linearisation (hovertop.linearize)"}
    system = System(source, t)
    eq = full_equilibrium(system, [0.0, 0.0, hover["height"]])
    top_spin = (
        1.5 * max(hi for _, hi in hover["windows_rad_s"]) / w0 if hover["windows_rad_s"] else 60.0
    )
    full = numerical_spin_windows(system, spin_max=top_spin, n_scan=60, equilibrium=eq, rtol=1e-6)
    out["spin_window_rpm"] = [
        [rad_per_s_to_rpm(w.lower * w0), rad_per_s_to_rpm(w.upper * w0)] for w in full
    ]
    out["equilibrium_height_m"] = s.to_si(Quantity.LENGTH, eq.height)
    if {"mass_tolerance_percent", "mass_tolerance_g"} & set(objectives):
        mw = mass_window_near(source, FixedInertia(t), t.mass)

        def stable(mass: float) -> bool:
            top_m = replace(t, mass=mass)
            try:
                eqs = equilibrium_heights(source, mass, t.moment)
            except HovertopError:
                return False
            for h in eqs.stable_heights:
                ws = spin_windows(top_m, source.axial_field(h))
                # spins across the on-axis window (and just outside it) at this mass
                spins = [
                    w.lower + f * (w.upper - w.lower)
                    for w in ws
                    for f in (0.02, 0.25, 0.5, 0.75, 0.98)
                ] or [0.5 * (hover["windows_rad_s"][0][0] + hover["windows_rad_s"][0][1]) / w0]
                if _full_stable(source, top_m, spins, h):
                    return True
            return False

        def edge(inside: float, outside: float) -> float:
            return bisect_edge(stable, inside, outside, rtol=2e-4)

        middle = 0.5 * (mw.lower + mw.upper)
        width = mw.upper - mw.lower
        if stable(middle):
            lo = edge(middle, mw.lower - 0.2 * width)
            hi = edge(middle, mw.upper + 0.2 * width)
            g = grams_per_m0(s)
            out["mass_window_g"] = [lo * g, hi * g]
            out["mass_tolerance_percent"] = 100.0 * (hi - lo) / hi
            out["mass_tolerance_g"] = (hi - lo) * g
        else:
            out["mass_window_g"] = None
            out["mass_tolerance_percent"] = 0.0
            out["mass_tolerance_g"] = 0.0
    finite = finite_size_report(design, hover)["finite_magnet"]
    if finite is not None:
        out["finite_magnet"] = {
            k: finite.get(k)
            for k in (
                "hover_height_m",
                "spin_window_rpm",
                "mass_window_g",
                "mass_tolerance_percent",
                "ballast_g",
                "error",
            )
        }
    return out


# --------------------------------------------------------------------------------------------
# Running a study
# --------------------------------------------------------------------------------------------


@dataclass
class StudyResult:
    """The outcome of :func:`run_study` (SI units; objective names as in :data:`OBJECTIVES`)."""

    study: Study
    pareto: list[dict[str, Any]]
    best: dict[str, Any] | None
    baseline: dict[str, Any] | None
    sensitivity: dict[str, Any]
    trials_complete: int
    trials_failed: int
    wall_s: float
    storage: str | None
    best_doc: dict[str, Any] | None = None
    history: list[dict[str, Any]] = field(default_factory=list)

    def as_json(self) -> dict[str, Any]:
        """``pareto``, ``best``, ``baseline``, ``sensitivity`` and the study's facts."""
        return {
            "name": self.study.name,
            "objectives": {
                n: {"direction": d, "unit": OBJECTIVES[n].unit, "meaning": OBJECTIVES[n].meaning}
                for n, d in zip(self.study.objectives, self.study.directions, strict=True)
            },
            "parameters": {
                p.name: {
                    "unit": p.unit,
                    "range": list(p.choices) if p.choices else [p.low, p.high],
                    "baseline": p.value,
                }
                for p in self.study.parameters
            },
            "mass_rule": self.study.mass,
            "sampler": self.study.sampler,
            "seed": self.study.seed,
            "trials_complete": self.trials_complete,
            "trials_failed": self.trials_failed,
            "wall_s": self.wall_s,
            "trials_per_s": self.trials_complete / self.wall_s if self.wall_s > 0 else None,
            "storage": self.storage,
            "pareto": self.pareto,
            "best": self.best,
            "baseline": self.baseline,
            "sensitivity": self.sensitivity,
        }


def _task(study: Study, params: dict[str, float], doc: dict[str, Any] | None = None) -> TrialTask:
    return TrialTask(
        doc=study.doc if doc is None else doc,
        params=dict(params),
        paths={p.name: p.path for p in study.parameters},
        objectives=study.objectives,
        mass=study.mass,
        ballast_part=study.ballast_part,
        hover_height_m=study.hover_height_m,
        constraints=dict(study.constraints),
    )


def _sampler(study: Study) -> Any:
    """The seeded sampler; constraints reach it through ``Trial.set_constraint`` (Optuna 5)."""
    import optuna

    if study.sampler == "nsga2":
        return optuna.samplers.NSGAIISampler(population_size=study.population, seed=study.seed)
    return optuna.samplers.TPESampler(
        seed=study.seed, n_startup_trials=min(10, study.trials), multivariate=True
    )


def _record(study: Any, trial_number: int, result: dict[str, Any]) -> None:
    """Tell Optuna one trial's outcome, with its facts as user attributes."""
    import optuna

    trial_id = study._storage.get_trial_id_from_study_id_trial_number(study._study_id, trial_number)
    storage = study._storage
    if result["error"] is not None:
        storage.set_trial_user_attr(trial_id, "error", result["error"])
        study.tell(trial_number, state=optuna.trial.TrialState.FAIL)
        return
    storage.set_trial_user_attr(trial_id, "facts", _plain(result["facts"]))
    storage.set_trial_user_attr(trial_id, "doc", result["doc"])
    storage.set_trial_user_attr(trial_id, "constraints", result["constraints"])
    names = [k for k in _CONSTRAINT_KEYS if k in result["constraint_names"]]
    trial = optuna.trial.Trial(study, trial_id)
    for key, value in zip(names, result["constraints"], strict=True):
        trial.set_constraint(key, float(value))
    values = [result["values"][n] for n in result["values"]]
    study.tell(trial_number, values)


def _plain(value: Any) -> Any:
    if isinstance(value, float | np.floating):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    return value


def _design_entry(study: Study, params: dict[str, Any], facts: dict[str, Any]) -> dict[str, Any]:
    entry: dict[str, Any] = {n: facts[n] for n in study.objectives}
    entry["parameters"] = {k: float(v) for k, v in params.items()}
    for k in ("top_mass_g", "hover_height_m", "spin_window_rpm", "mass_window_g"):
        if k in facts:
            entry[k] = facts[k]
    return entry


def _feasible(trial: Any) -> bool:
    return all(c <= 0 for c in trial.user_attrs.get("constraints") or [])


def _pareto_trials(study: Study, trials: list[Any]) -> list[Any]:
    """Non-dominated feasible trials, best first by the first objective."""
    signs = [1.0 if d == "maximize" else -1.0 for d in study.directions]
    pts = [t for t in trials if _feasible(t)]
    front = []
    for t in pts:
        v = [s * x for s, x in zip(signs, t.values, strict=True)]
        dominated = False
        for u in pts:
            w = [s * x for s, x in zip(signs, u.values, strict=True)]
            if all(a >= b for a, b in zip(w, v, strict=True)) and any(
                a > b for a, b in zip(w, v, strict=True)
            ):
                dominated = True
                break
        if not dominated:
            front.append(t)
    unique: dict[tuple[float, ...], Any] = {}
    for t in front:  # one trial per distinct objective vector (the first found)
        unique.setdefault(tuple(round(x, 12) for x in t.values), t)
    return sorted(unique.values(), key=lambda t: -signs[0] * t.values[0])


def _sensitivity(
    study: Study,
    best_params: dict[str, float],
    best_values: dict[str, float],
    executor: Any,
    fraction: float = 0.05,
) -> dict[str, Any]:
    """Local finite-difference sensitivity of every objective to every range, at the best design.

    Central differences with a step of ``fraction`` of each parameter's range (one-sided at a
    bound); ``per_unit`` is d(objective)/d(parameter) in objective units per parameter unit,
    ``per_tenth_of_range`` the change across a tenth of the range. Choices are not varied.
    """
    tasks, where = [], []
    for p in study.parameters:
        if p.choices is not None:
            continue
        assert p.low is not None
        assert p.high is not None
        x = float(best_params[p.name])
        h = fraction * (p.high - p.low)
        lo, hi = max(p.low, x - h), min(p.high, x + h)
        for v in (lo, hi):
            params = dict(best_params)
            params[p.name] = v
            tasks.append(_task(study, params))
        where.append((p, lo, hi))
    results = list(executor.map(evaluate_trial, tasks))
    out: dict[str, Any] = {
        "method": f"local central finite differences at the best design, step {fraction:g} of "
        "each range (one-sided at a bound); choices not varied",
        "objectives": {},
    }
    for n in study.objectives:
        rows: dict[str, dict[str, Any]] = {}
        for i, (p, lo, hi) in enumerate(where):
            a, b = results[2 * i], results[2 * i + 1]
            if a["values"] is None or b["values"] is None or hi == lo:
                rows[p.name] = {"per_unit": None, "per_tenth_of_range": None, "unit": None}
                continue
            d = (b["values"][n] - a["values"][n]) / (hi - lo)
            assert p.low is not None
            assert p.high is not None
            rows[p.name] = {
                "per_unit": d,
                "per_tenth_of_range": d * 0.1 * (p.high - p.low),
                "unit": f"{OBJECTIVES[n].unit} per {p.unit}",
            }
        out["objectives"][n] = rows
    del best_values
    return out


def run_study(
    study: Study,
    *,
    trials: int | None = None,
    workers: int | None = 1,
    scheduler: str | None = None,
    seed: int | None = None,
    out_dir: str | Path | None = None,
    confirm: bool = True,
    sensitivity: bool = True,
    progress: Callable[[str], None] | None = None,
) -> StudyResult:
    """Run (or resume) a study; see the module docstring.

    Parameters
    ----------
    study : Study
        From :func:`load_study`.
    trials : int, optional
        Total trials wanted (default: the study's); a resumed study runs only the rest.
    workers, scheduler
        Passed to :func:`hovertop.executors.open_executor`.
    seed : int, optional
        Overrides the study's seed.
    out_dir : path, optional
        Where the SQLite storage ``study.db`` lives (a resumed run reuses it); in memory
        without it.
    confirm, sensitivity : bool
        Whether to confirm the best designs with the full model and compute sensitivities.

    Returns
    -------
    StudyResult
    """
    import time
    from dataclasses import replace

    import optuna

    from hovertop.executors import open_executor

    say = progress or (lambda _m: None)
    if seed is not None:
        study = replace(study, seed=seed)
    total = study.trials if trials is None else trials
    if isinstance(total, bool) or not isinstance(total, int) or total < 1:
        raise _fail(f"trials must be an integer >= 1; got {total!r}.")
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    storage = None
    if out_dir is not None:
        path = Path(out_dir)
        if path.exists() and not path.is_dir():
            raise _fail(f"--out must be a folder; got {str(path)!r}, a file.")
        path.mkdir(parents=True, exist_ok=True)
        storage = f"sqlite:///{(path / 'study.db').resolve()}"
    directions: list[Any] = list(study.directions)  # "maximize" / "minimize"
    ostudy = optuna.create_study(
        study_name=f"{study.name} (seed {study.seed})",
        storage=storage,
        sampler=_sampler(study),
        directions=directions,
        load_if_exists=True,
    )
    distributions = {p.name: p.distribution() for p in study.parameters}
    if study.has_baseline and not ostudy.trials:
        ostudy.enqueue_trial({p.name: p.value for p in study.parameters})
    t0 = time.perf_counter()
    done_before = 0
    with open_executor(workers, scheduler) as executor:
        running = ostudy.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,))
        if running:  # an interrupted run: evaluate what was asked and never told
            say(f"resuming: {len(running)} trials left running")
            results = list(executor.map(evaluate_trial, [_task(study, t.params) for t in running]))
            for t, r in zip(running, results, strict=True):
                _record(ostudy, t.number, r)
        finished = (optuna.trial.TrialState.COMPLETE, optuna.trial.TrialState.FAIL)
        done_before = len(ostudy.get_trials(deepcopy=False, states=finished))
        done = done_before
        while done < total:
            asked = [ostudy.ask(distributions) for _ in range(min(study.batch, total - done))]
            results = list(executor.map(evaluate_trial, [_task(study, t.params) for t in asked]))
            for asked_trial, r in zip(asked, results, strict=True):
                _record(ostudy, asked_trial.number, r)
            done += len(asked)
            say(f"{done}/{total} trials")
        wall = time.perf_counter() - t0
        complete = ostudy.get_trials(deepcopy=False, states=(optuna.trial.TrialState.COMPLETE,))
        failed = len(ostudy.get_trials(deepcopy=False, states=(optuna.trial.TrialState.FAIL,)))
        front = _pareto_trials(study, complete)
        history = [
            {
                "number": t.number,
                "parameters": dict(t.params),
                "values": list(t.values),
                "pareto": t in front,
            }
            for t in complete
        ]
        pareto = [_design_entry(study, t.params, t.user_attrs["facts"]) for t in front]
        baseline = None
        if study.has_baseline:
            base_params = {p.name: float(p.value or 0.0) for p in study.parameters}
            task = _task(study, base_params)
            if study.mass == "window_middle":  # the baseline as built
                task = replace(task, mass="as_built")
            r = evaluate_trial(task)
            baseline = (
                {"error": r["error"], "parameters": base_params}
                if r["error"]
                else _design_entry(study, base_params, r["facts"])
            )
            if confirm and not r["error"]:
                say("confirming the baseline with the full model")
                baseline["full_model"] = _confirm(r["doc"], study.objectives)
        best = None
        best_doc = None
        sens: dict[str, Any] = {}
        if front:
            best = dict(pareto[0])
            best_doc = front[0].user_attrs["doc"]
            if confirm and study.confirm:
                for entry, t in list(zip(pareto, front, strict=True))[: study.confirm]:
                    say(f"confirming Pareto design (trial {t.number}) with the full model")
                    entry["full_model"] = _confirm(t.user_attrs["doc"], study.objectives)
                best = dict(pareto[0])
            if sensitivity:
                say("sensitivities at the best design")
                sens = _sensitivity(
                    study,
                    front[0].params,
                    dict(zip(study.objectives, front[0].values, strict=True)),
                    executor,
                )
    return StudyResult(
        study=study,
        pareto=pareto,
        best=best,
        baseline=baseline,
        sensitivity=sens,
        trials_complete=len(complete),
        trials_failed=failed,
        wall_s=wall,
        storage=storage,
        best_doc=best_doc,
        history=history,
    )


def _confirm(doc: dict[str, Any], objectives: Sequence[str]) -> dict[str, Any]:
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return dict(_plain(confirm_design(doc, objectives)))
    except (HovertopError, ValueError, ArithmeticError) as exc:
        return {"error": _line(exc)}


# --------------------------------------------------------------------------------------------
# Writing a design back
# --------------------------------------------------------------------------------------------


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(float(value)) if isinstance(value, float) else str(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise _fail(f"cannot write {value!r} to TOML.")


def to_toml(doc: dict[str, Any], header: str = "") -> str:
    """A design document as TOML text (tables, arrays of tables, numbers, strings, lists)."""
    lines = [f"# {line}" if line else "#" for line in header.splitlines()]

    def table(node: dict[str, Any], prefix: str) -> None:
        scalars = {k: v for k, v in node.items() if not isinstance(v, dict) and not _tables(v)}
        for k, v in scalars.items():
            lines.append(f"{k} = {_toml_value(v)}")
        for k, v in node.items():
            name = f"{prefix}.{k}" if prefix else k
            if isinstance(v, dict):
                if any(not isinstance(x, dict) and not _tables(x) for x in v.values()) or not v:
                    lines.append("")
                    lines.append(f"[{name}]")
                table(v, name)
            elif _tables(v):
                for item in v:
                    lines.append("")
                    lines.append(f"[[{name}]]")
                    table(item, name)

    table(doc, "")
    return "\n".join(lines).strip() + "\n"


def _tables(value: Any) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, dict) for v in value)


# --------------------------------------------------------------------------------------------
# Reporting
# --------------------------------------------------------------------------------------------


def _header(name: str, unit: str) -> str:
    return f"{name} [{unit}]"


def table_lines(result: StudyResult, limit: int = 20) -> list[str]:
    """The Pareto front (and the baseline) as a text table, units in the headers."""
    study = result.study
    cols = [_header(p.name, p.unit) for p in study.parameters]
    cols += [_header(n, OBJECTIVES[n].unit) for n in study.objectives]
    cols += ["top_mass_g [g]", "hover_height_m [m]", "full model"]
    rows = []

    def row(label: str, entry: dict[str, Any]) -> list[str]:
        cells = [label]
        cells += [f"{entry['parameters'][p.name]:.5g}" for p in study.parameters]
        cells += [f"{entry[n]:.5g}" for n in study.objectives]
        cells += [f"{entry.get('top_mass_g', float('nan')):.5g}"]
        cells += [f"{entry.get('hover_height_m', float('nan')):.5g}"]
        full = entry.get("full_model")
        if not isinstance(full, dict):
            cells.append("-")
        elif "error" in full:
            cells.append("error")
        else:
            shown = [f"{n}={full[n]:.4g}" for n in study.objectives if n in full]
            windows = full.get("spin_window_rpm") or []
            shown.append(
                "window " + (f"{windows[0][0]:.0f}-{windows[0][1]:.0f} rpm" if windows else "none")
            )
            cells.append(", ".join(shown))
        return cells

    if result.baseline is not None and "error" not in result.baseline:
        rows.append(row("baseline", result.baseline))
    for i, entry in enumerate(result.pareto[:limit]):
        rows.append(row("best" if i == 0 else f"pareto {i}", entry))
    head = ["design", *cols]
    widths = [
        max(len(head[j]), *(len(r[j]) for r in rows)) if rows else len(head[j])
        for j in range(len(head))
    ]
    lines = ["  ".join(h.ljust(w) for h, w in zip(head, widths, strict=True))]
    lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) for r in rows]
    if len(result.pareto) > limit:
        lines.append(f"... {len(result.pareto) - limit} more Pareto designs in optimise.json")
    return lines


def best_toml(result: StudyResult) -> str | None:
    """The best design as a ready-to-run design file (``hovertop design FILE``)."""
    if result.best_doc is None or result.best is None:
        return None
    doc = copy.deepcopy(result.best_doc)
    doc["name"] = f"{result.study.name}: best design"
    values = ", ".join(
        f"{n} = {result.best[n]:.5g} {OBJECTIVES[n].unit}" for n in result.study.objectives
    )
    header = (
        f"Best design of the study {result.study.path or result.study.name} (hovertop optimise,\n"
        f"seed {result.study.seed}, {result.trials_complete} trials; on-axis theory: {values}).\n"
        "Run it with: hovertop design FILE"
    )
    return to_toml(doc, header)


def write_outputs(result: StudyResult, out_dir: str | Path) -> list[str]:
    """optimise.json, pareto.csv, trials.csv, pareto.png and best_design.toml in ``out_dir``."""
    import csv
    import json

    from hovertop import plots

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    study = result.study
    files = []
    names = list(study.objectives)
    with (out / "trials.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            [
                "trial",
                *(_header(p.name, p.unit) for p in study.parameters),
                *(_header(n, OBJECTIVES[n].unit) for n in names),
                "pareto",
            ]
        )
        for h in result.history:
            w.writerow(
                [
                    h["number"],
                    *(h["parameters"][p.name] for p in study.parameters),
                    *h["values"],
                    int(h["pareto"]),
                ]
            )
    files.append("trials.csv")
    with (out / "pareto.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(
            [
                *(_header(p.name, p.unit) for p in study.parameters),
                *(_header(n, OBJECTIVES[n].unit) for n in names),
                "top_mass_g [g]",
                "hover_height_m [m]",
            ]
        )
        for e in result.pareto:
            w.writerow(
                [
                    *(e["parameters"][p.name] for p in study.parameters),
                    *(e[n] for n in names),
                    e.get("top_mass_g"),
                    e.get("hover_height_m"),
                ]
            )
    files.append("pareto.csv")
    if result.history:
        values = np.array([h["values"] for h in result.history], dtype=float)
        front = np.array([[e[n] for n in names] for e in result.pareto], dtype=float)
        param = _most_sensitive(result)
        parameter = None
        if param is not None:
            x = np.array([h["parameters"][param.name] for h in result.history], dtype=float)
            xf = np.array([e["parameters"][param.name] for e in result.pareto], dtype=float)
            parameter = (param.name, param.unit, x, xf)
        base = result.baseline
        fig = plots.plot_pareto_front(
            names,
            [OBJECTIVES[n].unit for n in names],
            values,
            front,
            parameter=parameter,
            baseline=None if base is None or "error" in base else [base[n] for n in names],
            best=None if result.best is None else [result.best[n] for n in names],
        )
        plots.save(fig, str(out / "pareto.png"))
        files.append("pareto.png")
    text = best_toml(result)
    if text is not None:
        (out / "best_design.toml").write_text(text)
        files.append("best_design.toml")
    with (out / "optimise.json").open("w") as fh:
        json.dump(_plain(result.as_json()), fh, indent=2)
    files.append("optimise.json")
    return files


def _most_sensitive(result: StudyResult) -> Parameter | None:
    """The parameter with the largest effect on the first objective (else the first range)."""
    numeric = [p for p in result.study.parameters if p.choices is None]
    if not numeric:
        return None
    rows = result.sensitivity.get("objectives", {}).get(result.study.objectives[0], {})

    def size(p: Parameter) -> float:
        v = rows.get(p.name, {}).get("per_tenth_of_range")
        return abs(v) if v is not None else -1.0

    return max(numeric, key=size)
