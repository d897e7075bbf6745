"""Command-line interface: ``hovertop paper | window | simulate | tilt | design | sweep``.

Exit codes: 0 success; 2 bad input (the message names the flag, the value typed and the valid
range); 1 a physics failure (no equilibrium, no vertical stability) or a failed computation;
130 interrupted. Messages are one line on stderr, never a traceback. With ``--json`` a failure
also prints a JSON error object on stdout::

    {"error": {"message": "...", "kind": "invalid_input", "exit_status": 2,
               "command": "window"}}

JSON naming rule: every key of a number with a unit ends in that unit (``_rad_s``, ``_rpm``,
``_Hz``, ``_m``, ``_g``, ``_deg``; in the paper's units ``_sqrt_g_over_R``, ``_R``, ``_m0``,
``_m0_R2``, ``_sqrt_R_over_g``); pure numbers have no suffix. Older keys stay as aliases.
A number that is not finite is written as ``null`` (no NaN or Infinity in the output).
Progress goes to stderr, as plain lines when stderr is not a terminal.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import io
import json
import math
import os
import sys
import warnings
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any, NoReturn, TextIO

from hovertop import __version__
from hovertop.errors import (
    HovertopError,
    HovertopWarning,
    InvalidParameterError,
    NoEquilibriumError,
    VerticallyUnstableError,
)

__all__ = ["build_parser", "console_main", "exit_now", "main"]

#: Longest error message printed (characters); longer ones are cut with an ellipsis.
_MAX_MESSAGE = 400


class _UsageError(Exception):
    """A command line that argparse rejects: (prog, message)."""

    def __init__(self, prog: str, message: str) -> None:
        super().__init__(message)
        self.prog = prog


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line (no usage block), reported by :func:`main`."""

    def error(self, message: str) -> NoReturn:
        raise _UsageError(self.prog, f"{message} (see --help)")


def _one_line(text: str) -> str:
    """``text`` on one line (newlines and runs of blanks become one space), at most 400 chars."""
    flat = " ".join(str(text).split())
    return flat if len(flat) <= _MAX_MESSAGE else flat[: _MAX_MESSAGE - 1] + "…"


def _typed(text: str, limit: int = 40) -> str:
    """What the user typed, quoted, shortened in the middle if longer than ``limit``."""
    if len(text) <= limit:
        return repr(text)
    return repr(text[: limit // 2] + "..." + text[-limit // 2 :]) + f" ({len(text)} characters)"


def _number(
    unit: str,
    low: float | None = None,
    high: float | None = None,
    *,
    magnitude: bool = False,
    zero: bool = False,
) -> Callable[[str], float]:
    """An argparse ``type=``: a finite float in ``[low, high]`` (of ``|x|`` if ``magnitude``).

    ``zero`` also admits exactly 0 where ``low > 0`` (e.g. I1 = 0, the classical spin). The
    error names the range and the text typed; argparse prefixes the flag ("argument --x: ...").
    """
    if magnitude:
        what = f"a number with {low:g} <= |value| <= {high:g}"
    elif low is not None and high is not None:
        what = f"a number in [{low:g}, {high:g}]"
    elif low is not None:
        what = f"a number >= {low:g}"
    else:
        what = "a finite number"
    if zero:
        what = f"0 or {what}"

    def convert(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        size = abs(value) if magnitude else value
        ok = math.isfinite(value) and (
            (zero and value == 0.0)
            or ((low is None or size >= low) and (high is None or size <= high))
        )
        if not ok:
            raise argparse.ArgumentTypeError(f"must be {what} ({unit}); got {_typed(text)}")
        return value

    convert.__name__ = "number"  # argparse names the type in some messages
    return convert


def _integer(name: str | None, low: int, high: int | None = None) -> Callable[[str], int]:
    """An argparse ``type=``: an integer in [low, high] (>= low when ``high`` is None), with
    ``name`` in parentheses in the message when given."""
    what = f"in [{low}, {high}]" if high is not None else f">= {low}"
    label = f" ({name})" if name else ""

    def convert(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = low - 1
        if value < low or (high is not None and value > high):
            raise argparse.ArgumentTypeError(
                f"must be an integer {what}{label}; got {_typed(text)}"
            )
        return value

    convert.__name__ = "integer"
    return convert


#: --n: an integer in [2, 10000] (points in lambda).
_count = _integer(None, 2, 10000)
#: --workers, --chunk-size: an integer >= 1.
_positive_count = _integer(None, 1)


def _out_dir(path: str) -> Path:
    """The folder of --out, created if missing (one-line error if it cannot be)."""
    out = Path(path)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InvalidParameterError(
            f"--out must be a folder that can be created; got {path!r} ({exc.strerror})."
        ) from None
    return out


def _check_output_paths(args: argparse.Namespace) -> None:
    """--out (a folder) and paper's --json FILE must be writable: checked before computing.

    The --out folder is created here (as ``paper`` always did); for --json FILE its folder is
    created and the file opened for appending, then removed again if it did not exist.
    """
    if getattr(args, "out", None):
        _out_dir(args.out)
    json_file = getattr(args, "json", None)
    if isinstance(json_file, str):  # paper --json FILE (the other commands' --json is a switch)
        path = Path(json_file)
        existed = path.exists()
        try:
            if path.is_dir():
                raise IsADirectoryError(21, "a folder")
            path.parent.mkdir(parents=True, exist_ok=True)
            with path.open("a"):
                pass
        except OSError as exc:
            raise InvalidParameterError(
                f"--json must be a file that can be written; got {json_file!r} "
                f"({exc.strerror or exc})."
            ) from None
        if not existed:
            path.unlink()


def _finite_or_none(value: float) -> float | None:
    return value if math.isfinite(value) else None


def _format(value: float | None, digits: int = 6) -> str:
    if value is None or math.isnan(value):
        return "—"
    if math.isinf(value):
        return "∞"
    return f"{value:.{digits}g}"


# --------------------------------------------------------------------------------------------
# hovertop paper
# --------------------------------------------------------------------------------------------


def _cmd_paper(args: argparse.Namespace) -> int:
    from hovertop.paper import reproduce, rows_as_json

    def progress(message: str) -> None:
        print(f"[hovertop paper] {message} ...", file=sys.stderr, flush=True)

    _out_dir(args.out)  # fail before the computation if the output folder cannot be made
    report = reproduce(args.out, progress=progress, workers=args.workers)
    header = ("quantity", "paper", "hovertop", "unit", "rel. diff")
    lines = [
        (
            r.quantity,
            _format(r.paper, 6),
            _format(r.hovertop, 7),
            r.unit,
            "—" if r.rel_diff is None else f"{100 * r.rel_diff:+.3f} %",
        )
        for r in report.rows
    ]
    widths = [max(len(h), *(len(line[i]) for line in lines)) for i, h in enumerate(header)]
    print(" | ".join(h.ljust(w) for h, w in zip(header, widths, strict=True)))
    print("-+-".join("-" * w for w in widths))
    for line in lines:
        print(" | ".join(c.ljust(w) for c, w in zip(line, widths, strict=True)))
    print()
    print("Units: spins in sqrt(g/R), heights in R (the loop radius), masses in m0 = mu H0/(g R).")
    print("Paper case: disk top a = 0.25 R above a current loop of radius R (Sec. 3).")
    notes = [r for r in report.rows if r.note]
    for r in notes:
        print(f"  {r.quantity}: {r.note}")
    if report.files:
        print(
            f"Wrote {len(report.files)} files to {args.out}: "
            + ", ".join(p.name for p in report.files)
        )
    if args.json:
        json_path = Path(args.json)
        json_path.parent.mkdir(parents=True, exist_ok=True)
        with json_path.open("w") as fh:
            json.dump(_json_safe(rows_as_json(report.rows)), fh, indent=2, allow_nan=False)
        print(f"Wrote {args.json}")
    return 0


# --------------------------------------------------------------------------------------------
# hovertop window
# --------------------------------------------------------------------------------------------

_SI_FLAGS = (
    "mass_kg",
    "moment_Am2",
    "I1_kgm2",
    "I3_kgm2",
    "field_T",
    "gradient_T_per_m",
    "curvature_T_per_m2",
)


def _flag(name: str) -> str:
    return "--" + name.replace("_", "-")


_SI_UNITS = {
    "mass_kg": "kg",
    "moment_Am2": "A m^2",
    "I1_kgm2": "kg m^2",
    "I3_kgm2": "kg m^2",
    "field_T": "T",
    "gradient_T_per_m": "T/m",
    "curvature_T_per_m2": "T/m^2",
    "K_T_per_m2": "T/m^2",
}


def _cmd_window(args: argparse.Namespace) -> int:
    curvature_flags = [
        f for f in ("curvature_T_per_m2", "K_T_per_m2") if getattr(args, f) is not None
    ]
    given_si = [n for n in (*_SI_FLAGS, "K_T_per_m2") if getattr(args, n) is not None]
    if given_si:
        loop_flags = {"--height": args.height, "--top-radius": args.top_radius, "--I1": args.I1}
        loop_flags |= {"--I3": args.I3, "--spin": args.spin}
        mixed = [flag for flag, value in loop_flags.items() if value is not None]
        if mixed:
            what = "is a loop-mode flag" if len(mixed) == 1 else "are loop-mode flags"
            raise InvalidParameterError(
                f"{', '.join(mixed)} {what} (--height, --top-radius or --I1/--I3, --spin), "
                f"which the SI local-field mode (--mass-kg ... --curvature-T-per-m2, "
                f"--spin-rpm) does not use; got {_flag(given_si[0])} and {mixed[0]}: give one "
                "mode's flags only."
            )
        if len(curvature_flags) == 2:
            raise InvalidParameterError(
                "give either --curvature-T-per-m2 (d2B/dz2) or --K-T-per-m2 (Simon et al.'s "
                "K = (1/2) d2B/dz2), not both."
            )
        missing = [
            _flag(n) for n in _SI_FLAGS if n != "curvature_T_per_m2" and getattr(args, n) is None
        ]
        if not curvature_flags:
            missing.append("--curvature-T-per-m2 (or --K-T-per-m2)")
        if missing:
            raise InvalidParameterError(
                "the SI local-field mode needs all of its flags; missing " + ", ".join(missing)
            )
        if args.intrinsic_s is not None:
            raise InvalidParameterError(
                "--intrinsic-s (paper units) belongs to the loop mode; the SI local-field mode "
                f"takes --intrinsic (s = mu/gamma); got --intrinsic-s {args.intrinsic_s:g}."
            )
        return _window_si(args)
    if args.intrinsic or args.gyromagnetic_ratio is not None:
        flag = "--intrinsic" if args.intrinsic else "--gyromagnetic-ratio"
        raise InvalidParameterError(
            f"{flag} belongs to the SI local-field mode (--mass-kg ... --curvature-T-per-m2), "
            "where the moment in A m^2 fixes the intrinsic angular momentum s = mu/gamma."
        )
    if args.spin_rpm is not None:
        raise InvalidParameterError(
            "--spin-rpm belongs to the SI local-field mode; in the loop mode give the spin as "
            f"--spin (units of sqrt(g/R)); got --spin-rpm {args.spin_rpm:g}."
        )
    return _window_loop(args)


def _validate_top_flags(args: argparse.Namespace) -> None:
    from hovertop._validation import require_nonnegative, require_positive

    if args.top_radius is not None:
        require_positive("--top-radius", args.top_radius, "R")
        if args.I1 is not None or args.I3 is not None:
            raise InvalidParameterError("give either --top-radius or --I1 and --I3, not both.")
    elif args.I1 is not None and args.I3 is not None:
        require_nonnegative("--I1", args.I1, "m0 R^2")
        require_positive("--I3", args.I3, "m0 R^2")
    else:
        raise InvalidParameterError(
            "the top needs --top-radius A (a disk, units of R) or both --I1 X and --I3 Y "
            "(units of m0 R^2)."
        )


def _require_rigid_body(args: argparse.Namespace) -> None:
    """The full model needs a rigid symmetric top: I3 <= I1 + I2 = 2 I1 (equality: a flat
    disk). The linear theory alone (``window``) also takes the classical spin I1 = 0."""
    if args.I1 is not None and args.I3 is not None and args.I3 > 2.0 * args.I1 * (1 + 1e-12):
        raise InvalidParameterError(
            f"--I3 must be <= 2 x --I1 for a rigid symmetric top (I3 <= I1 + I2; a flat disk "
            f"has I3 = 2 I1); got --I1 {args.I1!r} and --I3 {args.I3!r} (m0 R^2)."
        )


def _top_from_flags(args: argparse.Namespace, mass: float) -> Any:
    """The disk of --top-radius, or a top with --I1/--I3, with the given mass (m0)."""
    from hovertop.top import Top

    _validate_top_flags(args)
    if args.top_radius is not None:
        return Top.disk(mass=mass, radius=args.top_radius)
    return Top(mass=mass, I1=args.I1, I3=args.I3)


def _loop_hover(args: argparse.Namespace) -> tuple[Any, float, Any]:
    """(loop, height, top) for the loop-mode flags, with the height checked (Eq. 8, 11)."""
    from hovertop._validation import require_positive
    from hovertop.equilibrium import equilibrium_mass, vertical_stability_height
    from hovertop.errors import VerticallyUnstableError
    from hovertop.fields.loop import CurrentLoop

    if args.height is None:
        raise InvalidParameterError("--height is required (units of R), e.g. --height 0.55.")
    height = require_positive("--height", args.height, "R")
    _validate_top_flags(args)
    loop = CurrentLoop()
    h_min = vertical_stability_height(loop)
    if height <= h_min:
        raise VerticallyUnstableError(
            f"--height must be > {h_min:.6g} R for vertical stability above the loop (H'' < 0, "
            f"Eq. 11); got {height!r}."
        )
    return loop, height, _top_from_flags(args, equilibrium_mass(loop, height))


def _add_drag_flags(parser: argparse.ArgumentParser) -> None:
    """--drag-translational-per-s and --drag-tilt-per-s (issue 8: damped linear analysis)."""
    parser.add_argument(
        "--drag-translational-per-s",
        dest="drag_translational",
        type=_number("1/s", 0.0, 1e6),
        default=0.0,
        help="translational drag c_t/m, 1/s in the SI mode; in the loop mode in the paper's "
        "units sqrt(g/R) (default 0). Adds mode_growth_rates(_per_s) to the JSON",
    )
    parser.add_argument(
        "--drag-tilt-per-s",
        dest="drag_tilt",
        type=_number("1/s", 0.0, 1e6),
        default=0.0,
        help="tilt drag divided by I1 (torque -I1 B omega_perp), 1/s in the SI mode; in the "
        "loop mode in units of sqrt(g/R) (default 0)",
    )


def _growth_rates(top: Any, field: Any, spin: float, args: argparse.Namespace, w0: float) -> Any:
    """Real parts of the modes (damped Eq. 16) in the order of mode_frequencies, per unit time
    (w0 = 1: loop mode, sqrt(g/R); w0 = omega0: the SI mode, 1/s); the flags are per the same
    unit."""
    from hovertop.stability import damped_mode_growth_rates

    rates = damped_mode_growth_rates(
        top, field, spin, args.drag_translational / w0, args.drag_tilt / w0
    )
    return [float(r) * w0 for r in rates]


def _window_loop(args: argparse.Namespace) -> int:
    from hovertop._validation import require_real
    from hovertop.stability import mode_frequencies, spin_windows

    if args.spin is not None:
        require_real("--spin", args.spin, "sqrt(g/R)")
    loop, height, top = _loop_hover(args)
    mass = top.mass
    field = loop.axial_field(height)
    windows = spin_windows(top, field)
    pairs = [[w.lower, _finite_or_none(w.upper)] for w in windows]
    intrinsic = _intrinsic_loop(args.intrinsic_s, top, field)
    spin = args.spin
    if spin is None and intrinsic is not None:  # the centre of the first Omega_s > 0 window
        first = intrinsic["windows_positive_spin"][:1]
        if first and first[0][1] is not None:
            spin = 0.5 * (first[0][0] + first[0][1])
    elif spin is None and windows and math.isfinite(windows[0].upper):
        spin = 0.5 * (windows[0].lower + windows[0].upper)
    # Eq. 16 in ell = I3 Omega_s + s: the modes of the body's spin Omega_s are those at ell/I3
    s_over_I3 = 0.0 if intrinsic is None else intrinsic["intrinsic_s"] / top.I3
    modes = mode_frequencies(top, field, spin + s_over_I3) if spin is not None else None
    if args.json:
        # legacy keys first (kept), then the unit-suffixed names of the naming rule
        doc: dict[str, Any] = {
            "windows": pairs,
            "unit": "sqrt(g/R)",
            "height": height,
            "mass": mass,
            "I1": top.I1,
            "I3": top.I3,
            "spin_window_sqrt_g_over_R": pairs,
            "hover_height_R": height,
            "mass_m0": mass,
            "I1_m0_R2": top.I1,
            "I3_m0_R2": top.I3,
        }
        if modes is not None:
            real = [float(f.real) for f in modes.frequencies]
            imag_parts = [float(f.imag) for f in modes.frequencies]
            doc["spin"] = spin
            doc["mode_frequencies"] = real
            doc["mode_frequencies_imag"] = imag_parts
            doc["mode_labels"] = list(modes.labels)
            doc["mode_spin_sqrt_g_over_R"] = spin
            doc["mode_frequencies_sqrt_g_over_R"] = real
            doc["mode_growth_rates_sqrt_g_over_R"] = [abs(x) for x in imag_parts]
            # issue 8: signed real parts with friction (positive = growing), same order
            doc["mode_growth_rates"] = _growth_rates(top, field, spin + s_over_I3, args, 1.0)
            doc["drag_translational"] = args.drag_translational
            doc["drag_tilt"] = args.drag_tilt
        if intrinsic is not None:
            doc |= intrinsic
        print(json.dumps(doc, indent=2))
        return 0
    print(f"Current-loop base, top hovering at h = {height:g} R (units: g = R = 1)")
    print(f"  mass that hovers there (Eq. 8): m = {mass:.6g} m0")
    print(f"  I1 = {top.I1:.6g} m0 R^2, I3 = {top.I3:.6g} m0 R^2 (I3/I1 = {top.anisotropy:.4g})")
    print(f"  field: H = {field.H:.6g} H0, H' = {field.dH:.6g} H0/R, H'' = {field.d2H:.6g} H0/R^2")
    if not windows:
        print("  no spin is stable at this height.")
    elif len(windows) > 1:
        print(f"  {len(windows)} disjoint spin windows:")
    for w in windows:
        print(f"  stable for {_format(w.lower)} < Omega_s < {_format(w.upper)}  [sqrt(g/R)]")
    if modes is not None:
        print(f"  mode frequencies at Omega_s = {spin:.6g} sqrt(g/R):")
        for f, label in zip(modes.frequencies, modes.labels, strict=True):
            imag = f"  (growth rate {abs(f.imag):.4g})" if f.imag else ""
            print(f"    omega = {f.real:+.6g} sqrt(g/R)  {label}{imag}")
        if args.drag_translational or args.drag_tilt:
            rates = _growth_rates(top, field, spin + s_over_I3, args, 1.0)
            print(
                f"  with drag c_t/m = {args.drag_translational:g}, tilt {args.drag_tilt:g} "
                "sqrt(g/R): Re lambda per mode (sqrt(g/R), positive = growing):"
            )
            for label, rate in zip(modes.labels, rates, strict=True):
                print(f"    {rate:+.4g}  {label}")
    if intrinsic is not None:
        _print_intrinsic_loop(intrinsic)
    return 0


def _intrinsic_loop(s: float | None, top: Any, field: Any) -> dict[str, Any] | None:
    """--intrinsic-s in the loop mode: windows of both senses (paper units), or None."""
    if s is None:
        return None
    from hovertop.intrinsic import spin_windows_with_intrinsic

    result = spin_windows_with_intrinsic(top, field, s)

    def pairs(windows: Any) -> list[list[float | None]]:
        return [[w.lower, _finite_or_none(w.upper)] for w in windows]

    return {
        "intrinsic_s": result.s,
        "intrinsic_s_unit": "m0 R^2 sqrt(g/R)",
        "windows_positive_spin": pairs(result.positive),
        "windows_negative_spin": pairs(result.negative),
        "windows_positive_spin_sqrt_g_over_R": pairs(result.positive),
        "windows_negative_spin_sqrt_g_over_R": pairs(result.negative),
        "ell_windows_m0_R2_sqrt_g_over_R": pairs(result.ell_windows),
        "edge_shift_sqrt_g_over_R": result.edge_shift,
        "relative_asymmetry": _finite_or_none(result.relative_asymmetry),
        "levitates_on_intrinsic_alone": result.alone_stable,
    }


def _print_intrinsic_loop(doc: dict[str, Any]) -> None:
    print(
        f"  intrinsic angular momentum s = {doc['intrinsic_s']:.6g} m0 R^2 sqrt(g/R) along the "
        "moment (Eq. 16 in ell = I3 Omega_s + s; mode frequencies above at this s)"
    )
    for key, sense in (
        ("windows_positive_spin", "Omega_s > 0 (along the moment)"),
        ("windows_negative_spin", "Omega_s < 0 (against it), |Omega_s|"),
    ):
        if not doc[key]:
            print(f"  {sense}: no spin is stable.")
        for lo, hi in doc[key]:
            hi_f = math.inf if hi is None else hi
            print(f"  {sense}: {_format(lo, 10)} to {_format(hi_f, 10)} sqrt(g/R)")
    rel = doc["relative_asymmetry"]
    print(
        f"  left-right asymmetry: each edge moves by {doc['edge_shift_sqrt_g_over_R']:+.6g} "
        f"sqrt(g/R) (Omega_s > 0) and the opposite (Omega_s < 0); relative "
        f"{'n/a' if rel is None else format(rel, '.3g')}; Omega_s = 0 (s alone) "
        f"{'is' if doc['levitates_on_intrinsic_alone'] else 'is not'} stable."
    )


def _window_si(args: argparse.Namespace) -> int:
    from hovertop.si import LocalFieldTop, local_field_report
    from hovertop.units import Quantity, rad_per_s_to_rpm, rpm_to_rad_per_s

    # The flags' ranges are checked by argparse; the signs of the field's derivatives here,
    # under the flags' own names and with the values typed.
    if args.curvature_T_per_m2 is not None:
        curvature_flag, typed = "--curvature-T-per-m2", args.curvature_T_per_m2
        curvature = args.curvature_T_per_m2
    else:  # Simon, Heflinger & Ridgway: B_z = B0 + S z + K z^2 - K r^2/2, so d2B/dz2 = 2 K
        curvature_flag, typed = "--K-T-per-m2", args.K_T_per_m2
        curvature = 2.0 * args.K_T_per_m2
    B, dB = args.field_T, args.gradient_T_per_m
    if math.copysign(1.0, B) * dB >= 0.0:
        raise NoEquilibriumError(
            f"--gradient-T-per-m must have the opposite sign to --field-T (|B| decreasing "
            f"upward lifts the top); got --field-T {B:g} and --gradient-T-per-m {dB:g}."
        )
    if math.copysign(1.0, B) * curvature <= 0.0:
        raise VerticallyUnstableError(
            f"{curvature_flag} must have the same sign as --field-T (d2|B|/dz2 > 0) for "
            f"vertical stability (Eq. 11); got --field-T {B:g} and {curvature_flag} {typed:g}."
        )
    values = {n: getattr(args, n) for n in _SI_FLAGS} | {"curvature_T_per_m2": curvature}
    problem = LocalFieldTop(**values)
    spin = None if args.spin_rpm is None else rpm_to_rad_per_s(args.spin_rpm)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", HovertopWarning)
        report = local_field_report(problem, spin)
    for w in caught:
        print(f"hovertop window: warning: {_one_line(str(w.message))}", file=sys.stderr)
    if args.gyromagnetic_ratio is not None and not args.intrinsic:
        raise InvalidParameterError(
            "--gyromagnetic-ratio is used only with --intrinsic; got --gyromagnetic-ratio "
            f"{args.gyromagnetic_ratio:g} without it."
        )
    intrinsic = _intrinsic_si(args, problem) if args.intrinsic else None
    if args.json:
        windows = [[lo, _finite_or_none(hi)] for lo, hi in report.windows_rad_s]
        windows_rpm = [[lo, _finite_or_none(hi)] for lo, hi in report.windows_rpm]
        spin_rpm = None if report.spin_rad_s is None else rad_per_s_to_rpm(report.spin_rad_s)
        lateral = _finite_or_none(report.adiabatic_lateral_Hz)
        doc: dict[str, Any] = {
            "windows": windows,
            "unit": "rad/s",
            "windows_rpm": windows_rpm,
            "spin_rad_s": report.spin_rad_s,
            "mode_frequencies_Hz": list(report.mode_frequencies_Hz),
            "mode_labels": list(report.mode_labels),
            "vertical_Hz": report.vertical_Hz,
            "adiabatic_lateral_Hz": lateral,
            "force_balance_ratio": report.force_balance_ratio,
            # the names `design` uses for the same quantities
            "spin_window_rad_s": windows,
            "spin_window_rpm": windows_rpm,
            "mode_spin_rad_s": report.spin_rad_s,
            "mode_spin_rpm": spin_rpm,
            "lateral_adiabatic_Hz": lateral,
            "curvature_T_per_m2": curvature,
            "K_T_per_m2": curvature / 2.0,
        }
        if report.spin_rad_s is not None:  # issue 8: damped real parts, 1/s, positive = growing
            top, field = problem.dimensionless()
            w0 = problem.scales.factor(Quantity.FREQUENCY)
            doc["mode_growth_rates_per_s"] = _growth_rates(
                top, field, report.spin_rad_s / w0, args, w0
            )
            doc["drag_translational_per_s"] = args.drag_translational
            doc["drag_tilt_per_s"] = args.drag_tilt
        if intrinsic is not None:
            doc |= intrinsic
        print(json.dumps(doc, indent=2))
        return 0
    print("Measured base, local field at the hover point (SI units)")
    print(f"  lift/weight mu |dB/dz| / (m g) = {report.force_balance_ratio:.5f}")
    if not report.windows_rad_s:
        print("  no spin is stable.")
    for (lo, hi), (lo_rpm, hi_rpm) in zip(report.windows_rad_s, report.windows_rpm, strict=True):
        print(
            f"  stable for {_format(lo)} < Omega_s < {_format(hi)} rad/s"
            f"  ({_format(lo_rpm, 5)} to {_format(hi_rpm, 5)} rpm)"
        )
    print(
        f"  vertical mode: {report.vertical_Hz:.4g} Hz; adiabatic lateral mode: "
        f"{_format(report.adiabatic_lateral_Hz, 4)} Hz"
    )
    if report.spin_rad_s is not None:
        print(f"  mode frequencies at {report.spin_rad_s:.5g} rad/s (Hz, signed by sense):")
        for f, label in zip(report.mode_frequencies_Hz, report.mode_labels, strict=True):
            print(f"    {f:+.5g} Hz  {label}")
        if args.drag_translational or args.drag_tilt:
            top, field = problem.dimensionless()
            w0 = problem.scales.factor(Quantity.FREQUENCY)
            rates = _growth_rates(top, field, report.spin_rad_s / w0, args, w0)
            print("  with drag: Re lambda per mode (1/s, positive = growing):")
            for label, rate in zip(report.mode_labels, rates, strict=True):
                print(f"    {rate:+.4g} 1/s  {label}")
    if intrinsic is not None:
        _print_intrinsic(intrinsic)
    return 0


def _intrinsic_si(args: argparse.Namespace, problem: Any) -> dict[str, Any]:
    """--intrinsic: the windows of both senses with s = mu/gamma (Eq. 16 in I3 Omega_s + s)."""
    from hovertop.intrinsic import (
        ELECTRON_GYROMAGNETIC_RATIO,
        angular_momentum_unit,
        intrinsic_angular_momentum,
        spin_windows_with_intrinsic,
    )
    from hovertop.units import Quantity

    gamma = args.gyromagnetic_ratio
    if gamma is None:
        gamma = ELECTRON_GYROMAGNETIC_RATIO
    s_si = intrinsic_angular_momentum(problem.moment_Am2, gamma)
    scales = problem.scales
    top, field = problem.dimensionless()
    result = spin_windows_with_intrinsic(top, field, s_si / angular_momentum_unit(scales))
    w0 = scales.factor(Quantity.FREQUENCY)

    def pairs(windows: Any) -> list[list[float | None]]:
        return [[w.lower * w0, _finite_or_none(w.upper * w0)] for w in windows]

    positive, negative = pairs(result.positive), pairs(result.negative)
    return {
        "windows_positive_spin": positive,
        "windows_negative_spin": negative,
        "windows_positive_spin_rad_s": positive,
        "windows_negative_spin_rad_s": negative,
        "intrinsic_angular_momentum_kg_m2_s": s_si,
        "gyromagnetic_ratio_rad_per_s_T": gamma,
        "edge_shift_rad_s": result.edge_shift * w0,
        "relative_asymmetry": _finite_or_none(result.relative_asymmetry),
        "levitates_on_intrinsic_alone": result.alone_stable,
    }


def _print_intrinsic(doc: dict[str, Any]) -> None:
    from hovertop.units import rad_per_s_to_rpm

    print(
        f"  intrinsic angular momentum s = mu/gamma = "
        f"{doc['intrinsic_angular_momentum_kg_m2_s']:.5g} kg m^2/s "
        f"(gamma = {doc['gyromagnetic_ratio_rad_per_s_T']:.6g} rad/(s T); s < 0: against the "
        "moment)"
    )
    for key, sense in (
        ("windows_positive_spin", "Omega_s > 0 (along the moment)"),
        ("windows_negative_spin", "Omega_s < 0 (against it), |Omega_s|"),
    ):
        if not doc[key]:
            print(f"  {sense}: no spin is stable.")
        for lo, hi in doc[key]:
            hi_f = math.inf if hi is None else hi
            print(
                f"  {sense}: {lo:.10g} to {_format(hi_f, 10)} rad/s "
                f"({rad_per_s_to_rpm(lo):.8g} to {_format(rad_per_s_to_rpm(hi_f), 8)} rpm)"
            )
    rel = doc["relative_asymmetry"]
    print(
        f"  left-right asymmetry: each edge moves by {doc['edge_shift_rad_s']:+.4g} rad/s "
        f"(Omega_s > 0) and the opposite (Omega_s < 0); relative "
        f"{'n/a' if rel is None else format(rel, '.3g')}; Omega_s = 0 (s alone) "
        f"{'is' if doc['levitates_on_intrinsic_alone'] else 'is not'} stable."
    )


# --------------------------------------------------------------------------------------------
# hovertop simulate
# --------------------------------------------------------------------------------------------

_PERTURB_KEYS = {
    "dx": "R",
    "dy": "R",
    "dz": "R",
    "dvx": "sqrt(gR)",
    "dvy": "sqrt(gR)",
    "dvz": "sqrt(gR)",
    "tilt_deg": "deg",
}

#: Largest |value| of each --perturb key. An offset of one loop radius, or a speed of
#: 10 sqrt(gR) (kinetic energy 50 m g R, far above the depth of the trap), already throws the
#: top out of the hovering region; the axis may be tipped through any angle.
_PERTURB_LIMITS = {
    "dx": 1.0,
    "dy": 1.0,
    "dz": 1.0,
    "dvx": 10.0,
    "dvy": 10.0,
    "dvz": 10.0,
    "tilt_deg": 180.0,
}


def _parse_perturb(text: str) -> dict[str, float]:
    """'dx=0.01,tilt_deg=0.5' -> {'dx': 0.01, ..., 'tilt_deg': 0.5} (keys of _PERTURB_KEYS)."""
    out = dict.fromkeys(_PERTURB_KEYS, 0.0)
    for item in filter(None, (p.strip() for p in text.split(","))):
        key, sep, value = item.partition("=")
        key = key.strip()
        if not sep or key not in _PERTURB_KEYS:
            raise InvalidParameterError(
                f"--perturb must be a comma-separated list of key=value with keys "
                f"{', '.join(_PERTURB_KEYS)}; got {_typed(item)}."
            )
        try:
            number = float(value)
        except ValueError:
            number = math.nan
        limit = _PERTURB_LIMITS[key]
        if not (math.isfinite(number) and abs(number) <= limit):
            raise InvalidParameterError(
                f"--perturb {key} must be a number in [{-limit:g}, {limit:g}] "
                f"(units of {_PERTURB_KEYS[key]}); got {_typed(value.strip())}."
            )
        out[key] = number
    return out


class _ProgressState:
    """Whether a ``\\r`` progress line is open on stderr, and a note for the next bar."""

    def __init__(self) -> None:
        self.open = False
        self.note: str | None = None


_PROGRESS = _ProgressState()


def _end_progress_line() -> None:
    """End an unfinished progress line (a flight that ended early) with a newline."""
    if _PROGRESS.open:
        _PROGRESS.open = False
        print(file=sys.stderr, flush=True)


def _isatty(stream: TextIO) -> bool:
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError, OSError):
        return False


def _progress_bar(label: str) -> Callable[[float], None]:
    """Progress of a long run on stderr: a redrawn bar on a terminal, else a line per 10 %.

    A note set by :func:`main` (the first compile of the fast path) is printed first.
    """
    if _PROGRESS.note:
        print(f"[hovertop {label}] {_PROGRESS.note}", file=sys.stderr, flush=True)
        _PROGRESS.note = None
    tty = _isatty(sys.stderr)
    printed = [0]  # last tenth printed (plain lines: 10 %, 20 %, ...)

    def report(fraction: float) -> None:
        fraction = min(max(fraction, 0.0), 1.0) if math.isfinite(fraction) else 0.0
        if tty:
            done = int(30 * fraction)
            print(
                f"\r[hovertop {label}] [{'#' * done}{'.' * (30 - done)}] {100 * fraction:5.1f} %",
                end="",
                file=sys.stderr,
                flush=True,
            )
            _PROGRESS.open = True
            if fraction >= 1.0:
                _end_progress_line()
            return
        tenth = int(10 * fraction + 1e-9)
        if tenth > printed[0]:
            printed[0] = tenth
            print(f"[hovertop {label}] {10 * tenth:3d} % done", file=sys.stderr, flush=True)

    return report


def _simulate_air(args: argparse.Namespace, top: Any) -> tuple[Any, dict[str, Any] | None]:
    """The Damping of ``--air`` for the flight's top (hovertop.air), and its JSON summary.

    The flight is in the paper's units; its SI size comes from --loop-radius-m (R) and
    --top-mass-g (the top's mass, so m0 = mass / top.mass): the air's friction needs both.
    """
    if args.air is None or args.air == "none":
        return None, None
    from hovertop.air import air_damping, load_air
    from hovertop.presets import TopSI
    from hovertop.units import Quantity, Scales

    model = load_air(args.air)
    if model is None:  # pragma: no cover - "none" is handled above
        return None, None
    R, mass_kg = args.loop_radius_m, args.top_mass_g * 1e-3
    s = Scales.from_mass_unit(R, mass_kg / top.mass)
    top_si = TopSI(
        mass_kg=mass_kg,
        moment_Am2=s.to_si(Quantity.MOMENT, top.moment),
        I1_kgm2=s.to_si(Quantity.INERTIA, top.I1),
        I3_kgm2=s.to_si(Quantity.INERTIA, top.I3),
    )
    radius = None if args.top_radius is None else s.to_si(Quantity.LENGTH, args.top_radius)
    d = air_damping(model, top_si, s, radius)
    return d, {
        "model": model.name,
        "law": model.law,
        "shape_factor": model.shape_factor,
        "loop_radius_m": R,
        "top_mass_g": args.top_mass_g,
        "damping": {
            "translational": d.translational,
            "tilt": d.tilt,
            "spin": d.spin,
            "spin_exponent": d.spin_exponent,
        },
        "units": "translational, tilt: sqrt(g/R); spin: m0 g R / sqrt(g/R)^spin_exponent",
    }


def _cmd_simulate(args: argparse.Namespace) -> int:
    import numpy as np

    from hovertop._validation import require_positive, require_real
    from hovertop.damping import NO_DAMPING
    from hovertop.dynamics import FlightLimits, System, initial_state
    from hovertop.errors import NoEquilibriumError
    from hovertop.linearize import (
        continues_from_level,
        full_equilibrium,
        jacobian,
        linear_modes,
    )
    from hovertop.simulate import (
        FAILED,
        MATCH_RTOL,
        MIN_BINS,
        MODE_SIGNALS,
        match_modes,
        signed_linear_modes,
        simulate,
        spectral_lines,
    )
    from hovertop.stability import mode_frequencies, spin_windows

    spin = require_real("--spin", args.spin, "sqrt(g/R)")
    t_end = require_positive("--t-end", args.t_end, "sqrt(R/g)")
    tilt = require_real("--tilt-deg", args.tilt_deg, "deg")
    if not -90.0 < tilt < 90.0:
        raise InvalidParameterError(f"--tilt-deg must be in (-90, 90) (deg); got {tilt!r}.")
    perturb = _parse_perturb(args.perturb)
    _require_rigid_body(args)
    _check_animate(args)
    loop, height, top = _loop_hover(args)
    damping, air_doc = _simulate_air(args, top)  # --air (hovertop.air); None without friction
    intrinsic_s = args.intrinsic_s  # paper units m0 R^2 sqrt(g/R); 0: the paper's top
    system = System(
        loop,
        top,
        tilt,
        damping=damping if damping is not None else NO_DAMPING,
        intrinsic=intrinsic_s,
    )
    # the linear theory's spin: ell / I3 = Omega_s + s/I3 (Eq. 16 in I3 Omega_s + s)
    ell_spin = spin + intrinsic_s / top.I3
    if air_doc is not None:
        air_doc["applied"] = True
    note = ""
    try:
        eq = full_equilibrium(system, None if tilt else [0.0, 0.0, height])
        if tilt and not continues_from_level(system, eq):
            note = (
                f"the hover of the untilted base at h = {height:g} R does not continue to a "
                f"tilt of {tilt:g} deg (its branch ends at a fold of the statics); the flight "
                f"starts from the equilibrium of this mass on another branch, at "
                f"({eq.position[0]:.4g}, {eq.position[1]:.4g}, {eq.position[2]:.4g}) R"
            )
    except NoEquilibriumError:
        # The branch of the on-axis hover ended at a fold of the tilted statics before this
        # tilt; other equilibria may exist (they are all unstable for the paper's top): search
        # the plane y = 0 of the tilt (the statics are mirror-symmetric about it).
        found = []
        for x0 in np.linspace(-0.5, 0.5, 11):
            for dz in (-0.1, 0.0, 0.1):
                try:
                    found.append(full_equilibrium(system, [x0, 0.0, height + dz]))
                except NoEquilibriumError:
                    continue
        if not found:
            raise NoEquilibriumError(
                f"no equilibrium of the full model for mass {top.mass:.6g} m0 (the mass that "
                f"hovers at --height {height:g} R) at --tilt-deg {tilt:g}; try a smaller tilt."
            ) from None
        eq = min(found, key=lambda e: float(np.linalg.norm(e.position - [0.0, 0.0, height])))
        note = (
            f"the hover of the untilted base at h = {height:g} R does not continue to a tilt "
            f"of {tilt:g} deg (its branch ends at a fold of the statics); the flight starts "
            f"from the nearest equilibrium at ({eq.position[0]:.4g}, {eq.position[1]:.4g}, "
            f"{eq.position[2]:.4g}) R"
        )
    a = np.radians(perturb["tilt_deg"])
    axis = eq.axis
    if a:  # tilt the equilibrium axis about y
        c, s_ = np.cos(a), np.sin(a)
        n = eq.axis
        axis = np.array([c * n[0] + s_ * n[2], n[1], -s_ * n[0] + c * n[2]])
    y0 = initial_state(
        top,
        eq.position + np.array([perturb["dx"], perturb["dy"], perturb["dz"]]),
        velocity=[perturb["dvx"], perturb["dvy"], perturb["dvz"]],
        axis=axis,
        spin=spin,
        intrinsic=intrinsic_s,
    )
    limits = FlightLimits(up=1.0 if eq.axis[2] >= 0 else -1.0)  # upright = the hover's sense
    if system.damping.spin > 0.0:  # an undriven flight ends when the spin leaves the window
        if intrinsic_s == 0.0:
            sense_windows = spin_windows(top, loop.axial_field(height))
        else:  # the windows of this sense of rotation, |Omega_s| (hovertop.intrinsic)
            from hovertop.intrinsic import spin_windows_with_intrinsic

            both = spin_windows_with_intrinsic(top, loop.axial_field(height), intrinsic_s)
            sense_windows = both.positive if spin >= 0.0 else both.negative
        edge = next((w.lower for w in sense_windows if abs(spin) in w), None)
        if edge is not None and edge > 0.0:
            limits = limits.for_system(system, edge)
            if air_doc is not None:
                air_doc["spun_down_below"] = edge
    progress = _progress_bar("simulate")  # stderr, also with --json
    traj = simulate(
        system,
        y0,
        t_end,
        method=args.method,
        limits=limits,
        sample_dt=args.sample_dt,
        progress=progress,
        chunks=40,
    )
    if progress is not None and traj.t_survived < t_end:
        print(file=sys.stderr)  # end the bar's line when the flight ended early
    linear = linear_modes(system, spin, eq)
    lam, vec = np.linalg.eig(jacobian(system, spin, eq))
    quartic = mode_frequencies(top, loop.axial_field(height), ell_spin)
    reference = [
        (float(f.real), lab)
        for f, lab in zip(quartic.frequencies, quartic.labels, strict=True)
        if f.imag == 0.0
    ]
    modes = signed_linear_modes(lam, vec, reference)
    # spectra of the lateral offset and of the axis (rotating, complex) and of the height
    t = traj.t
    if t.size > 2 and abs((t[-1] - t[-2]) - (t[1] - t[0])) > 1e-6 * (t[1] - t[0]):
        t = t[:-1]  # an early end adds a sample at the event: keep the spacing uniform
    keep = t.size
    span = float(t[-1] - t[0]) if keep > 1 else 0.0
    resolution = 2 * np.pi / span if span > 0 else math.inf
    lines = []
    if keep >= 64:
        y = traj.y[:keep]
        lines = spectral_lines(
            t,
            {
                "lateral": (y[:, 0] - eq.position[0]) + 1j * (y[:, 1] - eq.position[1]),
                "axis": traj.axis[:keep, 0] + 1j * traj.axis[:keep, 1],
                "vertical": y[:, 2] - eq.position[2],
            },
            8,
            min_relative=1e-3,
        )
    matches = match_modes(lines, modes, resolution) if lines else []
    used = {id(m.line) for m in matches if m.line is not None}
    criterion = (
        "a line of the mode's signal (lateral x+iy: lateral and precession modes; axis "
        "n_x+i n_y: precession; z: vertical) with the same sense of rotation within one FFT "
        f"bin 2 pi/T and within {100 * MATCH_RTOL:g} % of the linear frequency; the strongest "
        f"such line; modes slower than {MIN_BINS:g} bins are below the resolution"
    )
    doc: dict[str, Any] = {
        "status": traj.status,
        "t_survived": traj.t_survived,
        "t_end": t_end,
        "energy_drift": traj.energy_drift,
        "jz_drift": traj.jz_drift,
        "frequencies": [ln.frequency for ln in lines],
        "spectral_lines": [
            {
                "signal": ln.signal,
                "frequency": ln.frequency,
                "amplitude": ln.amplitude,
                "relative_amplitude": ln.relative,
                "matched": id(ln) in used,
            }
            for ln in lines
        ],
        "linear_frequencies": [float(f) for f in linear.frequencies],
        "linear_modes": [
            {"frequency": m.frequency, "label": m.label, "growth_rate": m.growth_rate}
            for m in modes
        ],
        "matched_frequencies": [
            {
                "linear": abs(m.mode.frequency),
                "linear_signed": m.mode.frequency,
                "label": m.mode.label,
                "match": m.status,
                "motion": None if m.line is None else m.line.frequency,
                "signal": None if m.line is None else m.line.signal,
                "amplitude": None if m.line is None else m.line.amplitude,
                "rel_diff": m.rel_diff,
                "closer_than_resolution_to": list(m.close_to),
            }
            for m in matches
        ],
        "match_criterion": criterion,
        "linear_stable": linear.stable,
        "linear_growth_rate": linear.growth_rate,
        "fft_resolution": float(resolution) if math.isfinite(resolution) else None,
        "method": args.method,
        "spin": spin,
        "intrinsic_s": intrinsic_s,
        "height": height,
        "tilt_deg": tilt,
        "equilibrium": [float(v) for v in eq.position],
        "equilibrium_note": note,
        "air": air_doc,
        "units": {
            "time": "sqrt(R/g)",
            "frequency": "sqrt(g/R)",
            "length": "R",
            "amplitude": "R (lateral, vertical), 1 (axis)",
        },
    }
    failed = traj.status == FAILED
    if failed:
        doc["error"] = f"the flight failed: {traj.message}"

    def finite(value: Any) -> Any:  # --json never carries NaN or inf
        if isinstance(value, float) and not math.isfinite(value):
            return None
        if isinstance(value, dict):
            return {k: finite(v) for k, v in value.items()}
        if isinstance(value, list):
            return [finite(v) for v in value]
        return value

    doc = finite(doc)
    if args.out:
        doc["files"] = _write_flight(args.out, traj, doc)
    if getattr(args, "animate", None):
        doc["animation_file"] = _write_animate(args.animate, traj, top, doc)
    if args.json:
        print(json.dumps(doc, indent=2, allow_nan=False))
        return 1 if failed else 0
    if failed:
        print(f"hovertop simulate: error: {doc['error']}", file=sys.stderr)
        return 1
    print(
        f"Flight above the current loop: h = {height:g} R, spin {spin:g} sqrt(g/R), "
        f"base tilt {tilt:g} deg, method {args.method}"
    )
    if note:
        print(f"  note: {note}")
    if intrinsic_s:
        print(
            f"  intrinsic angular momentum s = {intrinsic_s:g} m0 R^2 sqrt(g/R): "
            f"L . n = I3 Omega_s + s = {top.I3 * spin + intrinsic_s:.6g}"
        )
    if air_doc is not None:
        d = air_doc["damping"]
        print(
            f"  air ({air_doc['model']}, R = {air_doc['loop_radius_m']:g} m, top "
            f"{air_doc['top_mass_g']:g} g): spin-down k = {d['spin']:.4g} m0 g R/omega0^"
            f"{d['spin_exponent']:g}, translational {d['translational']:.3g} and tilt "
            f"{d['tilt']:.3g} sqrt(g/R)" + (f"; {air_doc['note']}" if "note" in air_doc else "")
        )
    print(f"  status: {traj.status} after t = {traj.t_survived:.6g} sqrt(R/g) (of {t_end:g})")
    print(f"  energy drift {traj.energy_drift:.3e}, J_z drift {traj.jz_drift:.3e} (relative)")
    print(
        f"  linear theory: {'stable' if linear.stable else 'unstable'}"
        f" (largest growth rate {linear.growth_rate:.3g} sqrt(g/R))"
    )
    if not matches:
        print(f"  too few samples ({keep}) for the spectra (64 needed)")
    else:
        print(
            "  modes [sqrt(g/R)]: linear omega (signed by sense) | label | motion (FFT) | "
            "signal | amplitude | rel. diff"
        )
        for m in matches:
            if m.line is None:
                motion, signal, amp, diff = m.status, "", "", ""
            else:
                motion = f"{m.line.frequency:+.6f}"
                signal = m.line.signal
                amp = f"{m.line.amplitude:.3g}"
                diff = f"{100 * (m.rel_diff or 0.0):+.3f} %"
                if m.status == "unresolved":
                    diff += " (unresolved)"
            print(
                f"    {m.mode.frequency:+10.6f} | {m.mode.label:<15} | {motion:>16} | "
                f"{signal:<8} | {amp:>8} | {diff}"
            )
        print(f"  match: {criterion}; 2 pi/T = {resolution:.3g} sqrt(g/R)")
        for m in matches:
            for other in m.close_to:
                if abs(other) > abs(m.mode.frequency):
                    continue  # say each pair once
                o = next(x for x in matches if x.mode.frequency == other)
                apart = set(MODE_SIGNALS[m.mode.label]).isdisjoint(MODE_SIGNALS[o.mode.label])
                gap = abs(abs(other) - abs(m.mode.frequency))
                longer = f"; a flight longer than {2 * np.pi / gap:.3g} parts them" if gap else ""
                how = "told apart by their signals" if apart else "one FFT line may stand for both"
                print(
                    f"  note: {m.mode.label} {m.mode.frequency:+.6f} and {o.mode.label} "
                    f"{o.mode.frequency:+.6f} are closer than the FFT resolution ({how}{longer})"
                )
        others = [  # lines at no linear frequency: combination tones, not the same modes
            ln
            for ln in lines
            if ln.relative >= 1e-2
            and abs(ln.frequency) >= resolution
            and all(abs(abs(ln.frequency) - abs(m.frequency)) > resolution for m in modes)
        ]
        if others:
            print(
                "  other lines above 1 % of their signal's strongest (combination tones of the "
                "nonlinear motion): "
                + ", ".join(f"{ln.frequency:+.5f} ({ln.signal})" for ln in others)
            )
    if args.out:
        print(f"  wrote {', '.join(doc['files'])} to {args.out}")
    if doc.get("animation_file"):
        print(f"  wrote the animation {doc['animation_file']}")
    return 0


# --------------------------------------------------------------------------------------------
# hovertop simulate --animate, hovertop explore (the logic is in animation.py and explore.py)
# --------------------------------------------------------------------------------------------


def _check_animate(args: argparse.Namespace) -> None:
    """--animate FILE: a known suffix, an existing folder, ffmpeg for .mp4 (before flying)."""
    if getattr(args, "animate", None):
        from hovertop.animation import check_animation_path

        check_animation_path(args.animate)


def _write_animate(path: str, traj: Any, top: Any, doc: dict[str, Any]) -> str:
    """The flight as an offline 3-D HTML view, a GIF or an MP4 (by the suffix of ``path``)."""
    from hovertop.animation import flight_view, write_animation

    view = flight_view(
        traj,
        top_radius=math.sqrt(2.0 * top.I3 / top.mass),  # the disk with the top's I3/m
        title=(
            f"flight above the current loop: h = {doc['height']:g} R, spin {doc['spin']:g} "
            f"sqrt(g/R), base tilt {doc['tilt_deg']:g} deg: {traj.status}"
        ),
    )
    return str(write_animation(view, path))


def _port(text: str) -> int:
    """--port: an integer in [0, 65535] (0: a free port)."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if not 0 <= value <= 65535:
        raise argparse.ArgumentTypeError(
            f"must be an integer in [0, 65535] (TCP port; 0 picks a free one); got {_typed(text)}"
        )
    return value


def _cmd_explore(args: argparse.Namespace) -> int:
    from hovertop.explore import serve

    serve(args.design, port=args.port, open_browser=not args.no_browser)
    return 0


def _write_flight(out_dir: str, traj: Any, doc: dict[str, Any]) -> list[str]:
    """Trajectory (CSV), summary (JSON) and plots of a flight into ``out_dir``."""
    import numpy as np

    from hovertop import plots

    out = _out_dir(out_dir)
    header = "t,x,y,z,vx,vy,vz,qw,qx,qy,qz,Lx,Ly,Lz"
    np.savetxt(
        out / "trajectory.csv",
        np.column_stack([traj.t, traj.y]),
        delimiter=",",
        header=header,
        comments="",
        fmt="%.12g",
    )
    with (out / "summary.json").open("w") as fh:
        summary = _with_aliases(
            {k: v for k, v in doc.items() if k != "files"}, _JSON_ALIASES["simulate"]
        )  # the same keys as --json prints
        json.dump(_json_safe(summary), fh, indent=2, allow_nan=False)
    spectra: list[Any] = [None, None]
    if traj.t.size >= 64:
        dt = float(np.mean(np.diff(traj.t)))
        freqs = np.fft.fftshift(np.fft.fftfreq(traj.t.size, dt)) * 2 * np.pi
        window = np.hanning(traj.t.size)
        for k, signal in enumerate((traj.y[:, 0] + 1j * traj.y[:, 1], traj.y[:, 2] + 0j)):
            spec = np.abs(np.fft.fftshift(np.fft.fft((signal - signal.mean()) * window)))
            spectra[k] = (freqs, spec)
    fig = plots.plot_flight(
        traj,
        spectra[0],
        [m["frequency"] for m in doc.get("linear_modes", [])],
        height=doc.get("height"),
        spin=doc.get("spin"),
        tilt_deg=doc.get("tilt_deg", 0.0),
        vertical_spectrum=spectra[1],
    )
    plots.save(fig, str(out / "flight.png"))
    return ["trajectory.csv", "summary.json", "flight.png"]


# --------------------------------------------------------------------------------------------
# hovertop tilt
# --------------------------------------------------------------------------------------------


#: Largest spin ``hovertop tilt`` accepts, sqrt(g/R): far above every window of a real top
#: (the paper's disk top is stable below ~30), and small enough for the linearisation.
_TILT_SPIN_MAX = 1e4
_EDGE_WORDS = {
    "fold": "fold (the tilted equilibrium is lost)",
    "spin": "spin boundary (linear stability lost at this spin)",
    "search_boundary": "edge of the searched region",
    "mass_range": "end of the mass range",
}


def _cmd_tilt(args: argparse.Namespace) -> int:
    import numpy as np

    from hovertop._validation import require_real
    from hovertop.fields.loop import CurrentLoop
    from hovertop.forked import Background
    from hovertop.linearize import closing_tilt_analysis, default_search_region, tilt_scan
    from hovertop.top import Top

    spin = require_real("--spin", args.spin, "sqrt(g/R)")
    if not 0.0 < spin <= _TILT_SPIN_MAX:
        raise InvalidParameterError(
            f"--spin must be in (0, {_TILT_SPIN_MAX:g}] (units of sqrt(g/R)); got {args.spin!r}."
        )
    _validate_top_flags(args)
    _require_rigid_body(args)
    try:
        tilts = [float(t) for t in args.tilts_deg.split(",") if t.strip()]
        if not tilts:
            raise ValueError
    except ValueError:
        raise InvalidParameterError(
            f"--tilts-deg must be comma-separated numbers (degrees); got {args.tilts_deg!r}."
        ) from None
    for t in tilts:
        require_real("--tilts-deg", t, "deg")
        if not -90.0 < t < 90.0:
            raise InvalidParameterError(
                f"--tilts-deg values must be in (-90, 90) (units of deg); got {t!r}."
            )
    loop = CurrentLoop()
    if args.top_radius is not None:
        shape, fixed = Top.disk(mass=1.0, radius=args.top_radius), False
    else:
        shape, fixed = Top(mass=1.0, I1=args.I1, I3=args.I3), True

    def report(i: int, n: int, row: Any) -> None:
        print(
            f"[hovertop tilt] {i}/{n}: tilt {row.tilt_deg:g} deg done",
            file=sys.stderr,
            flush=True,
        )

    region = default_search_region(loop, shape, fixed)  # one search region for both studies
    # the closing-tilt search (two thirds of the work) does not need the scan: once the first
    # row has loaded numba's kernels here, a forked worker, which inherits them, searches
    # while this process scans the other tilts (hovertop.forked; a worker forked before
    # would load numba again, half a second, for a third of the work)
    rows = tilt_scan(loop, shape, spin, tilts[:1], fixed_inertia=fixed, region=region)
    report(1, len(tilts), rows[0])
    (search,) = Background.together(
        [
            (
                functools.partial(closing_tilt_analysis, fixed_inertia=fixed, region=region),
                (loop, shape, spin),
            )
        ]
    )

    def report_rest(i: int, _n: int, row: Any) -> None:
        report(i + 1, len(tilts), row)

    rows += tilt_scan(
        loop, shape, spin, tilts[1:], fixed_inertia=fixed, progress=report_rest, region=region
    )
    meanwhile = " (in a worker process, meanwhile)" if search.forked else ""
    print(f"[hovertop tilt] searching the closing tilt{meanwhile} ...", file=sys.stderr, flush=True)
    closing = search.result()

    def interval_doc(iv: Any) -> dict[str, Any]:
        return {
            "mass_min": iv.mass_min,
            "mass_max": iv.mass_max,
            "lower_kind": iv.lower_kind,
            "upper_kind": iv.upper_kind,
            "lower_position": [float(v) for v in iv.lower_position],
            "upper_position": [float(v) for v in iv.upper_position],
        }

    last = closing.last_open
    if closing.status == "no_window":
        message = (
            f"no mass hovers stably at spin {spin:g} sqrt(g/R) even on a level base, "
            "so there is no mass window to close"
        )
    elif closing.status == "open":
        message = (
            f"the mass window stays open up to the largest tilt searched ({closing.tilt_max:g} deg)"
        )
    else:
        message = (
            f"the mass window closes at a tilt of {closing.tilt_deg:.3f} deg, where its edges "
            f"({closing.edge_kinds[0]}, {closing.edge_kinds[1]}) meet at mass "
            f"{0.5 * (last.mass_min + last.mass_max):.6f} m0"  # type: ignore[union-attr]
        )
    doc = {
        "spin": spin,
        "rows": [
            {
                "tilt_deg": r.tilt_deg,
                "mass_min": None if np.isnan(r.mass_min) else r.mass_min,
                "mass_max": None if np.isnan(r.mass_max) else r.mass_max,
                "tolerance_percent": r.tolerance_percent,
                "lower_kind": r.lower_kind,
                "upper_kind": r.upper_kind,
                "intervals": [interval_doc(iv) for iv in r.intervals],
            }
            for r in rows
        ],
        "closing_tilt_deg": closing.tilt_deg,
        "closing_status": closing.status,
        "closing_edge_kinds": list(closing.edge_kinds),
        "closing_mass": None if last is None else 0.5 * (last.mass_min + last.mass_max),
        "window_at_zero_tilt": closing.status != "no_window",
        "tilt_max_deg": closing.tilt_max,
        "message": message,
        "edge_kinds": dict(_EDGE_WORDS),
        "units": {"mass": "m0", "tilt": "deg", "spin": "sqrt(g/R)", "position": "R"},
        "inertia": "fixed" if fixed else "scaled with the mass (disk shape kept)",
    }
    if args.json:
        print(json.dumps(doc, indent=2))
        return 0
    print(
        f"Mass window against base tilt, current loop, spin {spin:g} sqrt(g/R) "
        "(full-model linearisation on every equilibrium branch)"
    )
    print("  tilt [deg] | mass_min [m0] | mass_max [m0] | tolerance [%] | edges (lower, upper)")
    for r in rows:
        lo = "—" if np.isnan(r.mass_min) else f"{r.mass_min:.6f}"
        hi = "—" if np.isnan(r.mass_max) else f"{r.mass_max:.6f}"
        kinds = "—" if r.lower_kind is None else f"{r.lower_kind}, {r.upper_kind}"
        print(f"  {r.tilt_deg:10.4g} | {lo:>13} | {hi:>13} | {r.tolerance_percent:13.3f} | {kinds}")
        if len(r.intervals) > 1:
            parts = ", ".join(f"{iv.mass_min:.6f}-{iv.mass_max:.6f}" for iv in r.intervals)
            print(f"  {'':10} | {len(r.intervals)} disjoint stable intervals [m0]: {parts}")
    print(f"  {message}")
    print(
        "  edges: fold = the tilted equilibrium itself is lost (saddle-node of the statics); "
        "spin = linear stability is lost at this spin"
    )
    return 0


# --------------------------------------------------------------------------------------------
# hovertop scale
# --------------------------------------------------------------------------------------------


def _cmd_scale(args: argparse.Namespace) -> int:
    """Issue 12: the Levitron's window for geometrically similar tops, lambda on every length."""
    import numpy as np

    from hovertop.intrinsic import BOHR_MAGNETON, ELECTRON_G_FACTOR, ELECTRON_GYROMAGNETIC_RATIO
    from hovertop.presets import LEVITRON_TOP_SIMON
    from hovertop.scaling import (
        BOHR_RADIUS_M,
        SIMON_FIELD,
        SINGLE_DOMAIN_SIZE_M,
        SINGLE_DOMAIN_SOURCE,
        scale_alone,
        scaled_windows,
    )

    lo, hi, n = args.lambda_min, args.lambda_max, args.n
    if lo >= hi:
        raise InvalidParameterError(
            f"--lambda-min must be below --lambda-max (dimensionless); got --lambda-min {lo:g} "
            f"and --lambda-max {hi:g}."
        )
    out = _out_dir(args.out) if args.out else None
    lambdas = [float(x) for x in np.geomspace(lo, hi, n)]
    rows = scaled_windows(lambdas)
    study = scale_alone(lo, hi)

    def pairs(ws: Any) -> list[list[float | None]]:
        return [[a, _finite_or_none(b)] for a, b in ws]

    top = LEVITRON_TOP_SIMON
    B, dB, d2B = SIMON_FIELD
    ends = [r for r in (rows[0], rows[-1]) if r.spin_window_s0_rad_s]

    def slope(value: Any) -> float | None:  # log-log slope between the range's ends
        if len(ends) < 2:
            return None
        a, b = ends
        return math.log(abs(value(b)) / abs(value(a))) / math.log(b.lam / a.lam)

    doc: dict[str, Any] = {
        "scale_alone": study.scale_alone,
        "scale_alone_closed_form": study.scale_alone_closed_form,
        "scale_alone_upper_edge_closed_form": study.scale_alone_upper_edge_closed_form,
        "length_alone_m": study.length_alone_m,
        "exponents_derived": {
            "spin_window_rad_s": "-1/2",
            "angular_momentum_window_kg_m2_s": "7/2",
            "intrinsic_angular_momentum_kg_m2_s": "3",
            "s_over_ell_window": "-1/2",
        },
        "exponents_measured": {
            "spin_window_rad_s": slope(lambda r: r.spin_window_s0_rad_s[0][0]),
            "angular_momentum_window_kg_m2_s": slope(
                lambda r: r.angular_momentum_window_kg_m2_s[0][0]
            ),
            "intrinsic_angular_momentum_kg_m2_s": slope(
                lambda r: r.intrinsic_angular_momentum_kg_m2_s
            ),
            "s_over_ell_window": slope(
                lambda r: (
                    r.intrinsic_angular_momentum_kg_m2_s / r.angular_momentum_window_kg_m2_s[0][0]
                )
            ),
        },
        "mass_retuning": "m = m_1 lambda^2 (density / lambda): m/m0 and I/(m0 R^2) fixed",
        "rows": [
            {
                "lambda": r.lam,
                "length_m": r.length_m,
                "spin_window_rad_s": {
                    "positive_spin": pairs(r.positive_rad_s),
                    "negative_spin": pairs(r.negative_rad_s),
                    "without_intrinsic": pairs(r.spin_window_s0_rad_s),
                },
                "angular_momentum_window_kg_m2_s": pairs(r.angular_momentum_window_kg_m2_s),
                "intrinsic_angular_momentum_kg_m2_s": r.intrinsic_angular_momentum_kg_m2_s,
                "levitates_on_intrinsic_alone": r.alone_stable,
            }
            for r in rows
        ],
        "constants": {
            "electron_g_factor": {"value": ELECTRON_G_FACTOR, "source": "CODATA via scipy"},
            "bohr_magneton_J_per_T": {"value": BOHR_MAGNETON, "source": "CODATA via scipy"},
            "gyromagnetic_ratio_rad_per_s_T": {
                "value": ELECTRON_GYROMAGNETIC_RATIO,
                "source": "g_e mu_B / hbar (CODATA via scipy); ferromagnet g' ~ 2",
            },
            "bohr_radius_m": {"value": BOHR_RADIUS_M, "source": "CODATA via scipy"},
            "single_domain_size_m": {
                "value": list(SINGLE_DOMAIN_SIZE_M),
                "source": SINGLE_DOMAIN_SOURCE,
            },
            "top": {
                "mass_kg": top.mass_kg,
                "moment_Am2": top.moment_Am2,
                "I1_kgm2": top.I1_kgm2,
                "I3_kgm2": top.I3_kgm2,
                "source": top.source,
            },
            "field": {
                "field_T": B,
                "gradient_T_per_m": dB,
                "curvature_T_per_m2": d2B,
                "source": "Simon, Heflinger & Ridgway, Am. J. Phys. 65, 286 (1997)",
            },
        },
    }
    if out is not None:
        from hovertop import plots

        with_window = [r for r in rows if r.spin_window_s0_rad_s]
        fig = plots.plot_scaling(
            [r.lam for r in with_window],
            [r.spin_window_s0_rad_s[0][0] for r in with_window],
            [r.spin_window_s0_rad_s[0][1] for r in with_window],
            [r.angular_momentum_window_kg_m2_s[0][0] for r in with_window],
            [r.angular_momentum_window_kg_m2_s[0][1] for r in with_window],
            [abs(r.intrinsic_angular_momentum_kg_m2_s) for r in with_window],
            study.scale_alone,
        )
        plots.save(fig, str(out / "scale.png"))
        (out / "scale.json").write_text(json.dumps(_json_safe(doc), indent=2, allow_nan=False))
        doc["files"] = ["scale.png", "scale.json"]
    if args.json:
        print(json.dumps(_json_safe(doc), indent=2, allow_nan=False))
        return 0
    print("Levitron (Simon et al.) scaled by lambda on every length, mass retuned to m_1 lambda^2")
    print("(keeps m/m0 and I/(m0 R^2)); s = mu/gamma_e.")
    print(
        f"{'lambda':<10} {'R [m]':<11} {'window, s = 0 [rad/s]':<24} "
        f"{'ell window [kg m^2/s]':<24} |s| [kg m^2/s]"
    )
    for r in rows:
        w = r.spin_window_s0_rad_s[0] if r.spin_window_s0_rad_s else (math.nan, math.nan)
        e = r.angular_momentum_window_kg_m2_s[0] if r.angular_momentum_window_kg_m2_s else w
        alone = "  s alone stable" if r.alone_stable else ""
        print(
            f"{r.lam:<10.3g} {r.length_m:<11.4g} {w[0]:<10.4g} to {_format(w[1], 4):<10} "
            f"{e[0]:<10.4g} to {_format(e[1], 4):<10} "
            f"{abs(r.intrinsic_angular_momentum_kg_m2_s):.4g}{alone}"
        )
    m = doc["exponents_measured"]
    if m["spin_window_rad_s"] is not None:
        print(
            f"Power laws (log-log slopes over the range): window [rad/s] "
            f"{m['spin_window_rad_s']:.4f} (-1/2), ell {m['angular_momentum_window_kg_m2_s']:.4f} "
            f"(7/2), s {m['intrinsic_angular_momentum_kg_m2_s']:.4f} (3), s/ell "
            f"{m['s_over_ell_window']:.4f} (-1/2)."
        )
    found = "none in range" if study.scale_alone is None else f"{study.scale_alone:.6g}"
    print(
        f"s alone in the window (scale_alone): {found}; closed form "
        f"{study.scale_alone_closed_form:.6g} (R = {study.length_alone_m:.3g} m, against the "
        f"Bohr radius {BOHR_RADIUS_M:.3g} m and a single-domain size "
        f"{SINGLE_DOMAIN_SIZE_M[0]:.0e} to {SINGLE_DOMAIN_SIZE_M[1]:.0e} m: the classical "
        "model fails long before)."
    )
    if out is not None:
        print(f"Wrote {out / 'scale.png'} and {out / 'scale.json'}")
    return 0


# --------------------------------------------------------------------------------------------
# hovertop spintrap
# --------------------------------------------------------------------------------------------


def _cmd_spintrap(args: argparse.Namespace) -> int:
    """Issue 12: an atom as a top with only intrinsic angular momentum; Majorana lifetimes."""
    from hovertop.spintrap import ATOMS, loop_radius_for_lifetime, loop_trap, quadrupole_trap

    atom = ATOMS[args.atom]
    T = args.temperature_uK * 1e-6
    loop = loop_trap(atom, loop_radius_m=args.loop_radius_m, height=args.height, temperature_K=T)
    quad = quadrupole_trap(atom, radial_gradient_T_m=args.gradient_T_per_m, temperature_K=T)
    r_1s = loop_radius_for_lifetime(atom, 1.0, height=args.height, temperature_K=T)
    doc: dict[str, Any] = {
        "atom": {
            "name": atom.name,
            "mass_kg": atom.mass_kg,
            "g_F": atom.g_F,
            "moment_J_T": atom.moment_J_T,
            "spin_J_s": atom.spin_J_s,
        },
        "temperature_K": T,
        "loop": {
            "loop_radius_m": loop.loop_radius_m,
            "height_m": loop.height_m,
            "loop_centre_field_T": loop.loop_centre_field_T,
            "field_T": loop.field_T,
            "gradient_T_per_m": loop.gradient_T_m,
            "curvature_T_per_m2": loop.curvature_T_m2,
            "ell_max_J_s": loop.ell_max_J_s,
            "spin_over_ell_max": atom.spin_J_s / loop.ell_max_J_s,
            "classically_stable": loop.classically_stable,
            "larmor_rad_s": loop.larmor_rad_s,
            "vertical_rad_s": loop.vertical_rad_s,
            "lateral_rad_s": loop.lateral_rad_s,
            "adiabatic_ratio": loop.adiabatic_ratio,
            "epsilon_thermal": loop.epsilon_thermal,
            "log10_loss_per_crossing": loop.log10_loss_per_crossing,
            "log10_lifetime_s": loop.log10_lifetime_s,
            "loop_radius_for_1_s_lifetime_m": r_1s,
        },
        "quadrupole": {
            "radial_gradient_T_per_m": quad.radial_gradient_T_m,
            "holds_against_gravity": quad.holds_against_gravity,
            "classically_stable": quad.classically_stable,
            "cloud_radius_m": quad.cloud_radius_m,
            "loss_cross_section_m2": quad.loss_cross_section_m2,
            "loss_rate_per_s": quad.loss_rate_per_s,
            "lifetime_s": quad.lifetime_s,
            "petrich_rate_per_s": quad.petrich_rate_per_s,
        },
    }
    if args.json:
        print(json.dumps(_json_safe(doc), indent=2, allow_nan=False))
        return 0
    lp = doc["loop"]
    print(
        f"{atom.name}: m = {atom.mass_kg:.6e} kg, g_F = {atom.g_F:.6f}, "
        f"mu = g_F m_F mu_B = {atom.moment_J_T:.5e} J/T, s = |m_F| hbar = {atom.spin_J_s:.5e} J s"
    )
    print(f"temperature {T:.3g} K")
    print(
        f"\nAbove the paper's current loop, R = {loop.loop_radius_m:.4g} m, hover at "
        f"{loop.height_m:.4g} m (loop centre field {loop.loop_centre_field_T:.4g} T):"
    )
    print(
        f"  |B| = {loop.field_T:.4g} T, dB/dz = {loop.gradient_T_m:.4g} T/m (= m g / mu), "
        f"d2B/dz2 = {loop.curvature_T_m2:.4g} T/m^2"
    )
    print(
        f"  classical (Eq. 16, I1 = I3 = 0): stable for ell < {loop.ell_max_J_s:.4g} J s; "
        f"s / ell_max = {lp['spin_over_ell_max']:.3g} -> "
        f"{'stable' if loop.classically_stable else 'unstable'}"
    )
    print(
        f"  Larmor {loop.larmor_rad_s:.4g} rad/s against trap {loop.vertical_rad_s:.4g} "
        f"(vertical) and {loop.lateral_rad_s:.4g} (lateral) rad/s: ratio "
        f"{loop.adiabatic_ratio:.3g}"
    )
    print(
        f"  Majorana loss: epsilon = {loop.epsilon_thermal:.3g} at the thermal speed, "
        f"log10 loss per crossing {loop.log10_loss_per_crossing:.5g}, lifetime "
        f"10^{loop.log10_lifetime_s:.5g} s"
    )
    print(f"  the lifetime falls to 1 s for a loop of radius {r_1s:.3g} m")
    print(
        f"\nSpherical quadrupole, B'_rho = {quad.radial_gradient_T_m:.4g} T/m (axial twice): "
        f"{'holds' if quad.holds_against_gravity else 'does NOT hold'} against gravity; at "
        f"the zero the Larmor frequency vanishes, classically "
        f"{'stable' if quad.classically_stable else 'unstable'}"
    )
    print(
        f"  cloud radius {quad.cloud_radius_m:.3g} m, loss cross-section "
        f"{quad.loss_cross_section_m2:.3g} m^2, Majorana rate {quad.loss_rate_per_s:.4g} /s "
        f"(lifetime {quad.lifetime_s:.4g} s; Petrich's scale hbar/(m r^2) = "
        f"{quad.petrich_rate_per_s:.4g} /s)"
    )
    return 0


# hovertop hover-time (air friction: hovertop.air)
# --------------------------------------------------------------------------------------------


def _air_lines(doc: dict[str, Any]) -> list[str]:
    """The hover-time lines of a design report (SI units in every line)."""
    air = doc.get("air")
    if not isinstance(air, dict):
        return []
    law = (
        f"{air['law']} law, k = {air['spin_down_k_SI']:.4g} {air['spin_down_k_unit']}, "
        f"shape factor {air['shape_factor']:.3g} ({air['model']}), air "
        f"{air['temperature_C']:g} C, {air['pressure_Pa']:g} Pa, rho "
        f"{air['density_kg_m3']:.4g} kg/m^3"
    )
    if doc.get("hover_time_s") is None:
        return [f"  hover time: none, {air['message']}", f"    air drag: {law}"]
    lines = [
        f"  hover time: launched at {doc['launch_spin_rpm']:.0f} rpm it hovers "
        f"{doc['hover_time_s']:.4g} s, until the spin falls to {doc['fall_spin_rpm']:.0f} rpm "
        "(the window's lower edge)",
        f"    air drag: {law}; Re = {air['reynolds_launch']:.3g} to {air['reynolds_fall']:.3g}"
        + ("" if air["regime_ok"] else f" ({air['regime_note']})"),
    ]
    growth = doc.get("friction_growth_time_s")
    if growth is not None:
        lines.append(
            f"    friction instability (GST Sec. 4): the mode at "
            f"{air['friction_growing_mode_frequency_Hz']:.3g} Hz grows by e in {growth:.4g} s"
        )
    return lines + ([f"    note: {air['note']}"] if air.get("note") else [])


def _cmd_hover_time(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from hovertop.air import load_air
    from hovertop.design import hover_time_report, load_design

    design = load_design(args.file)
    if args.air is not None:
        model = load_air(args.air)
        if model is None:
            raise InvalidParameterError(
                "--air none has no hover time to give (no spin-down); use default, a preset "
                "or a FILE.toml."
            )
        design = replace(design, air=model, air_note=f"--air {args.air}")
    doc = hover_time_report(design, args.launch_rpm)
    if args.json:
        print(json.dumps(_json_safe(doc), indent=2))
        return 0
    air = doc["air"]
    if doc["hover_time_s"] is None:
        print(f"{doc['name']}: {air['message']}")
    else:
        print(
            f"launch at {doc['launch_spin_rpm']:.0f} rpm: hovers {doc['hover_time_s']:.4g} s "
            f"(falls at {doc['fall_spin_rpm']:.0f} rpm, the lower edge of the spin window "
            + ", ".join(f"{lo:.0f}-{_format(hi, 4)} rpm" for lo, hi in doc["spin_window_rpm"])
            + ")"
        )
    print(_air_lines(doc)[1].strip())
    return 0


def _add_hover_time_parser(sub: Any) -> None:
    ht = sub.add_parser(
        "hover-time",
        help="how long a design's top hovers before air drag slows it out of the window",
        description=(
            "Quasi-static spin-down by air drag (hovertop.air: laminar rotating-disk boundary "
            "layer by default, calibrated to the Levitron's measured 2 minutes) from a launch "
            "spin to the lower edge of the design's spin window: 'launch at X rpm: hovers Y s'."
            " Takes about a second."
        ),
    )
    ht.add_argument("file", metavar="DESIGN.toml", help="the design file (its [air] section)")
    ht.add_argument(
        "--launch-rpm",
        type=_number("rpm", 1e-3, 1e6),
        help="launch spin, rpm (default: [air] launch_spin_rpm, else the window's middle)",
    )
    ht.add_argument(
        "--air",
        metavar="default|flat-disk|FILE.toml",
        help="air model instead of the design's [air] section (a preset or a TOML [air] table)",
    )
    ht.add_argument("--json", action="store_true", help="print JSON instead of text")
    ht.set_defaults(func=_cmd_hover_time)


# --------------------------------------------------------------------------------------------
# hovertop design
# --------------------------------------------------------------------------------------------


def _cmd_design(args: argparse.Namespace) -> int:
    from hovertop.design import analyse, load_design

    design = load_design(args.file)

    def progress(message: str) -> None:  # on stderr, with --json too
        print(f"[hovertop design] {message} ...", file=sys.stderr, flush=True)

    report = analyse(design, progress)
    doc = report.as_json()
    if args.out:
        doc["files"] = _write_design(args.out, report, progress)
    if args.json:
        print(json.dumps(_json_safe(doc), indent=2))
        return 0
    for line in _design_lines(doc):
        print(line)
    if args.out:
        print(f"  wrote {', '.join(doc['files'])} to {args.out}")
    return 0


# --------------------------------------------------------------------------------------------
# hovertop capture (issue 9): Monte Carlo of launches from a rising plate
# --------------------------------------------------------------------------------------------


def _count_of(name: str, low: int, high: int) -> Callable[[str], int]:
    """An argparse ``type=``: an integer in [low, high] (see :func:`_integer`)."""
    return _integer(name, low, high)


def _add_capture_parser(sub: Any) -> None:
    cp = sub.add_parser(
        "capture",
        help="launch from a rising plate: capture probability over masses and spins (issue 9)",
        description=(
            "Monte Carlo of launches from a slowly rising plate (hovertop.launch): masses across "
            "the stable mass window, spins, lateral offsets and kicks, axis tilts and plate "
            "speeds drawn uniformly; each launch is a full nonlinear flight on the fast path, "
            "classified captured / escaped / fell / flipped, with Wilson 95 % intervals, and "
            "compared with the energy criterion (carried energy below the escape saddle of "
            "E_eff, Eq. 1). Without FILE: the paper's loop and disk top (units of R, m0, "
            "sqrt(g/R)); with a design FILE.toml whose base is made of coils: grams and rpm. "
            "About 0.1-0.3 s per launch."
        ),
    )
    cp.add_argument("file", nargs="?", metavar="DESIGN.toml", help="a design (coil bases)")
    cp.add_argument(
        "--samples",
        type=_count_of("samples", 1, 1_000_000),
        default=200,
        help="launches (1 to 1e6; default %(default)s)",
    )
    cp.add_argument(
        "--seed",
        type=_count_of("seed", 0, 2**63 - 1),
        default=0,
        help="seed of the random draws (integer >= 0; default %(default)s)",
    )
    cp.add_argument(
        "--top-radius",
        type=_RADIUS,
        default=None,
        help="loop mode: disk top radius a, units of R (default 0.25, the paper's)",
    )
    cp.add_argument("--plot", metavar="FILE", help="write the capture-probability figure (PNG)")
    cp.add_argument("--json", action="store_true", help="print JSON instead of text")
    cp.set_defaults(func=_cmd_capture)


def _cmd_capture(args: argparse.Namespace) -> int:
    from hovertop.air import air_damping
    from hovertop.damping import NO_DAMPING
    from hovertop.launch import (
        DEFAULT_REACTION_TIME,
        GENTLE_LAUNCH,
        GENTLE_LAUNCH_M_S,
        REACTION_TIME_S,
        SampleRanges,
        capture_study,
        launch_mass_window,
        trap_scale,
    )
    from hovertop.region import FixedInertia, mass_window
    from hovertop.top import Top
    from hovertop.units import Quantity, rad_per_s_to_rpm

    if args.plot:
        plot_path = Path(args.plot)
        if plot_path.is_dir() or not (plot_path.parent.exists() or str(plot_path.parent) == ""):
            raise InvalidParameterError(
                f"--plot must be a file in an existing folder; got {args.plot!r}."
            )
    if args.file is None:
        from hovertop.fields.loop import CurrentLoop

        source: Any = CurrentLoop()
        flight_source: Any = None
        radius = 0.25 if args.top_radius is None else args.top_radius
        shape: Any = Top.disk(mass=1.0, radius=radius)
        window = mass_window(source, shape)
        spins = (5.0, 25.0)
        mass_unit, spin_unit, to_mass, to_spin = "m0", "sqrt(g/R)", 1.0, 1.0
        what = f"paper's loop, disk top a = {radius:g} R (no air: the paper's units have no SI)"
        damping: Any = NO_DAMPING
        gentle_speed, react = GENTLE_LAUNCH, DEFAULT_REACTION_TIME
    else:
        if args.top_radius is not None:
            raise InvalidParameterError(
                "--top-radius is for loop mode (no FILE); the design file gives the top."
            )
        from hovertop.design import has_coil_base, launch_inputs, load_design

        design = load_design(args.file)
        if not has_coil_base(design):
            raise InvalidParameterError(
                f'capture needs a base made of coils ([[base.magnet]] type = "coil"), whose '
                f"field the fast path computes; {args.file!r} has other magnets."
            )
        inputs = launch_inputs(design)
        if inputs.spin_window is None:
            raise InvalidParameterError(
                f"the design {args.file!r} has no stable spin at its hover height: nothing to "
                "capture."
            )
        source, flight_source = inputs.source, inputs.flight_source
        shape = FixedInertia(inputs.top)
        window = inputs.mass_window
        lo, hi = inputs.spin_window
        spins = (0.7 * lo, 1.2 * hi if math.isfinite(hi) else 3.0 * lo)
        s = inputs.scales
        mass_unit, spin_unit = "g", "rpm"
        to_mass = s.to_si(Quantity.MASS, 1.0) * 1e3
        to_spin = rad_per_s_to_rpm(s.to_si(Quantity.FREQUENCY, 1.0))
        what = f"design {args.file}, with its air ({design.air.name})"
        damping = air_damping(design.air, design.top, s)  # friction on the flights
        gentle_speed = s.from_si(Quantity.SPEED, GENTLE_LAUNCH_M_S)
        react = s.from_si(Quantity.TIME, REACTION_TIME_S)
    # offsets scale with the trap (h* = 0.5 R for the paper's loop), speeds with its root
    k = trap_scale(flight_source or source) / 0.5
    ranges = SampleRanges(
        mass=(window.lower, window.upper),
        spin=spins,
        offset=(0.0, 0.03 * k),
        lateral_velocity=(0.0, 0.01 * math.sqrt(k)),
        plate_speed=(0.002 * math.sqrt(k), 0.03 * math.sqrt(k)),
    )
    print(f"[hovertop capture] {args.samples} launches, {what} ...", file=sys.stderr, flush=True)
    study = capture_study(
        source,
        shape,
        ranges,
        args.samples,
        args.seed,
        flight_source=flight_source,
        damping=damping,
    )
    try:
        gentle = launch_mass_window(source, shape, gentle_speed, react)
        gentle_doc: Any = [gentle.mass_min * to_mass, gentle.mass_max * to_mass]
    except HovertopError:
        gentle_doc = None
    by_mass = study.binned("mass")
    by_spin = study.binned("spin")

    def rows(binned: dict[str, Any], key: str, factor: float) -> list[dict[str, Any]]:
        return [
            {
                key: float(c) * factor,
                "probability": float(p) if math.isfinite(p) else None,
                "low": float(a),
                "high": float(b),
                "count": int(n),
            }
            for c, p, a, b, n in zip(
                binned["centres"],
                binned["probability"],
                binned["low"],
                binned["high"],
                binned["count"],
                strict=True,
            )
        ]

    mass_key = f"mass_{mass_unit}"
    spin_key = "spin_rpm" if spin_unit == "rpm" else "spin_sqrt_g_over_R"
    doc: dict[str, Any] = {
        "case": what,
        "samples": args.samples,
        "seed": args.seed,
        "damping_paper_units": {
            "translational": damping.translational,
            "tilt": damping.tilt,
            "spin": damping.spin,
            "spin_exponent": damping.spin_exponent,
        },
        "counts": study.counts(),
        "shares": study.shares(),
        "confidence": study.confidence,
        "criterion_agreement": study.agreement(),
        f"gentle_launch_mass_window_{mass_unit}": gentle_doc,
        f"capture_probability_vs_{mass_key}": rows(by_mass, mass_key, to_mass),
        f"capture_probability_vs_{spin_key}": rows(by_spin, spin_key, to_spin),
        "ranges": {
            f"{mass_key}": [ranges.mass[0] * to_mass, ranges.mass[1] * to_mass],
            f"{spin_key}": [ranges.spin[0] * to_spin, ranges.spin[1] * to_spin],
            "offset_R": list(ranges.offset),
            "lateral_velocity_sqrt_gR": list(ranges.lateral_velocity),
            "tilt_deg": list(ranges.tilt_deg),
            "plate_speed_sqrt_gR": list(ranges.plate_speed),
        },
        "t_end_sqrt_R_over_g": study.t_end,
    }
    if args.plot:
        from hovertop import plots

        fig = plots.plot_capture_probability(
            by_mass,
            by_spin,
            mass_unit=mass_unit,
            spin_unit=spin_unit,
            mass_factor=to_mass,
            spin_factor=to_spin,
            gentle_window=gentle_doc,
        )
        plots.save(fig, str(args.plot))
        doc["plot"] = str(args.plot)
    if args.json:
        print(json.dumps(_json_safe(doc), indent=2))
        return 0
    print(f"capture study: {what}, {args.samples} launches (seed {args.seed})")
    for name, share in doc["shares"].items():
        print(
            f"  {name:9s} {doc['counts'][name]:6d}  {100 * share['share']:6.2f} %  "
            f"(95 % CI {100 * share['low']:.2f} to {100 * share['high']:.2f} %)"
        )
    agree = doc["criterion_agreement"]
    print(
        "  criterion vs flights: both captured {both_captured}, both lost {both_lost}, "
        "criterion only {criterion_only}, flight only {flight_only}".format(**agree)
    )
    if gentle_doc is not None:
        print(
            f"  gentle launch (criterion): masses {gentle_doc[0]:.4g} to {gentle_doc[1]:.4g} "
            f"{mass_unit} are caught"
        )
    for key, unit in ((mass_key, mass_unit), (spin_key, spin_unit)):
        print(f"  capture probability against {key.split('_')[0]} ({unit}), 95 % interval:")
        for r in doc[f"capture_probability_vs_{key}"]:
            p = "—" if r["probability"] is None else f"{100 * r['probability']:.0f} %"
            print(
                f"    {r[key]:10.4g}  {p:>5s}  [{100 * r['low']:.0f}, {100 * r['high']:.0f}] %"
                f"  n={r['count']}"
            )
    if args.plot:
        print(f"  wrote {args.plot}")
    return 0


def _rpm_windows(windows_rad_s: Sequence[Sequence[float]]) -> str:
    """'934-2247 rpm (97.8-235.3 rad/s)' for each window, or 'none'."""
    parts = []
    for lo, hi in windows_rad_s:
        rpm = 60.0 / (2.0 * math.pi)
        parts.append(f"{lo * rpm:.0f}-{_format(hi * rpm, 4)} rpm ({lo:.1f}-{_format(hi, 4)} rad/s)")
    return ", ".join(parts) or "none"


def _design_lines(doc: dict[str, Any]) -> list[str]:
    """The text report of ``hovertop design``: the verdict first, then the details (SI)."""
    out = [f"Design: {doc['name']}", f"  verdict: {doc['headline']}"]
    out.append(f"  base: {doc['base']}")
    out.append(f"  top:  {doc['top']}, {doc['top_mass_g']:.4g} g")
    wash = doc["washers"]
    fm = doc.get("finite_magnet")
    if isinstance(fm, dict):
        if fm.get("error"):
            out.append(f"  finite top magnet (the real model): {fm['error']}")
        else:
            text = (
                f"  finite top magnet (the real model): hovers at "
                f"{fm['hover_height_m'] * 1e3:.4g} mm, spin window "
                f"{_rpm_windows(fm.get('spin_window_rad_s') or [])}"
            )
            if fm.get("mass_window_g"):
                lo_g, hi_g = fm["mass_window_g"]
                text += f", mass window {lo_g:.3f} to {hi_g:.3f} g"
            if fm.get("ballast_g") is not None:
                from hovertop.design import ballast_advice

                text += f", ballast: {ballast_advice(fm['ballast_g'], wash['washer_mass_g'])}"
            out.append(text)
        out.append(
            "  point dipole at the centre of mass (Sec. 2.1's model, for comparison; every "
            "line below is this model's):"
        )
    nested_from = len(out) if isinstance(fm, dict) else None
    heights = ", ".join(
        f"{h * 1e3:.4g} mm ({'stable' if ok else 'vertically unstable'})"
        for h, ok in zip(doc["hover_heights_m"], doc["vertically_stable"], strict=True)
    )
    out.append(f"  equilibria on the axis: {heights}")
    out.append(f"  hover height: {doc['hover_height_m'] * 1e3:.4g} mm")
    if doc.get("note"):
        out.append(f"  note: {doc['note']}")
    if not doc["spin_window_rpm"]:
        out.append("  no spin is stable at this height (see the mass window and ballast below)")
    for (lo, hi), (lo_r, hi_r), (lo_s, hi_s) in zip(
        doc["spin_window_rpm"], doc["spin_window_rad_s"], doc["spin_window_rps"], strict=True
    ):
        out.append(
            f"  spin window: {lo:.0f} to {_format(hi, 4)} rpm  ({lo_r:.1f} to "
            f"{_format(hi_r, 4)} rad/s, {lo_s:.2f} to {_format(hi_s, 4)} rps)"
        )
    out += _air_lines(doc)  # hover time (hovertop.air)
    out += _reference_lines(doc)
    out.append(
        f"  vertical mode {doc['vertical_Hz']:.3g} Hz; adiabatic lateral mode "
        + (
            f"{_format(doc['lateral_adiabatic_Hz'], 3)} Hz"
            if doc["lateral_adiabatic_Hz"] is not None
            else "none (E_eff has no lateral minimum here, Eq. 1)"
        )
    )
    if doc["mode_frequencies_Hz"]:
        modes = ", ".join(
            f"{f:+.3g} Hz ({lab})"
            for f, lab in zip(doc["mode_frequencies_Hz"], doc["mode_labels"], strict=True)
        )
        out.append(f"  modes at {doc['mode_spin_rpm']:.0f} rpm: {modes}")
    lo_g, hi_g = doc["mass_window_g"]
    out.append(
        f"  mass window: {lo_g:.3f} to {hi_g:.3f} g (tolerance "
        f"{doc['mass_tolerance_percent']:.2f} %, Eq. 19)"
    )
    if doc.get("launch_mass_window_g"):
        lo_l, hi_l = doc["launch_mass_window_g"]
        out.append(
            f"  gentle launch (plate at {1e3 * doc['launch']['plate_speed_m_s']:.3g} mm/s): "
            f"{lo_l:.3f} to {hi_l:.3f} g are caught (tolerance "
            f"{doc['launch']['mass_tolerance_percent']:.2f} %)"
        )
    if wash["advice"] == "no change":
        out.append(
            "  ballast: none needed (the top is within half a washer of the mass window's "
            f"middle, {wash['window_middle_g']:.3f} g)"
        )
    else:
        out.append(
            f"  ballast: {wash['advice']}, to reach the middle of the mass window "
            f"({wash['window_middle_g']:.3f} g)"
        )
    out += _temperature_lines(doc)
    prof = doc.get("profile")
    if prof:
        out.append(
            f"  from the profile fit at the hover height: B = {prof['B_T']:.5g} ± "
            f"{prof['sigma_B_T']:.2g} T, B' = {prof['dB_T_per_m']:.5g} ± "
            f"{prof['sigma_dB_T_per_m']:.2g} T/m, B'' = {prof['d2B_T_per_m2']:.5g} ± "
            f"{prof['sigma_d2B_T_per_m2']:.2g} T/m^2"
        )
        share = 100.0 * prof.get("share_without_window", 0.0)
        n = prof["monte_carlo_samples"]
        if prof["spin_window_rpm_sigma"]:
            (lo_m, hi_m), (lo_s, hi_s) = prof["spin_window_rpm_mean"], prof["spin_window_rpm_sigma"]
            out.append(
                f"  spin window over {n} plausible fields (1 sigma): lower edge {lo_m:.0f} ± "
                f"{lo_s:.0f} rpm, upper edge {hi_m:.0f} ± {hi_s:.0f} rpm; {share:.0f} % of them"
                " have no window at all"
            )
        else:
            out.append(f"  none of {n} plausible fields from the profile fit has a spin window")
    fs = doc.get("finite_size")
    if fs and not isinstance(fm, dict):  # the finite_magnet lines above replace this one
        text = (
            f"  finite top magnet vs point dipole: lift {fs['lift_change_percent']:+.2f} % at "
            "the same height"
        )
        if "hover_height_m_finite" in fs:
            windows = (
                ", ".join(f"{lo:.0f}-{hi:.0f} rpm" for lo, hi in fs["spin_window_rpm_finite"])
                or "none"
            )
            text += f"; hovers at {fs['hover_height_m_finite'] * 1e3:.4g} mm, spin window {windows}"
        else:
            text += f"; {fs.get('error', '')}"
        out.append(text)
    tilt = doc.get("tilt")
    if tilt:
        closing = tilt["closing_tilt_deg"]
        status = tilt.get("status", "closes" if closing is not None else "open")
        if "error" in tilt:
            what = f"not found ({tilt['error']})"
        elif status == "no_window":
            what = "no mass window to close at this spin"
        elif status == "open" or closing is None:
            what = f"beyond {tilt.get('tilt_max_deg', 5):g} deg (still open there)"
        else:
            kinds = tilt.get("edge_kinds") or []
            what = f"{closing:.3f} deg" + (f" (edges: {', '.join(kinds)})" if kinds else "")
        at_spin = "" if tilt.get("spin_rpm") is None else f" (spin {tilt['spin_rpm']:.0f} rpm)"
        out.append(f"  base tilt that closes the mass window: {what}{at_spin}")
    full = doc.get("full_model")
    if full:
        windows = ", ".join(f"{lo:.0f}-{hi:.0f} rpm" for lo, hi in full["spin_window_rpm"])
        out.append(
            f"  full-model linearisation (no axial symmetry): spin window {windows or 'none'}"
            f"; growth rate at {doc['mode_spin_rpm']:.0f} rpm "
            + _growth_text(full["growth_rate_per_s_at_mode_spin"], doc["mode_frequencies_Hz"])
        )
    if nested_from is not None:  # indent the point-dipole block under its header
        out[nested_from:] = ["  " + line for line in out[nested_from:]]
    return out


def _reference_lines(doc: dict[str, Any]) -> list[str]:
    """The file's [reference] values beside the predictions, with relative differences."""
    ref = doc.get("reference")
    if not ref:
        return []
    out = []
    rows = [
        ("linear theory", "theory_spin_limits_rad_s"),
        ("simulation", "simulation_spin_limits_rad_s"),
        ("measured", "measured_spin_limits_rad_s"),
    ]
    ours = doc["spin_window_rad_s"][0] if doc["spin_window_rad_s"] else None
    if any(key in ref for _, key in rows):
        source = f" ({ref['source']})" if ref.get("source") else ""
        out.append(f"  spin limits, rad/s: lower / upper{source}")
        if ours is not None:
            hi_text = f"{ours[1]:8.1f}" if math.isfinite(ours[1]) else f"{'∞':>8}"
            out.append(f"    {'hovertop (GST quartic)':<24}{ours[0]:8.1f} {hi_text}")
        for label, key in rows:
            if key not in ref:
                continue
            lo, hi = ref[key]
            diff = ""
            if ours is not None:
                diff = (
                    f"   hovertop {100 * (ours[0] / lo - 1) if lo else math.inf:+.1f} % / "
                    f"{100 * (ours[1] / hi - 1):+.1f} %"
                )
            out.append(f"    {label:<24}{lo:8.4g} {hi:8.4g}{diff}")
    if "hover_height_m" in ref:
        h_ref = ref["hover_height_m"]
        out.append(
            f"  hover height {doc['hover_height_m'] * 1e3:.4g} mm; reference "
            f"{h_ref * 1e3:.4g} mm (hovertop {100 * (doc['hover_height_m'] / h_ref - 1):+.1f} %)"
        )
    return out


def _temperature_lines(doc: dict[str, Any]) -> list[str]:
    """Temperature margins (K, both ways), rates per kelvin and where the coefficients came
    from."""
    out = []
    margin = doc.get("temperature_margin_K") or {}
    warm, cool = margin.get("warmer"), margin.get("cooler")
    if doc["spin_window_rpm"]:
        out.append(
            "  temperature margin: it falls if the room "
            + (f"warms by {warm:.3g} K" if warm is not None else "warms by more than 200 K")
            + " or "
            + (f"cools by {cool:.3g} K" if cool is not None else "cools by more than 200 K")
            + " (hover recomputed with the magnetisations scaled)"
        )
    temp = doc.get("temperature", {})
    if temp.get("error"):
        out.append(f"  temperature: {temp['error']}")
    elif "hover_height_mm_per_K" in temp:
        text = (
            f"  per +1 K: lift {temp['lift_percent_per_K']:+.2f} %, hover height "
            f"{temp['hover_height_mm_per_K']:+.3f} mm"
        )
        if "mass_window_g_per_K" in temp:
            lo_k, hi_k = temp["mass_window_g_per_K"]
            text += f", mass window {lo_k:+.3f} / {hi_k:+.3f} g"
        for lo_k, hi_k in temp["spin_window_rpm_per_K"]:
            text += f", spin window edges {lo_k:+.2f} / {hi_k:+.2f} rpm"
        out.append(text)
    if "base_coefficient_per_K" in temp:
        notes = temp.get("coefficient_notes", {})
        out.append(
            f"  temperature coefficients: base {100 * temp['base_coefficient_per_K']:+.3g} %/K"
            f" ({notes.get('base', '')}), top {100 * temp['top_coefficient_per_K']:+.3g} %/K "
            f"({notes.get('top', '')})"
        )
    return out


def _json_safe(value: Any) -> Any:
    """Replace non-finite floats by None so the output is strict JSON."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json_safe(v) for v in value]
    return value


def _write_design(
    out_dir: str, report: Any, progress: Callable[[str], None] | None = None
) -> list[str]:
    """Figures of a design in SI units and its JSON summary.

    The two region figures are drawn in a forked worker (:class:`hovertop.forked.Background`,
    after matplotlib is imported here, so that it inherits it) while this process draws the
    others: the same files, about a second sooner on two cores (measured: four figures of
    0.4-0.65 s of CPU each).
    """
    from hovertop import plots
    from hovertop.design import mode_curves_si, region_si
    from hovertop.forked import Background

    out = _out_dir(out_dir)
    doc = report.as_json()
    mine = {
        "height_mm": doc["hover_height_m"] * 1e3,
        "mass_g": doc["top_mass_g"],
        "windows_rpm": doc["spin_window_rpm"],
    }
    regions = Background(_write_design_regions, out, region_si(report), mine)
    if progress is not None:
        where = "the region figures in a worker process" if regions.forked else "in this process"
        progress(f"drawing the figures into {out} ({where})")
    files = []
    curves = mode_curves_si(report)
    if curves is not None:
        plots.save(plots.plot_design_modes(curves), str(out / "modes_rpm.png"))
        files.append("modes_rpm.png")
    spin_down = []
    if report.figures.get("spin_down") is not None:  # hover time (hovertop.air)
        plots.save(plots.plot_spin_down(report.figures["spin_down"]), str(out / "spin_down.png"))
        spin_down.append("spin_down.png")
    files += regions.result() + spin_down
    with (out / "design.json").open("w") as fh:
        json.dump(_json_safe(doc), fh, indent=2)
    files.append("design.json")
    return files


def _write_design_regions(out: Path, region: Any, mine: dict[str, Any]) -> list[str]:
    """The stability region (rpm against mm) and the mass window (g) of a design."""
    from hovertop import plots

    plots.save(plots.plot_design_region(region, top=mine), str(out / "stability_region_rpm_mm.png"))
    plots.save(
        plots.plot_design_region(region, against="mass", top=mine),
        str(out / "mass_window_g.png"),
    )
    return ["stability_region_rpm_mm.png", "mass_window_g.png"]


# --------------------------------------------------------------------------------------------
# hovertop sweep
# --------------------------------------------------------------------------------------------


def _cmd_sweep(args: argparse.Namespace) -> int:
    from hovertop.sweep import load_spec, run_sweep

    spec = load_spec(args.spec)
    try:
        result = run_sweep(
            args.spec,
            args.out,
            workers=args.workers,
            scheduler=args.scheduler,
            chunk_size=args.chunk_size,
            progress=not args.quiet,
        )
    except KeyboardInterrupt:
        print(
            f"hovertop sweep: the finished chunks are in {args.out}; run the same command "
            "again to compute the rest.",
            file=sys.stderr,
        )
        raise
    rate = result.n_computed / result.elapsed_s if result.elapsed_s > 0 else None
    doc = {
        "out": str(result.out),
        "command": spec.command,
        "n_points": result.n_points,
        "n_done_before": result.n_done_before,
        "n_computed": result.n_computed,
        "n_errors": result.n_errors,
        "complete": result.complete,
        "elapsed_s": result.elapsed_s,
        "points_per_s": rate,
    }
    if args.json:
        print(json.dumps(_json_safe(doc), indent=2))
        return 0
    print(f"Sweep of hovertop {spec.command}: {result.n_points} points in {result.out}")
    if result.n_done_before:
        print(f"  {result.n_done_before} points were already done (resumed)")
    print(
        f"  computed {result.n_computed} points in {result.elapsed_s:.3g} s"
        + (f" ({rate:.3g} points/s)" if rate else "")
        + f"; {result.n_errors} with status error"
    )
    print("  read them with hovertop.sweep.read_results(DIR) (a pyarrow Table)")
    return 0


# hovertop optimise (issue 11; the logic lives in hovertop.optimise)
# --------------------------------------------------------------------------------------------


def _cmd_optimise(args: argparse.Namespace) -> int:
    from hovertop.optimise import load_study, run_study, table_lines, write_outputs

    study = load_study(args.spec)

    def progress(message: str) -> None:  # on stderr, with --json too
        print(f"[hovertop optimise] {message}", file=sys.stderr, flush=True)

    result = run_study(
        study,
        trials=args.trials,
        workers=args.workers,
        scheduler=args.scheduler,
        seed=args.seed,
        out_dir=args.out,
        progress=progress,
    )
    doc = result.as_json()
    if args.out:
        doc["files"] = write_outputs(result, args.out)
    if args.json:
        print(json.dumps(_json_safe(doc), indent=2))
        return 0
    print(
        f"Study: {study.name} ({result.trials_complete} trials complete, "
        f"{result.trials_failed} failed, {result.wall_s:.3g} s, sampler {study.sampler}, "
        f"seed {study.seed})"
    )
    objectives = ", ".join(
        f"{n} ({d})" for n, d in zip(study.objectives, study.directions, strict=True)
    )
    print(f"  objectives: {objectives}; mass rule: {study.mass}")
    print("  Pareto front (on-axis theory; 'full model': the 6-DOF linearisation):")
    for line in table_lines(result):
        print("    " + line)
    sens = result.sensitivity.get("objectives", {})
    if sens:
        print("  sensitivity at the best design (change across a tenth of each range):")
        for name, rows in sens.items():
            parts = [
                f"{p} {r['per_tenth_of_range']:+.3g}"
                for p, r in rows.items()
                if r["per_tenth_of_range"] is not None
            ]
            print(f"    {name}: " + ("; ".join(parts) or "none"))
    if args.out:
        print(f"  wrote {', '.join(doc['files'])} to {args.out}")
    return 0


def _add_optimise_parser(sub: Any) -> None:
    op = sub.add_parser(
        "optimise",
        help="the best base and top for a maker's constraints (a study TOML, issue 11)",
        description=(
            "Optimise a design whose numbers are ranges (layout: the docstring of "
            "hovertop.optimise; example: examples/optimise_ferrite_ring.toml) with Optuna: "
            "every trial on the fast on-axis theory, the best designs confirmed with the full "
            "model (linearisation). Prints the Pareto front with units; --out writes the "
            "study storage (resumable), tables, figure and best_design.toml."
        ),
    )
    op.add_argument("spec", metavar="SPEC.toml", help="the study file")
    op.add_argument("--trials", type=_integer("trials", 1, 1_000_000), help="total trials")
    op.add_argument("--scheduler", metavar="ADDRESS", help="a dask scheduler's address")
    op.add_argument(
        "--workers",
        type=_integer("workers", 1, 4096),
        default=1,
        help="local worker processes (default 1: in this process)",
    )
    op.add_argument("--seed", type=_integer("seed", 0, 2**31 - 1), help="seed")
    op.add_argument("--out", metavar="DIR", help="study storage (resumable) and outputs")
    op.add_argument("--json", action="store_true", help="print JSON instead of text")
    op.set_defaults(func=_cmd_optimise)


# --------------------------------------------------------------------------------------------


#: Ranges of the command-line numbers (closed intervals), chosen to hold every physical top
#: with room to spare; outside them the numerics, not the physics, would decide the answer.
#: Loop mode, units of R and m0 R^2: a disk top of 1e-4 R to 10 R; inertias 1e-8 to 1e4.
#: Spins: |Omega_s| <= 1e4 sqrt(g/R) (for R = 1 cm that is 3e5 rad/s, 3 million rpm, beyond
#: any rotor's bursting speed). SI mode: 1 mg to 1 t, 1e-9 to 1e6 A m^2, inertias up to
#: 1e3 kg m^2, 1 nT <= |B| <= 100 T, 1e-9 <= |dB/dz| <= 1e6 T/m, |d2B/dz2| <= 1e9 T/m^2,
#: |spin| <= 1e6 rpm.
_RADIUS = _number("units of R", 1e-4, 10.0)
_INERTIA = _number("units of m0 R^2", 1e-8, 1e4)
_INERTIA1 = _number("units of m0 R^2", 1e-8, 1e4, zero=True)
_SPIN = _number("units of sqrt(g/R)", 0.0, 1e4, magnitude=True)


def _add_top_flags(parser: argparse.ArgumentParser, kept: str = "") -> None:
    """--top-radius (a disk) or --I1/--I3, dimensionless (units of R and m0 R^2)."""
    parser.add_argument("--top-radius", type=_RADIUS, help="disk top radius a, units of R")
    parser.add_argument(
        "--I1", type=_INERTIA1, help=f"transverse moment of inertia, units of m0 R^2{kept}"
    )
    parser.add_argument(
        "--I3", type=_INERTIA, help=f"axial moment of inertia, units of m0 R^2{kept}"
    )


#: A growth rate below this fraction of the fastest mode's angular frequency is rounding: in
#: a window the undamped linearisation's eigenvalues are imaginary, and what is left of their
#: real parts is rounding (square_plate: 4e-16 1/s against 288 rad/s).
GROWTH_RATE_FLOOR = 1e-9


def _growth_text(rate: float, frequencies_Hz: Sequence[float | None]) -> str:
    """The largest growth rate (1/s) for the text report: '0' when it is rounding."""
    fastest = max((2 * math.pi * abs(f) for f in frequencies_Hz if f is not None), default=0.0)
    if fastest > 0 and abs(rate) <= GROWTH_RATE_FLOOR * fastest:
        return (
            f"0 1/s (neutral: the largest real part, {rate:.1e} 1/s, is below "
            f"{GROWTH_RATE_FLOOR:g} of the fastest mode: rounding)"
        )
    return f"{rate:.3g} 1/s"


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``hovertop`` command."""
    parser = _Parser(
        prog="hovertop",
        description="Physics of the hovering magnetic top (Gov, Shtrikman & Thomas).",
    )
    parser.add_argument("-V", "--version", action="version", version=f"hovertop {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser(
        "paper",
        help="reproduce the paper's numbers and Figs. 2-5 (about 5 s)",
        description=(
            "Recompute every number Gov, Shtrikman & Thomas quote (spin window, critical "
            "heights, mass window and tolerance) and regenerate Figs. 2-5 with their data. "
            "Takes a few seconds (about 8 s of CPU time; with two or more cores the figures are "
            "drawn in worker processes meanwhile, see --workers; progress on stderr)."
        ),
    )
    p.add_argument(
        "--out",
        default="hovertop-paper",
        metavar="DIR",
        help="folder for the figures (PNG) and their data (CSV); default %(default)s",
    )
    p.add_argument("--json", metavar="FILE", help="also write the table as JSON to FILE")
    p.add_argument(
        "--workers",
        type=_integer("workers", 1, 64),
        default=None,
        help="processes that draw the figures while the numbers are computed (default: one "
        "per figure, at most 3 and the usable CPUs; 1: everything in this process)",
    )
    p.set_defaults(func=_cmd_paper)

    w = sub.add_parser(
        "window",
        help="spin window(s) and mode frequencies at a hover point (about a second)",
        description=(
            "Spin windows of a top from the secular quartic (Eqs. 16-17) and the mode "
            "frequencies at one spin; takes about a second. Loop mode (dimensionless, "
            "g = R = 1): --height with --top-radius or --I1/--I3, optional --spin. SI "
            "local-field mode, for a measured base: --mass-kg, --moment-Am2, --I1-kgm2, "
            "--I3-kgm2, --field-T, --gradient-T-per-m and one of --curvature-T-per-m2 "
            "(d2B/dz2) or --K-T-per-m2 (Simon et al.'s K = (1/2) d2B/dz2), optional --spin-rpm."
            " A flag of the other mode is an error."
        ),
    )
    w.add_argument("--height", type=float, help="hover height above the loop, units of R")
    _add_top_flags(w)
    w.add_argument(
        "--spin",
        type=_SPIN,
        help="loop mode: spin for the mode frequencies, sqrt(g/R), |spin| <= 1e4 "
        "(default: window centre)",
    )
    w.add_argument("--mass-kg", dest="mass_kg", type=_number("kg", 1e-6, 1e3), help="top mass, kg")
    w.add_argument(
        "--moment-Am2",
        dest="moment_Am2",
        type=_number("A m^2", 1e-9, 1e6),
        help="top magnetic moment, A m^2",
    )
    w.add_argument(
        "--I1-kgm2",
        dest="I1_kgm2",
        type=_number("kg m^2", 1e-15, 1e3, zero=True),
        help="transverse moment of inertia I1, kg m^2",
    )
    w.add_argument(
        "--I3-kgm2",
        dest="I3_kgm2",
        type=_number("kg m^2", 1e-15, 1e3),
        help="axial moment of inertia I3, kg m^2",
    )
    w.add_argument(
        "--field-T",
        dest="field_T",
        type=_number("T", 1e-9, 100.0, magnitude=True),
        help="on-axis B at the hover point, T (either sign)",
    )
    w.add_argument(
        "--gradient-T-per-m",
        dest="gradient_T_per_m",
        type=_number("T/m", 1e-9, 1e6, magnitude=True),
        help="dB/dz at the hover point, T/m (opposite sign to B)",
    )
    w.add_argument(
        "--curvature-T-per-m2",
        dest="curvature_T_per_m2",
        type=_number("T/m^2", 0.0, 1e9, magnitude=True),
        help="d2B/dz2 at the hover point, T/m^2 (same sign as B); or give --K-T-per-m2",
    )
    w.add_argument(
        "--K-T-per-m2",
        dest="K_T_per_m2",
        type=_number("T/m^2", 0.0, 5e8, magnitude=True),
        help="Simon et al.'s K = (1/2) d2B/dz2 (B_z = B0 + S z + K z^2 - K r^2/2), T/m^2; "
        "instead of --curvature-T-per-m2",
    )
    w.add_argument(
        "--spin-rpm",
        type=_number("rpm", 0.0, 1e6, magnitude=True),
        help="SI mode: spin for the mode frequencies, rpm (default: window centre)",
    )
    w.add_argument(
        "--intrinsic",
        action="store_true",
        help="SI mode: include the electrons' intrinsic angular momentum s = mu/gamma along the "
        "axis and give the windows for both senses of rotation (Eq. 16 with I3 Omega_s + s)",
    )
    w.add_argument(
        "--gyromagnetic-ratio",
        dest="gyromagnetic_ratio",
        type=_number("rad/(s T)", 1e3, 1e15, magnitude=True),
        help="with --intrinsic: gamma, rad/(s T), signed (default: the electron spin's "
        "g_e mu_B/hbar, CODATA via scipy.constants, negative)",
    )
    w.add_argument(
        "--intrinsic-s",
        dest="intrinsic_s",
        type=_number("m0 R^2 sqrt(g/R)", -1e6, 1e6),
        help="loop mode: intrinsic angular momentum s along the moment, in the paper's units "
        "m0 R^2 sqrt(g/R), signed; adds windows_positive_spin and windows_negative_spin "
        "(sqrt(g/R), |Omega_s| for each sense) and gives the modes at ell = I3 Omega_s + s",
    )
    _add_drag_flags(w)
    w.add_argument("--json", action="store_true", help="print JSON instead of text")
    w.set_defaults(func=_cmd_window)

    sim = sub.add_parser(
        "simulate",
        help="nonlinear 6-DOF flight above the loop, with the linear modes next to it",
        description=(
            "Integrate the full equations of motion (dimensionless, g = R = 1) from the hover "
            "point at --height, perturbed by --perturb, and compare the motion's frequencies "
            "with the linearised model. A few seconds for the default --t-end 200 with "
            "--method fast (the first run also compiles the fast path, 20-40 s, cached "
            "afterwards); --method reference (scipy DOP853) is much slower. Progress on stderr."
        ),
    )
    sim.add_argument("--height", type=float, help="hover height above the loop, units of R")
    _add_top_flags(sim)
    sim.add_argument("--spin", type=_SPIN, required=True, help="spin Omega_s, sqrt(g/R)")
    sim.add_argument(
        "--tilt-deg", type=_number("deg", -90.0, 90.0), default=0.0, help="base tilt, degrees"
    )
    sim.add_argument(
        "--intrinsic-s",
        dest="intrinsic_s",
        type=_number("m0 R^2 sqrt(g/R)", -1e6, 1e6),
        default=0.0,
        help="intrinsic (electronic) angular momentum s of the magnet along the moment, in the "
        "paper's units m0 R^2 sqrt(g/R), signed (negative for electron spin); the flight's "
        "L . n = I3 Omega_s + s with --spin the body's Omega_s; default 0 (the paper's top)",
    )
    sim.add_argument(
        "--perturb",
        default="dx=0.01",
        help="initial offsets: dx,dy,dz (R), dvx,dvy,dvz (sqrt(gR)), tilt_deg "
        "(axis), e.g. 'dx=0.01,tilt_deg=0.5'; default %(default)s",
    )
    sim.add_argument(
        "--t-end",
        type=_number("sqrt(R/g)", 1e-3, 1e5),
        default=200.0,
        help="flight length, sqrt(R/g), 1e-3 to 1e5; default %(default)s",
    )
    sim.add_argument(
        "--method",
        choices=("fast", "reference", "auto"),
        default="fast",
        help="compiled symplectic splitting, scipy DOP853, or auto (fast when the source "
        "compiles); default %(default)s",
    )
    sim.add_argument(
        "--sample-dt",
        type=_number("sqrt(R/g)", 1e-4, 10.0),
        default=0.05,
        help="sampling interval of the stored trajectory, sqrt(R/g), 1e-4 to 10; "
        "default %(default)s",
    )
    sim.add_argument(
        "--air",
        metavar="default|none|flat-disk|FILE.toml",
        help="air friction (hovertop.air): a preset or a TOML [air] table; default none",
    )
    sim.add_argument(
        "--loop-radius-m",
        type=_number("m", 1e-4, 100.0),
        default=0.05,
        help="the loop radius R in metres, for --air only; default %(default)s",
    )
    sim.add_argument(
        "--top-mass-g",
        type=_number("g", 1e-3, 1e7),
        default=20.0,
        help="the top's mass in grams (sets m0), for --air only; default %(default)s",
    )
    sim.add_argument("--out", metavar="DIR", help="write trajectory.csv, summary.json, flight.png")
    sim.add_argument(
        "--animate",
        metavar="FILE",
        help="also write the flight as FILE.html (offline 3-D view: play, scrub, speed, time "
        "series), FILE.gif or FILE.mp4 (needs ffmpeg)",
    )
    sim.add_argument("--json", action="store_true", help="print JSON instead of text")
    sim.set_defaults(func=_cmd_simulate)

    ex = sub.add_parser(
        "explore",
        help="interactive explorer in the browser: sliders, Figs. 2-5 live, flights",
        description=(
            "A local web app (Bokeh server, bound to 127.0.0.1) that recomputes the spin "
            "window, the stability region (Figs. 4-5) and the mode frequencies (Figs. 2-3) as "
            "you drag sliders, with a 'fly' button for a flight on the fast path. With "
            "DESIGN.toml (see `hovertop design`) it adds the design's view in SI units. Stop "
            "it with Ctrl+C."
        ),
    )
    ex.add_argument("design", nargs="?", metavar="DESIGN.toml", help="a design file (optional)")
    ex.add_argument(
        "--port", type=_port, default=5006, help="TCP port (0: a free one); default %(default)s"
    )
    ex.add_argument(
        "--no-browser", action="store_true", help="print the URL but do not open a browser"
    )
    ex.set_defaults(func=_cmd_explore)

    tl = sub.add_parser(
        "tilt",
        help="mass window against the tilt of the base (full-model linearisation)",
        description="Masses that hover stably at one spin on a tilted loop base: every "
        "equilibrium branch is traced (no cap at the level base's maximum lift) and judged by "
        "the linearised full model; each window edge is a fold of the statics or a spin "
        "boundary. Then the tilt that closes the window. Takes about 3 s.",
    )
    tl.add_argument("--spin", type=_SPIN, required=True, help="spin Omega_s, sqrt(g/R)")
    _add_top_flags(tl, kept=" (kept fixed as the mass varies)")
    tl.add_argument(
        "--tilts-deg",
        default="0,0.1,0.2,0.3,0.4,0.5",
        help="comma-separated tilts, degrees; default %(default)s",
    )
    tl.add_argument("--json", action="store_true", help="print JSON instead of text")
    tl.set_defaults(func=_cmd_tilt)

    dz = sub.add_parser(
        "design",
        help="a real base and top in SI units, from a TOML file (see examples/)",
        description=(
            "Analyse a base and a top given in SI units by a TOML file (layout: the docstring "
            "of hovertop.design; examples in examples/): the verdict first (hovers, marginal "
            "or does not hover), then the hover height, spin window (rpm, rad/s, rps), mass "
            "window and ballast (g), temperature margins (K) and rates, modes (Hz), and the "
            "base tilt that closes the mass window. Takes about 3 s on two cores, the tilt "
            "search ([analysis] tilt = true, the default) included; --out adds about 2 s "
            "for the figures. Progress on stderr."
        ),
    )
    dz.add_argument("file", metavar="FILE.toml", help="the design file")
    dz.add_argument("--out", metavar="DIR", help="write figures (SI units) and design.json")
    dz.add_argument("--json", action="store_true", help="print JSON instead of text")
    dz.set_defaults(func=_cmd_design)
    _add_hover_time_parser(sub)

    _add_capture_parser(sub)

    sc = sub.add_parser(
        "scale",
        help="size scaling: the Levitron's spin window for similar tops (issue 12)",
        description=(
            "Scale every length of Simon et al.'s Levitron (top and base) by lambda, materials "
            "fixed and mass retuned to keep m/m0: spin window in rad/s (both senses, with the "
            "electrons' intrinsic angular momentum s = mu/gamma_e), in ell = I3 Omega_s + s "
            "(kg m^2/s), and the lambda at which s alone lies in the window (scale_alone)."
        ),
    )
    sc.add_argument(
        "--lambda-min",
        dest="lambda_min",
        type=_number("dimensionless", 1e-30, 1e3),
        default=1e-18,
        help="smallest scale factor (default 1e-18)",
    )
    sc.add_argument(
        "--lambda-max",
        dest="lambda_max",
        type=_number("dimensionless", 1e-30, 1e3),
        default=1.0,
        help="largest scale factor (default 1, the Levitron)",
    )
    sc.add_argument(
        "--n",
        type=_count,
        default=37,
        help="number of lambdas, log-spaced (2 to 10000, default 37)",
    )
    sc.add_argument("--out", metavar="DIR", help="write scale.png and scale.json there")
    sc.add_argument("--json", action="store_true", help="print JSON instead of text")
    sc.set_defaults(func=_cmd_scale)

    st = sub.add_parser(
        "spintrap",
        help="an atom as a top with only intrinsic angular momentum: Majorana lifetime (issue 12)",
        description=(
            "The paper's secular equation with I1 = I3 = 0 and ell = s for a neutral atom in a "
            "weak-field-seeking state, above the paper's loop (with gravity) and at the zero of a "
            "spherical quadrupole: classical stability, the adiabatic condition and the Majorana "
            "(Landau-Zener) loss rate. SI units."
        ),
    )
    st.add_argument(
        "--atom",
        choices=("rb87-f2-mf2", "rb87-f2-mf1", "rb87-f1-mf-1"),
        default="rb87-f2-mf2",
        help="atom and Zeeman state (default rb87-f2-mf2: 87Rb |F=2, m_F=2>)",
    )
    st.add_argument(
        "--loop-radius-m",
        dest="loop_radius_m",
        type=_number("m", 1e-9, 10.0),
        default=0.01,
        help="radius R of the current loop, m (1e-9 to 10, default 0.01)",
    )
    st.add_argument(
        "--height",
        type=_number("R", 0.3, 1.0),
        default=0.6,
        help="hover height above the loop, units of R (default 0.6)",
    )
    st.add_argument(
        "--temperature-uK",
        dest="temperature_uK",
        type=_number("uK", 1e-6, 1e6),
        default=1.0,
        help="temperature of the atoms' motion, microkelvin (default 1)",
    )
    st.add_argument(
        "--gradient-T-per-m",
        dest="gradient_T_per_m",
        type=_number("T/m", 1e-6, 1e3),
        default=0.5,
        help="radial gradient of the quadrupole, T/m (axial twice; default 0.5)",
    )
    st.add_argument("--json", action="store_true", help="print JSON instead of text")
    st.set_defaults(func=_cmd_spintrap)

    sw = sub.add_parser(
        "sweep",
        help="one command over many parameter points, from a TOML spec, into Parquet",
        description=(
            "Evaluate window, design or simulate over a grid, random or Latin-hypercube sample "
            "of its flags (layout: the docstring of hovertop.sweep) and write one row per point "
            "to a Parquet dataset in --out DIR, chunk by chunk; a sweep that was stopped resumes "
            "when run again with the same spec and DIR. Progress on stderr."
        ),
    )
    sw.add_argument("spec", metavar="SPEC.toml", help="the sweep spec")
    sw.add_argument("--out", required=True, metavar="DIR", help="folder of the Parquet dataset")
    sw.add_argument(
        "--workers",
        type=_positive_count,
        help="local worker processes (default: the usable cores; 1 runs in this process)",
    )
    sw.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="address of a dask.distributed scheduler to run on, e.g. tcp://127.0.0.1:8786",
    )
    sw.add_argument(
        "--chunk-size",
        dest="chunk_size",
        type=_positive_count,
        help="points per task and per Parquet file (default: about 32 chunks per worker)",
    )
    sw.add_argument("--quiet", action="store_true", help="no progress bar")
    sw.add_argument("--json", action="store_true", help="print the summary as JSON")
    sw.set_defaults(func=_cmd_sweep)
    _add_optimise_parser(sub)
    return parser


# --------------------------------------------------------------------------------------------
# main: errors, JSON output, progress
# --------------------------------------------------------------------------------------------

#: Unit-suffixed names added next to the older keys of commands whose JSON predates the naming
#: rule (key -> new key; nested lists of objects by "list_key.key"). A key already present is
#: left alone, so a command may also write the new names itself.
_JSON_ALIASES: dict[str, dict[str, str]] = {
    "simulate": {
        "t_survived": "t_survived_sqrt_R_over_g",
        "t_end": "t_end_sqrt_R_over_g",
        "frequencies": "frequencies_sqrt_g_over_R",
        "linear_frequencies": "linear_frequencies_sqrt_g_over_R",
        "linear_growth_rate": "linear_growth_rate_sqrt_g_over_R",
        "fft_resolution": "fft_resolution_sqrt_g_over_R",
        "spin": "spin_sqrt_g_over_R",
        "height": "hover_height_R",
        "equilibrium": "equilibrium_R",
        "matched_frequencies.linear": "linear_sqrt_g_over_R",
        "matched_frequencies.motion": "motion_sqrt_g_over_R",
        "matched_frequencies.linear_signed": "linear_signed_sqrt_g_over_R",
        "linear_modes.frequency": "frequency_sqrt_g_over_R",
        "linear_modes.growth_rate": "growth_rate_sqrt_g_over_R",
        "spectral_lines.frequency": "frequency_sqrt_g_over_R",
    },
    "tilt": {
        "spin": "spin_sqrt_g_over_R",
        "rows.mass_min": "mass_min_m0",
        "rows.mass_max": "mass_max_m0",
        "rows.intervals.mass_min": "mass_min_m0",
        "rows.intervals.mass_max": "mass_max_m0",
        "rows.intervals.lower_position": "lower_position_R",
        "rows.intervals.upper_position": "upper_position_R",
        "closing_mass": "closing_mass_m0",
    },
}


def _with_aliases(doc: dict[str, Any], aliases: dict[str, str]) -> dict[str, Any]:
    """``doc`` with each alias inserted right after its key (nested: "list.key")."""
    out: dict[str, Any] = {}
    for key, value in doc.items():
        nested = {k.partition(".")[2]: v for k, v in aliases.items() if k.startswith(key + ".")}
        if nested and isinstance(value, list):
            value = [_with_aliases(v, nested) if isinstance(v, dict) else v for v in value]
        out[key] = value
        alias = aliases.get(key)
        if alias and alias not in doc:
            out[alias] = value
    return out


def _print_json(command: str, text: str) -> None:
    """The JSON a command printed, made strict (non-finite -> null) and given the new names."""
    try:
        doc = json.loads(text)
    except ValueError:  # not JSON: pass it on unchanged rather than lose it
        sys.stdout.write(text)
        return
    if isinstance(doc, dict) and command in _JSON_ALIASES:
        doc = _with_aliases(doc, _JSON_ALIASES[command])
    print(json.dumps(_json_safe(doc), indent=2, allow_nan=False))


def _fail(command: str | None, message: str, kind: str, status: int, json_out: bool) -> int:
    """One line on stderr and, for a --json run, the JSON error object on stdout."""
    prog = f"hovertop {command}" if command else "hovertop"
    message = _one_line(message)
    _end_progress_line()
    print(f"{prog}: error: {message}", file=sys.stderr, flush=True)
    if json_out:
        error = {"message": message, "kind": kind, "exit_status": status, "command": command}
        print(json.dumps({"error": error}, indent=2))
    return status


def _error_kind(exc: BaseException) -> tuple[str, int]:
    """(kind, exit status) of an exception; see the module docstring."""
    if isinstance(exc, InvalidParameterError):
        return "invalid_input", 2
    if isinstance(exc, NoEquilibriumError):
        return "no_equilibrium", 1
    if isinstance(exc, VerticallyUnstableError):
        return "vertically_unstable", 1
    if isinstance(exc, HovertopError):
        return "physics", 1
    if isinstance(exc, OSError):
        return "io_error", 1
    return "computation_failed", 1


_COMMANDS = (
    "paper",
    "window",
    "simulate",
    "tilt",
    "design",
    "scale",
    "spintrap",
    "hover-time",
    "sweep",
    "capture",
    "optimise",
    "explore",
)


def _command_of(argv: Sequence[str]) -> str | None:
    return next((a for a in argv if not a.startswith("-")), None)


def _fast_path_cached() -> bool:
    """Whether numba's cache of the fast path exists (else the first run compiles it)."""
    import importlib.util

    spec = importlib.util.find_spec("hovertop.fastpath")
    if spec is None or spec.origin is None:  # pragma: no cover - the module always exists
        return True
    source = Path(spec.origin)
    places = [source.parent / "__pycache__", Path.home() / ".cache" / "numba"]
    if os.environ.get("NUMBA_CACHE_DIR"):
        places.insert(0, Path(os.environ["NUMBA_CACHE_DIR"]))
    pattern = f"{source.stem}._fly_kernel-*.nbi"
    return any(any(place.rglob(pattern)) for place in places if place.is_dir())


class _ClosingStdout(io.TextIOBase):
    """stdout that first ends an unfinished progress line on stderr (results never join it)."""

    def __init__(self, stream: TextIO) -> None:
        super().__init__()
        self._stream = stream

    def write(self, text: str) -> int:
        _end_progress_line()
        return self._stream.write(text)

    def flush(self) -> None:
        self._stream.flush()

    def isatty(self) -> bool:
        return _isatty(self._stream)


@contextlib.contextmanager
def _command_output(buffer: io.StringIO | None) -> Iterator[None]:
    """stdout of a command: into ``buffer`` (a --json run), else the terminal's, guarded."""
    target: Any = buffer if buffer is not None else _ClosingStdout(sys.stdout)
    with contextlib.redirect_stdout(target):
        yield


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``hovertop`` command; returns the exit status (see the module docstring).

    Set ``HOVERTOP_DEBUG=1`` to see the traceback of an unexpected failure.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except _UsageError as exc:
        typed = _command_of(argv)
        known = typed in _COMMANDS
        name = exc.prog.removeprefix("hovertop").strip() or (typed if known else None)
        json_out = "--json" in argv and known and typed != "paper"
        return _fail(name, str(exc), "invalid_input", 2, json_out)
    command = args.command
    json_out = command != "paper" and bool(getattr(args, "json", False))
    buffer = io.StringIO() if json_out else None
    _PROGRESS.open = False
    _PROGRESS.note = None
    try:
        _check_output_paths(args)
        if command == "simulate" and args.method == "fast" and not _fast_path_cached():
            _PROGRESS.note = (
                "compiling the fast path (first run, about 20-40 s; later runs use the cache)"
            )
        with _command_output(buffer), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # numerics report via results
            status = int(args.func(args))
        _end_progress_line()
        if buffer is not None:
            _print_json(command, buffer.getvalue())
        return status
    except BrokenPipeError:  # output piped into e.g. `head`: no "Exception ignored" at exit
        with contextlib.suppress(OSError, ValueError):
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except KeyboardInterrupt:
        return _fail(command, "interrupted", "interrupted", 130, json_out)
    except Exception as exc:
        if os.environ.get("HOVERTOP_DEBUG"):
            raise
        kind, status = _error_kind(exc)
        message = str(exc)
        if kind == "computation_failed":
            message = (
                f"the computation failed ({type(exc).__name__}: {message}); check the inputs, "
                "and report it if they are valid."
            )
        elif kind == "io_error" and isinstance(exc, OSError) and exc.filename:
            message = f"{exc.strerror or message}: {exc.filename!r}"
        return _fail(command, message, kind, status, json_out)
    finally:
        _PROGRESS.note = None
        _end_progress_line()


def exit_now(status: int) -> NoReturn:
    """End the process with ``status`` as the interpreter's exit would, without its teardown.

    At exit, Python deletes every loaded module object by object; after numpy, scipy and
    numba that takes 0.2-0.5 s on the project's 2-core machine, for a process that is ending
    anyway (a tenth to a sixth of a ``design`` command). So this does what the exit does, in
    its order, and stops before the teardown:

    1. ``threading._shutdown()``: the threading exit hooks (``concurrent.futures`` wakes its
       pools' manager threads), then every non-daemon thread is joined;
    2. the :mod:`atexit` handlers (``multiprocessing`` joins its children, temporary folders
       are removed, logging is flushed);
    3. stdout and stderr are flushed, and :func:`os._exit` ends the process.

    Steps 1 and 2 call the two hooks that the interpreter itself calls by name at exit
    (``threading._shutdown`` and ``atexit._run_exitfuncs``; not in the documented API, but
    present in every CPython 3); where either is missing, the normal exit is taken.

    Parameters
    ----------
    status : int
        The exit status (0 success; see the module docstring for the others).
    """
    import atexit
    import threading

    join_threads = getattr(threading, "_shutdown", None)
    run_exit_handlers = getattr(atexit, "_run_exitfuncs", None)
    if not callable(join_threads) or not callable(run_exit_handlers):
        sys.exit(status)
    join_threads()
    run_exit_handlers()
    for stream in (sys.stdout, sys.stderr):
        with contextlib.suppress(OSError, ValueError):  # a closed pipe: the status still holds
            stream.flush()
    os._exit(status)


def console_main() -> NoReturn:  # pragma: no cover - thin wrapper for the entry point
    """Entry point that exits with :func:`main`'s status (:func:`exit_now`)."""
    exit_now(main())
