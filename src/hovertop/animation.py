"""Flights you can watch: a self-contained 3-D HTML view, or a GIF / MP4 video.

:func:`write_animation` draws a flight (any object with ``t``, ``position`` and ``axis``, such
as :class:`hovertop.simulate.Trajectory`) as

- ``.html``: one offline file (plotly.js inlined, no CDN) with a 3-D view of the base, the top
  as a disk with its symmetry axis and a trail, play / pause / speed buttons and a time slider,
  and the time series of the lateral offset, the height and the tilt of the axis beside it,
  each with a cursor that follows the frame shown;
- ``.gif`` (matplotlib's Pillow writer) or ``.mp4`` (matplotlib's ffmpeg writer; a clear error
  where ffmpeg is not installed): the same view as a video.

Nothing here computes physics: the samples are drawn as given. Lengths are in the flight's
units (R for the paper's model), times in sqrt(R/g) unless ``time_unit`` says otherwise.
Offsets and tilts can be drawn magnified (``magnify``) about the first sample's position and
axis; the time series always show the true values, and the title says the magnification.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from hovertop._validation import FloatArray
from hovertop.errors import InvalidParameterError

__all__ = [
    "ANIMATION_SUFFIXES",
    "FlightView",
    "animation_html",
    "check_animation_path",
    "flight_view",
    "write_animation",
]

#: The file types :func:`write_animation` writes, chosen by the file name's suffix.
ANIMATION_SUFFIXES = (".html", ".gif", ".mp4")
#: Points on the rim of the drawn disk and on each ring of the base.
_RIM_POINTS = 36
_RING_POINTS = 90


class _Flight(Protocol):
    @property
    def t(self) -> FloatArray: ...

    @property
    def position(self) -> FloatArray: ...

    @property
    def axis(self) -> FloatArray: ...


@dataclass(frozen=True)
class FlightView:
    """What an animation draws: the samples and the scene around them.

    Attributes
    ----------
    t : ndarray, shape (k,)
        Sample times, ``time_unit``.
    position : ndarray, shape (k, 3)
        Centre of the top, ``length_unit``.
    axis : ndarray, shape (k, 3)
        Unit symmetry axis of the top.
    top_radius : float
        Radius of the disk drawn for the top, ``length_unit``.
    base_rings : tuple of (radius, z)
        Circles about the z axis drawn as the base (a current loop, the rims of a ring
        magnet), ``length_unit``.
    title : str
        Shown above the view.
    length_unit, time_unit : str
        Units of the axes' labels.
    """

    t: FloatArray
    position: FloatArray
    axis: FloatArray
    top_radius: float
    base_rings: tuple[tuple[float, float], ...] = ((1.0, 0.0),)
    title: str = "flight"
    length_unit: str = "R"
    time_unit: str = "sqrt(R/g)"

    def __post_init__(self) -> None:
        k = np.shape(self.t)[0] if np.ndim(self.t) == 1 else 0
        if k < 2 or np.shape(self.position) != (k, 3) or np.shape(self.axis) != (k, 3):
            raise InvalidParameterError(
                "a flight view needs t of shape (k,), position and axis of shape (k, 3) with "
                f"k >= 2; got shapes {np.shape(self.t)}, {np.shape(self.position)}, "
                f"{np.shape(self.axis)}."
            )
        if not (math.isfinite(self.top_radius) and self.top_radius > 0):
            raise InvalidParameterError(
                f"top_radius must be a positive length ({self.length_unit}); "
                f"got {self.top_radius!r}."
            )

    @property
    def offset(self) -> FloatArray:
        """Distance of the top from the base's axis, (k,), ``length_unit``."""
        return np.hypot(self.position[:, 0], self.position[:, 1])

    @property
    def height(self) -> FloatArray:
        """Height of the top, (k,), ``length_unit``."""
        return self.position[:, 2]

    @property
    def tilt_deg(self) -> FloatArray:
        """Angle of the axis from the vertical (either sense), (k,), degrees."""
        n = self.axis / np.linalg.norm(self.axis, axis=1, keepdims=True)
        return np.degrees(np.arccos(np.clip(np.abs(n[:, 2]), 0.0, 1.0)))


def flight_view(
    flight: _Flight,
    *,
    top_radius: float,
    base_rings: Sequence[tuple[float, float]] = ((1.0, 0.0),),
    title: str = "flight",
    length_unit: str = "R",
    time_unit: str = "sqrt(R/g)",
    length_scale: float = 1.0,
    time_scale: float = 1.0,
) -> FlightView:
    """A :class:`FlightView` of ``flight`` (a Trajectory), lengths and times multiplied by the
    given scales (e.g. R in mm to draw in mm; 1 to keep the paper's units)."""
    return FlightView(
        t=np.asarray(flight.t, dtype=float) * time_scale,
        position=np.asarray(flight.position, dtype=float) * length_scale,
        axis=np.asarray(flight.axis, dtype=float),
        top_radius=float(top_radius),
        base_rings=tuple((float(r), float(z)) for r, z in base_rings),
        title=title,
        length_unit=length_unit,
        time_unit=time_unit,
    )


# --------------------------------------------------------------------------------------------
# Geometry of the drawing (shared by the HTML and the video)
# --------------------------------------------------------------------------------------------


def _frame_indices(k: int, frames: int) -> FloatArray:
    if frames < 2:
        raise InvalidParameterError(f"frames must be an integer >= 2; got {frames!r}.")
    return np.unique(np.linspace(0, k - 1, min(frames, k)).round().astype(int))


def _drawn(view: FlightView, magnify: float) -> tuple[FloatArray, FloatArray]:
    """Positions and axes as drawn: offsets from the first sample multiplied by ``magnify``."""
    if not (math.isfinite(magnify) and 1.0 <= magnify <= 1e4):
        raise InvalidParameterError(f"magnify must be a number in [1, 1e4]; got {magnify!r}.")
    p0, n0 = view.position[0], view.axis[0]
    pos = p0 + magnify * (view.position - p0)
    n = n0 + magnify * (view.axis - n0)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return pos, n


def _rim(centre: FloatArray, n: FloatArray, radius: float) -> FloatArray:
    """Points on the rim of a disk of ``radius`` about ``centre`` normal to ``n``, (m, 3)."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(n, helper)
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    phi = np.linspace(0.0, 2 * np.pi, _RIM_POINTS + 1)
    return centre + radius * (np.outer(np.cos(phi), u) + np.outer(np.sin(phi), v))


def _scene_box(view: FlightView, pos: FloatArray) -> tuple[float, float, float]:
    """Half-width of the x/y box and the z range that hold the base, top and trail."""
    a = view.top_radius
    ring = max((r for r, _ in view.base_rings), default=a)
    half = max(ring, float(np.max(np.abs(pos[:, :2]))) + 1.6 * a) * 1.05
    zs = [z for _, z in view.base_rings] + [float(pos[:, 2].min()) - 1.6 * a]
    z_lo = min(zs) - 0.05 * half
    z_hi = float(pos[:, 2].max()) + 1.6 * a + 0.05 * half
    return half, z_lo, z_hi


def _magnified_note(magnify: float) -> str:
    return "" if magnify == 1.0 else f" (offsets and tilt drawn ×{magnify:g})"


# --------------------------------------------------------------------------------------------
# HTML (plotly, offline)
# --------------------------------------------------------------------------------------------


#: Plotly.animate rejects its promise with ``undefined`` when a newer animation (pause, a
#: slider step) interrupts it: expected here, so it is not reported as an uncaught error.
_QUIET_INTERRUPTED_ANIMATION = (
    "window.addEventListener('unhandledrejection', function (e) {"
    " if (e.reason === undefined) { e.preventDefault(); } });"
)


def animation_html(
    view: FlightView, *, frames: int = 200, magnify: float = 1.0, trail: int = 60
) -> str:
    """The self-contained HTML page of the flight (plotly.js inlined: works offline).

    Parameters
    ----------
    view : FlightView
    frames : int
        Number of frames (samples are picked evenly; at most one per sample).
    magnify : float
        Offsets and tilt from the first sample drawn this many times larger (1 to 1e4).
    trail : int
        Frames of the trail drawn behind the top.
    """
    import plotly.graph_objects as go
    from plotly.subplots import make_subplots

    idx = _frame_indices(view.t.size, int(frames))
    pos, n = _drawn(view, magnify)
    half, z_lo, z_hi = _scene_box(view, pos)
    a, L = view.top_radius, view.length_unit
    series = (
        (view.offset, f"offset from the axis ({L})"),
        (view.height, f"height ({L})"),
        (view.tilt_deg, "tilt of the axis (deg)"),
    )
    fig = make_subplots(
        rows=3,
        cols=2,
        column_widths=[0.58, 0.42],
        specs=[[{"type": "scene", "rowspan": 3}, {"type": "xy"}], [None, {}], [None, {}]],
        shared_xaxes=True,
        vertical_spacing=0.06,
        horizontal_spacing=0.08,
        subplot_titles=("", *(label for _, label in series)),
    )
    phi = np.linspace(0.0, 2 * np.pi, _RING_POINTS + 1)
    for r, z in view.base_rings:
        fig.add_trace(
            go.Scatter3d(
                x=r * np.cos(phi),
                y=r * np.sin(phi),
                z=np.full_like(phi, z),
                mode="lines",
                line={"color": "#555555", "width": 5},
                name="base",
                showlegend=False,
                hoverinfo="skip",
            ),
            row=1,
            col=1,
        )
    fixed = len(fig.data)

    def moving(i: int) -> list[Any]:
        k = int(idx[i])
        lo = int(idx[max(0, i - trail)])
        rim = _rim(pos[k], n[k], a)
        tip = np.array([pos[k] - 1.5 * a * n[k], pos[k] + 1.5 * a * n[k]])
        out: list[Any] = [
            go.Scatter3d(
                x=pos[lo : k + 1, 0],
                y=pos[lo : k + 1, 1],
                z=pos[lo : k + 1, 2],
                mode="lines",
                line={"color": "#1f77b4", "width": 3},
                name="trail",
                hoverinfo="skip",
            ),
            go.Mesh3d(
                x=np.append(rim[:-1, 0], pos[k, 0]),
                y=np.append(rim[:-1, 1], pos[k, 1]),
                z=np.append(rim[:-1, 2], pos[k, 2]),
                i=np.full(_RIM_POINTS, _RIM_POINTS),
                j=np.arange(_RIM_POINTS),
                k=(np.arange(_RIM_POINTS) + 1) % _RIM_POINTS,
                color="#d62728",
                opacity=0.85,
                name="top",
                hoverinfo="skip",
            ),
            go.Scatter3d(
                x=tip[:, 0],
                y=tip[:, 1],
                z=tip[:, 2],
                mode="lines",
                line={"color": "#111111", "width": 6},
                name="axis",
                hoverinfo="skip",
            ),
        ]
        for values, _ in series:
            lo_v, hi_v = float(np.min(values)), float(np.max(values))
            pad = 0.05 * (hi_v - lo_v) or 1e-12
            out.append(
                go.Scatter(
                    x=[view.t[k], view.t[k]],
                    y=[lo_v - pad, hi_v + pad],
                    mode="lines",
                    line={"color": "#d62728", "width": 1.5},
                    showlegend=False,
                    hoverinfo="skip",
                )
            )
        return out

    for trace in moving(0)[:3]:
        fig.add_trace(trace, row=1, col=1)
    for row, (values, label) in enumerate(series, start=1):
        fig.add_trace(
            go.Scatter(
                x=view.t,
                y=values,
                mode="lines",
                line={"color": "#1f77b4", "width": 1},
                name=label,
                showlegend=False,
            ),
            row=row,
            col=2,
        )
    cursors = len(fig.data)
    for row, trace in enumerate(moving(0)[3:], start=1):
        fig.add_trace(trace, row=row, col=2)
    animated = [fixed, fixed + 1, fixed + 2, cursors, cursors + 1, cursors + 2]
    fig.frames = [go.Frame(data=moving(i), traces=animated, name=str(i)) for i in range(idx.size)]

    def play(ms: float) -> dict[str, Any]:
        return {
            "frame": {"duration": ms, "redraw": True},
            "fromcurrent": True,
            "transition": {"duration": 0},
            "mode": "immediate",
        }

    buttons = [
        {"label": "▶ play", "method": "animate", "args": [None, play(40)]},
        {
            "label": "❚❚ pause",
            "method": "animate",
            "args": [[None], {"frame": {"duration": 0, "redraw": False}, "mode": "immediate"}],
        },
        {"label": "×¼", "method": "animate", "args": [None, play(160)]},
        {"label": "×½", "method": "animate", "args": [None, play(80)]},
        {"label": "×2", "method": "animate", "args": [None, play(20)]},
        {"label": "×4", "method": "animate", "args": [None, play(10)]},
    ]
    steps = [
        {
            "method": "animate",
            "label": f"{view.t[int(k)]:.3g}",
            "args": [
                [str(i)],
                {"mode": "immediate", "frame": {"duration": 0, "redraw": True}},
            ],
        }
        for i, k in enumerate(idx)
    ]
    fig.update_layout(
        title={"text": view.title + _magnified_note(magnify), "font": {"size": 14}},
        height=640,
        margin={"l": 10, "r": 20, "t": 60, "b": 10},
        showlegend=False,
        scene={
            "xaxis": {"range": [-half, half], "title": f"x ({L})"},
            "yaxis": {"range": [-half, half], "title": f"y ({L})"},
            "zaxis": {"range": [z_lo, z_hi], "title": f"z ({L})"},
            "aspectmode": "manual",
            "aspectratio": {"x": 1.0, "y": 1.0, "z": (z_hi - z_lo) / (2 * half)},
        },
        updatemenus=[
            {
                "type": "buttons",
                "direction": "left",
                "x": 0.0,
                "y": -0.02,
                "xanchor": "left",
                "yanchor": "top",
                "buttons": buttons,
                "showactive": True,
            }
        ],
        sliders=[
            {
                "active": 0,
                "currentvalue": {"prefix": f"t ({view.time_unit}) = "},
                "x": 0.0,
                "len": 0.58,
                "y": -0.09,
                "yanchor": "top",
                "steps": steps,
            }
        ],
    )
    fig.update_xaxes(title_text=f"t ({view.time_unit})", row=3, col=2)
    html: str = fig.to_html(
        include_plotlyjs=True,
        full_html=True,
        auto_play=False,
        div_id="hovertop-flight",
        post_script=_QUIET_INTERRUPTED_ANIMATION,
    )
    return html


# --------------------------------------------------------------------------------------------
# Video (matplotlib.animation)
# --------------------------------------------------------------------------------------------


def _write_video(
    view: FlightView, path: Path, *, frames: int, magnify: float, fps: int, trail: int
) -> None:
    from matplotlib import animation
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    suffix = path.suffix.lower()
    idx = _frame_indices(view.t.size, frames)
    pos, n = _drawn(view, magnify)
    half, z_lo, z_hi = _scene_box(view, pos)
    a, L = view.top_radius, view.length_unit
    from matplotlib.ticker import MaxNLocator

    fig = Figure(figsize=(8.0, 4.5), dpi=72)  # no pyplot: the user's backend is left alone
    FigureCanvasAgg(fig)
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    phi = np.linspace(0.0, 2 * np.pi, _RING_POINTS + 1)
    for r, z in view.base_rings:
        ax3.plot(r * np.cos(phi), r * np.sin(phi), np.full_like(phi, z), color="0.35", lw=2)
    ax3.set(xlim=(-half, half), ylim=(-half, half), zlim=(z_lo, z_hi))
    ax3.set_xlabel(f"x ({L})")
    ax3.set_ylabel(f"y ({L})")
    ax3.set_zlabel(f"z ({L})")
    for axis3 in (ax3.xaxis, ax3.yaxis, ax3.zaxis):
        axis3.set_major_locator(MaxNLocator(3))
    ax3.tick_params(labelsize=7)
    ax3.set_box_aspect((1.0, 1.0, (z_hi - z_lo) / (2 * half)))
    (trail_line,) = ax3.plot([], [], [], color="tab:blue", lw=1)
    (rim_line,) = ax3.plot([], [], [], color="tab:red", lw=2)
    (axis_line,) = ax3.plot([], [], [], color="k", lw=2)
    series = (
        (view.offset, f"offset ({L})"),
        (view.height, f"height ({L})"),
        (view.tilt_deg, "tilt (deg)"),
    )
    cursors = []
    for row, (values, label) in enumerate(series):
        ax = fig.add_subplot(3, 2, 2 * row + 2)
        ax.plot(view.t, values, color="tab:blue", lw=0.8)
        ax.set_ylabel(label, fontsize=8)
        ax.tick_params(labelsize=7)
        ax.yaxis.set_major_locator(MaxNLocator(3))
        cursors.append(ax.axvline(view.t[0], color="tab:red", lw=1))
        if row == 2:
            ax.set_xlabel(f"t ({view.time_unit})", fontsize=8)
    fig.suptitle(view.title + _magnified_note(magnify), fontsize=10)
    fig.tight_layout()

    def draw(i: int) -> None:
        k = int(idx[i])
        lo = int(idx[max(0, i - trail)])
        trail_line.set_data_3d(pos[lo : k + 1, 0], pos[lo : k + 1, 1], pos[lo : k + 1, 2])
        rim = _rim(pos[k], n[k], a)
        rim_line.set_data_3d(rim[:, 0], rim[:, 1], rim[:, 2])
        tip = np.array([pos[k] - 1.5 * a * n[k], pos[k] + 1.5 * a * n[k]])
        axis_line.set_data_3d(tip[:, 0], tip[:, 1], tip[:, 2])
        for c in cursors:
            c.set_xdata([view.t[k], view.t[k]])

    writer: Any = (
        animation.PillowWriter(fps=fps) if suffix == ".gif" else animation.FFMpegWriter(fps=fps)
    )
    with writer.saving(fig, str(path), dpi=fig.dpi):  # one draw per frame
        for i in range(idx.size):
            draw(i)
            writer.grab_frame()


def check_animation_path(path: str | Path) -> Path:
    """``path`` if an animation can be written there (suffix known, ffmpeg for .mp4, folder
    exists), else one clear error: checked before a flight is computed.

    Raises
    ------
    InvalidParameterError
        For an unknown suffix or a missing folder.
    InvalidParameterError
        Also for .mp4 where ffmpeg is not installed.
    """
    out = Path(path)
    suffix = out.suffix.lower()
    if suffix not in ANIMATION_SUFFIXES:
        raise InvalidParameterError(
            f"--animate must be a file ending in {', '.join(ANIMATION_SUFFIXES)}; "
            f"got {str(path)!r}."
        )
    if not out.parent.is_dir():
        raise InvalidParameterError(
            f"--animate must be a file in an existing folder; got {str(path)!r} (no folder "
            f"{str(out.parent)!r})."
        )
    if suffix == ".mp4":
        from matplotlib import animation

        if not animation.writers.is_available("ffmpeg"):
            raise InvalidParameterError(
                f"writing {out.name} needs ffmpeg, which is not installed (not on PATH): install "
                "it (e.g. apt-get install ffmpeg) or write .gif or .html instead."
            )
    return out


def write_animation(
    view: FlightView,
    path: str | Path,
    *,
    frames: int | None = None,
    magnify: float = 1.0,
    fps: int = 20,
    trail: int = 60,
) -> Path:
    """Write the flight to ``path``: .html (offline 3-D view), .gif or .mp4 (video).

    Parameters
    ----------
    view : FlightView
    path : str or Path
        Output file; its suffix picks the format (:data:`ANIMATION_SUFFIXES`).
    frames : int, optional
        Number of frames; default 200 for HTML, 60 for a video.
    magnify : float
        Offsets and tilt drawn this many times larger (1 to 1e4); the time series stay true.
    fps : int
        Frames per second of a video.
    trail : int
        Frames of trail behind the top.

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    InvalidParameterError
        For an unknown suffix, a bad parameter, or .mp4 where ffmpeg is not installed.
    """
    out = check_animation_path(path)
    suffix = out.suffix.lower()
    if suffix == ".html":
        text = animation_html(view, frames=frames or 200, magnify=magnify, trail=trail)
        out.write_text(text, encoding="utf-8")
    else:
        _write_video(view, out, frames=frames or 60, magnify=magnify, fps=fps, trail=trail)
    return out
