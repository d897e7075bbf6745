"""Matplotlib figures of the paper (Figs. 2-5). With animation.py, the only module that imports
matplotlib.

Every function takes computed data, an optional ``ax``, and returns the Axes; none calls
``plt.show()`` or changes global rcParams. Axes carry units: spins and mode frequencies in
sqrt(g/R), heights in R, masses in m0 = mu H0/(g R).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import cast

import matplotlib.image as mpl_image
import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.text import Text

from hovertop._validation import FloatArray

__all__ = [
    "FixedLayout",
    "ModeCurves",
    "new_figure",
    "plot_capture_probability",
    "plot_mass_region",
    "plot_mode_frequencies",
    "plot_pareto_front",
    "plot_scaling",
    "plot_stability_region",
]

#: Resolution of the PNGs written by :func:`save`, dots per inch.
SAVE_DPI = 150
#: zlib level of those PNGs: 1 encodes faster than PIL's default 6 (files a few % larger);
#: the pixels are the same (PNG is lossless).
PNG_COMPRESSION = 1

SPIN_LABEL = r"spin $\Omega_s$ [$\sqrt{g/R}$]"
OMEGA_LABEL = r"mode frequency $\omega$ [$\sqrt{g/R}$]"


@dataclass(frozen=True, slots=True)
class ModeCurves:
    """Curves of Fig. 2 at one height, all as (spin, omega) pairs in sqrt(g/R).

    ``inhomogeneous`` is the exact Omega_s(omega) of Eq. (17), ``homogeneous`` the same with
    H' = H'' = 0, ``fast`` the fast-precession asymptote Omega_s = (I1/I3) omega and ``slow``
    the slow-precession asymptote omega = mu |H| / (I3 Omega_s). ``window`` is the stable spin
    interval(s).
    """

    height: float
    inhomogeneous: tuple[FloatArray, FloatArray]
    homogeneous: tuple[FloatArray, FloatArray]
    fast: tuple[FloatArray, FloatArray]
    slow: tuple[FloatArray, FloatArray]
    windows: tuple[tuple[float, float], ...]


@dataclass(frozen=True, slots=True)
class FixedLayout:
    """An Axes grid at fixed places in the figure, instead of a layout engine.

    ``left``, ``right``, ``bottom`` and ``top`` are the edges of the grid as fractions of the
    figure's width and height; ``wspace`` and ``hspace`` the gaps between Axes as fractions of
    the mean Axes width and height (matplotlib's ``subplots_adjust``).

    A layout engine (matplotlib's constrained layout) measures every text of the figure,
    tick labels included, before it draws; for the six asinh panels of Fig. 3 that is a
    third of the drawing time. The paper's figures have fixed sizes, fonts and labels, so
    their grids are given here, at the places constrained layout chose for them.
    """

    left: float
    right: float
    bottom: float
    top: float
    wspace: float = 0.2
    hspace: float = 0.2


def new_figure(
    ncols: int = 1,
    nrows: int = 1,
    size: tuple[float, float] = (6.4, 4.8),
    layout: FixedLayout | None = None,
) -> tuple[Figure, np.ndarray]:
    """A figure with a grid of Axes (returned as a flat array).

    Headless: the figure has its own Agg canvas, without pyplot (which is slower to import
    and keeps every figure until closed), and the user's backend is left alone. The Axes are
    placed by constrained layout, or at the fixed places of ``layout``.
    """
    fig = Figure(figsize=size, dpi=SAVE_DPI, layout="constrained" if layout is None else None)
    if layout is not None:
        fig.subplots_adjust(
            left=layout.left,
            right=layout.right,
            bottom=layout.bottom,
            top=layout.top,
            wspace=layout.wspace,
            hspace=layout.hspace,
        )
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    return fig, axes.ravel()


#: The omega axis: asinh scale, linear within |omega| < OMEGA_LINEAR_WIDTH and logarithmic
#: beyond, smooth everywhere (a symlog axis has a corner where |omega| crosses its threshold).
OMEGA_LINEAR_WIDTH = 0.5


def set_omega_scale(
    ax: Axes,
    linear_width: float = OMEGA_LINEAR_WIDTH,
    ticks: Sequence[float] = (-2, -1, -0.5, 0, 0.5, 1, 2, 5, 10, 20, 50),
) -> None:
    """Put the y axis on the smooth asinh scale (slow ~0.5 and fast ~2 Omega_s modes), with
    plainly written ticks."""
    from matplotlib.ticker import FixedLocator, NullLocator

    ax.set_yscale("asinh", linear_width=linear_width)
    ax.yaxis.set_major_locator(FixedLocator(list(ticks)))
    ax.yaxis.set_minor_locator(NullLocator())
    ax.set_yticklabels([f"{v:g}" for v in ticks])


def _branch_points(
    spin: FloatArray, omega: FloatArray, at: float
) -> list[tuple[float, float, float]]:
    """(spin, omega, slope sign) where the curve Omega_s(omega) crosses spin = ``at``,
    largest omega first; the sign is that of d omega / d spin there."""
    d = np.asarray(spin, dtype=float) - at
    omega = np.asarray(omega, dtype=float)
    spin = np.asarray(spin, dtype=float)
    with np.errstate(invalid="ignore"):  # NaN gaps: not crossings
        (idx,) = np.nonzero(np.isfinite(d[:-1]) & np.isfinite(d[1:]) & (d[:-1] * d[1:] < 0))
    f = d[idx] / (d[idx] - d[idx + 1])
    w = omega[idx] + f * (omega[idx + 1] - omega[idx])
    slope = np.sign((omega[idx + 1] - omega[idx]) * (spin[idx + 1] - spin[idx]))
    out = [(at, float(wi), float(si)) for wi, si in zip(w, slope, strict=True)]
    return sorted(out, key=lambda p: -p[1])


def label_branches(ax: Axes, spin: FloatArray, omega: FloatArray, at: float) -> list[str]:
    """Name the mode branches where they cross spin = ``at`` (hovertop.stability's labels).

    Four crossings (a stable spin) read, from the top: fast precession, slow precession,
    vibrational, vibrational (omega < 0: the clockwise one). Returns the labels drawn.
    """
    pts = _branch_points(spin, omega, at)
    names = ["fast precession", "slow precession", "vibrational", "vibrational"]
    if len(pts) != 4:
        return []
    labelled = list(zip(pts, names, strict=True))
    to_points = 72.0 / ax.figure.dpi
    y_disp = [float(ax.transData.transform(p[:2])[1]) * to_points for p in pts]
    if abs(y_disp[2] - y_disp[3]) < 14.0:  # the two vibrational modes too close to name apart
        low = pts[3]  # name them under the lower one, where the plot is empty
        labelled = [*labelled[:2], ((low[0], low[1], 1.0), "both vibrational modes")]
    x_lo, x_hi = ax.get_xlim()
    drawn = []
    for (x, y, slope), name in labelled:
        text = name + (r" ($\omega < 0$: clockwise)" if y < 0 else "")
        above = slope < 0  # keep the text on the side the curve leaves free to the right
        right = (x - x_lo) < 0.55 * (x_hi - x_lo)  # else to the left, inside the axes
        ax.annotate(
            text,
            (x, y),
            xytext=(6 if right else -6, 5 if above else -6),
            textcoords="offset points",
            fontsize=7,
            ha="left" if right else "right",
            va="bottom" if above else "top",
            color="0.25",
        )
        drawn.append(text)
    return drawn


def plot_mode_frequencies(
    curves: ModeCurves,
    ax: Axes | None = None,
    *,
    spin_max: float = 30.0,
    comparisons: bool = True,
    labels: bool = True,
) -> Axes:
    """Mode frequencies against spin (Fig. 2; one panel of Fig. 3).

    Solid: inhomogeneous field; dashed: homogeneous field; dotted: fast-precession limit;
    dash-dotted: slow-precession limit. The stable spin window is shaded. The omega axis is
    on the asinh scale (:func:`set_omega_scale`), so that the slow vibrational modes (~0.5),
    the negative branch and the fast precession (~2 Omega_s) show together without false
    corners. With ``labels`` the branches are named inside the first window.
    """
    if ax is None:
        _, axes = new_figure()
        ax = axes[0]
    for lo, hi in curves.windows:
        ax.axvspan(lo, min(hi, spin_max), color="tab:green", alpha=0.12, lw=0, label="stable spins")
    spin, omega = curves.inhomogeneous
    ax.plot(spin, omega, "-", color="k", lw=1.4, label="inhomogeneous field")
    if comparisons:
        ax.plot(*curves.homogeneous, "--", color="tab:blue", lw=1.0, label="homogeneous field")
        ax.plot(*curves.fast, ":", color="tab:red", lw=1.2, label="fast precession limit")
        ax.plot(*curves.slow, "-.", color="tab:purple", lw=1.0, label="slow precession limit")
    ax.set_xlim(0.0, spin_max)
    set_omega_scale(ax)
    ax.set_ylim(-3.0, 80.0)
    ax.set_xlabel(SPIN_LABEL)
    ax.set_ylabel(OMEGA_LABEL)
    edges = (
        ", ".join(rf"{lo:.2f} < $\Omega_s$ < {hi:.2f}" for lo, hi in curves.windows)
        or "no stable spin"
    )
    ax.set_title(f"h = {curves.height:g} R: stable for {edges}", fontsize=9)
    ax.axhline(0.0, color="0.7", lw=0.5)
    if labels and curves.windows:
        lo, hi = curves.windows[0]
        label_branches(ax, spin, omega, lo + 0.3 * (min(hi, spin_max) - lo))
    return ax


def plot_mode_zoom(
    curves: ModeCurves,
    ax: Axes | None = None,
    *,
    min2: tuple[float, float] | None = None,
    omega_range: tuple[float, float] = (-0.004, 0.05),
    spin_max: float = 10.0,
) -> Axes:
    """Linear close-up of the slow vibrational branches near omega = 0 (Fig. 3 inset).

    ``min2`` = (Omega_min2, omega there), sqrt(g/R), is marked: the new minimum that appears
    above h_c1 (Sec. 3), invisible at the scale of the full panel.
    """
    if ax is None:
        _, axes = new_figure()
        ax = axes[0]
    for lo, hi in curves.windows:
        ax.axvspan(lo, min(hi, spin_max), color="tab:green", alpha=0.12, lw=0)
    spin, omega = curves.inhomogeneous
    ax.plot(spin, omega, "-", color="k", lw=1.4)
    ax.axhline(0.0, color="0.7", lw=0.5)
    if min2 is not None:
        ax.plot([min2[0]], [min2[1]], "o", color="tab:orange", ms=5)
        ax.annotate(
            rf"$\Omega_{{s,\min 2}}$ = {min2[0]:.3f}",
            min2,
            xytext=(8, 8),
            textcoords="offset points",
            fontsize=8,
            color="tab:orange",
        )
    ax.set_xlim(0.0, spin_max)
    ax.set_ylim(*omega_range)
    ax.set_xlabel(SPIN_LABEL)
    ax.set_ylabel(OMEGA_LABEL)
    ax.set_title(rf"h = {curves.height:g} R, close-up near $\omega$ = 0 (linear axes)", fontsize=9)
    return ax


def plot_stability_region(
    heights: FloatArray,
    min1: FloatArray,
    min2: FloatArray,
    maximum: FloatArray,
    windows: FloatArray,
    critical: Mapping[str, float | None],
    ax: Axes | None = None,
    *,
    xlabel: str = r"hover height $h$ [$R$]",
) -> Axes:
    """Boundaries of the stability region (Fig. 4; Fig. 5 when ``heights`` are masses).

    Parameters
    ----------
    heights : ndarray, shape (n,)
        Abscissa: heights (R) or masses (m0).
    min1, min2, maximum : ndarray, shape (n,)
        The branches Omega_min1, Omega_min2 and Omega_max, sqrt(g/R) (NaN where absent).
    windows : ndarray, shape (n, 2, 2)
        Stable spin intervals at each abscissa (shaded).
    critical : dict
        Named abscissae to mark with vertical lines (e.g. h_c1).
    """
    if ax is None:
        _, axes = new_figure()
        ax = axes[0]
    for k in range(windows.shape[1]):
        lo, hi = windows[:, k, 0], windows[:, k, 1]
        ok = ~np.isnan(lo)
        ax.fill_between(
            heights,
            np.where(ok, lo, np.nan),
            np.where(ok, hi, np.nan),
            color="tab:green",
            alpha=0.25,
            lw=0,
            label="stable" if k == 0 else None,
        )
    ax.plot(heights, min1, "-", color="tab:blue", label=r"$\Omega_{s,\min 1}$")
    ax.plot(heights, min2, "-", color="tab:orange", label=r"$\Omega_{s,\min 2}$")
    ax.plot(heights, maximum, "-", color="tab:red", label=r"$\Omega_{s,\max}$")
    mark_abscissae(ax, critical)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(SPIN_LABEL)
    finite_upper = windows[:, :, 1][np.isfinite(windows[:, :, 1])]
    if finite_upper.size:
        top = float(np.max(finite_upper))
    elif np.any(np.isfinite(maximum)):
        top = float(np.nanmax(maximum[np.isfinite(maximum)]))
    else:
        top = 30.0
    ax.set_ylim(0.0, 1.3 * top)
    ax.legend(fontsize=8, loc="best")
    return ax


def mark_abscissae(ax: Axes, marks: Mapping[str, float | None], fontsize: float = 8) -> list[Text]:
    """Dashed vertical lines at named abscissae, with labels that do not overlap.

    Each rotated label hangs from the top of the axes beside its line, on the left; if it
    would overlap an earlier label (judged with the renderer's text extents) it goes to the
    right of its line, and failing that further down. Returns the Text artists.
    """
    fig = cast(Figure, ax.get_figure(root=True))
    engine = fig.get_layout_engine()
    if engine is not None:
        engine.execute(fig)  # settle the layout so that the extents are final (no draw)
    # without an engine the Axes are where they will be drawn; the data limits are settled
    # by asking for them (matplotlib autoscales lazily)
    ax.get_xlim()
    ax.get_ylim()
    renderer = fig.canvas.get_renderer()  # type: ignore[attr-defined]
    to_axes = ax.transAxes.inverted()
    placed: list[Text] = []

    def clashes(text: Text) -> list[Text]:
        box = text.get_window_extent(renderer).expanded(1.1, 1.05)
        return [p for p in placed if box.overlaps(p.get_window_extent(renderer))]

    for name, x in sorted(
        ((n, v) for n, v in marks.items() if v is not None), key=lambda nv: float(nv[1])
    ):
        ax.axvline(x, color="0.5", lw=0.7, ls="--")
        text = ax.annotate(
            _math_label(name),
            (x, 0.98),
            xycoords=("data", "axes fraction"),
            rotation=90,
            fontsize=fontsize,
            ha="right",
            va="top",
        )
        if clashes(text):
            text.set_horizontalalignment("left")
        y = 0.98
        for _ in range(20):
            clash = clashes(text)
            if not clash:
                break
            low = min(p.get_window_extent(renderer).y0 for p in clash)
            y = float(to_axes.transform((0.0, low))[1]) - 0.02
            text.set_position((x, y))
        placed.append(text)
    return placed


def mark_user_top(
    ax: Axes, x: float, windows: FloatArray | Sequence[Sequence[float]], label: str
) -> None:
    """Mark the user's own top: a vertical line at ``x`` and its spin window(s) as a bar."""
    ax.axvline(x, color="tab:purple", lw=1.4, label=label, gid="user-top")
    for lo, hi in np.asarray(windows, dtype=float).reshape(-1, 2):
        if np.isfinite(lo) and np.isfinite(hi):
            ax.plot([x, x], [lo, hi], color="tab:purple", lw=5, alpha=0.6, solid_capstyle="butt")


def _math_label(name: str) -> str:
    """'h_c1' -> '$h_{c1}$', 'm(h_min)' -> '$m(h_{min})$' for axis annotations."""
    import re

    return "$" + re.sub(r"_(\w+)", r"_{\1}", name) + "$"


def plot_mass_region(
    masses: FloatArray,
    min1: FloatArray,
    min2: FloatArray,
    maximum: FloatArray,
    windows: FloatArray,
    critical: Mapping[str, float | None],
    ax: Axes | None = None,
) -> Axes:
    """Stability region in the (mass, spin) plane (Fig. 5); masses in m0 = mu H0/(g R)."""
    return plot_stability_region(
        masses,
        min1,
        min2,
        maximum,
        windows,
        critical,
        ax,
        xlabel=r"mass of the top $m$ [$m_0 = \mu H_0/(gR)$]",
    )


def save(fig: Figure, path: str) -> None:
    """Write ``fig`` to ``path`` (PNG, 150 dpi; another suffix goes through ``savefig``).

    A PNG is drawn once: ``savefig`` first draws the whole figure without output to settle
    a layout engine and then draws it again to render it; here the one draw runs the layout
    engine and renders (the same pixels, a third less time).
    """
    if not path.lower().endswith(".png"):
        fig.savefig(path, dpi=SAVE_DPI)
        return
    canvas = fig.canvas if isinstance(fig.canvas, FigureCanvasAgg) else FigureCanvasAgg(fig)
    dpi = fig.dpi
    fig.dpi = SAVE_DPI
    try:
        canvas.draw()  # type: ignore[no-untyped-call]
        mpl_image.imsave(
            path,
            canvas.buffer_rgba(),  # type: ignore[no-untyped-call]
            format="png",
            origin="upper",
            dpi=SAVE_DPI,
            pil_kwargs={"compress_level": PNG_COMPRESSION},
        )
    finally:
        fig.dpi = dpi


def plot_flight(
    trajectory: object,
    spectrum: tuple[FloatArray, FloatArray] | None = None,
    linear_frequencies: Sequence[float] = (),
    *,
    height: float | None = None,
    spin: float | None = None,
    tilt_deg: float = 0.0,
    vertical_spectrum: tuple[FloatArray, FloatArray] | None = None,
) -> Figure:
    """Six panels of a flight: height, radial offset and axis tilt against time, the xy trace,
    and the spectra of the lateral motion x + i y and of the height z with the linear mode
    frequencies marked.

    ``trajectory`` is a :class:`hovertop.simulate.Trajectory` (times in sqrt(R/g), lengths in
    R); ``spectrum`` is (angular frequency in sqrt(g/R), |FFT|) of x + i y and
    ``vertical_spectrum`` the same of z; ``linear_frequencies`` are signed (sqrt(g/R)).
    ``height`` (R), ``spin`` (sqrt(g/R)) and ``tilt_deg`` go into the title.
    """
    traj = trajectory
    t = traj.t  # type: ignore[attr-defined]
    fig, axes = new_figure(ncols=3, nrows=2, size=(13.0, 7.0))
    time_label = r"time $t$ [$\sqrt{R/g}$]"
    ax = axes[0]
    ax.plot(t, traj.y[:, 2], lw=0.8)  # type: ignore[attr-defined]
    ax.set_xlabel(time_label)
    ax.set_ylabel(r"height $z$ [$R$]")
    ax = axes[1]
    ax.plot(t, traj.radial_offset, lw=0.8)  # type: ignore[attr-defined]
    ax.set_xlabel(time_label)
    ax.set_ylabel(r"radial offset $\rho$ [$R$]")
    ax = axes[2]
    ax.plot(t, traj.axis_tilt_deg, lw=0.8)  # type: ignore[attr-defined]
    ax.set_xlabel(time_label)
    ax.set_ylabel("axis tilt from vertical [deg]")
    ax = axes[3]
    ax.plot(traj.y[:, 0], traj.y[:, 1], lw=0.5)  # type: ignore[attr-defined]
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(r"$x$ [$R$]")
    ax.set_ylabel(r"$y$ [$R$]")
    ax.set_title("trace of the centre of mass", fontsize=9)
    top = max((abs(float(f)) for f in linear_frequencies), default=5.0)
    for ax, spec, name in (
        (axes[4], spectrum, r"$x + iy$"),
        (axes[5], vertical_spectrum, r"$z$"),
    ):
        if spec is not None:
            freqs, mag = spec
            ax.semilogy(freqs, mag + 1e-300, lw=0.7, label=f"|FFT of {name}|")
            for i, f in enumerate(linear_frequencies):
                ax.axvline(
                    float(f),
                    color="tab:red",
                    lw=0.6,
                    ls=":",
                    label=r"linear modes $\omega$" if i == 0 else None,
                )
            ax.set_xlim(-1.2 * top if name != r"$z$" else 0.0, 1.2 * top)
            ax.legend(fontsize=8)
        ax.set_xlabel(r"angular frequency $\omega$ [$\sqrt{g/R}$]")
        ax.set_ylabel(f"spectral amplitude of {name} [arb.]")
    status = getattr(traj, "status", "")
    where = f"h = {height:g} R, " if height is not None else ""
    turning = rf"spin $\Omega_s$ = {spin:g} $\sqrt{{g/R}}$, " if spin is not None else ""
    fig.suptitle(
        f"Flight above the current loop: {where}{turning}base tilt {tilt_deg:g} deg; "
        f"{status} at t = {getattr(traj, 't_survived', float('nan')):.4g} "
        r"$\sqrt{R/g}$",
        fontsize=10,
    )
    return fig


def plot_design_modes(curves: Mapping[str, FloatArray], ax: Axes | None = None) -> Figure:
    """Mode frequencies (Hz) against spin (rpm) of the user's top at its own hover height.

    The top's spin window is shaded and named in the legend; the frequency axis is asinh
    (smooth, no false corners). SI units.
    """
    fig, axes = new_figure()
    ax = axes[0]
    height = float(curves["height_mm"])
    for i, (lo, hi) in enumerate(curves["windows_rpm"]):
        ax.axvspan(
            lo,
            hi,
            color="tab:green",
            alpha=0.12,
            lw=0,
            label=f"your top's spin window {lo:.0f}-{hi:.0f} rpm" if i == 0 else None,
            gid="user-top",
        )
    ax.plot(curves["spin_rpm"], curves["frequency_Hz"], "k-", lw=1.2, label="mode frequencies")
    top = 3.0 * float(np.max(curves["windows_rpm"])) if curves["windows_rpm"].size else 4000.0
    ax.set_xlim(0.0, top)
    set_omega_scale(ax, linear_width=0.5, ticks=(-2, -1, 0, 1, 2, 5, 10, 20, 50, 100, 200, 500))
    fmax = float(np.nanmax(curves["frequency_Hz"]))
    ax.set_ylim(-3.0, fmax)
    ax.set_xlabel("spin [rpm]")
    ax.set_ylabel("mode frequency [Hz] (< 0: turns clockwise)")
    ax.set_title(f"Modes of your top at its hover height {height:.3g} mm", fontsize=9)
    ax.axhline(0.0, color="0.7", lw=0.5)
    if curves["windows_rpm"].size:
        lo, hi = (float(v) for v in curves["windows_rpm"][0])
        label_branches(ax, curves["spin_rpm"], curves["frequency_Hz"], lo + 0.3 * (hi - lo))
    ax.legend(fontsize=8, loc="upper left")
    return fig


def plot_design_region(
    region: Mapping[str, FloatArray],
    against: str = "height",
    top: Mapping[str, object] | None = None,
) -> Figure:
    """Stability region of a design: spin (rpm) against hover height (mm) or mass (g).

    ``top`` (or the keys ``top_height_mm``, ``top_mass_g``, ``top_windows_rpm`` of
    ``region``) marks the user's own top: its hover height (mm) or mass (g) and its spin
    window(s) (rpm).
    """
    fig, axes = new_figure()
    x = region["height_mm"] if against == "height" else region["mass_g"]
    label = "hover height above the base [mm]" if against == "height" else "mass of the top [g]"
    plot_stability_region(
        x,
        region["min1_rpm"],
        region["min2_rpm"],
        region["max_rpm"],
        region["windows_rpm"],
        {},
        axes[0],
        xlabel=label,
    )
    axes[0].set_ylabel("spin [rpm]")
    mine = dict(top or {})
    for key in ("height_mm", "mass_g", "windows_rpm"):
        if f"top_{key}" in region and key not in mine:
            mine[key] = region[f"top_{key}"]
    where = mine.get("height_mm" if against == "height" else "mass_g")
    if where is not None:
        value = float(where)  # type: ignore[arg-type]
        unit = "mm" if against == "height" else "g"
        mark_user_top(
            axes[0],
            value,
            np.asarray(mine.get("windows_rpm", np.empty((0, 2))), dtype=float),
            f"your top: {value:.4g} {unit}",
        )
        axes[0].legend(fontsize=8, loc="upper left")
    title = "height" if against == "height" else "mass"
    axes[0].set_title(f"Stability region of the design against the {title} (SI)", fontsize=9)
    return fig


def plot_scaling(
    lambdas: Sequence[float],
    spin_lower: Sequence[float],
    spin_upper: Sequence[float],
    ell_lower: Sequence[float],
    ell_upper: Sequence[float],
    intrinsic: Sequence[float],
    scale_alone: float | None = None,
) -> Figure:
    """The spin window against the scale factor lambda (issue 12), log axes, SI units.

    Parameters
    ----------
    lambdas : sequence of float
        Scale factors, dimensionless.
    spin_lower, spin_upper : sequence of float
        Edges of the s = 0 spin window, rad/s.
    ell_lower, ell_upper : sequence of float
        Edges of the window in ell = I3 Omega_s + s, kg m^2/s.
    intrinsic : sequence of float
        |s| = |mu/gamma|, kg m^2/s.
    scale_alone : float or None
        lambda at which |s| alone reaches the window (a vertical line), dimensionless.

    Returns
    -------
    Figure
    """
    fig, (ax_w, ax_l) = new_figure(ncols=2, size=(11.0, 4.6))
    lam = np.asarray(lambdas, dtype=float)
    ax_w.fill_between(lam, spin_lower, spin_upper, color="tab:blue", alpha=0.3, label="stable")
    ax_w.plot(lam, spin_lower, color="tab:blue")
    ax_w.plot(lam, spin_upper, color="tab:blue")
    ax_w.set(xscale="log", yscale="log", xlabel=r"scale factor $\lambda$")
    ax_w.set_ylabel(r"spin $\Omega_s$ [rad/s] ($s = 0$; $\propto \lambda^{-1/2}$)")
    ax_w.set_title("spin window")
    ax_l.fill_between(lam, ell_lower, ell_upper, color="tab:blue", alpha=0.3, label="stable ell")
    ax_l.plot(lam, ell_lower, color="tab:blue")
    ax_l.plot(lam, ell_upper, color="tab:blue")
    ax_l.plot(lam, intrinsic, color="tab:red", label=r"$|s| = |\mu/\gamma_e|$")
    ax_l.set(xscale="log", yscale="log", xlabel=r"scale factor $\lambda$")
    ax_l.set_ylabel(r"angular momentum $\ell = I_3\Omega_s + s$ [kg m$^2$/s]")
    ax_l.set_title("window in angular momentum and intrinsic $s$")
    if scale_alone is not None:
        for ax in (ax_w, ax_l):
            ax.axvline(scale_alone, color="tab:red", ls="--", lw=0.8)
        ax_l.annotate(
            rf"$s$ alone: $\lambda$ = {scale_alone:.3g}",
            (scale_alone, float(np.min(intrinsic))),
            fontsize=8,
            xytext=(5, 5),
            textcoords="offset points",
        )
    ax_l.legend(fontsize=8, loc="upper left")
    return fig


def plot_spin_down(curve: Mapping[str, object], ax: Axes | None = None) -> Figure:
    """Spin (rpm) against time (s) as air drag slows the top, with the window's edges.

    ``curve``: ``time_s`` and ``spin_rpm`` (arrays), ``window_rpm`` (lower, upper; upper may
    be inf), ``hover_time_s`` (s) and ``label`` (the air law). SI units.
    """
    fig, axes = new_figure()
    ax = axes[0]
    t = np.asarray(curve["time_s"], dtype=float)
    spin = np.asarray(curve["spin_rpm"], dtype=float)
    lo, hi = (float(v) for v in cast("Sequence[float]", curve["window_rpm"]))
    t_hover = float(cast(float, curve["hover_time_s"]))
    ax.plot(t, spin, "k-", lw=1.4, label=f"spin-down ({curve['label']})")
    top = max(float(np.max(spin)), lo) * 1.1
    if np.isfinite(hi):
        top = max(top, hi * 1.05)
        ax.axhline(hi, color="tab:red", ls="--", lw=1, label=f"window upper edge {hi:.0f} rpm")
    ax.axhline(lo, color="tab:blue", ls="--", lw=1, label=f"window lower edge {lo:.0f} rpm")
    ax.axhspan(lo, hi if np.isfinite(hi) else top, color="tab:green", alpha=0.1, lw=0)
    ax.axvline(t_hover, color="0.5", lw=0.8)
    ax.annotate(
        f"falls after {t_hover:.3g} s",
        (t_hover, lo),
        xytext=(4, 8),
        textcoords="offset points",
        fontsize=8,
    )
    ax.set_xlim(0.0, float(t[-1]))
    ax.set_ylim(0.0, top)
    ax.set_xlabel("time since launch [s]")
    ax.set_ylabel("spin [rpm]")
    ax.set_title("Spin-down by air drag (quasi-static)", fontsize=9)
    ax.legend(fontsize=8, loc="lower left")
    return fig


def plot_capture_probability(
    by_mass: Mapping[str, FloatArray],
    by_spin: Mapping[str, FloatArray],
    *,
    mass_unit: str = "m0",
    spin_unit: str = "sqrt(g/R)",
    mass_factor: float = 1.0,
    spin_factor: float = 1.0,
    gentle_window: Sequence[float] | None = None,
) -> Figure:
    """Capture probability of launches from a rising plate against mass and spin (issue 9).

    Parameters
    ----------
    by_mass, by_spin : mapping
        Binned shares (``hovertop.launch.CaptureStudy.binned``): ``centres`` (paper units),
        ``probability``, ``low``, ``high`` (Wilson interval) and ``count``.
    mass_unit, spin_unit : str
        Units shown on the axes ("g" and "rpm" for a design, "m0" and "sqrt(g/R)" for the
        paper's loop).
    mass_factor, spin_factor : float
        Conversions from the paper's units to those units.
    gentle_window : (float, float), optional
        Masses a gentle launch captures by the energy criterion, in ``mass_unit`` (shaded).

    Returns
    -------
    Figure
    """
    fig, (ax_m, ax_s) = new_figure(ncols=2, size=(10.0, 4.2))
    for ax, binned, factor, label in (
        (ax_m, by_mass, mass_factor, f"mass of the top [{mass_unit}]"),
        (ax_s, by_spin, spin_factor, f"spin [{spin_unit}]"),
    ):
        x = np.asarray(binned["centres"], dtype=float) * factor
        p = np.asarray(binned["probability"], dtype=float)
        lo = np.asarray(binned["low"], dtype=float)
        hi = np.asarray(binned["high"], dtype=float)
        edges = np.asarray(binned.get("edges", binned["centres"]), dtype=float) * factor
        width = float(np.min(np.diff(edges))) if edges.size > 1 else 1.0
        ax.bar(x, np.nan_to_num(p), width=0.9 * width, color="tab:green", alpha=0.5)
        ax.errorbar(
            x,
            p,
            yerr=[np.clip(p - lo, 0, None), np.clip(hi - p, 0, None)],
            fmt="o",
            color="tab:green",
            ms=3,
            capsize=3,
            label="captured (95 % Wilson interval)",
        )
        ax.set(xlabel=label, ylabel="capture probability", ylim=(0.0, 1.05))
    if gentle_window is not None:
        ax_m.axvspan(
            gentle_window[0],
            gentle_window[1],
            color="tab:blue",
            alpha=0.15,
            label="gentle launch caught (energy criterion)",
        )
    ax_m.legend(fontsize=8, loc="upper left")
    ax_m.set_title("capture probability against mass", fontsize=9)
    ax_s.set_title("capture probability against spin", fontsize=9)
    return fig


def plot_pareto_front(
    names: Sequence[str],
    units: Sequence[str],
    values: FloatArray,
    front: FloatArray,
    parameter: tuple[str, str, FloatArray, FloatArray] | None = None,
    baseline: Sequence[float] | None = None,
    best: Sequence[float] | None = None,
) -> Figure:
    """An optimisation's trials and Pareto front (``hovertop optimise``), SI units.

    Parameters
    ----------
    names, units : sequence of str
        The objectives' names and units (first two plotted against each other; with one
        objective, its value against the trial number).
    values : ndarray, shape (n, k)
        Objective values of every complete trial, in trial order.
    front : ndarray, shape (p, k)
        The Pareto front's values.
    parameter : (name, unit, x, x_front), optional
        A parameter (its values at every trial and on the front) for a second panel of the
        first objective against it.
    baseline, best : sequence of float, optional
        The spec's own design and the best design (each k values).

    Returns
    -------
    Figure
    """
    fig, axes = new_figure(ncols=2 if parameter is not None else 1, size=(11.0, 4.6))
    ax = axes[0]
    vals = np.asarray(values, dtype=float).reshape(-1, len(names))
    fr = np.asarray(front, dtype=float).reshape(-1, len(names))
    label0 = f"{names[0]} [{units[0]}]"
    if len(names) >= 2:
        label1 = f"{names[1]} [{units[1]}]"
        ax.scatter(vals[:, 1], vals[:, 0], s=10, color="0.6", label="trials")
        order = np.argsort(fr[:, 1])
        ax.plot(fr[order, 1], fr[order, 0], "o-", color="tab:blue", ms=4, label="Pareto front")
        ax.set(xlabel=label1, ylabel=label0)
        if baseline is not None:
            ax.plot(baseline[1], baseline[0], "*", color="tab:red", ms=12, label="baseline")
        if best is not None:
            ax.plot(best[1], best[0], "s", color="tab:green", ms=7, mfc="none", label="best")
    else:
        n = np.arange(vals.shape[0])
        ax.scatter(n, vals[:, 0], s=10, color="0.6", label="trials")
        ax.set(xlabel="complete trial (in order)", ylabel=label0)
        if baseline is not None:
            ax.axhline(baseline[0], color="tab:red", ls="--", lw=0.8, label="baseline")
        if best is not None:
            ax.axhline(best[0], color="tab:green", ls=":", lw=1.0, label="best")
    ax.set_title("trials and Pareto front")
    ax.legend(fontsize=8)
    if parameter is not None:
        name, unit, x, x_front = parameter
        ax2 = axes[1]
        ax2.scatter(x, vals[:, 0], s=10, color="0.6", label="trials")
        ax2.scatter(x_front, fr[:, 0], s=18, color="tab:blue", label="Pareto front")
        ax2.set(xlabel=f"{name} [{unit}]", ylabel=label0)
        ax2.set_title(f"against {name}", fontsize=10)
        ax2.legend(fontsize=8)
    return fig
