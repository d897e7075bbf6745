"""Matplotlib figures of the paper (Figs. 2-5). The only module that imports matplotlib.

Every function takes computed data, an optional ``ax``, and returns the Axes; none calls
``plt.show()`` or changes global rcParams. Axes carry units: spins and mode frequencies in
sqrt(g/R), heights in R, masses in m0 = mu H0/(g R).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import matplotlib

matplotlib.use("Agg")  # headless: figures are written to files

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from hovertop._validation import FloatArray

__all__ = [
    "ModeCurves",
    "new_figure",
    "plot_mass_region",
    "plot_mode_frequencies",
    "plot_stability_region",
]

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


def new_figure(
    ncols: int = 1, nrows: int = 1, size: tuple[float, float] = (6.4, 4.8)
) -> tuple[Figure, np.ndarray]:
    """A figure with a grid of Axes (returned as a flat array)."""
    fig, axes = plt.subplots(nrows, ncols, figsize=size, squeeze=False, layout="constrained")
    return fig, axes.ravel()


def plot_mode_frequencies(
    curves: ModeCurves,
    ax: Axes | None = None,
    *,
    spin_max: float = 30.0,
    comparisons: bool = True,
) -> Axes:
    """Mode frequencies against spin (Fig. 2; one panel of Fig. 3).

    Solid: inhomogeneous field; dashed: homogeneous field; dotted: fast-precession limit;
    dash-dotted: slow-precession limit. The stable spin window is shaded. The omega axis is
    symmetric-logarithmic so that the slow vibrational modes (~0.5) and the fast precession
    (~2 Omega_s) show together.
    """
    if ax is None:
        _, axes = new_figure()
        ax = axes[0]
    for lo, hi in curves.windows:
        ax.axvspan(lo, min(hi, spin_max), color="tab:green", alpha=0.12, lw=0)
    spin, omega = curves.inhomogeneous
    ax.plot(spin, omega, "-", color="k", lw=1.4, label="inhomogeneous field")
    if comparisons:
        ax.plot(*curves.homogeneous, "--", color="tab:blue", lw=1.0, label="homogeneous field")
        ax.plot(*curves.fast, ":", color="tab:red", lw=1.2, label="fast precession limit")
        ax.plot(*curves.slow, "-.", color="tab:purple", lw=1.0, label="slow precession limit")
    ax.set_xlim(0.0, spin_max)
    ax.set_yscale("symlog", linthresh=1.0)
    ax.set_ylim(-1.0, 80.0)
    ax.set_xlabel(SPIN_LABEL)
    ax.set_ylabel(OMEGA_LABEL)
    edges = ", ".join(f"{lo:.2f} < Ω_s < {hi:.2f}" for lo, hi in curves.windows) or "no window"
    ax.set_title(f"h = {curves.height:g} R: stable for {edges}", fontsize=9)
    ax.axhline(0.0, color="0.7", lw=0.5)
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
    for i, (name, x) in enumerate(critical.items()):
        if x is not None:
            ax.axvline(x, color="0.5", lw=0.7, ls="--")
            ax.annotate(
                _math_label(name),
                (x, 0.02 + 0.08 * (i % 2)),
                xycoords=("data", "axes fraction"),
                rotation=90,
                fontsize=8,
                ha="right",
                va="bottom",
            )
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
    ax.legend(fontsize=8, loc="upper left")
    return ax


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
    """Write ``fig`` to ``path`` (PNG, 150 dpi) and close it."""
    fig.savefig(path, dpi=150)
    plt.close(fig)


def plot_flight(
    trajectory: object,
    spectrum: tuple[FloatArray, FloatArray] | None = None,
    linear_frequencies: Sequence[float] = (),
) -> Figure:
    """Five panels of a flight: height, radial offset and axis tilt against time, the xy trace,
    and the spectrum of the lateral motion with the linear mode frequencies marked.

    ``trajectory`` is a :class:`hovertop.simulate.Trajectory` (times in sqrt(R/g), lengths in R);
    ``spectrum`` is (angular frequency in sqrt(g/R), |FFT|) of x + i y.
    """
    traj = trajectory
    t = traj.t  # type: ignore[attr-defined]
    fig, axes = new_figure(ncols=3, nrows=2, size=(13.0, 7.0))
    ax = axes[0]
    ax.plot(t, traj.y[:, 2], lw=0.8)  # type: ignore[attr-defined]
    ax.set_xlabel(r"time [$\sqrt{R/g}$]")
    ax.set_ylabel(r"height $z$ [$R$]")
    ax = axes[1]
    ax.plot(t, traj.radial_offset, lw=0.8)  # type: ignore[attr-defined]
    ax.set_xlabel(r"time [$\sqrt{R/g}$]")
    ax.set_ylabel(r"radial offset $\rho$ [$R$]")
    ax = axes[2]
    ax.plot(t, traj.axis_tilt_deg, lw=0.8)  # type: ignore[attr-defined]
    ax.set_xlabel(r"time [$\sqrt{R/g}$]")
    ax.set_ylabel("axis tilt from vertical [deg]")
    ax = axes[3]
    ax.plot(traj.y[:, 0], traj.y[:, 1], lw=0.5)  # type: ignore[attr-defined]
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(r"$x$ [$R$]")
    ax.set_ylabel(r"$y$ [$R$]")
    ax.set_title("trace of the centre of mass", fontsize=9)
    ax = axes[4]
    if spectrum is not None:
        freqs, mag = spectrum
        ax.semilogy(freqs, mag + 1e-300, lw=0.7, label=r"|FFT of $x + iy$|")
        for i, f in enumerate(linear_frequencies):
            for sign in (1, -1):
                ax.axvline(
                    sign * f,
                    color="tab:red",
                    lw=0.6,
                    ls=":",
                    label="linear |ω|" if i == 0 and sign == 1 else None,
                )
        top = max(abs(float(f)) for f in linear_frequencies) if linear_frequencies else 5.0
        ax.set_xlim(-1.2 * top, 1.2 * top)
        ax.legend(fontsize=8)
    ax.set_xlabel(r"angular frequency $\omega$ [$\sqrt{g/R}$]")
    ax.set_ylabel("spectral amplitude")
    axes[5].axis("off")
    status = getattr(traj, "status", "")
    fig.suptitle(
        f"flight: {status} at t = {getattr(traj, 't_survived', float('nan')):.4g}", fontsize=10
    )
    return fig


def plot_design_modes(curves: Mapping[str, FloatArray], ax: Axes | None = None) -> Figure:
    """Mode frequencies (Hz) against spin (rpm) of a real design, window shaded (SI units)."""
    fig, axes = new_figure()
    ax = axes[0]
    for lo, hi in curves["windows_rpm"]:
        ax.axvspan(lo, hi, color="tab:green", alpha=0.12, lw=0, label="stable spins")
    ax.plot(curves["spin_rpm"], curves["frequency_Hz"], "k-", lw=1.2)
    top = 3.0 * float(np.max(curves["windows_rpm"])) if curves["windows_rpm"].size else 4000.0
    ax.set_xlim(0.0, top)
    ax.set_yscale("symlog", linthresh=1.0)
    ax.set_ylim(-3.0, float(np.nanmax(curves["frequency_Hz"])))
    ax.set_xlabel("spin [rpm]")
    ax.set_ylabel("mode frequency [Hz]")
    ax.set_title(f"modes at the hover height {float(curves['height_mm']):.3g} mm", fontsize=9)
    if curves["windows_rpm"].size:
        ax.legend(fontsize=8)
    return fig


def plot_design_region(region: Mapping[str, FloatArray], against: str = "height") -> Figure:
    """Stability region of a design: spin (rpm) against hover height (mm) or mass (g)."""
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
    return fig
