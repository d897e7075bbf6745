"""Command-line interface: ``hovertop paper`` and ``hovertop window``.

Exit codes: 0 success; 2 bad input (the message names the parameter, its value and the valid
range); 1 a physics failure (no equilibrium, no vertical stability). Messages are one line on
stderr, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NoReturn

from hovertop import __version__
from hovertop.errors import HovertopError, HovertopWarning, InvalidParameterError

__all__ = ["main"]


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line (no usage block) and exit with status 2."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see --help)\n")


def _finite_or_none(value: float) -> float | None:
    return value if math.isfinite(value) else None


def _format(value: float | None, digits: int = 6) -> str:
    if value is None:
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

    try:  # fail before the computation if the output folder cannot be made
        Path(args.out).mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InvalidParameterError(
            f"--out must be a folder that can be created; got {args.out!r} ({exc.strerror})."
        ) from None
    report = reproduce(args.out, progress=progress)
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
        with open(args.json, "w") as fh:
            json.dump(rows_as_json(report.rows), fh, indent=2)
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
}


def _cmd_window(args: argparse.Namespace) -> int:
    given_si = [n for n in _SI_FLAGS if getattr(args, n) is not None]
    if given_si:
        if args.height is not None or args.top_radius is not None or args.I1 is not None:
            raise InvalidParameterError(
                "use either the loop mode (--height with --top-radius or --I1/--I3) or the SI "
                "local-field mode (--mass-kg ... --curvature-T-per-m2), not both."
            )
        missing = [_flag(n) for n in _SI_FLAGS if getattr(args, n) is None]
        if missing:
            raise InvalidParameterError(
                "the SI local-field mode needs all of its flags; missing " + ", ".join(missing)
            )
        return _window_si(args)
    return _window_loop(args)


def _window_loop(args: argparse.Namespace) -> int:
    from hovertop._validation import require_nonnegative, require_positive, require_real
    from hovertop.equilibrium import equilibrium_mass, vertical_stability_height
    from hovertop.errors import VerticallyUnstableError
    from hovertop.fields.loop import CurrentLoop
    from hovertop.stability import mode_frequencies, spin_windows
    from hovertop.top import Top

    if args.height is None:
        raise InvalidParameterError("--height is required (units of R), e.g. --height 0.55.")
    height = require_positive("--height", args.height, "R")
    if args.top_radius is not None:
        require_positive("--top-radius", args.top_radius, "R")
    if args.I1 is not None:
        require_nonnegative("--I1", args.I1, "m0 R^2")
    if args.I3 is not None:
        require_positive("--I3", args.I3, "m0 R^2")
    if args.spin is not None:
        require_real("--spin", args.spin, "sqrt(g/R)")
    loop = CurrentLoop()
    h_min = vertical_stability_height(loop)
    if height <= h_min:
        raise VerticallyUnstableError(
            f"--height must be > {h_min:.6g} R for vertical stability above the loop (H'' < 0, "
            f"Eq. 11); got {height!r}."
        )
    mass = equilibrium_mass(loop, height)
    if args.top_radius is not None:
        if args.I1 is not None or args.I3 is not None:
            raise InvalidParameterError("give either --top-radius or --I1 and --I3, not both.")
        top = Top.disk(mass=mass, radius=args.top_radius)
    elif args.I1 is not None and args.I3 is not None:
        top = Top(mass=mass, I1=args.I1, I3=args.I3)
    else:
        raise InvalidParameterError(
            "the top needs --top-radius A (a disk, units of R) or both --I1 X and --I3 Y "
            "(units of m0 R^2)."
        )
    field = loop.axial_field(height)
    windows = spin_windows(top, field)
    pairs = [[w.lower, _finite_or_none(w.upper)] for w in windows]
    spin = args.spin
    if spin is None and windows and math.isfinite(windows[0].upper):
        spin = 0.5 * (windows[0].lower + windows[0].upper)
    modes = mode_frequencies(top, field, spin) if spin is not None else None
    if args.json:
        doc: dict[str, Any] = {
            "windows": pairs,
            "unit": "sqrt(g/R)",
            "height": height,
            "mass": mass,
            "I1": top.I1,
            "I3": top.I3,
        }
        if modes is not None:
            doc["spin"] = spin
            doc["mode_frequencies"] = [float(f.real) for f in modes.frequencies]
            doc["mode_frequencies_imag"] = [float(f.imag) for f in modes.frequencies]
            doc["mode_labels"] = list(modes.labels)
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
    return 0


def _window_si(args: argparse.Namespace) -> int:
    from hovertop._validation import require_nonnegative, require_positive, require_real
    from hovertop.si import LocalFieldTop, local_field_report
    from hovertop.units import rpm_to_rad_per_s

    # validate under the flags' own names before the library sees the values
    for name in ("mass_kg", "moment_Am2", "I3_kgm2"):
        require_positive(_flag(name), getattr(args, name), _SI_UNITS[name])
    require_nonnegative(_flag("I1_kgm2"), args.I1_kgm2, _SI_UNITS["I1_kgm2"])
    for name in ("field_T", "gradient_T_per_m", "curvature_T_per_m2"):
        require_real(_flag(name), getattr(args, name), _SI_UNITS[name])
    problem = LocalFieldTop(**{n: getattr(args, n) for n in _SI_FLAGS})
    spin = None
    if args.spin_rpm is not None:
        spin = rpm_to_rad_per_s(require_real("--spin-rpm", args.spin_rpm, "rpm"))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", HovertopWarning)
        report = local_field_report(problem, spin)
    for w in caught:
        print(f"hovertop: warning: {w.message}", file=sys.stderr)
    if args.json:
        doc = {
            "windows": [[lo, _finite_or_none(hi)] for lo, hi in report.windows_rad_s],
            "unit": "rad/s",
            "windows_rpm": [[lo, _finite_or_none(hi)] for lo, hi in report.windows_rpm],
            "spin_rad_s": report.spin_rad_s,
            "mode_frequencies_Hz": list(report.mode_frequencies_Hz),
            "mode_labels": list(report.mode_labels),
            "vertical_Hz": report.vertical_Hz,
            "adiabatic_lateral_Hz": _finite_or_none(report.adiabatic_lateral_Hz),
            "force_balance_ratio": report.force_balance_ratio,
        }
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
    return 0


# --------------------------------------------------------------------------------------------


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``hovertop`` command."""
    parser = _Parser(
        prog="hovertop",
        description="Physics of the hovering magnetic top (Gov, Shtrikman & Thomas).",
    )
    parser.add_argument("--version", action="version", version=f"hovertop {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("paper", help="reproduce the paper's numbers and Figs. 2-5")
    p.add_argument(
        "--out",
        default="hovertop-paper",
        metavar="DIR",
        help="folder for the figures (PNG) and their data (CSV); default %(default)s",
    )
    p.add_argument("--json", metavar="FILE", help="also write the table as JSON to FILE")
    p.set_defaults(func=_cmd_paper)

    w = sub.add_parser(
        "window",
        help="spin window(s) at a hover point",
        description=(
            "Spin windows of a top. Loop mode (dimensionless, g = R = 1): --height with "
            "--top-radius or --I1/--I3. SI local-field mode: the seven --*-kg/-Am2/-T flags."
        ),
    )
    w.add_argument("--height", type=float, help="hover height above the loop, units of R")
    w.add_argument("--top-radius", type=float, help="disk top radius a, units of R")
    w.add_argument("--I1", type=float, help="transverse moment of inertia, units of m0 R^2")
    w.add_argument("--I3", type=float, help="axial moment of inertia, units of m0 R^2")
    w.add_argument(
        "--spin",
        type=float,
        help="spin for the mode frequencies, sqrt(g/R) (default: window centre)",
    )
    w.add_argument("--mass-kg", dest="mass_kg", type=float, help="top mass, kg")
    w.add_argument("--moment-Am2", dest="moment_Am2", type=float, help="top moment, A m^2")
    w.add_argument("--I1-kgm2", dest="I1_kgm2", type=float, help="I1, kg m^2")
    w.add_argument("--I3-kgm2", dest="I3_kgm2", type=float, help="I3, kg m^2")
    w.add_argument("--field-T", dest="field_T", type=float, help="on-axis B at the hover point, T")
    w.add_argument("--gradient-T-per-m", dest="gradient_T_per_m", type=float, help="dB/dz, T/m")
    w.add_argument(
        "--curvature-T-per-m2", dest="curvature_T_per_m2", type=float, help="d2B/dz2, T/m^2"
    )
    w.add_argument("--spin-rpm", type=float, help="SI mode: spin for the mode frequencies, rpm")
    w.add_argument("--json", action="store_true", help="print JSON instead of text")
    w.set_defaults(func=_cmd_window)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the ``hovertop`` command; returns the exit status."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # numerics report via results
            status: int = args.func(args)
            return status
    except InvalidParameterError as exc:
        print(f"hovertop {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except HovertopError as exc:
        print(f"hovertop {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # output piped into e.g. `head`
        return 0
    except OSError as exc:
        print(f"hovertop {args.command}: error: {exc}", file=sys.stderr)
        return 1


def console_main() -> NoReturn:  # pragma: no cover - thin wrapper for the entry point
    """Entry point that exits with :func:`main`'s status."""
    sys.exit(main())
