"""Reproduce every number and figure of Gov, Shtrikman & Thomas (the `hovertop paper` job).

The worked example of the paper's Sec. 3: a thin disk top of radius a = 0.25 R above a current
loop of radius R, at h = 0.55 R for Fig. 2. Units: g = R = 1, spins in sqrt(g/R), heights in
R, masses in m0 = mu H0/(g R). Each quoted number becomes a :class:`PaperRow`; the figures'
data are computed here and drawn by :mod:`hovertop.plots`.
"""

from __future__ import annotations

import csv
import functools
import math
import multiprocessing
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from hovertop._validation import FloatArray
from hovertop.adiabatic import lateral_stability_limit
from hovertop.equilibrium import equilibrium_mass, maximum_lift
from hovertop.errors import InvalidParameterError
from hovertop.fields.base import AxialField
from hovertop.fields.loop import CurrentLoop
from hovertop.forked import Background, fork_safe, usable_cpus
from hovertop.region import (
    CriticalHeights,
    StabilityRegion,
    critical_heights,
    mass_at_height,
    mass_window,
    stability_region,
)
from hovertop.stability import (
    compiled_kernel,
    homogeneous_minimum_spin,
    mode_frequencies,
    secular_coefficients,
    spin_of_frequency,
    spin_windows,
)
from hovertop.top import Top
from hovertop.units import STANDARD_GRAVITY

if TYPE_CHECKING:
    from hovertop.plots import ModeCurves

# The launch and tilted-base rows (hovertop.launch, hovertop.linearize) and the figures
# (hovertop.plots) import numba and matplotlib; they are imported where used, so that
# :func:`reproduce` can start the figure workers before either is loaded (each worker loads
# only matplotlib, the main process only numba).

__all__ = [
    "FIG2_HEIGHT",
    "FIG3_HEIGHTS",
    "PAPER_TOP_RADIUS",
    "PaperRow",
    "mode_curves",
    "paper_rows",
    "reproduce",
]

PAPER_TOP_RADIUS = 0.25  # a, units of R (Sec. 3: "approximately the parameters for the Levitron")
FIG2_HEIGHT = 0.55  # h, units of R
FIG3_HEIGHTS = (0.55, 0.6, 0.6325, 0.64, 0.65)
#: Radii over which the paper's Omega_max/Omega_min ~ 0.66 R/a is checked (Sec. 4), units of R.
RATIO_RADII = (0.1, 0.15, 0.2, 0.25, 0.3)
#: A second height for the spin-ratio coefficient, near h_min = R/2, to show how it depends on h.
RATIO_LOW_HEIGHT = 0.51
#: The introduction's Levitron: hover height ~3 cm, spin ~25 Hz (Sec. 1.2). With h = 0.55 R this
#: fixes R = 3 cm / 0.55 for the frequency estimates.
LEVITRON_HEIGHT_M = 0.03
#: The mass window as the paper prints it (Sec. 3), units of m0.
PAPER_MASS_MIN, PAPER_MASS_MAX = 0.803, 0.859
LEVITRON_SPIN_HZ = 25.0
#: Spin at which the tilt that closes the mass window is computed (inside every window of the
#: stable region below h_c2), sqrt(g/R).
TILT_SPIN = 12.0
#: The paper's closing tilt (Sec. 3: "goes to zero for a tilt of about 0.45 degrees"), deg.
PAPER_CLOSING_TILT_DEG = 0.45


@dataclass(frozen=True, slots=True)
class PaperRow:
    """One quoted number: the paper's value next to hovertop's (``None`` where absent)."""

    quantity: str
    paper: float | None
    hovertop: float | None
    unit: str
    description: str
    note: str = ""

    @property
    def rel_diff(self) -> float | None:
        """(hovertop - paper) / paper, or None."""
        if self.paper is None or self.hovertop is None or self.paper == 0:
            return None
        return (self.hovertop - self.paper) / self.paper


def paper_top(height: float, loop: CurrentLoop | None = None) -> Top:
    """The paper's disk top (a = 0.25 R) with the mass that hovers at ``height`` (Eq. 8)."""
    loop = loop or CurrentLoop()
    return Top.disk(mass=equilibrium_mass(loop, height), radius=PAPER_TOP_RADIUS)


@functools.lru_cache(maxsize=4)
def _critical_heights(loop: CurrentLoop) -> CriticalHeights:
    """:func:`critical_heights` (R) of the paper's disk top above ``loop``, once per loop (the
    table and Figs. 4-5 both need them; the loop is a frozen value, the result immutable)."""
    return critical_heights(loop, Top.disk(mass=1.0, radius=PAPER_TOP_RADIUS))


def _spin_ratio_coefficient(loop: CurrentLoop, height: float) -> tuple[float, list[float]]:
    """Least-squares c in Omega_max/Omega_min = c R/a over RATIO_RADII at ``height``."""
    values = []
    for a in RATIO_RADII:
        top = Top.disk(mass=equilibrium_mass(loop, height), radius=a)
        (w,) = spin_windows(top, loop.axial_field(height))
        values.append(w.upper / w.lower)
    inv_a = 1.0 / np.asarray(RATIO_RADII)
    c = float(np.dot(values, inv_a) / np.dot(inv_a, inv_a))
    return c, values


def _levitron_estimates(loop: CurrentLoop) -> dict[str, float]:
    """Lateral and precession frequencies (Hz) of the paper's model scaled to the Levitron."""
    R = LEVITRON_HEIGHT_M / FIG2_HEIGHT
    omega0 = math.sqrt(STANDARD_GRAVITY / R)
    spin = 2 * math.pi * LEVITRON_SPIN_HZ / omega0
    modes = mode_frequencies(paper_top(FIG2_HEIGHT, loop), loop.axial_field(FIG2_HEIGHT), spin)
    to_hz = omega0 / (2 * math.pi)
    freq = {label: [] for label in set(modes.labels)}  # type: dict[str, list[float]]
    for f, label in zip(modes.frequencies, modes.labels, strict=True):
        freq[label].append(abs(float(f.real)) * to_hz)
    return {
        "lateral": float(np.mean(freq.get("vibrational", [math.nan]))),
        "precession": float(np.mean(freq.get("slow precession", [math.nan]))),
        "spin_in_window": float(modes.stable),
    }


def _tilt_row(loop: CurrentLoop, shape: Top) -> tuple[float | None, str]:
    """Closing tilt (deg) at TILT_SPIN and the computed reason it differs from the paper's."""
    from hovertop.dynamics import System
    from hovertop.linearize import (
        FullEquilibrium,
        closing_tilt_analysis,
        numerical_spin_windows,
    )

    closing = closing_tilt_analysis(loop, shape, TILT_SPIN, tilt_step=0.2, atol=1e-3)
    if closing.status != "closes" or closing.last_open is None or closing.tilt_deg is None:
        return None, f"the window does not close below {closing.tilt_max:g} deg ({closing.status})"
    last = closing.last_open
    lower, upper = closing.edge_kinds
    mass = 0.5 * (last.mass_min + last.mass_max)
    widest = max(last.intervals, key=lambda iv: iv.mass_max - iv.mass_min)
    where = 0.5 * (widest.lower_position + widest.upper_position)
    level_lift = maximum_lift(loop).lift
    edges = (
        f"both edges that meet are {lower}s"
        if lower == upper
        else (f"the edges that meet are a {lower} and a {upper}")
    )
    reason = (
        f"{edges}, at {mass:.4f} m0, "
        f"{100 * (mass / level_lift - 1):.2f} % above the level base's largest lift "
        f"{level_lift:.4f} m0, {abs(where[0]):.3f} R downhill of the axis"
    )
    if lower == upper == "fold":
        top = shape.with_mass(mass)
        eq = FullEquilibrium(where, -_unit(loop.field(where[np.newaxis, :])[0]), 0.0)
        system = System(loop, top, last.tilt_deg)
        windows = numerical_spin_windows(
            system, spin_max=60.0, n_scan=60, rtol=1e-4, equilibrium=eq
        )
        spins = ", ".join(f"{w.lower:.3g}-{w.upper:.3g}" for w in windows) or "none"
        reason += (
            f": a cusp of the statics, where the tilted equilibrium is lost for every mass; "
            f"the spin only has to hold that equilibrium (stable for spins {spins} sqrt(g/R)), "
            f"so within that range the closing tilt does not depend on the paper's unstated "
            f"spin; outside it the window closes earlier, at a spin edge"
        )
    if mass > level_lift:
        reason += "; a mass scan capped at the level base's lift cannot reach it and closes early"
    return closing.tilt_deg, reason


#: Spin of the confirming launch flights (inside the window at every height they use).
LAUNCH_SPIN = 12.0
#: The paper's experimental tolerance (Sec. 3: "Experimentally the tolerance is only about 1%").
PAPER_EXPERIMENTAL_TOLERANCE = 1.0


def _launch_rows(loop: CurrentLoop, shape: Top, a_txt: str) -> list[PaperRow]:
    """Rows of a gentle launch (issue 9): window, release height, barrier, confirming flights."""
    from hovertop.launch import (
        GENTLE_LAUNCH,
        capture_criterion,
        confirming_flights,
        launch_mass_window,
    )

    window = launch_mass_window(loop, shape, GENTLE_LAUNCH)
    crit = capture_criterion(loop, paper_top(FIG2_HEIGHT, loop), GENTLE_LAUNCH)
    # four full flights, one on either side of each edge of the window: 0.003 R inside and
    # outside the heavy edge (h_min, where the top falls back through the loop once the plate
    # is withdrawn), 0.3 % in mass inside and outside the light one (where it escapes sideways)
    masses = (
        mass_at_height(loop, window.h_min + 0.003),
        mass_at_height(loop, window.h_min - 0.003),
        window.mass_min * 1.003,
        window.mass_min * 0.997,
    )
    flights = confirming_flights(loop, shape, masses, LAUNCH_SPIN, GENTLE_LAUNCH)
    flown = "; ".join(
        f"m = {m:.4f} m0: criterion {'captures' if v else 'loses'}, flight {o}"
        for m, v, o in flights
    )
    gentle = (
        f"gentle launch (plate at {GENTLE_LAUNCH:g} sqrt(gR), on the axis, {a_txt}) delivers "
        "into a stable hover: the energy carried from the release (lift = weight below the "
        "trap) stays below the escape saddle of E_eff (Eq. 1)"
    )
    return [
        PaperRow(
            "launch_mass_min",
            None,
            window.mass_min,
            "m0",
            f"lightest mass a {gentle}",
            "paper: masses below 0.818 m0 are 'difficult to access'",
        ),
        PaperRow(
            "launch_mass_max",
            None,
            window.mass_max,
            "m0",
            "heaviest mass a gentle launch delivers into a stable hover: heavier tops hover so "
            "close above the release point that, left there with the plate's speed as it is "
            "withdrawn, they fall back through the loop",
            f"full flights (offset 0.002 R, spin {LAUNCH_SPIN:g}): {flown}",
        ),
        PaperRow(
            "launch_mass_tolerance_percent",
            PAPER_EXPERIMENTAL_TOLERANCE,
            window.tolerance_percent,
            "%",
            "100 (m_max - m_min)/m_max over the masses a gentle launch captures",
            "paper: 'experimentally ... only about 1 %' against the theoretical '≃ 7 %' "
            "(mass_tolerance_percent); the launch's finite energy closes most of the gap",
        ),
        PaperRow(
            "launch_h_max",
            None,
            window.h_max,
            "R",
            "highest hover height a gentle launch reaches (the lightest mass it captures)",
        ),
        PaperRow(
            "launch_release_height",
            None,
            crit.release_height,
            "R",
            f"where the rising plate lets go of the top that hovers at h = {FIG2_HEIGHT:g} R "
            "(lower root of mu H' = m g)",
        ),
        PaperRow(
            "launch_escape_barrier",
            None,
            crit.barrier,
            "m0 g R",
            f"saddle of E_eff = m g z + mu |H| above the hover point h = {FIG2_HEIGHT:g} R, at "
            f"rho = {crit.saddle_rho:.3f} R, z = {crit.saddle_z:.3f} R (a gentle launch "
            f"carries {crit.carried_energy:.3g} m0 g R)",
        ),
    ]


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def paper_rows(loop: CurrentLoop | None = None, *, with_tilt: bool = True) -> list[PaperRow]:
    """Every number the paper quotes, computed by hovertop, as rows of a table.

    ``with_tilt=False`` skips the tilted-base row (a few seconds of branch tracing and
    linearisations).
    """
    # the launch rows (and the tilted base) load numba anyway: the critical heights' hundred
    # small window batches then take the compiled kernel, 0.3 s less, the same numbers to
    # the bit here (the kernels agree to rounding: tests/test_stability.py)
    with compiled_kernel():
        return _rows(loop or CurrentLoop(), with_tilt)


def _rows(loop: CurrentLoop, with_tilt: bool) -> list[PaperRow]:
    h = FIG2_HEIGHT
    top = paper_top(h, loop)
    field = loop.axial_field(h)
    (window,) = spin_windows(top, field)
    shape = Top.disk(mass=1.0, radius=PAPER_TOP_RADIUS)
    crit = _critical_heights(loop)
    masses = mass_window(loop, shape)
    ratio_c, _ = _spin_ratio_coefficient(loop, h)
    ratio_low, _ = _spin_ratio_coefficient(loop, RATIO_LOW_HEIGHT)
    lev = _levitron_estimates(loop)
    tilt_value, tilt_reason = _tilt_row(loop, shape) if with_tilt else (None, "not computed")
    a_txt = f"a = {PAPER_TOP_RADIUS:g} R"
    return [
        PaperRow(
            "spin_min",
            7.1,
            window.lower,
            "sqrt(g/R)",
            f"minimum spin at h = {h:g} R, {a_txt} (Fig. 2)",
        ),
        PaperRow(
            "spin_max",
            19.3,
            window.upper,
            "sqrt(g/R)",
            f"maximum spin at h = {h:g} R, {a_txt} (Fig. 2)",
        ),
        PaperRow(
            "homogeneous_spin_min",
            None,
            homogeneous_minimum_spin(top, field),
            "sqrt(g/R)",
            "minimum spin in a homogeneous field, sqrt(4 mu |H| I1)/I3",
            "paper: 'almost the same' as spin_min",
        ),
        PaperRow("h_min", 0.5, crit.h_min, "R", "lowest stable height, H'' = 0 (Eq. 18)"),
        PaperRow(
            "h_c1",
            math.sqrt(2 / 5),
            crit.h_c1,
            "R",
            "new minimum Omega_min2 appears (paper: sqrt(2/5) R)",
        ),
        PaperRow(
            "adiabatic_lateral_limit",
            math.sqrt(2 / 5),
            lateral_stability_limit(loop),
            "R",
            "adiabatic E_eff loses lateral curvature (Eq. 1; paper: sqrt(2/5) R)",
        ),
        PaperRow("h_c2", 0.634, crit.h_c2, "R", "Omega_min2 overtakes Omega_min1 (Fig. 4)"),
        PaperRow("h_c3", 0.658, crit.h_c3, "R", "top of the stability region (Fig. 4)"),
        PaperRow(
            "mass_min",
            PAPER_MASS_MIN,
            masses.lower,
            "m0",
            f"lightest stable mass, {a_txt} (Fig. 5)",
        ),
        PaperRow(
            "mass_max",
            PAPER_MASS_MAX,
            masses.upper,
            "m0",
            f"heaviest stable mass, {a_txt} (Fig. 5)",
        ),
        PaperRow(
            "mass_tolerance_percent",
            7.0,
            masses.tolerance_percent,
            "%",
            "100 (m_max - m_min)/m_max (Eq. 19)",
            f"paper: '≃ 7 %', from its rounded masses (0.859 - 0.803)/0.859 = "
            f"{100 * (PAPER_MASS_MAX - PAPER_MASS_MIN) / PAPER_MASS_MAX:.2f} %",
        ),
        PaperRow(
            "mass_at_h_c1",
            0.818,
            mass_at_height(loop, crit.h_c1 or math.nan),
            "m0",
            "mass hovering at h_c1: below it 'difficult to access' (Sec. 3)",
        ),
        PaperRow(
            "spin_ratio_coefficient",
            0.66,
            ratio_c,
            "1",
            f"c in Omega_max/Omega_min = c R/a, least squares over a = "
            f"{RATIO_RADII[0]:g}..{RATIO_RADII[-1]:g} R at h = {h:g} R (Sec. 4)",
            f"paper: '≃ 0.66 R/r' with no height or radii given; the coefficient depends on "
            f"both: {ratio_low:.3f} at h = {RATIO_LOW_HEIGHT:g} R over the same radii",
        ),
        PaperRow(
            "levitron_lateral_Hz",
            1.0,
            lev["lateral"],
            "Hz",
            f"mean |vibrational mode| at spin {LEVITRON_SPIN_HZ:g} Hz, R = 3 cm/0.55",
            "paper (Sec. 1.2): 'Omega_lateral ≃ 1 Hz'; order of magnitude",
        ),
        PaperRow(
            "levitron_precession_Hz",
            5.0,
            lev["precession"],
            "Hz",
            f"slow precession at spin {LEVITRON_SPIN_HZ:g} Hz, R = 3 cm/0.55",
            "paper (Sec. 1.2): 'Omega_precession ~ 5 Hz'; order of magnitude",
        ),
        PaperRow(
            "tilt_closing_deg",
            PAPER_CLOSING_TILT_DEG,
            tilt_value,
            "deg",
            f"base tilt at which the mass window closes, spin {TILT_SPIN:g} sqrt(g/R), {a_txt}, "
            f"every equilibrium branch, full-model linearisation (Sec. 3); {tilt_reason}",
            "paper: 'goes to zero for a tilt of about 0.45 degrees', with no spin, top or "
            f"method given; hovertop: {tilt_reason}",
        ),
        *_launch_rows(loop, shape, a_txt),
    ]


# --------------------------------------------------------------------------------------------
# Figure data
# --------------------------------------------------------------------------------------------


def mode_curves(height: float, loop: CurrentLoop | None = None, n: int = 4001) -> ModeCurves:
    """Data of Fig. 2 (one panel of Fig. 3) at ``height``: see :class:`plots.ModeCurves`."""
    from hovertop.plots import ModeCurves

    loop = loop or CurrentLoop()
    top = paper_top(height, loop)
    field = loop.axial_field(height)
    c = secular_coefficients(top, field)
    # NaN between the two senses of rotation so that the curves are not joined through 0
    # down to |omega| = 1e-6: near h_c1 a vibrational root comes close to zero (Fig. 3)
    omega = np.concatenate(
        [-np.geomspace(3.0, 1e-6, n // 2), [np.nan], np.geomspace(1e-6, 80.0, n)]
    )
    spin = spin_of_frequency(c, omega)
    hom = secular_coefficients(top, AxialField(H=field.H, dH=0.0, d2H=0.0))
    omega_h = np.geomspace(1e-2, 80.0, n)
    slow_spin = np.linspace(0.5, 40.0, 400)
    return ModeCurves(
        height=height,
        inhomogeneous=(spin, omega),
        homogeneous=(spin_of_frequency(hom, omega_h), omega_h),
        fast=(top.I1 / top.I3 * omega_h, omega_h),
        slow=(slow_spin, top.moment * abs(field.H) / (top.I3 * slow_spin)),
        windows=tuple((w.lower, w.upper) for w in spin_windows(top, field)),
    )


def region_data(
    loop: CurrentLoop | None = None, n: int = 1201
) -> tuple[StabilityRegion, CriticalHeights]:
    """Data of Figs. 4 and 5: the region over heights h_min..0.68 R and the critical heights."""
    loop = loop or CurrentLoop()
    shape = Top.disk(mass=1.0, radius=PAPER_TOP_RADIUS)
    crit = _critical_heights(loop)
    heights = np.linspace(crit.h_min + 1e-6, 0.68, n)
    extra = [x for x in (crit.h_c1, crit.h_c2, crit.h_c3) if x is not None]
    heights = np.unique(np.concatenate([heights, extra, np.nextafter(extra, 0)]))
    return stability_region(loop, shape, heights), crit


def _write_csv(path: Path, header: list[str], columns: list[FloatArray]) -> None:
    with path.open("w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        for row in zip(*columns, strict=True):
            writer.writerow([f"{v:.10g}" for v in row])


@dataclass(frozen=True, slots=True)
class PaperReport:
    """What :func:`reproduce` computed and wrote."""

    rows: list[PaperRow]
    files: list[Path]


#: Most worker processes :func:`reproduce` uses: one per figure job (Fig. 2, Fig. 3, Figs. 4-5).
MAX_WORKERS = 3


def default_workers() -> int:
    """Worker processes :func:`reproduce` uses by default: one per figure job
    (:data:`MAX_WORKERS`), at most the CPUs this process may run on; 1 (no workers) where
    processes cannot be forked."""
    if "fork" not in multiprocessing.get_all_start_methods():
        return 1
    return max(1, min(MAX_WORKERS, usable_cpus()))


def _draw(job: int, out: Path, loop: CurrentLoop) -> list[Path]:
    """Run figure job ``job`` (an index into :data:`_FIGURE_JOBS`); a worker's entry point."""
    return _FIGURE_JOBS[job][1](out, loop)


def _draw_jobs(jobs: Sequence[int], out: Path, loop: CurrentLoop) -> dict[int, list[Path]]:
    """Figure jobs one after the other: their files by job; a helper worker's entry point."""
    return {job: _draw(job, out, loop) for job in jobs}


def _draw_all(out: Path, loop: CurrentLoop, workers: int) -> dict[int, tuple[list[Path], bool]]:
    """Every figure job in ``workers`` processes in all, this one and ``workers - 1`` helpers
    forked from it once matplotlib is imported here: imported once, not once per worker
    (0.6-0.9 s of CPU each, measured). The first worker's entry point.

    This process draws the longest job; the helpers share the others, longest first. Returns
    each job's files and whether its helper died, so that it was drawn here instead.
    """
    import hovertop.plots  # noqa: F401  (matplotlib, inherited by the helpers with the fork)

    first, *rest = _LONGEST_FIRST
    n_helpers = max(1, min(workers - 1, len(rest)))
    helpers = [Background(_draw_jobs, rest[i::n_helpers], out, loop) for i in range(n_helpers)]
    done = {first: (_draw(first, out, loop), False)}
    for helper in helpers:
        for job, files in helper.result().items():
            done[job] = (files, helper.fell_back)
    return done


def reproduce(
    out_dir: str | Path | None = None,
    progress: Callable[[str], None] | None = None,
    workers: int | None = None,
) -> PaperReport:
    """Compute the paper's table and, if ``out_dir`` is given, write Figs. 2-5 (PNG + CSV).

    Parameters
    ----------
    out_dir : path, optional
        Folder for fig2.png ... fig5.png and their data as CSV (created if missing).
    progress : callable, optional
        Called with a short message before each step (and as each figure is written).
    workers : int, optional
        Processes that draw the figures while this one computes the table: 1 draws them
        here, after the table; the default is :func:`default_workers` (one per figure, at
        most the usable CPUs; a larger number starts no more than that, and ``progress``
        says so). Workers are forked (POSIX); where forking is not available, or
        not safe because other threads run in this process, the figures are drawn here (and
        ``progress`` says so). The files and numbers do not depend on it.

    Notes
    -----
    The figures are independent of the table and of each other, and drawing them (matplotlib)
    is about half of the work, so on two or more cores they are drawn in forked worker
    processes (:class:`hovertop.forked.Background`) while the numbers are computed. The
    first worker is forked before numba is imported; it imports matplotlib (which this
    process never does) and then forks the others, which inherit it (:func:`_draw_all`). If
    a worker dies, its figures are drawn here (all of them, if the first one dies).
    """
    if workers is None:
        workers = default_workers()
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InvalidParameterError(
            f"workers must be an integer >= 1 (1: no worker processes); got {workers!r}"
        )
    say = progress or (lambda _msg: None)
    loop = CurrentLoop()
    if out_dir is None:
        say("computing the paper's numbers (the tilted-base row takes a few seconds)")
        return PaperReport(rows=paper_rows(loop), files=[])
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    asked, workers = workers, min(workers, MAX_WORKERS, usable_cpus())
    done: dict[int, list[Path]] = {}
    if asked > 1 and workers < 2:
        say("one CPU usable: drawing the figures here, after the numbers")
    if workers > 1 and not fork_safe():
        say(
            "other threads run in this process (forking it could deadlock a worker): "
            "drawing the figures here"
        )
        workers = 1
    if workers > 1:
        capped = (
            f" ({asked} asked; {MAX_WORKERS} figure jobs, {usable_cpus()} usable CPUs)"
            if workers < asked
            else ""
        )
        say(f"drawing Figs. 2-5 in {workers} worker processes{capped} while computing the numbers")
        drawing = Background(_draw_all, out, loop, workers)
        say("computing the paper's numbers (the tilted-base row takes a few seconds)")
        rows = paper_rows(loop)
        drawn = drawing.result()  # drawn here if the first worker died
        for job in _LONGEST_FIRST:
            done[job], fell_back = drawn[job]
            stopped = fell_back or drawing.fell_back
            how = "its worker process stopped; drawn here" if stopped else "written"
            say(f"{_FIGURE_JOBS[job][0]}: {how}")
    else:
        say("computing the paper's numbers (the tilted-base row takes a few seconds)")
        rows = paper_rows(loop)
    for job, (message, write) in enumerate(_FIGURE_JOBS):
        if job not in done:
            say(message)
            done[job] = write(out, loop)
    files = [p for job in range(len(_FIGURE_JOBS)) for p in done[job]]
    return PaperReport(rows=rows, files=files)


#: The figures shown in the README (docs/images), drawn by the same functions as
#: ``hovertop paper``; tests/test_plots.py checks that the committed images are current.
README_FIGURES = ("fig2.png", "fig4.png")


def figure2(loop: CurrentLoop | None = None) -> tuple[object, ModeCurves]:
    """Fig. 2 (mode frequencies against spin at h = 0.55 R) and its data."""
    from hovertop import plots

    loop = loop or CurrentLoop()
    curves = mode_curves(FIG2_HEIGHT, loop)
    fig, axes = plots.new_figure(size=(6.4, 4.8), layout=plots.FixedLayout(*FIG2_GRID))
    plots.plot_mode_frequencies(curves, axes[0]).legend(
        fontsize=8, loc="center right", bbox_to_anchor=(1.0, 0.67)
    )
    fig.suptitle(
        f"Mode frequencies of the disk top a = {PAPER_TOP_RADIUS:g} R (Fig. 2)",
        fontsize=10,
        y=SUPTITLE_Y,
    )
    return fig, curves


def write_figure2(out: Path, loop: CurrentLoop | None = None) -> list[Path]:
    """fig2.png and fig2.csv into ``out``."""
    from hovertop import plots

    loop = loop or CurrentLoop()
    fig, curves = figure2(loop)
    files = [out / "fig2.png", out / "fig2.csv"]
    plots.save(fig, str(files[0]))  # type: ignore[arg-type]
    _write_csv(
        files[1],
        ["omega_sqrt_g_over_R", "spin_inhomogeneous", "spin_homogeneous"],
        [
            curves.inhomogeneous[1],
            curves.inhomogeneous[0],
            spin_of_frequency(
                secular_coefficients(
                    paper_top(FIG2_HEIGHT, loop),
                    AxialField(H=loop.axial_field(FIG2_HEIGHT).H, dH=0.0, d2H=0.0),
                ),
                curves.inhomogeneous[1],
            ),
        ],
    )
    return files


#: Axes grids of the figures (plots.FixedLayout: left, right, bottom, top as fractions of the
#: figure; wspace, hspace as fractions of the Axes), where constrained layout puts them
#: (matplotlib 3.11): fixed, the figures are drawn without measuring every text first.
FIG2_GRID = (0.1023, 0.9799, 0.1083, 0.9066)
FIG3_GRID = (0.0503, 0.9901, 0.0693, 0.9402, 0.2268, 0.2574)
FIG45_GRID = (0.0866, 0.9935, 0.0986, 0.9542)
#: Top of the figures' titles, as a fraction of the height (above the grid's Axes titles).
SUPTITLE_Y = 0.995

#: Height of Fig. 3 whose new minimum Omega_min2 gets the close-up panel (just above h_c1).
FIG3_ZOOM_HEIGHT = 0.6325


def figure3(loop: CurrentLoop | None = None) -> tuple[object, list[ModeCurves]]:
    """Fig. 3: the five heights, and a linear close-up of h = 0.6325 R near omega = 0."""
    from hovertop import plots
    from hovertop.stability import boundary_branches

    loop = loop or CurrentLoop()
    fig, axes = plots.new_figure(
        ncols=3, nrows=2, size=(13.0, 7.5), layout=plots.FixedLayout(*FIG3_GRID)
    )
    all_curves = []
    for ax, height in zip(axes, FIG3_HEIGHTS, strict=False):
        c3 = mode_curves(height, loop)
        plots.plot_mode_frequencies(c3, ax, comparisons=False)
        all_curves.append(c3)
    zoom = all_curves[FIG3_HEIGHTS.index(FIG3_ZOOM_HEIGHT)]
    b = boundary_branches(paper_top(FIG3_ZOOM_HEIGHT, loop), loop.axial_field(FIG3_ZOOM_HEIGHT))
    min2 = None
    if np.isfinite(b.min2[0]):
        spin, omega = zoom.inhomogeneous
        ok = np.isfinite(spin) & (omega > 0) & (omega < 0.1)
        k = int(np.argmin(np.where(ok, np.abs(spin - b.min2[0]), np.inf)))
        min2 = (float(b.min2[0]), float(omega[k]))
    plots.plot_mode_zoom(zoom, axes[5], min2=min2)
    fig.suptitle(
        f"Mode frequencies against spin at five heights, disk top a = {PAPER_TOP_RADIUS:g} R "
        "(Fig. 3); the last panel is a close-up of h = 0.6325 R",
        fontsize=10,
        y=SUPTITLE_Y,
    )
    return fig, all_curves


def write_figure3(out: Path, loop: CurrentLoop | None = None) -> list[Path]:
    """fig3.png and fig3.csv into ``out``."""
    from hovertop import plots

    fig, all_curves = figure3(loop)
    files = [out / "fig3.png", out / "fig3.csv"]
    plots.save(fig, str(files[0]))  # type: ignore[arg-type]
    header = ["omega_sqrt_g_over_R"] + [f"spin_h_{c.height:g}" for c in all_curves]
    columns = [all_curves[0].inhomogeneous[1]] + [c.inhomogeneous[0] for c in all_curves]
    _write_csv(files[1], header, columns)
    return files


def figure4(region: StabilityRegion, crit: CriticalHeights) -> object:
    """Fig. 4: boundaries of the stability region against the hover height."""
    from hovertop import plots

    b = region.branches
    marks = {"h_min": crit.h_min, "h_c1": crit.h_c1, "h_c2": crit.h_c2, "h_c3": crit.h_c3}
    fig, axes = plots.new_figure(layout=plots.FixedLayout(*FIG45_GRID))
    plots.plot_stability_region(
        region.heights, b.min1, b.min2, b.max, region.windows, marks, axes[0]
    )
    axes[0].set_title(
        f"Boundaries of the stability region, disk top a = {PAPER_TOP_RADIUS:g} R (Fig. 4)",
        fontsize=9,
    )
    return fig


def figure5(region: StabilityRegion, crit: CriticalHeights, loop: CurrentLoop) -> object:
    """Fig. 5: the stability region against the mass of the top."""
    from hovertop import plots

    b = region.branches
    marks = {"h_min": crit.h_min, "h_c1": crit.h_c1, "h_c2": crit.h_c2, "h_c3": crit.h_c3}
    fig, axes = plots.new_figure(layout=plots.FixedLayout(*FIG45_GRID))
    mass_marks = {f"m({k})": mass_at_height(loop, v) for k, v in marks.items() if v is not None}
    plots.plot_mass_region(
        region.masses, b.min1, b.min2, b.max, region.windows, mass_marks, axes[0]
    )
    axes[0].set_title(
        f"Stability region against the mass of the top, a = {PAPER_TOP_RADIUS:g} R (Fig. 5)",
        fontsize=9,
    )
    return fig


def write_figures45(out: Path, loop: CurrentLoop | None = None) -> list[Path]:
    """fig4.png, fig5.png and fig4_fig5.csv into ``out``."""
    from hovertop import plots

    loop = loop or CurrentLoop()
    region, crit = region_data(loop)
    b = region.branches
    files = [out / "fig4.png", out / "fig5.png", out / "fig4_fig5.csv"]
    plots.save(figure4(region, crit), str(files[0]))  # type: ignore[arg-type]
    plots.save(figure5(region, crit, loop), str(files[1]))  # type: ignore[arg-type]
    _write_csv(
        files[2],
        [
            "height_R",
            "mass_m0",
            "spin_min1",
            "spin_min2",
            "spin_max",
            "window1_low",
            "window1_high",
            "window2_low",
            "window2_high",
        ],
        [
            region.heights,
            region.masses,
            b.min1,
            b.min2,
            b.max,
            region.windows[:, 0, 0],
            region.windows[:, 0, 1],
            region.windows[:, 1, 0],
            region.windows[:, 1, 1],
        ],
    )
    return files


#: The figure jobs of :func:`reproduce`, in the order of their files: progress message and
#: writer (each writes its PNG and CSV files into a folder).
_FIGURE_JOBS: tuple[tuple[str, Callable[[Path, CurrentLoop], list[Path]]], ...] = (
    ("Fig. 2: mode frequencies against spin at h = 0.55 R", write_figure2),
    ("Fig. 3: mode frequencies at five heights", write_figure3),
    ("Figs. 4 and 5: stability region over heights and masses", write_figures45),
)
#: The order in which workers take the jobs: longest first, so that they finish together.
_LONGEST_FIRST = (1, 2, 0)


def write_readme_figures(out_dir: str | Path) -> list[Path]:
    """The README's images (:data:`README_FIGURES`) into ``out_dir`` (docs/images)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    from hovertop import plots

    loop = CurrentLoop()
    fig, _ = figure2(loop)
    plots.save(fig, str(out / "fig2.png"))  # type: ignore[arg-type]
    region, crit = region_data(loop)
    plots.save(figure4(region, crit), str(out / "fig4.png"))  # type: ignore[arg-type]
    return [out / name for name in README_FIGURES]


def rows_as_json(rows: list[PaperRow]) -> dict[str, list[dict[str, object]]]:
    """The JSON document of ``hovertop paper --json``: {"rows": [{quantity, paper, ...}]}."""
    out = []
    for r in rows:
        d = asdict(r)
        d["rel_diff"] = r.rel_diff
        out.append(d)
    return {"rows": out}
