"""`hovertop design`: a real base and top in SI units, from a TOML file, analysed end to end.

A maker's questions, answered from the magnets' dimensions and magnetisation: does it hover
(the report's first line, ``verdict`` and ``headline`` in JSON), where the top floats, how fast
to spin it (rad/s, rpm, rps), which masses hover (grams) and how many grams of ballast to add
or remove, how far the room's temperature may drift before it falls (K, both ways), and which
base tilt closes the mass window. Everything is computed in the paper's units through one
:class:`~hovertop.units.Scales` (R = the base's size, B0 = |B| one R above the base's top face,
mu = the top's moment) and converted back to SI for the report.

File layout (all lengths in metres, fields in tesla, masses in grams where the key says so)::

    [base]                       # exactly one of [[base.magnet]], [base.measured], [base.profile]
    [[base.magnet]]              # magnets and coils, superposed
    type = "ring"                # "cylinder" | "disk" | "ring" | "cuboid" | "dipole_ring" | "coil"
    radius_m = 0.05
    inner_radius_m = 0.02
    thickness_m = 0.02
    polarization_T = -0.38       # negative: magnetised downwards (the paper's convention)
    z_center_m = -0.01           # z = 0 is the base's top face; heights are measured from it
    [base.measured]              # the on-axis field measured at the hover point
    field_T = 0.0136             # B_z, T
    gradient_T_per_m = -0.322    # dB_z/dz, T/m
    K_T_per_m2 = 1.12            # Simon et al.'s K = (1/2) d2B_z/dz2, T/m^2, or instead
    # curvature_T_per_m2 = 2.24  # d2B_z/dz2 itself, T/m^2 (give exactly one of the two)
    [base.profile]               # Hall-probe readings on the axis
    z_m = [0.035, 0.036, ...]    # heights above the base's top face, m
    B_T = [-0.018, -0.0178, ...] # B_z, T
    sigma_T = 5e-5               # optional: the noise of one reading, T

    [top]
    preset = "levitron-simon"    # or mass_g, moment_Am2, I1_kgm2, I3_kgm2, or [[top.part]]
    [washers]
    mass_g = 0.25
    [temperature]                # fractional change of the magnetisation per kelvin
    base_coefficient_per_K = -0.002   # default: ferrite, -0.2 %/K (0 for a base of coils)
    top_coefficient_per_K = -0.002    # default: ferrite
    [analysis]
    tilt = true                  # the tilt that closes the mass window (full-model linearisation)
    launch = true                # launch_mass_window_g: the masses a gentle launch catches
    [air]                        # optional: air friction, spin-down and hover time
    preset = "levitron"          # "default" (= "levitron": calibrated to Simon et al.'s 2 min)
                                 # or "flat-disk"; or instead law = "laminar" | "stokes" |
                                 # "turbulent" with shape_factor = 1.0
    temperature_C = 20.0         # C
    pressure_Pa = 101325.0       # Pa
    launch_spin_rpm = 2000.0     # rpm (default: the middle of the spin window)
    [reference]                  # optional published or measured values printed beside ours
    source = "Simon, Heflinger & Ridgway, Am. J. Phys. 65, 286 (1997)"
    measured_spin_limits_rad_s = [114, 254]
    theory_spin_limits_rad_s = [98, 227]
    simulation_spin_limits_rad_s = [98, 251]
    hover_height_m = 0.032

Simon, Heflinger & Ridgway expand the base's field as B_z = B0 + S z + K z^2 - K r^2/2, so
their K is half the second derivative: ``K_T_per_m2 = curvature_T_per_m2 / 2``. Every key and
section is checked: a misspelt one is an error that names the nearest valid key.
"""

from __future__ import annotations

import difflib
import math
import re
import tomllib
from collections.abc import Callable, Collection
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hovertop.adiabatic import adiabatic_frequencies
from hovertop.air import (
    AirModel,
    air_damping,
    air_from_table,
    air_preset,
    equivalent_radius,
    hover_time,
    spin_down_curve,
)
from hovertop.compiled_fields import compiled_source
from hovertop.damping import Damping
from hovertop.equilibrium import equilibrium_heights, heights_of, lift, maximum_lift
from hovertop.errors import HovertopError, InvalidParameterError, NoEquilibriumError
from hovertop.fields.composite import Superposition
from hovertop.fields.magnets import (
    MU_0,
    CircularCoil,
    CuboidMagnet,
    CylinderMagnet,
    DipoleRing,
)
from hovertop.fields.profile import fit_axial_profile
from hovertop.forked import Background
from hovertop.presets import PRESETS, TopSI, annulus, rod, top_from_parts
from hovertop.region import FixedInertia, MassWindow, height_windows, mass_window, stability_region
from hovertop.scan import bisect_edge, expand_bracket
from hovertop.stability import compiled_kernel, mode_frequencies, spin_windows
from hovertop.top import Top
from hovertop.units import Quantity, Scales, rad_per_s_to_rpm, rpm_to_rad_per_s

__all__ = [
    "Design",
    "DesignReport",
    "LaunchInputs",
    "analyse",
    "ballast_advice",
    "below_trap_masked",
    "design_from_table",
    "design_scales",
    "dimensionless_top",
    "equivalent_loop",
    "finite_size_report",
    "grams_per_m0",
    "has_coil_base",
    "hover_analysis",
    "hover_time_report",
    "launch_inputs",
    "load_design",
    "mass_window_near",
    "mode_curves_si",
    "region_si",
    "scaled_base",
    "temperature_margin",
]

#: Ferrite's remanence falls by about 0.2 % per kelvin: the default temperature coefficient
#: of a magnet (base or top) when the file gives none.
FERRITE_COEFFICIENT_PER_K = -0.002


# --------------------------------------------------------------------------------------------
# Reading a design
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Design:
    """A parsed design: an SI base, an SI top, washers, coefficients and options.

    ``base_coefficient_per_K`` and ``top_coefficient_per_K`` are fractional changes of the
    magnetisation (or current) per kelvin; ``coefficient_notes`` says where each came from
    (the file or a default). ``measured_height_m`` is the height (m) at which a
    ``[base.measured]`` field was given, if any.
    """

    name: str
    base: Any
    base_description: str
    axisymmetric: bool
    top: TopSI
    washer_mass_kg: float
    base_coefficient_per_K: float
    top_coefficient_per_K: float
    tilt: bool
    reference: dict[str, Any] = field(default_factory=dict)
    top_magnet: dict[str, float] | None = None
    profile_fit: Any = None
    coefficient_notes: dict[str, str] = field(default_factory=dict)
    measured_height_m: float | None = None
    air: AirModel = field(default_factory=lambda: air_preset("default"))
    air_note: str = "default preset"
    launch: bool = True


# Lengths of bodies: at least a micrometre (smaller, e.g. sub-normal floats, overflow the
# kernels' 1/size factors) and at most 100 m; positions on the axis within 100 m.
_SIZE = (1e-6, 100.0)
_SIZE_RANGE = (*_SIZE, "m")
_POSITION_RANGE = (-100.0, 100.0, "m")
_POLARIZATION_RANGE = (1e-6, 10.0, "T")  # |J|; a magnet of zero polarisation is no magnet
_DENSITY_RANGE = (1e-3, 1e5, "kg/m^3")
_COEFFICIENT_RANGE = (-0.1, 0.1, "per K")


def _shown(value: Any) -> str:
    """The user's value as one short line (no multi-line reprs)."""
    text = repr(value).replace("\n", " ")
    return text if len(text) <= 60 else text[:57] + "..."


def _fail(message: str) -> InvalidParameterError:
    return InvalidParameterError(" ".join(message.split()))


def _check_keys(table: dict[str, Any], where: str, allowed: Collection[str]) -> None:
    """Every key of ``table`` must be in ``allowed``; else name the nearest valid one."""
    for key in table:
        if key in allowed:
            continue
        close = difflib.get_close_matches(str(key), list(allowed), n=1, cutoff=0.6)
        hint = (
            f"did you mean {close[0]!r}?" if close else f"valid keys: {', '.join(sorted(allowed))}."
        )
        value = table[key]
        if isinstance(value, dict) or (
            isinstance(value, list) and value and all(isinstance(x, dict) for x in value)
        ):
            full = f"{where}.{key}" if where else str(key)
            raise _fail(f"unknown section [{full}] ({full!r}); {hint}")
        place = f"in [{where}]" if where else "at the top level"
        raise _fail(f"unknown key {str(key)!r} {place}; {hint}")


def _table(doc: dict[str, Any], key: str, where: str) -> dict[str, Any]:
    value = doc.get(key, {})
    if not isinstance(value, dict):
        raise _fail(f"{where} must be a table ([{where}] with keys); got {_shown(value)}.")
    return value


def _number(
    table: dict[str, Any],
    key: str,
    where: str,
    default: float | None = None,
    *,
    rng: tuple[float, float, str] | None = None,
    nonzero: bool = False,
    allow_zero: bool = False,
) -> float:
    """``table[key]`` as a finite float in ``rng = (low, high, unit)`` (its magnitude there if
    ``nonzero``; exactly 0 also accepted if ``allow_zero``)."""
    low, high, unit = rng if rng is not None else (None, None, "")
    name = f"{where}.{key}"
    units = f" {unit}" if unit else ""
    in_units = f" ({unit})" if unit else ""
    if key not in table:
        if default is not None:
            return default
        raise _fail(f"{name} is required (a number{in_units}); it is missing.")
    value = table[key]
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise _fail(f"{name} must be a finite number{in_units}; got {_shown(value)}.")
    x = float(value)
    if allow_zero and x == 0.0:
        return x
    size = abs(x) if nonzero else x
    if nonzero and x == 0.0:
        raise _fail(f"{name} must be non-zero{in_units}; got {_shown(value)}.")
    if (low is not None and size < low) or (high is not None and size > high):
        what = f"{name} must have |{key}|" if nonzero else f"{name} must be"
        zero = " (or 0)" if allow_zero else ""
        raise _fail(f"{what} in [{low:g}, {high:g}]{units}{zero}; got {_shown(value)}.")
    return x


def _numbers(table: dict[str, Any], key: str, where: str, *, unit: str) -> list[float]:
    """``table[key]`` as a non-empty list of finite numbers."""
    name = f"{where}.{key}"
    value = table.get(key)
    if value is None:
        raise _fail(f"{name} is required (a list of numbers, {unit}); it is missing.")
    if not isinstance(value, list) or not value:
        raise _fail(f"{name} must be a non-empty list of numbers ({unit}); got {_shown(value)}.")
    for i, x in enumerate(value):
        if isinstance(x, bool) or not isinstance(x, int | float) or not math.isfinite(x):
            raise _fail(
                f"{name}[{i}] must be a finite number ({unit}); got {_shown(x)} "
                f"(in {name} = {_shown(value)})."
            )
    return [float(x) for x in value]


def _text(table: dict[str, Any], key: str, where: str, default: str) -> str:
    value = table.get(key, default)
    if not isinstance(value, str):
        raise _fail(f"{where}.{key} must be a string; got {_shown(value)}.")
    return value


def _tables(value: Any, where: str) -> list[dict[str, Any]]:
    if not isinstance(value, list) or not value or not all(isinstance(x, dict) for x in value):
        raise _fail(f"{where} must be a list of tables ([[{where}]] entries); got {_shown(value)}.")
    return value


def equivalent_loop(
    field_T: float, gradient_T_per_m: float, curvature_T_per_m2: float
) -> tuple[CircularCoil, float]:
    """The current loop whose on-axis B, B', B'' at some height match the measured ones.

    Parameters
    ----------
    field_T, gradient_T_per_m, curvature_T_per_m2 : float
        B_z (T), dB_z/dz (T/m) and d2B_z/dz2 (T/m^2) on the axis. The last is twice the K of
        Simon, Heflinger & Ridgway (B_z = B0 + S z + K z^2 - K r^2/2).

    Notes
    -----
    With x = h/R the loop has B'/B = -3x/(R(1+x^2)) and B''/B = -3(1-4x^2)/(R^2(1+x^2)^2)
    (Eq. 18), so x = 1/sqrt(4 - 3 k2/k1^2) with k1 = B'/B, k2 = B''/B, then R and the current
    follow. Returns the coil (in the plane z = 0) and the hover height h = x R (m). This
    extends a three-number measurement to all heights under the assumption that the base
    looks like a loop: state it when you use it.
    """
    B, dB, d2B = field_T, gradient_T_per_m, curvature_T_per_m2
    if B == 0 or dB == 0:
        raise InvalidParameterError(
            "base.measured needs field_T and gradient_T_per_m both non-zero to fit a loop."
        )
    k1, k2 = dB / B, d2B / B
    denominator = 4.0 - 3.0 * k2 / (k1 * k1)
    if denominator <= 0 or k1 >= 0:
        raise InvalidParameterError(
            "base.measured cannot be matched by a current loop: it needs |B| decreasing upward "
            f"and B''/B < 4/3 (B'/B)^2; got B'/B = {k1:.4g} 1/m, B''/B = {k2:.4g} 1/m^2."
        )
    x = 1.0 / math.sqrt(denominator)
    R = -3.0 * x / ((1.0 + x * x) * k1)
    center_field = B * (1.0 + x * x) ** 1.5
    current = 2.0 * R * center_field / MU_0
    return CircularCoil(radius_m=R, current_A=current, z_m=0.0), x * R


_MAGNET_KEYS: dict[str, tuple[str, ...]] = {
    "cylinder": ("radius_m", "thickness_m", "polarization_T", "inner_radius_m", "z_center_m"),
    "cuboid": (
        "length_m",
        "width_m",
        "thickness_m",
        "polarization_T",
        "z_center_m",
        "hole_radius_m",
    ),
    "dipole_ring": ("count", "radius_m", "moment_Am2", "z_m"),
    "coil": ("radius_m", "current_A", "z_m"),
}
_MAGNET_KEYS["disk"] = _MAGNET_KEYS["ring"] = _MAGNET_KEYS["cylinder"]


def _magnet(spec: dict[str, Any], i: int) -> tuple[Any, bool, str]:
    where = f"base.magnet[{i}]"
    kind = spec.get("type")
    if not isinstance(kind, str) or kind not in _MAGNET_KEYS:
        raise _fail(
            f"{where}.type must be one of cylinder, disk, ring, cuboid, dipole_ring, coil; "
            f"got {_shown(kind)}."
        )
    _check_keys(spec, where, ("type", "name", *_MAGNET_KEYS[kind]))
    try:
        if kind in ("cylinder", "disk", "ring"):
            t = _number(spec, "thickness_m", where, rng=_SIZE_RANGE)
            m = CylinderMagnet(
                radius_m=_number(spec, "radius_m", where, rng=_SIZE_RANGE),
                thickness_m=t,
                polarization_T=_number(
                    spec, "polarization_T", where, rng=_POLARIZATION_RANGE, nonzero=True
                ),
                inner_radius_m=_number(
                    spec, "inner_radius_m", where, 0.0, allow_zero=True, rng=_SIZE_RANGE
                ),
                z_center_m=_number(spec, "z_center_m", where, -0.5 * t, rng=_POSITION_RANGE),
            )
            return (
                m,
                True,
                f"{kind} magnet a = {m.radius_m * 1e3:g} mm, t = {m.thickness_m * 1e3:g} mm",
            )
        if kind == "cuboid":
            t = _number(spec, "thickness_m", where, rng=_SIZE_RANGE)
            c = CuboidMagnet(
                length_m=_number(spec, "length_m", where, rng=_SIZE_RANGE),
                width_m=_number(spec, "width_m", where, rng=_SIZE_RANGE),
                thickness_m=t,
                polarization_T=_number(
                    spec, "polarization_T", where, rng=_POLARIZATION_RANGE, nonzero=True
                ),
                z_center_m=_number(spec, "z_center_m", where, -0.5 * t, rng=_POSITION_RANGE),
                hole_radius_m=_number(
                    spec, "hole_radius_m", where, 0.0, allow_zero=True, rng=_SIZE_RANGE
                ),
            )
            return c, False, f"plate {c.length_m * 1e3:g} x {c.width_m * 1e3:g} mm"
        if kind == "dipole_ring":
            count = spec.get("count")
            if not isinstance(count, int) or isinstance(count, bool) or not 1 <= count <= 10_000:
                raise _fail(f"{where}.count must be an integer in [1, 10000]; got {_shown(count)}.")
            r = DipoleRing(
                count=count,
                radius_m=_number(spec, "radius_m", where, rng=_SIZE_RANGE),
                moment_Am2=_number(
                    spec, "moment_Am2", where, rng=(1e-9, 1e6, "A m^2"), nonzero=True
                ),
                z_m=_number(spec, "z_m", where, 0.0, rng=_POSITION_RANGE),
            )
            noun = "dipole" if count == 1 else "dipoles"
            return r, count >= 4, f"ring of {count} {noun}, radius {r.radius_m * 1e3:g} mm"
        c2 = CircularCoil(
            radius_m=_number(spec, "radius_m", where, rng=_SIZE_RANGE),
            current_A=_number(spec, "current_A", where, rng=(1e-9, 1e9, "A"), nonzero=True),
            z_m=_number(spec, "z_m", where, 0.0, rng=_POSITION_RANGE),
        )
        return c2, True, f"current loop radius {c2.radius_m * 1e3:g} mm, {c2.current_A:g} A"
    except InvalidParameterError as exc:
        text = str(exc)
        raise _fail(text if where in text else f"{where}: {text}") from None


_TOP_KEYS = ("preset", "part", "name", "shape", "radius_m", "mass_g", "moment_Am2")
_TOP_KEYS_ALL = (*_TOP_KEYS, "I1_kgm2", "I3_kgm2")
_ANNULUS_KEYS = (
    "type",
    "name",
    "outer_radius_m",
    "inner_radius_m",
    "thickness_m",
    "density_kg_m3",
    "center_m",
    "remanence_T",
)
_ROD_KEYS = ("type", "name", "radius_m", "length_m", "density_kg_m3", "center_m")
_MASS_G = (1e-6, 1e7, "g")
_MOMENT = (1e-9, 1e6, "A m^2")
_INERTIA = (1e-15, 1e3, "kg m^2")


def _top(spec: dict[str, Any]) -> tuple[TopSI, dict[str, float] | None]:
    _check_keys(spec, "top", _TOP_KEYS_ALL)
    ways = [k for k in ("preset", "part", "shape") if k in spec]
    if len(ways) > 1:
        raise _fail(
            f"[top] must use one of preset, [[top.part]] or shape; got {' and '.join(ways)}."
        )
    if "preset" in spec:
        name = spec["preset"]
        extra = sorted(set(spec) - {"preset"})
        if extra:
            raise _fail(
                f"top.preset sets the whole top; remove {', '.join(extra)} (or drop the preset)."
            )
        if not isinstance(name, str) or name not in PRESETS:
            raise _fail(
                f"top.preset must be one of {', '.join(sorted(PRESETS))}; got {_shown(name)}."
            )
        return PRESETS[name], None
    if "part" in spec:
        extra = sorted(set(spec) - {"part", "name"})
        if extra:
            raise _fail(
                f"[top] with [[top.part]] entries takes only a name; remove {', '.join(extra)}."
            )
        parts = []
        magnet: dict[str, float] | None = None
        for i, p in enumerate(_tables(spec["part"], "top.part")):
            where = f"top.part[{i}]"
            kind = p.get("type")
            center = _number(p, "center_m", where, 0.0, rng=(-10.0, 10.0, "m"))
            try:
                if kind in ("magnet", "washer", "annulus"):
                    _check_keys(p, where, _ANNULUS_KEYS)
                    outer = _number(p, "outer_radius_m", where, rng=_SIZE_RANGE)
                    inner = _number(
                        p, "inner_radius_m", where, 0.0, allow_zero=True, rng=_SIZE_RANGE
                    )
                    thickness = _number(p, "thickness_m", where, rng=_SIZE_RANGE)
                    part = annulus(
                        name=_text(p, "name", where, kind),
                        outer_radius_m=outer,
                        inner_radius_m=inner,
                        thickness_m=thickness,
                        density_kg_m3=_number(p, "density_kg_m3", where, rng=_DENSITY_RANGE),
                        center_m=center,
                        remanence_T=_number(p, "remanence_T", where, 0.0, rng=(-10.0, 10.0, "T")),
                    )
                    if part.moment_Am2 and magnet is None:
                        magnet = {
                            "outer_radius_m": outer,
                            "inner_radius_m": inner,
                            "thickness_m": thickness,
                            "center_m": center,
                        }
                elif kind in ("spindle", "rod"):
                    _check_keys(p, where, _ROD_KEYS)
                    part = rod(
                        name=_text(p, "name", where, kind),
                        radius_m=_number(p, "radius_m", where, rng=_SIZE_RANGE),
                        length_m=_number(p, "length_m", where, rng=_SIZE_RANGE),
                        density_kg_m3=_number(p, "density_kg_m3", where, rng=_DENSITY_RANGE),
                        center_m=center,
                    )
                else:
                    raise _fail(
                        f"{where}.type must be magnet, washer, annulus, spindle or rod; "
                        f"got {_shown(kind)}."
                    )
            except InvalidParameterError as exc:
                text = str(exc)
                raise _fail(text if where in text else f"{where}: {text}") from None
            parts.append(part)
        try:
            top = top_from_parts(parts, name=_text(spec, "name", "top", "assembled top"))
        except InvalidParameterError as exc:
            raise _fail(f"top.part: {exc} (give a magnet part a remanence_T)") from None
        if magnet is not None:
            magnet["center_m"] -= sum(q.mass_kg * q.center_m for q in parts) / top.mass_kg
        return top, magnet
    if "shape" in spec:
        if spec["shape"] != "disk":
            raise _fail(f"top.shape must be 'disk'; got {_shown(spec['shape'])}.")
        _check_keys(spec, "top", ("shape", "name", "radius_m", "mass_g", "moment_Am2"))
        mass = _number(spec, "mass_g", "top", rng=_MASS_G) * 1e-3
        a = _number(spec, "radius_m", "top", rng=_SIZE_RANGE)
        return TopSI(
            mass_kg=mass,
            moment_Am2=_number(spec, "moment_Am2", "top", rng=_MOMENT),
            I1_kgm2=mass * a * a / 4.0,
            I3_kgm2=mass * a * a / 2.0,
            name=_text(spec, "name", "top", f"disk top a = {a * 1e3:g} mm"),
            source="thin disk, Sec. 3",
        ), None
    if "radius_m" in spec:
        raise _fail("top.radius_m needs shape = 'disk' (a thin disk top); it is given without.")
    return TopSI(
        mass_kg=_number(spec, "mass_g", "top", rng=_MASS_G) * 1e-3,
        moment_Am2=_number(spec, "moment_Am2", "top", rng=_MOMENT),
        I1_kgm2=_number(spec, "I1_kgm2", "top", allow_zero=True, rng=_INERTIA),
        I3_kgm2=_number(spec, "I3_kgm2", "top", rng=_INERTIA),
        name=_text(spec, "name", "top", "top"),
    ), None


_SECTIONS = ("name", "base", "top", "washers", "temperature", "analysis", "air", "reference")
_REFERENCE_PAIRS = (
    "spin_limits_rad_s",  # measured (the key of earlier files)
    "measured_spin_limits_rad_s",
    "theory_spin_limits_rad_s",
    "simulation_spin_limits_rad_s",
)


def _reference(doc: dict[str, Any]) -> dict[str, Any]:
    ref = _table(doc, "reference", "reference")
    _check_keys(ref, "reference", (*_REFERENCE_PAIRS, "hover_height_m", "source"))
    out: dict[str, Any] = {}
    for key in _REFERENCE_PAIRS:
        if key in ref:
            pair = _numbers(ref, key, "reference", unit="rad/s")
            if len(pair) != 2 or not 0 <= pair[0] < pair[1]:
                raise _fail(
                    f"reference.{key} must be [lower, upper] with 0 <= lower < upper (rad/s); "
                    f"got {_shown(ref[key])}."
                )
            out["measured_spin_limits_rad_s" if key == "spin_limits_rad_s" else key] = pair
    if "spin_limits_rad_s" in ref and "measured_spin_limits_rad_s" in ref:
        raise _fail(
            "reference.spin_limits_rad_s and reference.measured_spin_limits_rad_s are the same "
            "thing; give one."
        )
    if "hover_height_m" in ref:
        out["hover_height_m"] = _number(ref, "hover_height_m", "reference", rng=(0.0, 100.0, "m"))
    if "source" in ref:
        out["source"] = _text(ref, "source", "reference", "")
    return out


def _measured(meas: dict[str, Any]) -> tuple[float, float, float]:
    """B (T), dB/dz (T/m), d2B/dz2 (T/m^2) from [base.measured] (K = d2B/dz2 / 2 accepted)."""
    where = "base.measured"
    _check_keys(meas, where, ("field_T", "gradient_T_per_m", "curvature_T_per_m2", "K_T_per_m2"))
    B = _number(meas, "field_T", where, rng=(1e-9, 100.0, "T"), nonzero=True)
    dB = _number(meas, "gradient_T_per_m", where, rng=(1e-9, 1e6, "T/m"), nonzero=True)
    given = [k for k in ("curvature_T_per_m2", "K_T_per_m2") if k in meas]
    if len(given) != 1:
        raise _fail(
            "base.measured needs exactly one of curvature_T_per_m2 (d2B_z/dz2, T/m^2) and "
            "K_T_per_m2 (Simon et al.'s K = d2B_z/dz2 / 2, T/m^2); got "
            + (" and ".join(given) if given else "neither")
            + "."
        )
    d2B = _number(meas, given[0], where, rng=(1e-12, 1e9, "T/m^2"), nonzero=True)  # any sign
    return B, dB, d2B * (2.0 if given[0] == "K_T_per_m2" else 1.0)


def _profile(prof: Any) -> Any:
    where = "base.profile"
    if not isinstance(prof, dict):
        raise _fail(f"{where} must be a table ([{where}]); got {_shown(prof)}.")
    _check_keys(prof, where, ("z_m", "B_T", "sigma_T"))
    z = _numbers(prof, "z_m", where, unit="m")
    b = _numbers(prof, "B_T", where, unit="T")
    if len(z) != len(b):
        raise _fail(
            f"{where}.z_m and {where}.B_T must have equal lengths (one reading per height); "
            f"got {len(z)} and {len(b)}."
        )
    if min(z) < 0.0 or max(z) > _SIZE[1]:
        raise _fail(
            f"{where}.z_m must be heights in [0, {_SIZE[1]:g}] m above the base's top face; "
            f"got {min(z):g} to {max(z):g} m."
        )
    if max(z) - min(z) < _SIZE[0]:
        raise _fail(
            f"{where}.z_m must span more than a micrometre; got {min(z):g} to {max(z):g} m."
        )
    peak = max(abs(x) for x in b)
    if peak == 0.0 or peak > 100.0:
        raise _fail(
            f"{where}.B_T must be readings of a magnet, with 0 < max |B| <= 100 T; got max |B| "
            f"= {peak:g} T."
        )
    sigma: Any = None
    if "sigma_T" in prof:
        if isinstance(prof["sigma_T"], list):
            sigma = _numbers(prof, "sigma_T", where, unit="T")
            if len(sigma) != len(z) or min(sigma) <= 0 or max(sigma) > 100.0:
                raise _fail(
                    f"{where}.sigma_T must be one number or one per reading, each in (0, 100] T;"
                    f" got {_shown(prof['sigma_T'])}."
                )
        else:
            sigma = _number(prof, "sigma_T", where, rng=(1e-15, 100.0, "T"))
    try:
        return fit_axial_profile(np.asarray(z), np.asarray(b), sigma_T=sigma)
    except InvalidParameterError as exc:
        raise _fail(f"{where}: {exc}") from None


def _all_coils(base: Any) -> bool:
    if isinstance(base, Superposition):
        return all(_all_coils(s) for s in base.sources)
    return isinstance(base, CircularCoil)


def load_design(path: str | Path) -> Design:
    """Read and validate a design file (see the module docstring for its layout).

    Raises
    ------
    InvalidParameterError
        One line naming the file, section or key and what it holds, for a file that cannot be
        read, is not UTF-8 TOML, has an unknown key (the nearest valid one is named), a value
        of the wrong type or outside its range.
    """
    p = Path(path)
    try:
        with p.open("rb") as fh:
            doc = tomllib.load(fh)
    except OSError as exc:
        raise _fail(
            f"FILE must be a readable TOML file; got {str(p)!r} ({exc.strerror})."
        ) from None
    except UnicodeDecodeError as exc:
        raise _fail(
            f"FILE {str(p)!r} is not UTF-8 text (byte {exc.object[exc.start]:#04x} at offset "
            f"{exc.start}); save it as UTF-8."
        ) from None
    except tomllib.TOMLDecodeError as exc:
        raise _fail(f"FILE {str(p)!r} is not valid TOML: {exc}.") from None
    try:
        return design_from_table(doc, p)
    except InvalidParameterError:
        raise
    except (ArithmeticError, TypeError, ValueError, AttributeError, KeyError, IndexError) as exc:
        # a last resort: every class of bad input found so far has its own message above
        raise _fail(
            f"FILE {str(p)!r} could not be read as a design ({type(exc).__name__}: {exc})."
        ) from None


def design_from_table(doc: dict[str, Any], p: Path) -> Design:
    """A design from its parsed TOML table (what :func:`load_design` does after reading).

    Parameters
    ----------
    doc : dict
        The file's table (layout in the module docstring; SI: metres, tesla, grams).
    p : Path
        The file it came from; its stem names the design when ``doc`` has no ``name``.

    Returns
    -------
    Design

    Raises
    ------
    InvalidParameterError
        One line naming the section or key, for a missing or unknown key or a value of the
        wrong type or out of range (:func:`load_design` also turns the rare other errors
        into that line).
    """
    _check_keys(doc, "", _SECTIONS)
    base_spec = doc.get("base")
    if not isinstance(base_spec, dict):
        raise _fail(
            "the design needs a [base] table; "
            + ("it is missing." if base_spec is None else f"got base = {_shown(base_spec)}.")
        )
    _check_keys(base_spec, "base", ("magnet", "measured", "profile"))
    kinds = [k for k in ("magnet", "measured", "profile") if k in base_spec]
    if len(kinds) != 1:
        raise _fail(
            "[base] needs exactly one of [[base.magnet]] entries, a [base.measured] table or a "
            "[base.profile] table; got " + (" and ".join(kinds) if kinds else "none") + "."
        )
    reference = _reference(doc)
    profile_fit = None
    measured_height: float | None = None
    base: Any
    if "profile" in base_spec:
        profile_fit = _profile(base_spec["profile"])
        base = profile_fit.profile
        axisym = True
        z = profile_fit.profile
        description = (
            f"on-axis profile measured at {len(base_spec['profile']['z_m'])} heights, "
            f"{z.z_min_m * 1e3:g} to {z.z_max_m * 1e3:g} mm, smoothed (rms residual "
            f"{profile_fit.residual_rms_T:.3g} T)"
        )
    elif "measured" in base_spec:
        B, dB, d2B = _measured(_table(base_spec, "measured", "base.measured"))
        coil, measured_height = equivalent_loop(B, dB, d2B)
        base = coil
        axisym = True
        description = (
            f"measured field B = {B:g} T, B' = {dB:g} T/m, B'' = {d2B:g} T/m^2 "
            f"(K = B''/2 = {d2B / 2:g} T/m^2), matched by a loop of radius "
            f"{coil.radius_m * 1e3:.4g} mm (hover point {measured_height * 1e3:.4g} mm above it)"
        )
    else:
        specs = _tables(base_spec["magnet"], "base.magnet")
        built = [_magnet(s, i) for i, s in enumerate(specs)]
        sources = [b[0] for b in built]
        base = sources[0] if len(sources) == 1 else Superposition(tuple(sources))
        axisym = all(b[1] for b in built)
        description = " + ".join(b[2] for b in built)
    top, top_magnet = _top(_table(doc, "top", "top"))
    washers = _table(doc, "washers", "washers")
    _check_keys(washers, "washers", ("mass_g",))
    temperature = _table(doc, "temperature", "temperature")
    _check_keys(temperature, "temperature", ("base_coefficient_per_K", "top_coefficient_per_K"))
    analysis = _table(doc, "analysis", "analysis")
    _check_keys(analysis, "analysis", ("tilt", "launch"))
    tilt = analysis.get("tilt", True)
    launch = analysis.get("launch", True)
    if not isinstance(launch, bool):
        raise _fail(f"analysis.launch must be true or false; got {_shown(launch)}.")
    if not isinstance(tilt, bool):
        raise _fail(f"analysis.tilt must be true or false; got {_shown(tilt)}.")
    notes = {}
    # a measured field is matched by an equivalent loop, but the magnets that made it are
    # not coils: only a base built of [[base.magnet]] coils gets the zero default
    coils_only = "magnet" in base_spec and _all_coils(base)
    if "base_coefficient_per_K" in temperature:
        notes["base"] = "from the file"
    elif coils_only:
        notes["base"] = "default for a base of coils: a current does not drift with temperature"
    else:
        notes["base"] = "default for ferrite"
    notes["top"] = (
        "from the file" if "top_coefficient_per_K" in temperature else "default for ferrite"
    )
    name = doc.get("name", p.stem)
    if not isinstance(name, str):
        raise _fail(f"name must be a string; got {_shown(name)}.")
    air_table = _table(doc, "air", "air")
    air = air_from_table(air_table, "air")
    return Design(
        air=air,
        air_note="from the file" if air_table else "default preset",
        name=name,
        base=base,
        base_description=description,
        axisymmetric=axisym,
        top=top,
        washer_mass_kg=_number(washers, "mass_g", "washers", 0.25, rng=_MASS_G) * 1e-3,
        base_coefficient_per_K=_number(
            temperature,
            "base_coefficient_per_K",
            "temperature",
            0.0 if coils_only else FERRITE_COEFFICIENT_PER_K,
            rng=_COEFFICIENT_RANGE,
        ),
        top_coefficient_per_K=_number(
            temperature,
            "top_coefficient_per_K",
            "temperature",
            FERRITE_COEFFICIENT_PER_K,
            rng=_COEFFICIENT_RANGE,
        ),
        tilt=tilt,
        launch=launch,
        reference=reference,
        top_magnet=top_magnet,
        profile_fit=profile_fit,
        coefficient_notes=notes,
        measured_height_m=measured_height,
    )


# --------------------------------------------------------------------------------------------
# Analysis
# --------------------------------------------------------------------------------------------


@dataclass
class DesignReport:
    """Everything ``hovertop design`` reports, in SI units (see :meth:`as_json`)."""

    name: str
    base: str
    top: str
    doc: dict[str, Any]
    figures: dict[str, Any] = field(default_factory=dict)

    def as_json(self) -> dict[str, Any]:
        """The JSON document: hover_height_m, spin_window_rpm, mass_window_g and the rest."""
        return self.doc


def _base_size(base: Any) -> float:
    if hasattr(base, "z_max_m"):  # a measured profile: its highest reading sets the scale
        return float(base.z_max_m)
    if isinstance(base, Superposition):
        return max(float(s.size_m) for s in base.sources)
    return float(base.size_m)


def design_scales(design: Design) -> Scales:
    """The design's unit system: R = the base's size (m), B0 = |B| one R above the base's
    top face (T; 1e-3 T where that field is 0), mu = the top's moment (A m^2).

    Parameters
    ----------
    design : Design

    Returns
    -------
    Scales
        Every conversion of the design report goes through it.
    """
    R = _base_size(design.base)
    B0 = abs(float(design.base.axial_derivatives_si([R], 0)[0, 0]))
    if B0 == 0.0:
        B0 = 1e-3
    return Scales(length_m=R, field_T=B0, moment_Am2=design.top.moment_Am2)


def dimensionless_top(top: TopSI, s: Scales) -> Top:
    """An SI top in the paper's units of ``s``.

    Parameters
    ----------
    top : TopSI
        Mass (kg), moments of inertia I1, I3 (kg m^2), moment (A m^2).
    s : Scales
        The unit system (:func:`design_scales`).

    Returns
    -------
    Top
        Mass in m0, I1 and I3 in m0 R^2, moment in units of ``s.moment_Am2`` (1 unless the
        top differs from the design's).
    """
    return Top(
        mass=s.from_si(Quantity.MASS, top.mass_kg),
        I1=s.from_si(Quantity.INERTIA, top.I1_kgm2),
        I3=s.from_si(Quantity.INERTIA, top.I3_kgm2),
        # 1 unless the top differs from the design's
        moment=s.from_si(Quantity.MOMENT, top.moment_Am2),
    )


def grams_per_m0(s: Scales) -> float:
    """Grams in one m0 (the paper's mass unit): the design report's one mass conversion.

    Parameters
    ----------
    s : Scales
        The unit system (:func:`design_scales`).

    Returns
    -------
    float
        g per m0 = mu B0 / (g R).
    """
    return s.to_si(Quantity.MASS, 1.0) * 1e3


def hover_analysis(
    design: Design, base: Any, top: TopSI, *, modes: bool = True, explain: bool = True
) -> dict[str, Any]:
    """Hover height(s), windows and frequencies of ``top`` above ``base`` (SI).

    Parameters
    ----------
    design : Design
        Supplies the unit system (:func:`design_scales`; its R and B0 are the design's own
        base's even when ``base`` differs, e.g. warmed).
    base : SI field source
        The base (metres, tesla), e.g. ``design.base`` or :func:`scaled_base` of it.
    top : TopSI
        The top (kg, kg m^2, A m^2).
    modes : bool
        False leaves out the mode and adiabatic frequencies (``modes_Hz`` empty,
        ``vertical_Hz`` and ``lateral_Hz`` NaN), for the temperature scans that need only the
        height and the windows.
    explain : bool
        False raises NoEquilibriumError without working out the reason and remedy (for a
        scan that only asks whether the top hovers).

    Returns
    -------
    dict
        ``scales`` (Scales), ``source`` (the base in paper units, compiled where it can be),
        ``top`` (the paper-units Top), ``height`` (the hover height used, R: the lowest stable
        one with a spin window, else the lowest stable one), ``heights_m`` (every balance
        height, m), ``stable_flags`` (vertical stability of each), ``windows_rad_s`` (spin
        windows, [(lo, hi)] in rad/s), ``vertical_Hz`` and ``lateral_Hz`` (adiabatic
        frequencies, Hz), ``middle_rad_s`` (the first window's middle, rad/s, or None) and
        ``modes_Hz`` ([(frequency in Hz, label)] at that spin).

    Raises
    ------
    NoEquilibriumError
        One line with the reason and remedy when the top balances nowhere, or only where it
        is vertically unstable (Eq. 11).
    """
    s = design_scales(design)
    # the compiled field table where the base has one (every axisymmetric base): the statics,
    # windows and linearisation below then run on compiled_fields' kernels
    source = compiled_source(base.in_paper_units(s))
    t = dimensionless_top(top, s)
    span = None  # the source's own heights (a measured profile) or the default range

    def mm(height: float) -> float:  # a height in R, in millimetres (for the messages)
        return s.to_si(Quantity.LENGTH, height) * 1e3

    try:
        eq = equilibrium_heights(source, t.mass, t.moment, span)
    except NoEquilibriumError:
        if not explain:
            raise
        best = maximum_lift(source, t.moment, span)
        lift_kg = s.to_si(Quantity.MASS, best.lift)
        excess_g = (top.mass_kg - lift_kg) * 1e3
        if lift_kg >= top.mass_kg:  # the balance lies outside the searched heights
            lo, hi = (mm(x) for x in heights_of(source, span))
            raise NoEquilibriumError(
                f"no height between {lo:.4g} and {hi:.4g} mm above the base balances the top "
                f"({top.mass_kg * 1e3:.4g} g), although the lift reaches {lift_kg * 1e3:.4g} g "
                f"at {mm(best.height):.4g} mm: check the base's dimensions "
                f"(its size sets the searched heights, {mm(1.0):.4g} mm here)."
            ) from None
        if not lift_kg > 1e-9 * top.mass_kg:  # the sources cancel (or push the wrong way)
            raise NoEquilibriumError(
                "the base lifts nothing on its axis (largest lift "
                f"{lift_kg * 1e3 + 0.0:.3g} g): its magnets or coils cancel each other or "
                "attract the top; check the signs of "
                "polarization_T / current_A in [[base.magnet]]."
            ) from None
        finite_note = _finite_lift_note(design, source, s, t, best.height)
        factor = top.mass_kg / lift_kg
        raise_by = (
            f"raise the field by {100 * (factor - 1) + 1:.3g} %"
            if factor < 3
            else f"make the field {factor:.3g} times stronger"
        )
        raise NoEquilibriumError(
            f"the top ({top.mass_kg * 1e3:.4g} g) is too heavy for this base: the largest lift "
            f"holds {lift_kg * 1e3:.4g} g, at {mm(best.height):.4g} mm above the "
            f"base. Remove {excess_g + 0.01 * lift_kg * 1e3:.3g} g, or {raise_by} (stronger or "
            f"larger magnets).{finite_note}"
        ) from None
    if not eq.stable_heights and not explain:
        raise NoEquilibriumError("no vertically stable equilibrium height")
    if not eq.stable_heights:
        from hovertop.equilibrium import vertical_stability_height

        remedy = "make it lighter so that it floats higher"
        try:
            h_min = vertical_stability_height(source, span)
            lift_kg = s.to_si(Quantity.MASS, float(lift(source, [h_min * 1.001], t.moment)[0]))
            if 0 < lift_kg < top.mass_kg:
                remedy = (
                    f"remove at least {(top.mass_kg - lift_kg) * 1e3:.3g} g so that it floats "
                    f"above {mm(h_min):.4g} mm, where the field holds it "
                    "vertically"
                )
            else:
                remedy = (
                    f"vertical stability starts at {mm(h_min):.4g} mm, where the "
                    f"lift holds {lift_kg * 1e3:.4g} g against the top's "
                    f"{top.mass_kg * 1e3:.4g} g, but the lift does not pass through the "
                    "top's weight above that height (the field reverses on the axis): change "
                    "the mass or the base"
                )
        except NoEquilibriumError:
            remedy = "no height above this base is vertically stable: change the base"
        raise NoEquilibriumError(
            "the top only balances at "
            + ", ".join(f"{mm(h):.4g} mm" for h in eq.heights)
            + f" above the base, where d2|B|/dz2 < 0 (vertically unstable, Eq. 11): {remedy}."
        )
    # several stable heights can exist (a ring's field reverses over its hole): take the
    # lowest one at which some spin is stable, else the lowest stable one
    h = eq.stable_heights[0]
    windows: tuple[Any, ...] = ()  # none at any stable height unless found below
    field_here = None
    for candidate in eq.stable_heights:
        field_at = source.axial_field(candidate)
        found = spin_windows(t, field_at)
        if found:
            h, windows, field_here = candidate, found, field_at
            break
    if field_here is None:
        field_here = source.axial_field(h)
    w0 = s.factor(Quantity.FREQUENCY)
    vertical, lateral = adiabatic_frequencies(t, field_here) if modes else (math.nan, math.nan)
    middle = None
    modes_Hz: list[tuple[float, str]] = []
    if windows:
        w = windows[0]
        middle = 0.5 * (w.lower + w.upper) if math.isfinite(w.upper) else 2.0 * w.lower
    if middle is not None and modes:
        m = mode_frequencies(t, field_here, middle)
        modes_Hz = [
            (float(f.real) * w0 / (2 * math.pi), lab)
            for f, lab in zip(m.frequencies, m.labels, strict=True)
        ]
    return {
        "scales": s,
        "source": source,
        "top": t,
        "height": h,
        "heights_m": [s.to_si(Quantity.LENGTH, x) for x in eq.heights],
        "stable_flags": list(eq.vertically_stable),
        "windows_rad_s": [(w.lower * w0, w.upper * w0) for w in windows],
        "vertical_Hz": vertical * w0 / (2 * math.pi),
        "lateral_Hz": lateral * w0 / (2 * math.pi),
        "middle_rad_s": None if middle is None else middle * w0,
        "modes_Hz": modes_Hz,
    }


def scaled_base(base: Any, factor: float) -> Any:
    """The base with every magnetisation and current multiplied by ``factor``.

    Parameters
    ----------
    base : SI field source
        Magnets (``polarization_T``, T), coils (``current_A``, A), dipole rings
        (``moment_Am2``, A m^2), a fitted profile (its coefficients, T) or a superposition.
    factor : float
        Dimensionless, e.g. 1 + coefficient x dT for a temperature change.

    Returns
    -------
    SI field source
        Same type and geometry, field multiplied by ``factor``.

    Raises
    ------
    InvalidParameterError
        For a source whose field cannot be scaled this way.
    """
    from dataclasses import replace

    if isinstance(base, Superposition):
        return Superposition(tuple(scaled_base(b, factor) for b in base.sources))
    if hasattr(base, "coefficients"):  # a fitted profile: the field is linear in them
        return replace(base, coefficients=tuple(c * factor for c in base.coefficients))
    for attr in ("polarization_T", "current_A", "moment_Am2"):
        if hasattr(base, attr):
            return replace(base, **{attr: getattr(base, attr) * factor})
    raise InvalidParameterError(f"cannot scale the field of {type(base).__name__}.")


def _top_magnet(mag: dict[str, float], s: Scales, t: Top) -> Any:
    """The top's magnet (``Design.top_magnet``, SI) as a FiniteMagnet in the paper's units."""
    from hovertop import finite_magnet as fm

    L = s.factor(Quantity.LENGTH)
    return fm.FiniteMagnet(
        outer_radius=mag["outer_radius_m"] / L,
        inner_radius=mag["inner_radius_m"] / L,
        thickness=mag["thickness_m"] / L,
        moment=t.moment,
        offset=mag["center_m"] / L,
    )


def _finite_lift_note(design: Design, source: Any, s: Scales, t: Top, height: float) -> str:
    """For an assembled top the point dipole cannot lift: what the finite magnet lifts.

    The finite magnet (hovertop.finite_magnet) can hold more than the point dipole at the
    centre of mass (the ferrite example: 41.7 g against 37.6 g), so a "too heavy" from the
    point dipole alone would mislead; the full finite-magnet report needs a top that the
    point dipole balances too (noted as a limitation). Empty when not applicable.
    """
    mag = design.top_magnet
    if mag is None or not design.axisymmetric:
        return ""
    from hovertop import finite_magnet as fm

    L = s.factor(Quantity.LENGTH)
    magnet = _top_magnet(mag, s, t)
    try:
        upright = fm.upright(source, height)
        lo, hi = fm._default_range(upright, magnet)
        grid = np.linspace(lo, hi, 801)
        lifts = fm.axial_lift(upright, magnet, grid)
    except HovertopError:
        return ""
    from scipy.optimize import minimize_scalar

    k = int(np.argmax(lifts))
    peak = minimize_scalar(  # polish the grid's best height (the lift is flat there)
        lambda z: -float(fm.axial_lift(upright, magnet, [z])[0]),
        bounds=(grid[max(k - 1, 0)], grid[min(k + 1, grid.size - 1)]),
        method="bounded",
        options={"xatol": 1e-10},
    )
    top_lift, at = -float(peak.fun), float(peak.x)
    grams = top_lift * grams_per_m0(s)
    if not top_lift > t.mass:
        return f" The finite top magnet lifts at most {grams:.4g} g too."
    return (
        f" But the finite top magnet (the real model: the magnet's size and its offset from "
        f"the centre of mass) lifts up to {grams:.4g} g (centre of mass "
        f"{at * L * 1e3:.4g} mm up), so this top may hover; hovertop's full report "
        "needs a top that the point dipole balances too (lighten it to see the finite "
        "magnet's mass window and ballast)."
    )


def finite_size_report(design: Design, hover: dict[str, Any]) -> dict[str, Any]:
    """The top's magnet as a finite rigid body off the centre of mass (``finite_magnet``).

    Uses :mod:`hovertop.finite_magnet`: force and torque by quadrature over the magnet's
    volume (the lever arm of its offset from the centre of mass included), the balance on
    the axis, the spin windows from Eq. (16) with the finite magnet's stiffnesses, and the
    mass window over the heights (ballast added at the centre of mass: I1, I3 and the offset
    kept). Returns ``{"finite_magnet": ..., "finite_size": ...}``; both None unless the top
    is assembled from parts with a magnet above an axisymmetric base. ``finite_size`` keeps
    the earlier summary keys (centre-of-mass height, windows, the lift change at the
    point-dipole height, volume-averaged B, B', B'').

    ``finite_magnet`` keys: ``hover_height_m`` (the magnet's centre, m; None when it does
    not balance), ``center_of_mass_height_m``, ``spin_window_rad_s`` and ``spin_window_rpm``
    (lists of [lo, hi], empty when none), ``mass_window_g`` ([lo, hi] or None),
    ``mass_tolerance_percent``, ``ballast_g`` (g to add at the centre of mass, negative to
    remove, to reach the middle of the mass window), ``vertical_Hz``, ``magnet_offset_m``,
    ``model``, ``error`` (one line, only when the top cannot hover as built), and for
    comparison ``point_dipole`` (the moment at the centre of mass: the rest of the report;
    its ``hover_height_m`` is the centre of mass's) and ``point_dipole_at_magnet`` (the
    moment at the magnet's centre: the offset alone, without the magnet's size).

    Parameters
    ----------
    design : Design
        The design; its ``top_magnet`` (SI, m) is the magnet modelled.
    hover : dict
        :func:`hover_analysis` of the design (its scales, source, top and height).

    Returns
    -------
    dict
        ``{"finite_magnet": dict or None, "finite_size": dict or None}`` (keys above, SI).
    """
    mag = design.top_magnet
    if mag is None or not design.axisymmetric:
        return {"finite_magnet": None, "finite_size": None}
    from hovertop import finite_magnet as fm

    s: Scales = hover["scales"]
    L, w0 = s.factor(Quantity.LENGTH), s.factor(Quantity.FREQUENCY)
    to_g = grams_per_m0(s)
    t: Top = hover["top"]
    h_pd = float(hover["height"])
    source = fm.upright(hover["source"], h_pd)
    field_sign = 1.0 if source is hover["source"] else -1.0  # the base's own sign, for B
    magnet = _top_magnet(mag, s, t)

    def rad_s(windows: tuple[Any, ...]) -> list[list[float]]:
        return [[w.lower * w0, w.upper * w0] for w in windows]

    def rpm(windows: list[list[float]]) -> list[list[float]]:
        return [[rad_per_s_to_rpm(lo), rad_per_s_to_rpm(hi)] for lo, hi in windows]

    def model(m: Any) -> dict[str, Any]:
        """Hover, windows, mass window and ballast of the top with coupling ``m``."""
        out: dict[str, Any] = {
            "hover_height_m": None,
            "center_of_mass_height_m": None,
            "spin_window_rad_s": [],
            "spin_window_rpm": [],
            "mass_window_g": None,
            "mass_tolerance_percent": None,
            "ballast_g": None,
            "vertical_Hz": None,
        }
        reason = None
        h_f = None
        try:
            eqs = fm.axial_equilibria(source, m, t.mass)
        except NoEquilibriumError:
            lo, hi = fm._default_range(source, m)
            grid = np.linspace(lo, hi, 801)
            lifts = fm.axial_lift(source, m, grid)
            best = int(np.argmax(lifts))
            reason = (
                f"too heavy: the finite magnet's largest lift holds {lifts[best] * to_g:.4g} g "
                f"(centre of mass {grid[best] * L * 1e3:.4g} mm up) against the top's "
                f"{t.mass * to_g:.4g} g"
            )
            eqs = ()
        stable = [e for e in eqs if e.vertically_stable]
        if eqs and not stable:
            reason = (
                "it balances only at "
                + ", ".join(f"{e.magnet_height * L * 1e3:.4g} mm" for e in eqs)
                + " (magnet centre), where the hover is vertically unstable"
            )
        if stable:
            best_eq = min(stable, key=lambda e: abs(e.height - h_pd))
            for e in stable:  # the one nearest the point dipole's height with a window
                c = fm.axial_coupling(source, m, [e.height])
                if fm.spin_windows(c, t):
                    best_eq = e
                    break
            h_f = best_eq.height
            coupling = fm.axial_coupling(source, m, [h_f])
            windows = rad_s(fm.spin_windows(coupling, t))
            out.update(
                hover_height_m=best_eq.magnet_height * L,
                center_of_mass_height_m=h_f * L,
                spin_window_rad_s=windows,
                spin_window_rpm=rpm(windows),
                vertical_Hz=math.sqrt(float(coupling.k_zz[0]) / t.mass) * w0 / (2 * math.pi),
            )
        mw = fm.finite_mass_window(source, m, t, h_f if h_f is not None else h_pd)
        if mw is None:
            reason = reason or "no height above this base gives a stable hover at any spin"
            reason += "; no mass hovers stably at any height near the point dipole's"
        else:
            middle = 0.5 * (mw.lower + mw.upper)
            out.update(
                mass_window_g=[mw.lower * to_g, mw.upper * to_g],
                mass_tolerance_percent=mw.tolerance_percent,
                ballast_g=(middle - t.mass) * to_g,
            )
            if reason is None and not out["spin_window_rad_s"]:
                reason = (
                    f"as built ({t.mass * to_g:.4g} g) it hovers at "
                    f"{out['hover_height_m'] * 1e3:.4g} mm (magnet centre), where no spin is "
                    f"stable: its mass window is {mw.lower * to_g:.4g}-{mw.upper * to_g:.4g} g"
                )
            if reason is not None:
                ballast = out["ballast_g"]
                reason += (
                    f"; {'add' if ballast > 0 else 'remove'} {abs(ballast):.3g} g at the centre "
                    "of mass to reach the middle of the mass window"
                )
        if reason is not None:
            out["error"] = reason
        return out

    finite = model(magnet)
    offset_only = model(magnet.as_point_dipole())
    pd_window = mass_window_near(hover["source"], FixedInertia(t), t.mass)
    finite["model"] = (
        "rigid, uniformly axially magnetised ring; force and torque by quadrature over its "
        "volume, its centre offset from the centre of mass"
    )
    finite["magnet_offset_m"] = mag["center_m"]
    finite["point_dipole"] = {  # the moment at the centre of mass (the rest of the report)
        "hover_height_m": h_pd * L,
        "spin_window_rad_s": [list(w) for w in hover["windows_rad_s"]],
        "spin_window_rpm": rpm([list(w) for w in hover["windows_rad_s"]]),
        "mass_window_g": [pd_window.lower * to_g, pd_window.upper * to_g],
        "ballast_g": (0.5 * (pd_window.lower + pd_window.upper) - t.mass) * to_g,
    }
    finite["point_dipole_at_magnet"] = {  # the offset alone: the moment at the magnet's centre
        k: offset_only[k]
        for k in ("hover_height_m", "spin_window_rad_s", "spin_window_rpm", "mass_window_g")
    } | {"ballast_g": offset_only["ballast_g"]}

    # the earlier summary, kept for compatibility
    B, dB, d2B = (float(v) for v in hover["source"].axial_derivatives([h_pd], 2)[:, 0])
    lift_pd = float(fm.axial_lift(source, magnet.as_point_dipole(), [h_pd - magnet.offset])[0])
    lift_finite = float(fm.axial_lift(source, magnet, [h_pd])[0])
    summary: dict[str, Any] = {
        "see": "finite_magnet",
        "lift_change_percent": 100.0 * (lift_finite / lift_pd - 1.0),
        "point_field_T": [
            s.to_si(Quantity.FIELD, B),
            s.to_si(Quantity.FIELD_GRADIENT, dB),
            s.to_si(Quantity.FIELD_CURVATURE, d2B),
        ],
    }
    if finite["center_of_mass_height_m"] is not None:
        h_f = finite["center_of_mass_height_m"] / L
        body, weights = magnet.nodes(azimuthal_order=1)
        H, G = _field_and_gradient(source, body + np.array([0.0, 0.0, h_f]))
        k_zz = float(fm.axial_coupling(source, magnet, [h_f]).k_zz[0])
        summary["averaged_field_T"] = [  # <B_z>, <dB_z/dz>, <d2B_z/dz2> over the magnet
            field_sign * s.to_si(Quantity.FIELD, float(H[:, 2] @ weights)),
            field_sign * s.to_si(Quantity.FIELD_GRADIENT, float(G[:, 2, 2] @ weights)),
            field_sign * s.to_si(Quantity.FIELD_CURVATURE, -k_zz / magnet.moment),
        ]
        summary["hover_height_m_finite"] = finite["center_of_mass_height_m"]
        summary["spin_window_rad_s_finite"] = finite["spin_window_rad_s"]
        summary["spin_window_rpm_finite"] = finite["spin_window_rpm"]
    if "error" in finite:
        summary["error"] = finite["error"]
    return {"finite_magnet": finite, "finite_size": summary}


def _field_and_gradient(source: Any, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    from hovertop.dynamics import field_and_gradient

    return field_and_gradient(source, points)


def _profile_uncertainty(design: Design, height_m: float, samples: int = 400) -> dict[str, Any]:
    """B, B', B'' at the hover height with their standard uncertainties from the profile fit,
    and the spread of the spin window they cause (Monte Carlo over the fit's covariance).

    Per edge of the first window: its mean and standard deviation (rpm) over the plausible
    fields that give a window; ``share_without_window`` is the fraction of plausible fields
    with no stable spin at all (or no vertical stability)."""
    from hovertop.si import first_window_rpm

    est = design.profile_fit.estimate(height_m)
    mean = np.array([est.B_T, est.dB_T_per_m, est.d2B_T_per_m2])
    cov = np.array(est.covariance)
    rng = np.random.default_rng(20261213)  # fixed seed: a reproducible report
    fields = rng.multivariate_normal(mean, cov, size=samples)
    first = first_window_rpm(design.top, fields[:, 0], fields[:, 1], fields[:, 2])
    has = ~np.isnan(first[:, 0])
    lows, highs = list(first[has, 0]), list(first[has, 1])
    return {
        "B_T": est.B_T,
        "sigma_B_T": est.sigma_B_T,
        "dB_T_per_m": est.dB_T_per_m,
        "sigma_dB_T_per_m": est.sigma_dB_T_per_m,
        "d2B_T_per_m2": est.d2B_T_per_m2,
        "sigma_d2B_T_per_m2": est.sigma_d2B_T_per_m2,
        "spin_window_rpm_sigma": [float(np.std(lows)), float(np.std(highs))] if lows else None,
        "spin_window_rpm_mean": [float(np.mean(lows)), float(np.mean(highs))] if lows else None,
        "monte_carlo_samples": samples,
        "samples_with_window": len(lows),
        "share_without_window": 1.0 - len(lows) / samples,
    }


def mass_window_near(source: Any, shape: FixedInertia, mass: float) -> MassWindow:
    """Mass window (m0) of the height window whose masses contain ``mass``, else the nearest.

    A base can trap at several height ranges (a ring's field reverses over its hole); each
    gives its own mass window (Eq. 8 over the heights of that range).

    Parameters
    ----------
    source : FieldSource
        The base in the paper's units (positions in R, fields in H0).
    shape : FixedInertia
        The top's shape (inertia and moment kept while the mass varies).
    mass : float
        The top's mass, m0.

    Returns
    -------
    MassWindow
        Lower and upper mass, m0 (lifts sampled at 2001 heights of the chosen window).

    Raises
    ------
    HovertopError
        From :func:`~hovertop.region.mass_window` when no height window exists.
    """
    windows = height_windows(source, shape)
    if not windows:
        return mass_window(source, shape)  # raises with the explanation
    best: MassWindow | None = None
    distance = math.inf
    for w in windows:
        masses = lift(source, np.linspace(w.lower, w.upper, 2001), shape.top.moment)
        candidate = MassWindow(lower=float(masses.min()), upper=float(masses.max()))
        d = (
            0.0
            if candidate.lower <= mass <= candidate.upper
            else min(abs(mass - candidate.lower), abs(mass - candidate.upper))
        )
        if d < distance:
            best, distance = candidate, d
    assert best is not None
    return best


def ballast_advice(ballast_g: float, washer_g: float) -> str:
    """'add 0.5 g of ballast (2 washers)', in grams first: washers only when a few will do.

    Parameters
    ----------
    ballast_g : float
        Grams to add (negative: remove).
    washer_g : float
        Mass of one washer, g (> 0).

    Returns
    -------
    str
        "no change" when less than half a washer; washers are named up to 12.
    """
    n = round(ballast_g / washer_g)
    if n == 0:
        return "no change"
    verb = "add" if ballast_g > 0 else "remove"
    text = f"{verb} {abs(ballast_g):.3g} g of ballast"
    if abs(n) <= 12:
        text += f" ({abs(n)} washer{'s' if abs(n) != 1 else ''} of {washer_g:g} g)"
    return text


def _hover_at(
    design: Design, kelvin: float, *, modes: bool = True, explain: bool = True
) -> dict[str, Any]:
    """The hover ``kelvin`` K warmer (negative: cooler), each magnetisation scaled by its
    temperature factor 1 + coefficient x kelvin (``modes``, ``explain``: as
    :func:`hover_analysis`)."""
    from dataclasses import replace

    factor_b = 1.0 + design.base_coefficient_per_K * kelvin
    factor_t = 1.0 + design.top_coefficient_per_K * kelvin
    if factor_b <= 0.0 or factor_t <= 0.0:
        raise NoEquilibriumError(f"a magnetisation vanishes {kelvin:+g} K from here.")
    base = design.base if factor_b == 1.0 else scaled_base(design.base, factor_b)
    top = replace(design.top, moment_Am2=design.top.moment_Am2 * factor_t)
    return hover_analysis(design, base, top, modes=modes, explain=explain)


def _hovers_at(design: Design, kelvin: float) -> bool:
    """Whether the top still has a stable hover with some stable spin ``kelvin`` K away."""
    try:
        return bool(_hover_at(design, kelvin, modes=False, explain=False)["windows_rad_s"])
    except HovertopError:
        return False


#: Temperature margins are bracketed up to this many kelvin, then bisected to 5 mK.
_MARGIN_MAX_K = 200.0
_MARGIN_TOL_K = 5e-3


def temperature_margin(design: Design, sign: float) -> float | None:
    """Kelvin the room may warm (sign +1) or cool (-1) before the top falls, K.

    Root finding on the temperature: the magnetisations are scaled by 1 + coefficient x dT
    (not extrapolated linearly from a 1 K step), the hover is recomputed (equilibrium,
    vertical stability, a non-empty spin window at the top's fixed mass and inertia), the
    first failing step of a doubling scan from 0.25 K brackets the edge and bisection finds
    it to 5 mK. None when the top does not fall within 200 K (or nothing drifts).

    Parameters
    ----------
    design : Design
        Its ``base_coefficient_per_K`` and ``top_coefficient_per_K`` (1/K) set the drift.
    sign : float
        +1 for warming, -1 for cooling.

    Returns
    -------
    float or None
        The margin, K (to 5 mK).
    """
    if design.base_coefficient_per_K == 0.0 and design.top_coefficient_per_K == 0.0:
        return None

    def hovers(kelvin: float) -> bool:
        return _hovers_at(design, sign * kelvin)

    bracket = expand_bracket(hovers, 0.25, _MARGIN_MAX_K)
    if bracket is None:
        return None
    return bisect_edge(hovers, *bracket, xtol=_MARGIN_TOL_K)


#: Half-step (K) of the central differences that give the temperature rates.
_RATE_STEP_K = 0.02


def _temperature(design: Design, hover: dict[str, Any]) -> dict[str, Any]:
    """Rates of change per kelvin (central differences over +-0.02 K) and the coefficients.

    The hover height (mm/K), the spin window's edges (rpm/K) and the mass window's edges (g/K,
    recomputed from the scaled fields, not assumed to scale with the lift) change at these
    rates; ``lift_percent_per_K`` is the lift's change for +1 K, the product of the two
    magnetisations' factors (Eq. 8: the lift is mu B')."""
    s: Scales = hover["scales"]
    out: dict[str, Any] = {
        "per_K": "rate of change per kelvin of room temperature (derivative at today's)",
        "base_coefficient_per_K": design.base_coefficient_per_K,
        "top_coefficient_per_K": design.top_coefficient_per_K,
        "coefficient_notes": dict(design.coefficient_notes),
    }
    factor = (1.0 + design.base_coefficient_per_K) * (1.0 + design.top_coefficient_per_K)
    out["lift_percent_per_K"] = 100.0 * (factor - 1.0)
    try:
        warm = _hover_at(design, _RATE_STEP_K, modes=False)
        cool = _hover_at(design, -_RATE_STEP_K, modes=False)
    except HovertopError as exc:
        out["error"] = f"the hover is lost within {_RATE_STEP_K:g} K: {exc}"
        return out
    span = 2.0 * _RATE_STEP_K
    out["hover_height_mm_per_K"] = (
        s.to_si(Quantity.LENGTH, warm["height"] - cool["height"]) * 1e3 / span
    )
    out["spin_window_rpm_per_K"] = [
        [rad_per_s_to_rpm((lw - lc) / span), rad_per_s_to_rpm((hw - hc) / span)]
        for (lw, hw), (lc, hc) in zip(warm["windows_rad_s"], cool["windows_rad_s"], strict=False)
    ]
    to_g = grams_per_m0(s)
    try:
        mw_warm, mw_cool = (
            mass_window_near(h["source"], FixedInertia(h["top"]), h["top"].mass)
            for h in (warm, cool)
        )
    except HovertopError as exc:
        out["mass_window_error"] = _plain(str(exc))
    else:
        out["mass_window_g_per_K"] = [
            (mw_warm.lower - mw_cool.lower) * to_g / span,
            (mw_warm.upper - mw_cool.upper) * to_g / span,
        ]
    return out


_NUM = r"([-+]?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?)"
_PROFILE_RANGE = re.compile(
    rf"points_m\[:, 2\] must lie in the profile's interval \[{_NUM}, {_NUM}\] "
    rf"\(units of m\); got {_NUM}\.?"
)


def _plain(message: str) -> str:
    """A computation's error in the user's words: no internal argument names, one line."""
    match = _PROFILE_RANGE.search(message)
    if match:
        lo, hi, z = (float(x) for x in match.groups())
        message = (
            message[: match.start()]
            + f"it needs the field at {z * 1e3:.4g} mm, outside the measured heights "
            f"({lo * 1e3:g} to {hi * 1e3:g} mm): measure the profile over a wider range"
            + message[match.end() :]
        )
    return " ".join(message.split())


def _translate_errors(doc: dict[str, Any]) -> None:
    """Every ``error`` string anywhere in the report, through :func:`_plain` (in place)."""
    for key, value in doc.items():
        if key == "error" and isinstance(value, str):
            doc[key] = _plain(value)
        elif isinstance(value, dict):
            _translate_errors(value)


def _rpm_range(lo: float, hi: float) -> str:
    return f"{lo:.0f}-{hi:.0f} rpm" if math.isfinite(hi) else f"above {lo:.0f} rpm"


def _verdict(doc: dict[str, Any]) -> tuple[str, str]:
    """``verdict`` ("hovers", "marginal" or "does not hover") and a one-line ``headline``.

    Every model that says the top cannot hover (no stable spin on the axis, the full model of
    a non-axisymmetric base, the finite top magnet) makes it "does not hover"; a temperature
    margin below 1 K either way makes it "marginal".
    """
    lo_g, hi_g = doc["mass_window_g"]
    mass = doc["top_mass_g"]
    no: list[str] = []
    fm = doc.get("finite_magnet")
    finite_ok = False
    if isinstance(fm, dict):
        if fm.get("error"):
            no.append(f"the finite top magnet (the real model) finds no hover: {fm['error']}")
        elif not fm.get("spin_window_rad_s"):
            text = "the finite top magnet (the real model) has no stable spin at this mass"
            window = fm.get("mass_window_g")
            ballast = fm.get("ballast_g")
            if window and ballast is not None:
                text += (
                    f"; {ballast_advice(ballast, doc['washers']['washer_mass_g'])} to reach "
                    f"the middle of its mass window {window[0]:.3f}-{window[1]:.3f} g"
                )
            no.append(text)
        else:
            finite_ok = True
    full = doc.get("full_model")
    if isinstance(full, dict) and not full.get("spin_window_rpm"):
        no.append(
            "the full six-degree-of-freedom model of this non-axisymmetric base finds no stable "
            f"spin (a mode grows at {full['growth_rate_per_s_at_mode_spin']:.3g} 1/s), although "
            "the on-axis field alone would give a window"
        )
    if not doc["spin_window_rpm"]:
        no.append(
            f"no spin is stable at {doc['hover_height_m'] * 1e3:.4g} mm with {mass:.4g} g "
            f"(mass window {lo_g:.3f}-{hi_g:.3f} g): "
            + ballast_advice(doc["ballast_g"], doc["washers"]["washer_mass_g"])
        )
    if no:
        return "does not hover", "does not hover: " + "; ".join(no) + "."
    if finite_ok:
        assert isinstance(fm, dict)
        windows = ", ".join(
            _rpm_range(rad_per_s_to_rpm(lo), rad_per_s_to_rpm(hi))
            for lo, hi in fm["spin_window_rad_s"]
        )
        where = (
            f"hovers at {fm['hover_height_m'] * 1e3:.4g} mm (finite magnet; point dipole "
            f"{doc['hover_height_m'] * 1e3:.4g} mm) for spins of {windows}"
        )
    else:
        windows = ", ".join(_rpm_range(lo, hi) for lo, hi in doc["spin_window_rpm"])
        rad = ", ".join(f"{lo:.1f}-{hi:.1f}" for lo, hi in doc["spin_window_rad_s"])
        where = (
            f"hovers at {doc['hover_height_m'] * 1e3:.4g} mm for spins of {windows} ({rad} rad/s)"
        )
    margin = doc.get("temperature_margin_K") or {}
    warm, cool = margin.get("warmer"), margin.get("cooler")
    falls = []
    if warm is not None:
        falls.append(f"warms by {warm:.2g} K")
    if cool is not None:
        falls.append(f"cools by {cool:.2g} K")
    if falls:
        where += "; it falls if the room " + " or ".join(falls)
    if any(m is not None and m < 1.0 for m in (warm, cool)):
        return "marginal", "marginal: " + where + "."
    return "hovers", where + "."


def _friction_growth(
    hover: dict[str, Any], damping: Damping, spin_rad_s: float
) -> tuple[float, float]:
    """Growth rate (1/s) and oscillation frequency (Hz) of the fastest-growing mode of the
    linearised full model with the translational and tilt drag of ``damping`` at
    ``spin_rad_s`` (GST Sec. 4).

    The spin-down torque only changes the spin, which the linearisation holds fixed, so it is
    left out (it is the hover time's business). Point dipole, level base, the on-axis hover.
    """
    from hovertop.dynamics import System
    from hovertop.linearize import full_equilibrium, linear_modes, mode_growth_rates

    s: Scales = hover["scales"]
    w0 = s.factor(Quantity.FREQUENCY)
    drag = Damping(translational=damping.translational, tilt=damping.tilt)
    system = System(hover["source"], hover["top"], damping=drag)
    eq = full_equilibrium(system, [0.0, 0.0, float(hover["height"])])
    spin = spin_rad_s / w0
    rates = np.asarray(mode_growth_rates(system, spin, eq), dtype=float)
    freqs = np.asarray(linear_modes(system, spin, eq).frequencies, dtype=float)
    k = int(np.argmax(rates))
    frequency_Hz = float(freqs[k]) * w0 / (2.0 * math.pi) if k < freqs.size else math.nan
    return float(rates[k]) * w0, frequency_Hz


def _air_report(
    design: Design, hover: dict[str, Any], launch_rpm: float | None = None
) -> tuple[dict[str, Any], dict[str, Any] | None]:
    """Hover time and spin-down of the design's top in its air (:mod:`hovertop.air`).

    Returns the report's keys (``launch_spin_rpm``, ``hover_time_s``, ``fall_spin_rpm``,
    ``spin_down_k_N_m_s1_5`` and the details under ``air``) and the spin-down curve (time s,
    spin rpm, the window's edges rpm) for the figure, None without a window. The launch is
    ``launch_rpm``, else the file's ``[air] launch_spin_rpm``, else the middle of the first
    window; the top falls at the window's lower edge. ``friction_growth_time_s`` is the
    e-folding time of the fastest-growing mode of the damped linearisation at the launch spin
    (:func:`_friction_growth`).
    """
    model = design.air
    top = design.top
    a = model.radius_m if model.radius_m is not None else equivalent_radius(top)
    radius_source = (
        "air.radius_m"
        if model.radius_m is not None
        else "disk with the top's m and I3: sqrt(2 I3/m)"
    )
    sd = model.spin_down(a)
    s: Scales = hover["scales"]
    damping = air_damping(model, top, s, a)
    air = model.air
    details: dict[str, Any] = {
        "model": model.name,
        "source": design.air_note,
        "temperature_C": air.temperature_C,
        "pressure_Pa": air.pressure_Pa,
        "relative_humidity": air.relative_humidity,
        "density_kg_m3": air.density_kg_m3,
        "viscosity_Pa_s": air.viscosity_Pa_s,
        "kinematic_viscosity_m2_s": air.kinematic_viscosity_m2_s,
        "law": model.law,
        "spin_exponent": sd.exponent,
        "shape_factor": model.shape_factor,
        "radius_m": a,
        "radius_source": radius_source,
        "spin_down_k_SI": sd.k,
        "spin_down_k_unit": f"N m s^{sd.exponent:g}",
        "translational_drag_per_s": model.translational_drag(a) / top.mass_kg,
        "tilt_drag_per_s": model.tilt_drag(a) / top.I1_kgm2 if top.I1_kgm2 > 0 else None,
        "damping_paper_units": {
            "translational": damping.translational,
            "tilt": damping.tilt,
            "spin": damping.spin,
            "spin_exponent": damping.spin_exponent,
        },
    }
    out: dict[str, Any] = {
        "launch_spin_rpm": None,
        "hover_time_s": None,
        "fall_spin_rpm": None,
        "spin_down_k_N_m_s1_5": sd.k if sd.exponent == 1.5 else None,
        "air": details,
    }
    if not hover["windows_rad_s"]:
        details["status"] = "no_window"
        details["message"] = "no spin is stable: the top does not hover, no hover time"
        return out, None
    lo, hi = hover["windows_rad_s"][0]
    rpm = launch_rpm if launch_rpm is not None else model.launch_spin_rpm
    launch = rpm_to_rad_per_s(rpm) if rpm is not None else float(hover["middle_rad_s"])
    ht = hover_time(top.I3_kgm2, sd, launch, lo, hi, warn=False)
    out["friction_growth_time_s"] = None
    if lo < launch < hi:
        rate, mode_Hz = _friction_growth(hover, damping, launch)
        details["friction_growth_rate_per_s"] = rate
        details["friction_growing_mode_frequency_Hz"] = mode_Hz
        details["friction_growth_note"] = (
            "the fastest-growing mode of the linearised full model (point dipole) with the "
            "translational and tilt drag at the launch spin (GST Sec. 4: with friction the hover "
            "is always unstable); e-folding time 1/rate"
        )
        out["friction_growth_time_s"] = 1.0 / rate if rate > 0.0 else None
    out["launch_spin_rpm"] = rad_per_s_to_rpm(launch)
    out["hover_time_s"] = ht.time_s
    out["fall_spin_rpm"] = rad_per_s_to_rpm(lo) if ht.time_s is not None else None
    details.update(
        {
            "status": ht.status,
            "message": ht.message,
            "method": ht.method,
            "launch_source": "given" if rpm is not None else "the middle of the spin window",
            "reynolds_launch": ht.regime_launch.reynolds,
            "reynolds_fall": ht.regime_fall.reynolds,
            "regime_ok": ht.regime_ok,
            "regime_note": ht.regime_fall.note if ht.regime_launch.ok else ht.regime_launch.note,
        }
    )
    curve = None
    if ht.time_s is not None:
        t = np.linspace(0.0, 1.25 * ht.time_s, 400)
        curve = {
            "time_s": t,
            "spin_rpm": spin_down_curve(top.I3_kgm2, sd, launch, t) * rad_per_s_to_rpm(1.0),
            "window_rpm": (rad_per_s_to_rpm(lo), rad_per_s_to_rpm(hi)),
            "hover_time_s": ht.time_s,
            "label": f"{model.law}, {model.name}, shape factor {model.shape_factor:.3g}",
        }
    return out, curve


def hover_time_report(design: Design, launch_rpm: float | None = None) -> dict[str, Any]:
    """The hover keys of :func:`analyse` alone, "launch at X rpm: hovers Y s" (SI).

    ``launch_rpm`` (rpm; None: the file's or the window's middle). Keys ``launch_spin_rpm``,
    ``hover_time_s`` (None outside the window), ``fall_spin_rpm``, ``spin_down_k_N_m_s1_5``,
    ``spin_window_rpm`` and ``air`` (details, ``status``, ``message``).
    """
    if launch_rpm is not None and not (math.isfinite(launch_rpm) and 0 < launch_rpm <= 1e6):
        raise InvalidParameterError(f"launch spin must be in (0, 1e6] rpm; got {launch_rpm!r}.")
    hover = hover_analysis(design, design.base, design.top)
    out, _curve = _air_report(design, hover, launch_rpm)
    if not design.axisymmetric:
        out["air"]["note"] = (
            "the base is not axisymmetric: this uses the on-axis window; hovertop design checks "
            "the full model"
        )
    out["spin_window_rpm"] = [
        [rad_per_s_to_rpm(lo), rad_per_s_to_rpm(hi)] for lo, hi in hover["windows_rad_s"]
    ]
    out["name"] = design.name
    return out


def analyse(design: Design, progress: Callable[[str], None] | None = None) -> DesignReport:
    """Compute the design report (SI units). See the module docstring."""
    # the report calls the window kernel hundreds of times on one or a few points, and its
    # compiled fields load numba anyway: the compiled kernel is then ~100x cheaper per call
    with compiled_kernel():
        return _analyse(design, progress)


def _analyse(design: Design, progress: Callable[[str], None] | None) -> DesignReport:
    say = progress or (lambda _m: None)
    top = design.top
    say("hover height, windows and frequencies")
    hover = hover_analysis(design, design.base, top)
    s: Scales = hover["scales"]
    w0 = s.factor(Quantity.FREQUENCY)
    to_g = grams_per_m0(s)
    # the tilted-base study, the finite magnet, the launch and the temperature study (each up
    # to a third of the analysis) share nothing with the rest but the hover: on a second core
    # they run in forked workers meanwhile (hovertop.forked), and their sections land where
    # they always did
    shape = FixedInertia(hover["top"])
    studies: dict[str, tuple[Callable[..., dict[str, Any]], tuple[object, ...]]] = {}
    if design.tilt and hover["windows_rad_s"]:
        studies["tilt"] = (_tilt_report, (hover, to_g))
    if design.top_magnet is not None and design.axisymmetric:  # the quadrature: a third
        studies["finite"] = (finite_size_report, (design, hover))
    if design.launch:
        studies["launch"] = (_launch_window, (design, hover, shape))
    studies["temperature"] = (_temperature_report, (design, hover))
    started = dict(zip(studies, Background.together(list(studies.values())), strict=True))
    tilt_study, launch_study = started.get("tilt"), started.get("launch")
    temperature_study, finite_study = started["temperature"], started.get("finite")
    doc: dict[str, Any] = {
        "name": design.name,
        "base": design.base_description,
        "top": top.name,
        "top_mass_g": top.mass_kg * 1e3,
        "hover_height_m": s.to_si(Quantity.LENGTH, hover["height"]),
        "hover_heights_m": hover["heights_m"],
        "vertically_stable": hover["stable_flags"],
        "spin_window_rad_s": [[lo, hi] for lo, hi in hover["windows_rad_s"]],
        "spin_window_rpm": [
            [rad_per_s_to_rpm(lo), rad_per_s_to_rpm(hi)] for lo, hi in hover["windows_rad_s"]
        ],
        "spin_window_rps": [
            [lo / (2 * math.pi), hi / (2 * math.pi)] for lo, hi in hover["windows_rad_s"]
        ],
        "vertical_Hz": hover["vertical_Hz"],
        "lateral_adiabatic_Hz": hover["lateral_Hz"] if math.isfinite(hover["lateral_Hz"]) else None,
        "mode_frequencies_Hz": [f for f, _ in hover["modes_Hz"]],
        "mode_labels": [lab for _, lab in hover["modes_Hz"]],
        "mode_spin_rpm": None
        if hover["middle_rad_s"] is None
        else rad_per_s_to_rpm(hover["middle_rad_s"]),
        "units": {"length": "m", "spin": "rpm / rad/s / rps", "mass": "g", "frequency": "Hz"},
    }
    if not design.axisymmetric:
        doc["note"] = (
            "the base is not axisymmetric: these windows use the on-axis field "
            "(its axisymmetric part); see full_model for the numerical linearisation"
        )
    say("mass window")
    mw = mass_window_near(hover["source"], shape, hover["top"].mass)
    doc["mass_window_g"] = [mw.lower * to_g, mw.upper * to_g]
    doc["mass_tolerance_percent"] = mw.tolerance_percent
    middle_g = 0.5 * (mw.lower + mw.upper) * to_g
    washer_g = design.washer_mass_kg * 1e3
    ballast_g = middle_g - top.mass_kg * 1e3
    n_washers = round(ballast_g / washer_g)
    doc["ballast_g"] = ballast_g
    doc["washers"] = {
        "washer_mass_g": washer_g,
        "change": n_washers,
        "ballast_g": ballast_g,
        "advice": ballast_advice(ballast_g, washer_g),
        "mass_after_g": top.mass_kg * 1e3 + n_washers * washer_g,
        "window_middle_g": middle_g,
    }
    if launch_study is not None:
        say(
            "gentle launch from a rising plate"
            + (" (in a worker process, meanwhile)" if launch_study.forked else "")
        )
        # its two keys hold their place; the values are collected at the end
        doc["launch_mass_window_g"] = doc["launch"] = None
        if not launch_study.forked:
            doc.update(launch_study.result())
    else:
        doc["launch_mass_window_g"] = None
        doc["launch"] = {"note": "not computed ([analysis] launch = false)"}
    say("temperature" + (" (in a worker process, meanwhile)" if temperature_study.forked else ""))
    doc["temperature"] = doc["temperature_margin_K"] = None  # collected at the end
    if not temperature_study.forked:
        doc.update(temperature_study.result())
    say(
        "finite-size top magnet"
        + (" (in a worker process, meanwhile)" if finite_study and finite_study.forked else "")
    )
    doc["finite_magnet"] = doc["finite_size"] = None  # the summary; collected at the end
    if finite_study is None or not finite_study.forked:
        doc.update(
            finite_size_report(design, hover) if finite_study is None else finite_study.result()
        )
    if design.tilt and not hover["windows_rad_s"]:
        doc["tilt"] = {
            "closing_tilt_deg": None,
            "spin_rpm": None,
            "status": "no_window",
            "edge_kinds": [],
            "note": "no spin is stable at the hover height, so there is no mass window to close",
        }
    if tilt_study is not None:
        say(
            "base tilt that closes the mass window (every equilibrium branch; under a minute)"
            + (" (in a worker process, meanwhile)" if tilt_study.forked else "")
        )
        doc["tilt"] = None if tilt_study.forked else tilt_study.result()
    if not design.axisymmetric and hover["windows_rad_s"]:
        say("full-model linearisation of the non-axisymmetric base")
        from hovertop.dynamics import System
        from hovertop.linearize import full_equilibrium, linear_modes, numerical_spin_windows

        system = System(hover["source"], hover["top"])
        eq = full_equilibrium(system, [0.0, 0.0, hover["height"]])
        top_spin = 3.0 * hover["windows_rad_s"][0][1] / w0
        full = numerical_spin_windows(system, spin_max=top_spin, n_scan=90, equilibrium=eq)
        doc["full_model"] = {
            "spin_window_rpm": [
                [rad_per_s_to_rpm(w.lower * w0), rad_per_s_to_rpm(w.upper * w0)] for w in full
            ],
            "equilibrium_m": [s.to_si(Quantity.LENGTH, float(v)) for v in eq.position],
            "growth_rate_per_s_at_mode_spin": linear_modes(
                system, hover["middle_rad_s"] / w0, eq
            ).growth_rate
            * w0,
        }
    if design.profile_fit is not None:
        doc["profile"] = _profile_uncertainty(design, doc["hover_height_m"])
    if design.reference:
        doc["reference"] = dict(design.reference)
    say("air: spin-down and hover time")
    air_keys, spin_curve = _air_report(design, hover)
    doc.update(temperature_study.result())  # waits for the worker, if it is still at work
    if finite_study is not None:
        doc.update(finite_study.result())  # finite_magnet, and finite_size (summary)
    if launch_study is not None:
        doc.update(launch_study.result())
    if tilt_study is not None:
        doc["tilt"] = tilt_study.result()
    air_keys["air"]["window_model"] = "point dipole on the axis (spin_window_rpm)"
    full_model = doc.get("full_model")
    fm = doc.get("finite_magnet")
    if isinstance(full_model, dict) and not full_model.get("spin_window_rpm"):
        air_keys["air"]["note"] = (
            "the full model of this non-axisymmetric base finds no stable spin: the hover "
            "time of the on-axis window does not apply"
        )
    elif isinstance(fm, dict) and fm.get("spin_window_rad_s"):
        air_keys["air"]["note"] = (
            "the hover time uses the point dipole's window; the finite top magnet's window is "
            "finite_magnet.spin_window_rpm"
        )
    elif isinstance(fm, dict):
        air_keys["air"]["note"] = (
            "the finite top magnet (the real model) finds no stable spin as built: the hover "
            "time of the point dipole's window does not apply until that is fixed"
        )
    doc.update(air_keys)
    _translate_errors(doc)
    doc["verdict"], doc["headline"] = _verdict(doc)
    return DesignReport(
        name=design.name,
        base=design.base_description,
        top=top.name,
        doc=doc,
        figures={"hover": hover, "mass_window": mw, "scales": s, "spin_down": spin_curve},
    )


def _temperature_report(design: Design, hover: dict[str, Any]) -> dict[str, Any]:
    """The report's ``temperature`` (hover and windows at other temperatures) and
    ``temperature_margin_K`` (how far warmer and cooler the top still hovers, K) sections."""
    return {
        "temperature": _temperature(design, hover),
        "temperature_margin_K": {
            "warmer": temperature_margin(design, +1.0) if hover["windows_rad_s"] else None,
            "cooler": temperature_margin(design, -1.0) if hover["windows_rad_s"] else None,
        },
    }


def _tilt_report(hover: dict[str, Any], to_g: float) -> dict[str, Any]:
    """The design report's ``tilt`` section: the base tilt that closes the mass window at the
    window's middle spin (:func:`hovertop.linearize.closing_tilt_analysis`); masses in g,
    spins in rpm, tilts in degrees."""
    from hovertop.linearize import closing_tilt_analysis, default_search_region

    s: Scales = hover["scales"]
    w0 = s.factor(Quantity.FREQUENCY)
    spin_rpm = rad_per_s_to_rpm(hover["middle_rad_s"])
    try:
        region = default_search_region(
            hover["source"], hover["top"], fixed_inertia=True, height=hover["height"]
        )
        closing = closing_tilt_analysis(
            hover["source"],
            hover["top"],
            hover["middle_rad_s"] / w0,
            tilt_step=0.2,
            n_scan=16,
            fixed_inertia=True,
            region=region,
        )
    except (NoEquilibriumError, InvalidParameterError) as exc:
        return {"closing_tilt_deg": None, "spin_rpm": spin_rpm, "error": str(exc)}
    last = closing.last_open
    untilted = closing.untilted
    return {
        "closing_tilt_deg": closing.tilt_deg,
        "spin_rpm": spin_rpm,
        "status": closing.status,
        "edge_kinds": list(closing.edge_kinds),
        "closing_mass_g": None
        if last is None or closing.status != "closes"
        else 0.5 * (last.mass_min + last.mass_max) * to_g,
        "untilted_mass_windows_g": [
            [iv.mass_min * to_g, iv.mass_max * to_g] for iv in untilted.intervals
        ],
        "tilt_max_deg": closing.tilt_max,
        "note": "closing_tilt_deg is null when status is 'open' (still open at "
        "tilt_max_deg) or 'no_window' (no mass is stable at this spin on a level "
        "base); edge kinds: 'fold' = the tilted equilibrium is lost, 'spin' = "
        "linear stability is lost at this spin",
    }


def _launch_window(design: Design, hover: dict[str, Any], shape: FixedInertia) -> dict[str, Any]:
    """``launch_mass_window_g`` ([lo, hi] g or None) and ``launch`` (details): the masses a
    gentle launch from a rising plate delivers into a stable hover (issue 9)."""
    from hovertop.launch import (
        GENTLE_LAUNCH_M_S,
        REACTION_TIME_S,
        capture_criterion,
        launch_mass_window,
    )

    s: Scales = hover["scales"]
    to_g = grams_per_m0(s)
    speed = s.from_si(Quantity.SPEED, GENTLE_LAUNCH_M_S)  # in sqrt(g R)
    react = s.from_si(Quantity.TIME, REACTION_TIME_S)
    info: dict[str, Any] = {
        "plate_speed_m_s": GENTLE_LAUNCH_M_S,
        "reaction_time_s": REACTION_TIME_S,
    }
    if not design.axisymmetric:
        info["note"] = "not computed: the escape saddle is searched for axisymmetric bases only"
        return {"launch_mass_window_g": None, "launch": info}
    try:
        window = launch_mass_window(hover["source"], shape, speed, react)
    except HovertopError as exc:
        info["error"] = _plain(str(exc))
        return {"launch_mass_window_g": None, "launch": info}
    info.update(
        mass_tolerance_percent=window.tolerance_percent,
        h_min_m=s.to_si(Quantity.LENGTH, window.h_min),
        h_max_m=s.to_si(Quantity.LENGTH, window.h_max),
    )
    energy_mJ = s.to_si(Quantity.ENERGY, 1.0) * 1e3
    try:  # this top, at its own mass
        crit = capture_criterion(hover["source"], hover["top"], speed, hover["height"], react)
    except HovertopError as exc:
        info.update(captured=False, captured_reason=_plain(str(exc)))
    else:
        info.update(
            release_height_m=s.to_si(Quantity.LENGTH, crit.release_height),
            escape_barrier_mJ=crit.barrier * energy_mJ,
            carried_energy_mJ=crit.carried_energy * energy_mJ,
            captured=crit.captured,
        )
    info.update(
        note="a gentle launch: the plate raised slowly on the axis and stopped after the "
        "maker's reaction time; the top is captured when the energy carried from the release "
        "stays below the escape saddle of E_eff = m g z + mu |B| and, if the plate stopped "
        "above the hover point, the plate's kinetic energy below the well's depth "
        "(hovertop.launch)",
    )
    return {
        "launch_mass_window_g": [window.mass_min * to_g, window.mass_max * to_g],
        "launch": info,
    }


@dataclass(frozen=True)
class LaunchInputs:
    """What a capture study of a design needs, in the paper's units of ``scales``.

    ``source`` is the base (for the criterion), ``flight_source`` the same base as coaxial
    loops for the fast path (None unless every magnet is a coil), ``top`` the design's top,
    ``height`` its hover height (R) and ``mass_window`` the stable masses (m0).
    """

    source: Any
    flight_source: Any
    top: Top
    height: float
    scales: Scales
    mass_window: MassWindow
    spin_window: tuple[float, float] | None


def _base_members(design: Design) -> tuple[Any, ...]:
    return tuple(design.base.sources) if isinstance(design.base, Superposition) else (design.base,)


def has_coil_base(design: Design) -> bool:
    """Whether every magnet of the base is a coil (the fast path flies over it)."""
    return all(isinstance(m, CircularCoil) for m in _base_members(design))


def launch_inputs(design: Design) -> LaunchInputs:
    """The design's base and top in the paper's units, for :mod:`hovertop.launch`."""
    from hovertop.launch import CoaxialLoop, CoaxialLoops

    hover = hover_analysis(design, design.base, design.top)
    s: Scales = hover["scales"]
    members = _base_members(design)
    loops = None
    if has_coil_base(design):
        loops = CoaxialLoops(
            tuple(
                CoaxialLoop(
                    radius=s.from_si(Quantity.LENGTH, m.radius_m),
                    z0=s.from_si(Quantity.LENGTH, m.z_m),
                    center_field=s.from_si(Quantity.FIELD, m.center_field_T),
                )
                for m in members
            )
        )
    windows = hover["windows_rad_s"]
    return LaunchInputs(
        source=hover["source"],
        flight_source=loops,
        top=hover["top"],
        height=hover["height"],
        scales=s,
        mass_window=mass_window_near(
            hover["source"], FixedInertia(hover["top"]), hover["top"].mass
        ),
        spin_window=(
            (
                s.from_si(Quantity.FREQUENCY, windows[0][0]),
                s.from_si(Quantity.FREQUENCY, windows[0][1]),
            )
            if windows
            else None
        ),
    )


def below_trap_masked(branch: np.ndarray, windows: np.ndarray) -> np.ndarray:
    """``branch`` with NaN at heights below the first one that has a window: at the vertical
    stability limit itself (H'' = 0) Eq. (17)'s maximum degenerates (a spurious ~1e25).

    Parameters
    ----------
    branch : ndarray, shape (n,)
        A branch of the stability region over n heights, in the caller's spin unit.
    windows : ndarray, shape (n, ...)
        The windows at those heights (NaN where none), any unit.

    Returns
    -------
    ndarray, shape (n,)
        A copy, NaN below the first height with a window (``branch`` itself if none has).
    """
    has_window = np.any(np.isfinite(windows.reshape(len(branch), -1)), axis=1)
    if not has_window.any():
        return branch
    out = np.array(branch, dtype=float)
    out[: int(np.argmax(has_window))] = np.nan
    return out


def region_si(report: DesignReport, n: int = 600) -> dict[str, np.ndarray]:
    """Stability region in SI: heights (mm), masses (g), spin branches and windows (rpm)."""
    hover = report.figures["hover"]
    s: Scales = report.figures["scales"]
    source = hover["source"]
    h0 = hover["height"]
    shape = FixedInertia(hover["top"])
    lo, hi = 0.8 * h0, 1.2 * h0
    for w in height_windows(source, shape):  # the trap the top is in, and a margin above it
        if w.lower <= h0 <= w.upper * 1.05 or not hover["windows_rad_s"]:
            lo, hi = w.lower, w.upper + 0.1 * (w.upper - w.lower)
            break
    heights = np.linspace(lo, hi, n)
    reg = stability_region(source, shape, heights)
    rpm = rad_per_s_to_rpm(s.factor(Quantity.FREQUENCY))
    return {
        "height_mm": s.to_si(Quantity.LENGTH, heights) * 1e3,
        "mass_g": reg.masses * grams_per_m0(s),
        "windows_rpm": reg.windows * rpm,
        "min1_rpm": reg.branches.min1 * rpm,
        "min2_rpm": reg.branches.min2 * rpm,
        "max_rpm": below_trap_masked(reg.branches.max, reg.windows) * rpm,
    }


def mode_curves_si(report: DesignReport) -> dict[str, np.ndarray] | None:
    """Mode frequencies (Hz) against spin (rpm) at the hover height, from Eq. (17)."""
    from hovertop.stability import secular_coefficients, spin_of_frequency

    hover = report.figures["hover"]
    s: Scales = report.figures["scales"]
    t = hover["top"]
    c = secular_coefficients(t, hover["source"].axial_field(hover["height"]))
    # NaN between the two senses of rotation so that plots do not join them through omega = 0
    omega = np.concatenate(
        [-np.geomspace(5.0, 1e-3, 1000), [np.nan], np.geomspace(1e-3, 200.0, 4000)]
    )
    spin = spin_of_frequency(c, omega)
    return {
        "spin_rpm": spin * rad_per_s_to_rpm(s.factor(Quantity.FREQUENCY)),
        "frequency_Hz": s.to_si(Quantity.FREQUENCY, omega) / (2 * math.pi),
        "windows_rpm": np.array(report.doc["spin_window_rpm"], dtype=float).reshape(-1, 2),
        "height_mm": np.array(s.to_si(Quantity.LENGTH, hover["height"]) * 1e3),
    }
