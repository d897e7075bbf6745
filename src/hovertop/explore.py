"""`hovertop explore`: the theory in a browser, recomputed live as the sliders move.

A local Bokeh server app (bound to 127.0.0.1) with two views:

- the paper's (g = R = 1): hover height h (R), disk radius a (R) and spin Omega_s (sqrt(g/R))
  as sliders; the stability region against height (Fig. 4) and against mass (Fig. 5) with the
  cursor (h, Omega_s), the four mode frequencies against spin at h (Figs. 2-3) with the window
  shaded, and a readout of the window's edges and the labelled frequencies at the cursor;
- a design file's, in SI units (``hovertop explore DESIGN.toml``): base size and
  magnetisation, ballast (grams, in steps of the file's washer), room temperature and spin
  (rpm) as sliders; hover height (mm), spin window (rpm), mass window (g) and the same three
  plots, with the top marked on each. Where :mod:`hovertop.air` is installed the report's
  hover time is shown too (computed in the background).

Every number comes from hovertop's vectorised on-axis kernels (:func:`stability_region`,
:func:`spin_windows`, :func:`mode_frequencies`, Eq. 17's :func:`spin_of_frequency`): nothing
is computed in JavaScript. A slider move recomputes in a few milliseconds (the readout says
how long); the slower exact edges (critical heights, the mass window refined by bisection, a
design's full report) and the "fly" button's flight run in a background thread, with a busy
note, and never block the page. A flight runs on the fast path
(:func:`hovertop.simulate.simulate`, ``method="fast"``) over the base itself (every
axisymmetric base; a plate is flown over the current loop with its B, B', B'' at the hover,
and the flight's note says so) and is shown as the offline 3-D animation of
:mod:`hovertop.animation`, served by the same server.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import shutil
import signal
import socket
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from functools import lru_cache, partial
from pathlib import Path
from typing import Any

import numpy as np

from hovertop._validation import FloatArray, require_in_range
from hovertop.design import Design, load_design
from hovertop.equilibrium import equilibrium_mass, heights_of, lift
from hovertop.errors import HovertopError, InvalidParameterError
from hovertop.fields.base import AxisymmetricSource
from hovertop.fields.loop import CurrentLoop
from hovertop.paper import FIG2_HEIGHT, PAPER_TOP_RADIUS
from hovertop.region import (
    FixedInertia,
    critical_heights,
    height_windows,
    mass_window,
    stability_region,
)
from hovertop.scan import grid_roots, runs
from hovertop.stability import (
    mode_frequencies,
    secular_coefficients,
    spin_of_frequency,
    spin_windows,
)
from hovertop.top import Top
from hovertop.units import Quantity, Scales, rad_per_s_to_rpm

__all__ = [
    "DesignKnobs",
    "DesignView",
    "PaperView",
    "design_view",
    "paper_view",
    "serve",
    "tuned_design",
]

#: Slider ranges of the paper's view: heights (R), disk radius (R), spin (sqrt(g/R)).
HEIGHT_RANGE = (0.5005, 0.68)
RADIUS_RANGE = (0.05, 0.5)
SPIN_RANGE = (0.0, 40.0)
#: Default spin of the paper's view: inside the Fig. 2 window (7.1 < Omega_s < 19.3).
DEFAULT_SPIN = 12.0
#: Heights of the region plots (Figs. 4-5): the loop's h_min = R/2 to 0.68 R.
_REGION_HEIGHTS = np.linspace(0.5 + 1e-6, 0.68, 700)
#: The omega axis is drawn as asinh(omega / width): linear near 0, logarithmic beyond (the
#: same scale as hovertop.plots' Figs. 2-3).
_OMEGA_WIDTH = 0.5
_OMEGA_TICKS = (-2.0, -1.0, -0.5, 0.0, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0)
#: Frequencies drawn for the curves of Figs. 2-3 (sqrt(g/R)): both senses of rotation.
_OMEGA_GRID = np.concatenate(
    [-np.geomspace(3.0, 1e-6, 800), [np.nan], np.geomspace(1e-6, 80.0, 2400)]
)
#: Flights of the "fly" button: length, sampling (sqrt(R/g)), lateral kick (R), frames.
FLIGHT_T_END = 100.0
FLIGHT_SAMPLE_DT = 0.1
FLIGHT_KICK = 0.01
FLIGHT_FRAMES = 150
FLIGHT_MAGNIFY = 10.0


# --------------------------------------------------------------------------------------------
# The numbers behind the paper's view (no Bokeh here)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PaperView:
    """Everything the paper's view draws for one (h, a, Omega_s), units g = R = 1.

    Attributes
    ----------
    height, radius, spin : float
        The cursor: h (R), disk radius a (R), Omega_s (sqrt(g/R)).
    mass : float
        Mass that hovers at h (Eq. 8), m0.
    windows : tuple of (lower, upper)
        Stable spins at h (Eqs. 16-17), sqrt(g/R).
    frequencies : ndarray, complex
        The four mode frequencies at the cursor, sqrt(g/R); ``labels`` names each.
    curve_spin, curve_omega : ndarray
        Eq. (17): the spin at which omega is a mode frequency (Figs. 2-3).
    region : dict of ndarray
        heights (R), masses (m0), windows (n, 2, 2) and branches min1, min2, max (sqrt(g/R))
        of Figs. 4-5 for this disk radius.
    grid_mass_window : (float, float) or None
        Smallest and largest mass with a window on the region's height grid, m0 (the exact
        edges come from :func:`paper_exact`).
    seconds : float
        Time this took, s.
    """

    height: float
    radius: float
    spin: float
    mass: float
    windows: tuple[tuple[float, float], ...]
    frequencies: Any
    labels: tuple[str, ...]
    stable: bool
    curve_spin: FloatArray
    curve_omega: FloatArray
    region: dict[str, FloatArray]
    grid_mass_window: tuple[float, float] | None
    seconds: float


def _disk(height: float, radius: float, loop: CurrentLoop) -> Top:
    return Top.disk(mass=equilibrium_mass(loop, height), radius=radius)


@lru_cache(maxsize=128)
def _paper_region(radius: float) -> dict[str, FloatArray]:
    """Figs. 4-5 for a disk of ``radius`` (R): the vectorised window kernel at 700 heights."""
    reg = stability_region(CurrentLoop(), Top.disk(mass=1.0, radius=radius), _REGION_HEIGHTS)
    return {
        "heights": reg.heights,
        "masses": reg.masses,
        "windows": reg.windows,
        "min1": reg.branches.min1,
        "min2": reg.branches.min2,
        "max": reg.branches.max,
    }


def _grid_mass_window(masses: FloatArray, windows: FloatArray) -> tuple[float, float] | None:
    stable = ~np.isnan(windows[:, 0, 0])
    if not np.any(stable):
        return None
    return float(np.min(masses[stable])), float(np.max(masses[stable]))


def paper_view(
    height: float, radius: float = PAPER_TOP_RADIUS, spin: float = DEFAULT_SPIN
) -> PaperView:
    """The paper's view at hover height ``height`` (R), disk radius ``radius`` (R) and spin
    ``spin`` (sqrt(g/R)); see :class:`PaperView`.

    Raises
    ------
    InvalidParameterError
        For a parameter outside the sliders' ranges (:data:`HEIGHT_RANGE` ...).
    """
    start = time.perf_counter()
    h = require_in_range("height", height, *HEIGHT_RANGE, "R")
    a = require_in_range("radius", radius, *RADIUS_RANGE, "R")
    w = require_in_range("spin", spin, *SPIN_RANGE, "sqrt(g/R)")
    loop = CurrentLoop()
    top = _disk(h, a, loop)
    field = loop.axial_field(h)
    windows = tuple((win.lower, win.upper) for win in spin_windows(top, field))
    modes = mode_frequencies(top, field, w)
    curve_spin = spin_of_frequency(secular_coefficients(top, field), _OMEGA_GRID)  # Eq. (17)
    region = _paper_region(a)
    return PaperView(
        height=h,
        radius=a,
        spin=w,
        mass=top.mass,
        windows=windows,
        frequencies=modes.frequencies,
        labels=modes.labels,
        stable=modes.stable,
        curve_spin=curve_spin,
        curve_omega=_OMEGA_GRID,
        region=region,
        grid_mass_window=_grid_mass_window(region["masses"], region["windows"]),
        seconds=time.perf_counter() - start,
    )


@lru_cache(maxsize=32)
def paper_exact(radius: float) -> dict[str, float | None]:
    """Critical heights (R) and the exact mass window (m0) of a disk of ``radius`` (R): the
    bisections of :mod:`hovertop.region` (a few tenths of a second: run in the background)."""
    loop = CurrentLoop()
    shape = Top.disk(mass=1.0, radius=radius)
    crit = critical_heights(loop, shape)
    out: dict[str, float | None] = {
        "h_min": crit.h_min,
        "h_c1": crit.h_c1,
        "h_c2": crit.h_c2,
        "h_c3": crit.h_c3,
        "mass_min": None,
        "mass_max": None,
    }
    with contextlib.suppress(HovertopError):
        mw = mass_window(loop, shape)
        out["mass_min"], out["mass_max"] = mw.lower, mw.upper
    return out


# --------------------------------------------------------------------------------------------
# The numbers behind a design's view (SI)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class DesignKnobs:
    """The design view's sliders.

    Attributes
    ----------
    size_factor : float
        Every length of the base multiplied by this (a magnet's field keeps its shape; a coil's
        weakens as 1/size at a fixed current).
    magnetisation_factor : float
        Every magnetisation (or current) of the base multiplied by this.
    ballast_g : float
        Mass added on the axis at the top's centre of mass (negative: removed), g.
    temperature_K : float
        Room temperature minus today's, K: the base's and the top's magnetisations scale by
        1 + coefficient x temperature_K (the file's coefficients).
    """

    size_factor: float = 1.0
    magnetisation_factor: float = 1.0
    ballast_g: float = 0.0
    temperature_K: float = 0.0


def _resized(base: Any, factor: float) -> Any:
    """``base`` with every length (a dataclass field ending in ``_m``) multiplied by ``factor``."""
    from hovertop.fields.composite import Superposition

    if factor == 1.0:
        return base
    if isinstance(base, Superposition):
        return Superposition(tuple(_resized(b, factor) for b in base.sources))
    if not dataclasses.is_dataclass(base) or hasattr(base, "coefficients"):
        raise InvalidParameterError(
            f"the base size cannot be changed for a {type(base).__name__} (a measured field); "
            "keep size_factor = 1."
        )
    changes = {
        f.name: getattr(base, f.name) * factor
        for f in dataclasses.fields(base)
        if f.name.endswith("_m") and isinstance(getattr(base, f.name), float | int)
    }
    return dataclasses.replace(base, **changes)  # type: ignore[type-var]


def _scaled_field(base: Any, factor: float) -> Any:
    from hovertop.design import scaled_base

    return base if factor == 1.0 else scaled_base(base, factor)


def tuned_design(design: Design, knobs: DesignKnobs) -> Design:
    """``design`` with the knobs applied (SI; see :class:`DesignKnobs`).

    Raises
    ------
    InvalidParameterError
        If a factor is not positive, the ballast leaves no mass, or the temperature makes a
        magnetisation vanish.
    """
    size = require_in_range("size_factor", knobs.size_factor, 0.2, 5.0, "1")
    mag = require_in_range("magnetisation_factor", knobs.magnetisation_factor, 0.05, 20.0, "1")
    kelvin = require_in_range("temperature_K", knobs.temperature_K, -200.0, 200.0, "K")
    factor_b = mag * (1.0 + design.base_coefficient_per_K * kelvin)
    factor_t = 1.0 + design.top_coefficient_per_K * kelvin
    if factor_b <= 0.0 or factor_t <= 0.0:
        raise InvalidParameterError(
            f"temperature_K {kelvin:g} K makes a magnetisation vanish (coefficients "
            f"{design.base_coefficient_per_K:g} and {design.top_coefficient_per_K:g} per K)."
        )
    base = _scaled_field(_resized(design.base, size), factor_b)
    top = design.top
    if knobs.ballast_g:
        top = top.with_extra_mass(knobs.ballast_g * 1e-3)
    top = dataclasses.replace(top, moment_Am2=top.moment_Am2 * factor_t)
    return dataclasses.replace(design, base=base, top=top)


@dataclass(frozen=True)
class DesignView:
    """Everything the design view draws, in SI units.

    Attributes
    ----------
    hover_height_mm : float
        Height of the hover above the base's top face, mm.
    spin_windows_rpm : tuple of (lower, upper)
        Stable spins at the hover, rpm.
    top_mass_g : float
        The top's mass with the ballast, g.
    grid_mass_window_g : (float, float) or None
        Masses (g) with a window on the region's height grid (:func:`design_exact` refines).
    region : dict of ndarray
        height_mm, mass_g, windows_rpm (n, 2, 2), min1_rpm, min2_rpm, max_rpm.
    curve_rpm, curve_Hz : ndarray
        Eq. (17) at the hover height: mode frequency (Hz) against spin (rpm).
    frequency_scale_Hz : float
        Hz per sqrt(g/R) of this design (the omega axis' linear width is 0.5 of it).
    seconds : float
        Time this took, s.
    """

    hover_height_mm: float
    spin_windows_rpm: tuple[tuple[float, float], ...]
    top_mass_g: float
    grid_mass_window_g: tuple[float, float] | None
    region: dict[str, FloatArray]
    curve_rpm: FloatArray
    curve_Hz: FloatArray
    frequency_scale_Hz: float
    hover: dict[str, Any]
    seconds: float

    def modes_at(self, spin_rpm: float) -> tuple[list[complex], tuple[str, ...], bool]:
        """Mode frequencies (Hz, complex) and labels at ``spin_rpm`` (rpm), and stability."""
        s: Scales = self.hover["scales"]
        w0 = s.factor(Quantity.FREQUENCY)
        spin = spin_rpm / rad_per_s_to_rpm(w0)
        m = mode_frequencies(
            self.hover["top"], self.hover["source"].axial_field(self.hover["height"]), spin
        )
        return [complex(f) * w0 / (2 * math.pi) for f in m.frequencies], m.labels, m.stable


def _trap_heights(source: AxisymmetricSource, shape: FixedInertia, h0: float) -> FloatArray:
    """Heights (R) around the stable run of the region that holds (or is nearest) ``h0``."""
    lo, hi = heights_of(source)  # a measured profile has its own range
    grid = np.linspace(max(0.4 * h0, lo), min(2.0 * h0, hi), 1200)
    stable = stability_region(source, shape, grid).stable
    if not np.any(stable):
        return np.linspace(max(0.8 * h0, lo), min(1.2 * h0, hi), 500)
    run = min(runs(stable), key=lambda r: min(abs(grid[r[0]] - h0), abs(grid[r[1]] - h0)))
    a, b = grid[max(run[0] - 1, 0)], grid[min(run[1] + 1, grid.size - 1)]
    margin = 0.1 * (b - a)
    return np.linspace(max(a - margin, lo), min(b + margin, hi), 500)


#: Grid of the force-balance scan (as hovertop.equilibrium's) and the root tolerance, R.
_HOVER_SCAN_POINTS = 4001
_HOVER_XTOL = 1e-14


def _hover_roots(source: Any, mass: float, moment: float) -> FloatArray:
    """Heights (R) where mu H'(h) = m g (Eq. 8), all refined at once
    (:func:`hovertop.equilibrium.refine_brackets`, vectorised Illinois).

    The scan and refinement of :func:`hovertop.equilibrium.equilibrium_heights` (4001
    heights over the source's range, one root per sign change, kinks of |H| dropped, every
    bracket refined together, one vectorised lift per step), without its error messages:
    an empty array where nothing balances.
    """
    lo, hi = heights_of(source)
    grid = np.linspace(lo, hi, _HOVER_SCAN_POINTS)
    r = lift(source, grid, moment) - mass
    field = np.sign(source.axial_derivatives(grid, 0)[0])
    # a sign change of the lift where the field itself changes sign is a kink of |H|, not a
    # balance (equilibrium_heights drops those after refining them)
    roots = grid_roots(
        lambda h: lift(source, h, moment) - mass,
        grid,
        values=r,
        xtol=_HOVER_XTOL,
        cells=lambda i: i[field[i] == field[i + 1]],
        vectorised=True,
    )
    if roots.size:  # a sign change at a kink of |H| (the field passing zero) is no balance
        keep = np.abs(lift(source, roots, moment) - mass) <= 1e-9 * max(1.0, mass)
        roots = roots[keep]
    return roots


def _quick_hover(design: Design) -> dict[str, Any]:
    """The hover of :func:`hovertop.design.hover_analysis` (height, windows, scales, source,
    top), found with :func:`_hover_roots`; where the top does not hover, ``hover_analysis``
    itself is called for its explanation (it raises)."""
    from hovertop.design import design_scales, dimensionless_top, hover_analysis

    s = design_scales(design)
    source = design.base.in_paper_units(s)
    t = dimensionless_top(design.top, s)
    roots = _hover_roots(source, t.mass, t.moment)
    if roots.size:
        H, _, d2H = source.axial_derivatives(roots, 2)
        stable = roots[np.sign(H) * d2H > 0]  # d2|H|/dz2 > 0: vertically stable (Eq. 11)
    else:
        stable = roots
    if not stable.size:
        return hover_analysis(design, design.base, design.top)  # raises with the reason and remedy
    h = float(stable[0])  # the lowest stable height with a spin window, else the lowest
    for candidate in stable:
        if spin_windows(t, source.axial_field(float(candidate))):
            h = float(candidate)
            break
    w0 = s.factor(Quantity.FREQUENCY)
    windows = spin_windows(t, source.axial_field(h))
    return {
        "scales": s,
        "source": source,
        "top": t,
        "height": h,
        "windows_rad_s": [(w.lower * w0, w.upper * w0) for w in windows],
    }


def design_view(design: Design, knobs: DesignKnobs | None = None) -> DesignView:
    """The design view for ``design`` with ``knobs`` (SI); see :class:`DesignView`.

    Raises
    ------
    HovertopError
        Where the tuned top does not hover (the message says why and what to change).
    """
    from hovertop.design import below_trap_masked

    start = time.perf_counter()
    tuned = tuned_design(design, knobs or DesignKnobs())
    hover = _quick_hover(tuned)
    s: Scales = hover["scales"]
    source, t, h0 = hover["source"], hover["top"], hover["height"]
    shape = FixedInertia(t)
    heights = _trap_heights(source, shape, h0)
    reg = stability_region(source, shape, heights)
    rpm = rad_per_s_to_rpm(s.factor(Quantity.FREQUENCY))
    to_g = s.to_si(Quantity.MASS, 1.0) * 1e3
    region = {
        "height_mm": s.to_si(Quantity.LENGTH, heights) * 1e3,
        "mass_g": reg.masses * to_g,
        "windows_rpm": reg.windows * rpm,
        "min1_rpm": reg.branches.min1 * rpm,
        "min2_rpm": reg.branches.min2 * rpm,
        "max_rpm": below_trap_masked(reg.branches.max, reg.windows) * rpm,
    }
    grid = _grid_mass_window(reg.masses, reg.windows)
    curve = spin_of_frequency(secular_coefficients(t, source.axial_field(h0)), _OMEGA_GRID)
    return DesignView(
        hover_height_mm=s.to_si(Quantity.LENGTH, h0) * 1e3,
        spin_windows_rpm=tuple(
            (rad_per_s_to_rpm(lo), rad_per_s_to_rpm(hi)) for lo, hi in hover["windows_rad_s"]
        ),
        top_mass_g=tuned.top.mass_kg * 1e3,
        grid_mass_window_g=None if grid is None else (grid[0] * to_g, grid[1] * to_g),
        region=region,
        curve_rpm=curve * rpm,
        curve_Hz=s.to_si(Quantity.FREQUENCY, _OMEGA_GRID) / (2 * math.pi),
        frequency_scale_Hz=s.factor(Quantity.FREQUENCY) / (2 * math.pi),
        hover=hover,
        seconds=time.perf_counter() - start,
    )


def design_exact(view: DesignView) -> dict[str, Any]:
    """The exact mass window (g) of the trap the top is in (bisection; in the background)."""
    hover = view.hover
    s: Scales = hover["scales"]
    source, t = hover["source"], hover["top"]
    to_g = s.to_si(Quantity.MASS, 1.0) * 1e3
    best: tuple[float, float] | None = None
    distance = math.inf
    for w in height_windows(source, FixedInertia(t)):
        masses = lift(source, np.linspace(w.lower, w.upper, 2001), t.moment)
        lo, hi = float(masses.min()), float(masses.max())
        d = 0.0 if lo <= t.mass <= hi else min(abs(t.mass - lo), abs(t.mass - hi))
        if d < distance:
            best, distance = (lo * to_g, hi * to_g), d
    return {"mass_window_g": best}


def design_hover_time(design: Design) -> float | None:
    """The report's ``hover_time_s`` (s) where :mod:`hovertop.air` exists, else None."""
    import importlib.util

    if importlib.util.find_spec("hovertop.air") is None:
        return None
    from hovertop.design import analyse

    doc = analyse(dataclasses.replace(design, tilt=False)).doc
    value = doc.get("hover_time_s")
    return float(value) if isinstance(value, int | float) else None


# --------------------------------------------------------------------------------------------
# Flights (the "fly" button)
# --------------------------------------------------------------------------------------------


def _equivalent_loop(source: Any, height: float) -> tuple[CurrentLoop, float]:
    """The current loop (paper units) with the same H, H', H'' as ``source`` at ``height``,
    and the height above it (R): the stand-in for a base the fast path cannot take."""
    from hovertop.design import equivalent_loop

    if isinstance(source, CurrentLoop) and source.z0 == 0.0:
        return source, height
    f = source.axial_field(height)
    # the match is unit-free (ratios H'/H and H''/H): given H0 and R it returns the radius in
    # R and the centre field in H0, whatever its SI names say
    coil, h = equivalent_loop(f.H, f.dH, f.d2H)
    return CurrentLoop(radius=coil.radius_m, center_field=coil.center_field_T), h


def fly(
    source: Any, top: Top, height: float, spin: float, tilt_deg: float = 0.0
) -> tuple[Any, float, str]:
    """A fast-path flight from the hover at ``height`` (R) kicked by FLIGHT_KICK (R).

    The flight is over ``source`` itself wherever the fast path takes it (every axisymmetric
    base: :func:`hovertop.compiled_fields.is_compilable`); any other base is flown over the
    current loop with its H, H', H'' at ``height``, and the note says so.

    Returns the trajectory, the radius of the ring that stands for the base in the picture
    (R: a loop's own radius, else 1, the base's size in a design's units) and the note.
    """
    from hovertop.compiled_fields import is_compilable
    from hovertop.dynamics import FlightLimits, System, initial_state
    from hovertop.linearize import full_equilibrium
    from hovertop.simulate import simulate

    if is_compilable(source):
        base, h, note = source, height, ""
        ring = source.radius if isinstance(source, CurrentLoop) else 1.0
    else:
        base, h = _equivalent_loop(source, height)
        note = " (above the current loop with the base's B, B', B'' at the hover height)"
        ring = base.radius
    system = System(base, top, tilt_deg)
    eq = full_equilibrium(system, None if tilt_deg else [0.0, 0.0, h])
    y0 = initial_state(
        top, eq.position + np.array([FLIGHT_KICK, 0.0, 0.0]), axis=eq.axis, spin=spin
    )
    traj = simulate(
        system,
        y0,
        FLIGHT_T_END,
        method="fast",
        limits=FlightLimits(up=1.0 if eq.axis[2] >= 0 else -1.0),
        sample_dt=FLIGHT_SAMPLE_DT,
    )
    return traj, ring, note


# --------------------------------------------------------------------------------------------
# The Bokeh app
# --------------------------------------------------------------------------------------------


def _asinh(omega: Any, width: float = _OMEGA_WIDTH) -> Any:
    return np.arcsinh(np.asarray(omega, dtype=float) / width)


def _omega_axis(fig: Any, width: float, ticks: tuple[float, ...]) -> None:
    """Ticks of an asinh(omega/width) axis written as omega (a formatter, not physics)."""
    from bokeh.models.formatters import CustomJSTickFormatter
    from bokeh.models.tickers import FixedTicker

    fig.yaxis.ticker = FixedTicker(ticks=[float(_asinh(v, width)) for v in ticks])
    fig.yaxis.formatter = CustomJSTickFormatter(
        args={"w": width}, code="return Number((w * Math.sinh(tick)).toPrecision(2)).toString();"
    )


def _band(region: dict[str, FloatArray], x: str, windows: str, k: int) -> dict[str, Any]:
    lo, hi = region[windows][:, k, 0], region[windows][:, k, 1]
    hi = np.where(np.isinf(hi), np.nan, hi)
    return {"x": region[x], "lo": lo, "hi": hi}


def _fmt(value: float | None, digits: int = 6) -> str:
    if value is None or not math.isfinite(value):
        return "–"
    return f"{value:.{digits}g}"


def _mode_rows(freqs: Any, labels: tuple[str, ...], unit: str) -> str:
    rows = []
    for f, lab in zip(freqs, labels, strict=True):
        z = complex(f)
        value = f"{z.real:+.5g}" + (f" ± {abs(z.imag):.3g} i" if z.imag else "")
        rows.append(f"<li>{lab}: {value} {unit}</li>")
    return "<ul style='margin:2px 0 2px 16px;padding:0'>" + "".join(rows) + "</ul>"


class _Session:
    """One browser tab: its widgets, data sources and background work."""

    def __init__(
        self, doc: Any, design: Design | None, flights: Path, pool: ThreadPoolExecutor
    ) -> None:
        self.doc = doc
        self.design = design
        self.flights = flights
        self.pool = pool
        self.generation = {"paper": 0, "design": 0}
        self.flight_count = 0

    # --- shared ---------------------------------------------------------------------------

    def later(self, fn: Callable[..., None], *args: Any) -> None:
        """Run ``fn(*args)`` on the document's thread (safe from a worker thread)."""
        self.doc.add_next_tick_callback(partial(fn, *args))

    def background(self, work: Callable[[], Any], done: Callable[[Any, str | None], None]) -> None:
        def run() -> None:
            try:
                result, error = work(), None
            except Exception as exc:  # shown on the page; the server keeps running
                result, error = None, str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            with contextlib.suppress(Exception):
                self.later(done, result, error)

        self.pool.submit(run)

    def flight_panel(self, title: str) -> tuple[Any, Any, Any]:
        from bokeh.models.widgets import Button, Div

        button = Button(label="fly", button_type="success", name=f"fly-{title}", width=120)
        status = Div(
            text="press fly for a flight on the fast path "
            "(the first one compiles it: up to a minute)",
            name=f"fly-status-{title}",
            css_classes=["fly-status"],
            width=600,
        )
        frame = Div(text="", name=f"flight-{title}", css_classes=["flight"], width=1150, height=20)
        return button, status, frame

    def show_flight(
        self, button: Any, status: Any, frame: Any, result: Any, error: str | None
    ) -> None:
        button.disabled = False
        button.label = "fly"
        if error is not None:
            status.text = (
                f"<span class='fly-error' style='color:#b00'>flight failed: {error}</span>"
            )
            return
        name, summary = result
        status.text = f"<span class='fly-done' data-file='{name}'>{summary}</span>"
        frame.height = 660
        frame.text = (
            f"<iframe class='flight-frame' src='/flights/{name}' width='1140' height='650' "
            "style='border:1px solid #ccc'></iframe>"
        )

    def start_flight(self, button: Any, status: Any) -> None:
        button.disabled = True
        button.label = "flying…"
        status.text = (
            "<span class='fly-busy'>flying on the fast path in the background "
            "(the page stays live)…</span>"
        )

    def write_flight(self, traj: Any, view_args: dict[str, Any], prefix: str) -> str:
        from hovertop.animation import flight_view, write_animation

        self.flight_count += 1
        name = f"{prefix}-{id(self):x}-{self.flight_count}.html"
        view = flight_view(traj, **view_args)
        write_animation(view, self.flights / name, frames=FLIGHT_FRAMES, magnify=FLIGHT_MAGNIFY)
        return name

    # --- the paper's view -----------------------------------------------------------------

    def paper_tab(self) -> Any:
        from bokeh.layouts import column, row
        from bokeh.models.annotations import BoxAnnotation, LabelSet, Span
        from bokeh.models.layouts import TabPanel
        from bokeh.models.ranges import Range1d
        from bokeh.models.sources import ColumnDataSource
        from bokeh.models.widgets import Div, Slider
        from bokeh.plotting import figure

        h_slider = Slider(
            title="hover height h (R)",
            start=HEIGHT_RANGE[0],
            end=HEIGHT_RANGE[1],
            value=FIG2_HEIGHT,
            step=0.0005,
            format="0.0000",
            name="height",
            width=330,
        )
        a_slider = Slider(
            title="disk radius a (R)",
            start=RADIUS_RANGE[0],
            end=RADIUS_RANGE[1],
            value=PAPER_TOP_RADIUS,
            step=0.005,
            format="0.000",
            name="radius",
            width=330,
        )
        w_slider = Slider(
            title="spin Ω_s (sqrt(g/R))",
            start=SPIN_RANGE[0],
            end=SPIN_RANGE[1],
            value=DEFAULT_SPIN,
            step=0.05,
            format="0.00",
            name="spin",
            width=330,
        )
        tilt_slider = Slider(
            title="base tilt for the flight (deg)",
            start=0.0,
            end=1.0,
            value=0.0,
            step=0.05,
            name="tilt",
            width=330,
        )
        readout = Div(text="", name="readout", css_classes=["readout"], width=520)
        exact = Div(text="", name="exact", css_classes=["exact"], width=520)
        src_band = [ColumnDataSource({"x": [], "lo": [], "hi": []}) for _ in range(2)]
        src_mband = [ColumnDataSource({"x": [], "lo": [], "hi": []}) for _ in range(2)]
        src_branch = ColumnDataSource({"h": [], "m": [], "min1": [], "min2": [], "max": []})
        src_cursor = ColumnDataSource({"h": [], "m": [], "spin": []})
        src_curve = ColumnDataSource({"spin": [], "y": []})
        src_modes = ColumnDataSource({"spin": [], "y": [], "label": []})
        tools = "pan,wheel_zoom,box_zoom,reset,save"

        fig4 = figure(
            title="Stability region against height (Fig. 4)",
            width=380,
            height=330,
            x_axis_label="hover height h (R)",
            y_axis_label="spin Ω_s (sqrt(g/R))",
            y_range=Range1d(start=0, end=40),
            tools=tools,
            name="fig4",
        )
        fig5 = figure(
            title="Stability region against mass (Fig. 5)",
            width=380,
            height=330,
            x_axis_label="mass m (m0)",
            y_axis_label="spin Ω_s (sqrt(g/R))",
            y_range=Range1d(start=0, end=40),
            tools=tools,
            name="fig5",
        )
        for fig, x, bands in ((fig4, "h", src_band), (fig5, "m", src_mband)):
            for band in bands:
                fig.varea(x="x", y1="lo", y2="hi", source=band, color="green", alpha=0.25)
            for key, color in (("min1", "#1f77b4"), ("min2", "#ff7f0e"), ("max", "#d62728")):
                fig.line(
                    x=x,
                    y=key,
                    source=src_branch,
                    color=color,
                    line_width=2,
                    legend_label=f"Ω_{key}",
                )
            fig.scatter(
                x=x,
                y="spin",
                source=src_cursor,
                size=14,
                marker="star",
                color="black",
                legend_label="your top",
            )
            fig.legend.label_text_font_size = "8pt"
            fig.legend.location = "top_left"
        mass_lo = Span(location=0, dimension="height", line_dash="dashed", line_color="gray")
        mass_hi = Span(location=0, dimension="height", line_dash="dashed", line_color="gray")
        fig5.add_layout(mass_lo)
        fig5.add_layout(mass_hi)

        fig2 = figure(
            title="Mode frequencies against spin (Figs. 2-3)",
            width=420,
            height=330,
            x_axis_label="spin Ω_s (sqrt(g/R))",
            y_axis_label="mode frequency ω (sqrt(g/R))",
            x_range=Range1d(start=0, end=30),
            y_range=Range1d(start=float(_asinh(-3.0)), end=float(_asinh(80.0))),
            tools=tools,
            name="fig2",
        )
        _omega_axis(fig2, _OMEGA_WIDTH, _OMEGA_TICKS)
        boxes = [
            BoxAnnotation(left=0, right=0, fill_color="green", fill_alpha=0.15) for _ in range(2)
        ]
        for box in boxes:
            fig2.add_layout(box)
        fig2.line(x="spin", y="y", source=src_curve, color="black", line_width=1.5)
        spin_line = Span(
            location=DEFAULT_SPIN, dimension="height", line_color="black", line_dash="dotted"
        )
        fig2.add_layout(spin_line)
        fig2.scatter(x="spin", y="y", source=src_modes, size=9, color="#d62728")
        fig2.add_layout(
            LabelSet(
                x="spin",
                y="y",
                text="label",
                source=src_modes,
                x_offset=6,
                y_offset=-6,
                text_font_size="8pt",
            )
        )

        drawn: dict[str, Any] = {}

        def redraw(attr: str, old: Any, new: Any) -> None:
            start = time.perf_counter()
            try:
                v = paper_view(h_slider.value, a_slider.value, w_slider.value)
            except HovertopError as exc:
                readout.text = f"<span class='readout-error' style='color:#b00'>{exc}</span>"
                return
            reg = v.region
            if drawn.get("radius") != v.radius:  # Figs. 4-5 depend on the radius only
                drawn["radius"] = v.radius
                for k in range(2):
                    src_band[k].data = _band(reg, "heights", "windows", k)
                    src_mband[k].data = _band(reg, "masses", "windows", k)
                src_branch.data = {
                    "h": reg["heights"],
                    "m": reg["masses"],
                    "min1": reg["min1"],
                    "min2": reg["min2"],
                    "max": reg["max"],
                }
            src_cursor.data = {"h": [v.height], "m": [v.mass], "spin": [v.spin]}
            if drawn.get("curve") != (v.height, v.radius):  # Eq. (17) at h: not the spin
                drawn["curve"] = (v.height, v.radius)
                src_curve.data = {"spin": v.curve_spin, "y": _asinh(v.curve_omega)}
            real = [complex(f) for f in v.frequencies if complex(f).imag == 0.0]
            labs = [
                lab
                for f, lab in zip(v.frequencies, v.labels, strict=True)
                if complex(f).imag == 0.0
            ]
            src_modes.data = {
                "spin": [v.spin] * len(real),
                "y": [float(_asinh(z.real)) for z in real],
                "label": labs,
            }
            for k, box in enumerate(boxes):
                lo, hi = v.windows[k] if k < len(v.windows) else (0.0, 0.0)
                box.left, box.right = lo, min(hi, 1e3)
            spin_line.location = v.spin
            if v.windows:
                lo, hi = v.windows[0]
                edges = " and ".join(
                    f"{_fmt(a, 6)} &lt; Ω_s &lt; {_fmt(b, 6)}" for a, b in v.windows
                )
                window = (
                    f"<span class='window-edges' data-height='{v.height!r}' data-lower='{lo!r}' "
                    f"data-upper='{hi!r}'>{edges}</span> sqrt(g/R)"
                )
            else:
                window = (
                    f"<span class='window-edges' data-height='{v.height!r}' data-lower='nan' "
                    "data-upper='nan'>no stable spin</span>"
                )
            inside = "stable" if v.stable else "unstable"
            grid = v.grid_mass_window
            readout.text = (
                f"<b>h = {v.height:.4f} R, a = {v.radius:.3f} R</b> (mass {v.mass:.5g} m0, Eq. 8)"
                f"<br>spin window: {window}"
                f"<br>at Ω_s = {v.spin:.2f} sqrt(g/R) the top is <b class='verdict'>{inside}</b>; "
                f"modes (sqrt(g/R)):{_mode_rows(v.frequencies, v.labels, '')}"
                f"mass window on the height grid: {_fmt(grid[0] if grid else None, 5)} to "
                f"{_fmt(grid[1] if grid else None, 5)} m0"
                f"<br><span class='latency' data-ms='{1e3 * (time.perf_counter() - start):.3f}'>"
                f"recomputed in {1e3 * (time.perf_counter() - start):.1f} ms</span>"
            )

        def exact_done(gen: int, result: Any, error: str | None) -> None:
            if gen != self.generation["paper"]:
                return
            if error is not None:
                exact.text = f"<span style='color:#b00'>exact edges failed: {error}</span>"
                return
            mass_lo.location = result["mass_min"] or 0.0
            mass_hi.location = result["mass_max"] or 0.0
            exact.text = (
                "<span class='exact-done'>exact (bisection): h_min "
                f"{_fmt(result['h_min'])}, h_c1 {_fmt(result['h_c1'])}, "
                f"h_c2 {_fmt(result['h_c2'])}, "
                f"h_c3 {_fmt(result['h_c3'])} R; mass window <span class='mass-window' "
                f"data-lower='{result['mass_min']!r}' data-upper='{result['mass_max']!r}'>"
                f"{_fmt(result['mass_min'], 5)} to {_fmt(result['mass_max'], 5)}</span> m0</span>"
            )

        def radius_changed(attr: str, old: Any, new: Any) -> None:
            redraw("value", None, None)
            self.generation["paper"] += 1
            gen = self.generation["paper"]
            exact.text = (
                "<span class='exact-busy'>computing the exact critical heights and mass "
                "window…</span>"
            )
            radius = float(a_slider.value)
            self.background(lambda: paper_exact(radius), partial(exact_done, gen))

        h_slider.on_change("value", redraw)
        w_slider.on_change("value", redraw)
        a_slider.on_change("value_throttled", radius_changed)
        a_slider.on_change("value", redraw)
        button, status, frame = self.flight_panel("paper")

        def fly_work(h: float, a: float, spin: float, tilt: float) -> tuple[str, str]:
            loop = CurrentLoop()
            traj, ring, _ = fly(loop, _disk(h, a, loop), h, spin, tilt)
            name = self.write_flight(
                traj,
                {
                    "top_radius": a,
                    "base_rings": ((ring, 0.0),),
                    "title": f"flight at h = {h:g} R, a = {a:g} R, Ω_s = {spin:g} sqrt(g/R), "
                    f"base tilt {tilt:g} deg: {traj.status}",
                },
                "paper",
            )
            return name, (
                f"flight {traj.status} after t = {traj.t_survived:.4g} sqrt(R/g) "
                f"(energy drift {traj.energy_drift:.2e}); offsets and tilt drawn "
                f"×{FLIGHT_MAGNIFY:g}"
            )

        def on_fly() -> None:
            args = (
                float(h_slider.value),
                float(a_slider.value),
                float(w_slider.value),
                float(tilt_slider.value),
            )
            self.start_flight(button, status)
            self.background(
                lambda: fly_work(*args), partial(self.show_flight, button, status, frame)
            )

        button.on_click(on_fly)
        redraw("value", None, None)
        radius_changed("value", None, None)
        intro = Div(
            text="<b>The paper's view</b> (Gov, Shtrikman &amp; Thomas; g = R = 1): "
            "a disk top above "
            "a current loop. Drag the sliders; the star is your top.",
            width=1100,
        )
        layout = column(
            intro,
            row(
                column(h_slider, a_slider, w_slider, tilt_slider, row(button, status)),
                column(readout, exact),
            ),
            row(fig4, fig5, fig2),
            frame,
        )
        return TabPanel(child=layout, title="Paper (g = R = 1)")

    # --- a design's view ------------------------------------------------------------------

    def design_tab(self, design: Design) -> Any:
        from bokeh.layouts import column, row
        from bokeh.models.annotations import BoxAnnotation, Span
        from bokeh.models.layouts import TabPanel
        from bokeh.models.ranges import Range1d
        from bokeh.models.sources import ColumnDataSource
        from bokeh.models.widgets import Div, Slider
        from bokeh.plotting import figure

        first = design_view(design)
        washer = design.washer_mass_kg * 1e3 or 0.1
        w_hi = max((hi for _, hi in first.spin_windows_rpm if math.isfinite(hi)), default=3000.0)
        w_mid = (
            0.5 * sum(first.spin_windows_rpm[0])
            if first.spin_windows_rpm and math.isfinite(first.spin_windows_rpm[0][1])
            else 0.5 * w_hi
        )
        resizable = True
        try:
            _resized(design.base, 1.01)
        except HovertopError:
            resizable = False
        sliders = {
            "size": Slider(
                title="base size (all its lengths ×)",
                start=0.5,
                end=2.0,
                value=1.0,
                step=0.01,
                name="d-size",
                width=330,
                disabled=not resizable,
            ),
            "mag": Slider(
                title="base magnetisation (×)",
                start=0.5,
                end=2.0,
                value=1.0,
                step=0.005,
                name="d-mag",
                width=330,
            ),
            "ballast": Slider(
                title=f"ballast (g, steps of one {washer:g} g washer)",
                start=-20 * washer,
                end=20 * washer,
                value=0.0,
                step=washer,
                name="d-ballast",
                width=330,
            ),
            "temp": Slider(
                title="room temperature change (K)",
                start=-40.0,
                end=40.0,
                value=0.0,
                step=0.5,
                name="d-temp",
                width=330,
            ),
            "spin": Slider(
                title="spin (rpm)",
                start=0.0,
                end=round(2.0 * w_hi),
                value=round(w_mid),
                step=1.0,
                name="d-spin",
                width=330,
            ),
            "tilt": Slider(
                title="base tilt for the flight (deg)",
                start=0.0,
                end=1.0,
                value=0.0,
                step=0.05,
                name="d-tilt",
                width=330,
            ),
        }
        readout = Div(text="", name="d-readout", css_classes=["d-readout"], width=520)
        exact = Div(text="", name="d-exact", css_classes=["d-exact"], width=520)
        src_band = [ColumnDataSource({"x": [], "lo": [], "hi": []}) for _ in range(2)]
        src_mband = [ColumnDataSource({"x": [], "lo": [], "hi": []}) for _ in range(2)]
        src_branch = ColumnDataSource({"h": [], "m": [], "min1": [], "min2": [], "max": []})
        src_cursor = ColumnDataSource({"h": [], "m": [], "spin": []})
        src_curve = ColumnDataSource({"spin": [], "y": []})
        src_modes = ColumnDataSource({"spin": [], "y": []})
        tools = "pan,wheel_zoom,box_zoom,reset,save"
        y_top = 1.5 * w_hi
        figr = figure(
            title="Stability region against height",
            width=380,
            height=330,
            x_axis_label="hover height (mm)",
            y_axis_label="spin (rpm)",
            y_range=Range1d(start=0, end=y_top),
            tools=tools,
            name="d-fig-height",
        )
        figm = figure(
            title="Stability region against mass",
            width=380,
            height=330,
            x_axis_label="top mass (g)",
            y_axis_label="spin (rpm)",
            y_range=Range1d(start=0, end=y_top),
            tools=tools,
            name="d-fig-mass",
        )
        for fig, x, bands in ((figr, "h", src_band), (figm, "m", src_mband)):
            for band in bands:
                fig.varea(x="x", y1="lo", y2="hi", source=band, color="green", alpha=0.25)
            for key, color in (("min1", "#1f77b4"), ("min2", "#ff7f0e"), ("max", "#d62728")):
                fig.line(x=x, y=key, source=src_branch, color=color, line_width=2, legend_label=key)
            fig.scatter(
                x=x,
                y="spin",
                source=src_cursor,
                size=14,
                marker="star",
                color="black",
                legend_label="your top",
            )
            fig.legend.label_text_font_size = "8pt"
            fig.legend.location = "top_left"
        width_Hz = _OMEGA_WIDTH * first.frequency_scale_Hz
        figf = figure(
            title="Mode frequencies at the hover height",
            width=420,
            height=330,
            x_axis_label="spin (rpm)",
            y_axis_label="mode frequency (Hz)",
            x_range=Range1d(start=0, end=1.5 * w_hi),
            y_range=Range1d(
                start=float(_asinh(-6 * width_Hz, width_Hz)),
                end=float(_asinh(160 * width_Hz, width_Hz)),
            ),
            tools=tools,
            name="d-fig-modes",
        )
        decade = 10.0 ** math.ceil(math.log10(width_Hz))
        _omega_axis(
            figf,
            width_Hz,
            tuple(decade * v for v in (-5, -2, -1, 0, 1, 2, 5, 10, 20, 50, 100, 200, 500)),
        )
        boxes = [
            BoxAnnotation(left=0, right=0, fill_color="green", fill_alpha=0.15) for _ in range(2)
        ]
        for box in boxes:
            figf.add_layout(box)
        figf.line(x="spin", y="y", source=src_curve, color="black", line_width=1.5)
        spin_line = Span(location=0, dimension="height", line_color="black", line_dash="dotted")
        figf.add_layout(spin_line)
        figf.scatter(x="spin", y="y", source=src_modes, size=9, color="#d62728")
        state: dict[str, Any] = {"view": first, "ok": True}

        def knobs() -> DesignKnobs:
            return DesignKnobs(
                size_factor=float(sliders["size"].value),
                magnetisation_factor=float(sliders["mag"].value),
                ballast_g=float(sliders["ballast"].value),
                temperature_K=float(sliders["temp"].value),
            )

        def redraw(attr: str, old: Any, new: Any, *, spin_only: bool = False) -> None:
            start = time.perf_counter()
            if spin_only and state.get("ok"):
                v = state["view"]  # a spin move changes no hover: only the cursor and modes
            else:
                try:
                    v = design_view(design, knobs())
                except HovertopError as exc:
                    state["ok"] = False
                    readout.text = (
                        "<span class='d-readout-error' style='color:#b00'>"
                        f"does not hover: {exc}</span>"
                    )
                    return
                state["view"], state["ok"] = v, True
            spin = float(sliders["spin"].value)
            reg = v.region
            for k in range(2):
                src_band[k].data = _band(reg, "height_mm", "windows_rpm", k)
                src_mband[k].data = _band(reg, "mass_g", "windows_rpm", k)
            src_branch.data = {
                "h": reg["height_mm"],
                "m": reg["mass_g"],
                "min1": reg["min1_rpm"],
                "min2": reg["min2_rpm"],
                "max": reg["max_rpm"],
            }
            src_cursor.data = {"h": [v.hover_height_mm], "m": [v.top_mass_g], "spin": [spin]}
            src_curve.data = {"spin": v.curve_rpm, "y": _asinh(v.curve_Hz, width_Hz)}
            freqs, labels, stable = v.modes_at(spin)
            real = [z.real for z in freqs if z.imag == 0.0]
            src_modes.data = {
                "spin": [spin] * len(real),
                "y": [float(_asinh(f, width_Hz)) for f in real],
            }
            for k, box in enumerate(boxes):
                lo, hi = v.spin_windows_rpm[k] if k < len(v.spin_windows_rpm) else (0.0, 0.0)
                box.left, box.right = lo, min(hi, 1e7)
            spin_line.location = spin
            windows = (
                " and ".join(f"{lo:.0f} to {hi:.0f}" for lo, hi in v.spin_windows_rpm) or "none"
            )
            grid = v.grid_mass_window_g
            readout.text = (
                f"<b>{design.name}</b>: hover height "
                f"<span class='d-height' data-mm='{v.hover_height_mm!r}'>"
                f"{v.hover_height_mm:.2f}</span> mm; top {v.top_mass_g:.3f} g"
                f"<br>spin window: <span class='d-window'>{windows}</span> rpm"
                f"<br>mass window (height grid): {_fmt(grid[0] if grid else None, 5)} to "
                f"{_fmt(grid[1] if grid else None, 5)} g"
                f"<br>at {spin:.0f} rpm the top is <b>{'stable' if stable else 'unstable'}</b>; "
                f"modes (Hz):{_mode_rows(freqs, labels, '')}"
                f"<span class='latency' data-ms='{1e3 * (time.perf_counter() - start):.3f}'>"
                "recomputed in "
                f"{1e3 * (time.perf_counter() - start):.1f} ms</span>"
            )

        def exact_done(gen: int, result: Any, error: str | None) -> None:
            if gen != self.generation["design"]:
                return
            if error is not None:
                exact.text = f"<span style='color:#b00'>background: {error}</span>"
                return
            mw, hover_time = result
            text = "exact mass window (bisection): " + (
                "none"
                if mw is None
                else f"<span class='d-mass-window'>{mw[0]:.4g} to {mw[1]:.4g}</span> g"
            )
            if hover_time is not None:
                text += f"<br>hover time (air friction, hovertop.air): {hover_time:.3g} s"
            exact.text = text

        def settled(attr: str, old: Any, new: Any) -> None:
            self.generation["design"] += 1
            gen = self.generation["design"]
            view = state["view"]
            exact.text = (
                "<span class='exact-busy'>refining the mass window in the background…</span>"
            )
            tuned = tuned_design(design, knobs())

            def work() -> tuple[Any, float | None]:
                return design_exact(view)["mass_window_g"], design_hover_time(tuned)

            self.background(work, partial(exact_done, gen))

        for key in ("size", "mag", "ballast", "temp"):
            sliders[key].on_change("value", redraw)

        def spin_moved(attr: str, old: Any, new: Any) -> None:
            redraw(attr, old, new, spin_only=True)

        sliders["spin"].on_change("value", spin_moved)
        for key in ("size", "mag", "ballast", "temp"):
            sliders[key].on_change("value_throttled", settled)
        button, status, frame = self.flight_panel("design")

        def fly_work(spin_rpm: float, tilt: float, view: DesignView) -> tuple[str, str]:
            hover = view.hover
            s: Scales = hover["scales"]
            spin = spin_rpm / rad_per_s_to_rpm(s.factor(Quantity.FREQUENCY))
            traj, ring, note = fly(hover["source"], hover["top"], hover["height"], spin, tilt)
            top_r = s.from_si(
                Quantity.LENGTH,
                (design.top_magnet or {}).get("outer_radius_m", s.to_si(Quantity.LENGTH, 0.1)),
            )
            name = self.write_flight(
                traj,
                {
                    "top_radius": s.to_si(Quantity.LENGTH, top_r) * 1e3,
                    "base_rings": ((s.to_si(Quantity.LENGTH, ring) * 1e3, 0.0),),
                    "title": f"{design.name}: {spin_rpm:.0f} rpm, base tilt {tilt:g} deg"
                    f"{note}: {traj.status}",
                    "length_unit": "mm",
                    "time_unit": "s",
                    "length_scale": s.factor(Quantity.LENGTH) * 1e3,
                    "time_scale": s.factor(Quantity.TIME),
                },
                "design",
            )
            return name, (
                f"flight {traj.status} after "
                f"{s.to_si(Quantity.TIME, traj.t_survived):.3g} s{note}; "
                f"offsets and tilt drawn ×{FLIGHT_MAGNIFY:g}"
            )

        def on_fly() -> None:
            args = (float(sliders["spin"].value), float(sliders["tilt"].value), state["view"])
            self.start_flight(button, status)
            self.background(
                lambda: fly_work(*args), partial(self.show_flight, button, status, frame)
            )

        button.on_click(on_fly)
        redraw("value", None, None)
        settled("value", None, None)
        intro = Div(
            text=f"<b>Design view (SI)</b>: {design.name} — {design.base_description}; "
            f"top: {design.top.name}",
            width=1100,
        )
        layout = column(
            intro,
            row(column(*sliders.values(), row(button, status)), column(readout, exact)),
            row(figr, figm, figf),
            frame,
        )
        return TabPanel(child=layout, title="Design (SI)")


def make_document(
    design: Design | None, flights: Path, pool: ThreadPoolExecutor
) -> Callable[[Any], None]:
    """The Bokeh application function: builds one session's page."""

    def build(doc: Any) -> None:
        from bokeh.models.layouts import Tabs

        session = _Session(doc, design, flights, pool)
        tabs = [session.paper_tab()]
        if design is not None:
            tabs.insert(0, session.design_tab(design))
        doc.add_root(Tabs(tabs=tabs, name="tabs"))
        doc.title = "hovertop explore"

    return build


def free_port() -> int:
    """A free TCP port on 127.0.0.1 (the OS picks it)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def serve(
    design_path: str | Path | None = None,
    *,
    port: int = 5006,
    address: str = "127.0.0.1",
    open_browser: bool = True,
    say: Callable[[str], None] | None = None,
    ready: threading.Event | None = None,
) -> None:
    """Run the explorer until interrupted (Ctrl+C).

    Parameters
    ----------
    design_path : path, optional
        A design file (TOML, see :mod:`hovertop.design`) for the SI view.
    port : int
        TCP port, 0 for a free one (default 5006, Bokeh's).
    address : str
        Interface to bind; 127.0.0.1 (this machine only) by default.
    open_browser : bool
        Open the page in the default browser.
    say : callable, optional
        Where the URL is reported (default: print to stdout).
    """
    report = say or (lambda m: print(m, flush=True))
    p = int(require_in_range("--port", port, 0, 65535, "TCP port"))
    design = None
    if design_path is not None:
        design = load_design(design_path)
        design_view(design)  # one clear error now if the design does not hover

    from bokeh.application import Application
    from bokeh.application.handlers.function import FunctionHandler
    from bokeh.server.server import Server
    from tornado.web import StaticFileHandler

    if p == 0:
        p = free_port()
    flights = Path(tempfile.mkdtemp(prefix="hovertop-flights-"))
    pool = ThreadPoolExecutor(max_workers=2, thread_name_prefix="hovertop-explore")
    app = Application(FunctionHandler(make_document(design, flights, pool)))
    try:
        server = Server(
            {"/": app},
            port=p,
            address=address,
            allow_websocket_origin=[f"{address}:{p}", f"localhost:{p}"],
            extra_patterns=[(r"/flights/(.*)", StaticFileHandler, {"path": str(flights)})],
        )
    except OSError as exc:
        raise InvalidParameterError(
            f"--port {p} cannot be used on {address} ({exc.strerror}); pick another, or 0 "
            "for a free one."
        ) from None
    server.start()
    url = f"http://{address}:{p}/"
    report(f"hovertop explore: serving {url} (Ctrl+C to stop)")
    if open_browser:
        server.io_loop.add_callback(server.show, "/")
    if ready is not None:
        ready.set()
    if threading.current_thread() is threading.main_thread():  # `kill` stops it like Ctrl+C

        def interrupt(signum: int, frame: Any) -> None:
            raise KeyboardInterrupt

        signal.signal(signal.SIGTERM, interrupt)
    try:
        server.io_loop.start()
    except KeyboardInterrupt:
        print("hovertop explore: stopped", file=sys.stderr)
    finally:
        pool.shutdown(wait=False, cancel_futures=True)
        shutil.rmtree(flights, ignore_errors=True)  # the flights' HTML files
