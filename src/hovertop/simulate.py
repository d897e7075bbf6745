"""Nonlinear flights of the full model: one front end over two integrators.

``simulate(system, y0, t_end, method=...)`` integrates the six-degree-of-freedom equations of
:mod:`hovertop.dynamics` either with scipy's ``solve_ivp`` (``method="reference"``: DOP853 at
tight tolerances, the independent check) or with the compiled symplectic splitting of
:mod:`hovertop.fastpath` (``method="fast"``). Both stop at the same events (fell, flipped,
escaped; see :class:`hovertop.dynamics.FlightLimits`) and return a :class:`Trajectory`.
Units: g = R = 1, times in sqrt(R/g), frequencies in sqrt(g/R).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import DOP853
from scipy.optimize import brentq

from hovertop._validation import FloatArray, require_finite_array, require_positive
from hovertop.dynamics import (
    COMPLETED,
    ESCAPED,
    FELL,
    FLIPPED,
    SPUN_DOWN,
    STATE_SIZE,
    STATUS_NAMES,
    FlightLimits,
    System,
    absolute_drift,
    axis_of,
    energy,
    relative_drift,
    rhs,
    vertical_angular_momentum,
)
from hovertop.errors import InvalidParameterError
from hovertop.top import Top

__all__ = [
    "FAILED",
    "METHODS",
    "LinearMode",
    "ModeMatch",
    "Solver",
    "SpectralLine",
    "Trajectory",
    "dominant_frequencies",
    "match_modes",
    "resolve_method",
    "signed_linear_modes",
    "simulate",
    "spectral_lines",
    "spin_of",
]

Method = Literal["auto", "fast", "splitting", "reference", "DOP853"]
#: Largest number of stored samples of one flight (13 floats each: 4e6 samples ~ 0.4 GB).
MAX_SAMPLES = 4_000_000
#: Status of a flight whose state stopped being finite (a numerical failure, not a physics end).
FAILED = "failed"


@dataclass(frozen=True, slots=True)
class Solver:
    """One integrator of the registry :data:`METHODS` (solvers as data, as solve_ivp's).

    Attributes
    ----------
    name : str
        The canonical name, reported as :attr:`Trajectory.method`.
    description : str
        What it is, for messages and ``--help``.
    """

    name: str
    description: str

    def refusal(self, system: System) -> str | None:
        """Why this solver cannot fly ``system`` (None when it can)."""
        if self.name != "fast":
            return None
        from hovertop.compiled_fields import field_table

        try:
            field_table(system.source)
        except InvalidParameterError as exc:  # NotCompilableError: tilted or not axisymmetric
            return str(exc)
        return None


FAST = Solver("fast", "compiled symplectic splitting (hovertop.fastpath)")
REFERENCE = Solver("reference", "scipy DOP853 on hovertop.dynamics.rhs")
#: The solvers by every accepted name; "auto" picks "fast" when the source compiles, else
#: "reference" (see :func:`resolve_method`).
METHODS: dict[str, Solver] = {
    "fast": FAST,
    "splitting": FAST,
    "reference": REFERENCE,
    "DOP853": REFERENCE,
}


def resolve_method(system: System, method: str) -> tuple[Solver, str]:
    """The solver for ``method`` ("auto" or a key of :data:`METHODS`) and a note saying why.

    Raises
    ------
    InvalidParameterError
        For an unknown name.
    """
    if method == "auto":
        reason = FAST.refusal(system)
        if reason is None:
            return FAST, f"auto: {FAST.description}, the source compiles"
        first = reason.split(";")[0]
        return REFERENCE, f"auto: {REFERENCE.description}, the fast path cannot ({first})"
    if method not in METHODS:
        names = ", ".join(repr(k) for k in ("auto", *METHODS))
        raise InvalidParameterError(f"method must be one of {names}; got {method!r}.")
    return METHODS[method], ""


@dataclass(frozen=True, slots=True)
class Trajectory:
    """A flight: samples, how it ended, and how well the integrator held the invariants.

    Attributes
    ----------
    t : ndarray, shape (k,)
        Sample times, units of sqrt(R/g): 0, the multiples of ``sample_dt`` (the fast path;
        the reference path spaces them evenly, t_end/round(t_end/sample_dt)) and the end.
    y : ndarray, shape (k, 13)
        States (see :mod:`hovertop.dynamics` for the layout).
    status : str
        "completed", "fell", "flipped", "escaped", "spun_down" (the spin fell below
        ``FlightLimits.min_spin``), or "failed" (non-finite state).
    t_survived : float
        Time at which the flight ended (t_end when completed), sqrt(R/g).
    energy_drift : float
        Relative: max |E(t) - E(0)| / |E(0)| over the samples (E includes the spin energy;
        :func:`hovertop.dynamics.relative_drift`). With friction it is the energy lost.
    jz_drift : float
        Relative: max |J_z(t) - J_z(0)| / |J_z(0)|, J_z = m (r x v)_z + L_z (conserved when
        untilted and undamped); absolute when J_z(0) = 0.
    method : str
        The solver that flew it: "fast" or "reference".
    message : str
        Which solver ``method="auto"`` chose and why, and why a "failed" flight failed (the
        integrator produced a non-finite state; the samples stop at the last finite one);
        empty otherwise.
    jz_drift_absolute : float
        max |J_z(t) - J_z(0)|, units of m0 sqrt(g R^3).
    """

    t: FloatArray
    y: FloatArray
    status: str
    t_survived: float
    energy_drift: float
    jz_drift: float
    method: str
    message: str = ""
    jz_drift_absolute: float = 0.0

    @property
    def position(self) -> FloatArray:
        """Centre of mass, (k, 3), units of R."""
        return self.y[:, 0:3]

    @property
    def axis(self) -> FloatArray:
        """Symmetry axis n, (k, 3)."""
        q = self.y[:, 6:10] / np.linalg.norm(self.y[:, 6:10], axis=1, keepdims=True)
        return np.array([axis_of(row) for row in q])

    @property
    def radial_offset(self) -> FloatArray:
        """Distance from the base axis, (k,), units of R."""
        return np.hypot(self.y[:, 0], self.y[:, 1])

    @property
    def axis_tilt_deg(self) -> FloatArray:
        """Angle of the axis from the vertical, (k,), degrees."""
        return np.degrees(np.arccos(np.clip(self.axis[:, 2], -1.0, 1.0)))


def spin_of(trajectory: Trajectory, top: Top, intrinsic: float = 0.0) -> FloatArray:
    """The body's spin Omega_3 = (L . n - s) / I3 at each sample, (k,), units of sqrt(g/R).

    ``intrinsic`` is the system's s (:attr:`hovertop.dynamics.System.intrinsic`),
    m0 R^2 sqrt(g/R); default 0.
    """
    return (np.einsum("ki,ki->k", trajectory.y[:, 10:13], trajectory.axis) - intrinsic) / top.I3


_KINDS = (FLIPPED, SPUN_DOWN, FELL, ESCAPED)  # the order of FlightLimits.classify


def _event_value(limits: FlightLimits, kind: int, y: FloatArray) -> float:
    """Crosses zero downwards when ``kind`` happens."""
    if kind == FLIPPED:
        n_z = axis_of(y[6:10] / np.linalg.norm(y[6:10]))[2]
        return float(limits.up * n_z - limits.flip_cos)
    if kind == SPUN_DOWN:
        return limits.spin_of(y) - limits.min_spin
    if kind == FELL:
        return float(y[2] - limits.floor)
    return float(min(limits.escape_radius - np.hypot(y[0], y[1]), limits.ceiling - y[2]))


def _invariants(system: System, y: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Energy and J_z at each state (the reference path's samples)."""
    e = np.array([energy(row, system) for row in y])
    jz = np.array([vertical_angular_momentum(row, system) for row in y])
    return e, jz


class _Progress:
    """Calls ``progress(i / chunks)`` once as the flight passes each i T / chunks."""

    def __init__(self, progress: Callable[[float], None] | None, chunks: int, T: float) -> None:
        self.progress, self.chunks, self.T, self.done = progress, chunks, T, 0

    def at(self, t: float) -> None:
        if self.progress is None:
            return
        while self.done < self.chunks and t >= self.T * (self.done + 1) / self.chunks * (
            1.0 - 1e-12
        ):
            self.done += 1
            self.progress(self.done / self.chunks)


def simulate(
    system: System,
    y0: ArrayLike,
    t_end: float,
    *,
    method: Method | str = "auto",
    limits: FlightLimits | None = None,
    sample_dt: float = 0.05,
    rtol: float = 1e-10,
    atol: float = 1e-12,
    dt: float | None = None,
    order: int = 4,
    progress: Callable[[float], None] | None = None,
    chunks: int = 20,
) -> Trajectory:
    """Integrate a flight from ``y0`` until ``t_end`` or an event.

    Parameters
    ----------
    system : System
        Source, top, tilt, coupling and damping; the flight integrates
        :mod:`hovertop.model`'s equations with them.
    y0 : array_like, shape (13,)
        Initial state (see :func:`hovertop.dynamics.initial_state`).
    t_end : float
        Length of the flight, units of sqrt(R/g).
    method : {"auto", "fast", "splitting", "reference", "DOP853"}
        A solver of :data:`METHODS`: the compiled symplectic splitting ("fast", alias
        "splitting"; friction as an exactly solved sub-flow), or scipy's DOP853 ("reference",
        alias "DOP853"; ``rtol``, ``atol``). "auto" (default) takes the fast path when the
        source compiles, else the reference path, and says which and why in
        :attr:`Trajectory.message`.
    limits : FlightLimits, optional
        Where the flight is stopped and with which status (``min_spin`` for spun_down).
    sample_dt : float
        Spacing of the returned samples, sqrt(R/g) (resolve the fastest mode you analyse).
    dt, order :
        Step and order (2, 4 or 6) of the fast path; ``dt`` defaults to
        :func:`hovertop.fastpath.default_step` at ``y0``.
    progress : callable, optional
        Called with the fraction done, i / ``chunks``, as the flight passes each of ``chunks``
        marks. It does not change the samples: the same times and states (to rounding) as
        without it.

    Returns
    -------
    Trajectory
    """
    y_start = require_finite_array("y0", y0)
    if y_start.shape != (STATE_SIZE,):
        raise InvalidParameterError(f"y0 must have shape (13,); got shape {y_start.shape}.")
    T = require_positive("t_end", t_end, "sqrt(R/g)")
    require_positive("sample_dt", sample_dt, "sqrt(R/g)")
    solver, note = resolve_method(system, str(method))
    if limits is None:  # upright is the sense the top starts in (down above an upward field)
        n_z0 = axis_of(y_start[6:10] / np.linalg.norm(y_start[6:10]))[2]
        limits = FlightLimits(up=1.0 if n_z0 >= 0 else -1.0)
    limits.require_matches(system)
    lim = limits
    n_samples = T / sample_dt
    if n_samples > MAX_SAMPLES:
        raise InvalidParameterError(
            f"t_end / sample_dt must be <= {MAX_SAMPLES:.0e} samples (memory); got "
            f"{T:g} / {sample_dt:g} = {n_samples:.3g}. Raise sample_dt."
        )
    n_chunks = max(1, int(chunks)) if progress is not None else 1
    marks = _Progress(progress, n_chunks, T)
    e0, jz0 = _invariants(system, y_start[np.newaxis, :])
    status = lim.classify(y_start)  # a start already past a limit ends at t = 0
    message = ""
    t_seg, y_seg = np.empty(0), np.empty((0, STATE_SIZE))
    e_seg, jz_seg = np.empty(0), np.empty(0)
    t_now = 0.0
    if status == COMPLETED and not (np.isfinite(e0[0]) and np.isfinite(jz0[0])):
        status, message = -1, "the energy of the initial state is not finite"
    elif status == COMPLETED:
        if solver is REFERENCE:
            t_seg, y_seg, status, t_now, message = _reference_flight(
                system, y_start, T, lim, sample_dt, rtol, atol, marks
            )
            e_seg, jz_seg = _invariants(system, y_seg)
        else:
            t_seg, y_seg, e_seg, jz_seg, status, t_now, message = _fast_flight(
                system, y_start, T, lim, sample_dt, dt, order, n_chunks, marks
            )
        finite = np.all(np.isfinite(y_seg), axis=1) & np.isfinite(e_seg) & np.isfinite(jz_seg)
        if not np.all(finite):  # keep the finite samples before the first bad one
            first_bad = int(np.argmin(finite))
            bad_t = float(t_seg[first_bad - 1]) if first_bad else 0.0  # last finite
            t_seg, y_seg = t_seg[:first_bad], y_seg[:first_bad]
            e_seg, jz_seg = e_seg[:first_bad], jz_seg[:first_bad]
            status = -1
            message = f"the state became non-finite (NaN or inf) after t = {bad_t:.6g} sqrt(R/g)"
            t_now = bad_t
    failed = status == -1
    energies = np.concatenate([e0, e_seg])
    momenta = np.concatenate([jz0, jz_seg])
    return Trajectory(
        t=np.concatenate([[0.0], t_seg]),
        y=np.concatenate([y_start[np.newaxis, :], y_seg]),
        status=FAILED if failed else STATUS_NAMES[status],
        t_survived=float(t_now if status != COMPLETED else T),
        energy_drift=relative_drift(energies),
        jz_drift=relative_drift(momenta),
        method=solver.name,
        message="; ".join(m for m in (note, message) if m),
        jz_drift_absolute=absolute_drift(momenta),
    )


class _NonFiniteStateError(ArithmeticError):
    """The reference integrator met a non-finite state or derivative at time ``t``."""

    def __init__(self, t: float) -> None:
        super().__init__(f"the state became non-finite (NaN or inf) at t = {t:.6g} sqrt(R/g)")
        self.t = t


def _checked_rhs(t: float, y: FloatArray, system: System) -> FloatArray:
    """:func:`hovertop.dynamics.rhs`, raising _NonFiniteStateError instead of passing NaN on."""
    if not np.all(np.isfinite(y)):
        raise _NonFiniteStateError(t)
    try:
        out = rhs(t, y, system)
    except InvalidParameterError:  # the field refuses a state that overflowed
        raise _NonFiniteStateError(t) from None
    if not np.all(np.isfinite(out)):
        raise _NonFiniteStateError(t)
    return out


def _reference_flight(
    system: System,
    y0: FloatArray,
    T: float,
    limits: FlightLimits,
    sample_dt: float,
    rtol: float,
    atol: float,
    marks: _Progress,
) -> tuple[FloatArray, FloatArray, int, float, str]:
    """DOP853 stepped by hand: samples at an even grid by dense output, events by brentq.

    The same steps whether or not progress is reported (it is read off the solver's time).
    A non-finite state keeps the samples before it. Returns (t, y, status, t_end, message).
    """
    n = max(1, round(T / sample_dt))
    grid = np.linspace(0.0, T, n + 1)[1:]
    solver = DOP853(lambda t, y: _checked_rhs(t, y, system), 0.0, y0, T, rtol=rtol, atol=atol)
    kinds = [k for k in _KINDS if k != SPUN_DOWN or limits.min_spin > 0.0]
    g_old = [_event_value(limits, k, y0) for k in kinds]
    ts: list[float] = []
    ys: list[FloatArray] = []
    i = 0
    while solver.status == "running":
        try:
            solver.step()
        except _NonFiniteStateError as exc:
            return (*_stacked(ts, ys), -1, float(ts[-1]) if ts else 0.0, str(exc))
        if solver.status == "failed":
            raise InvalidParameterError(f"the reference integration failed: {solver.message}")
        t_old, t_new = float(solver.t_old), float(solver.t)
        dense = solver.dense_output()
        g_new = [_event_value(limits, k, solver.y) for k in kinds]
        hits = []
        for kind, a, b in zip(kinds, g_old, g_new, strict=True):
            if a >= 0.0 and b <= 0.0 and a != b:  # downward crossing (direction -1)

                def g(t: float, kind: int = kind, dense: Any = dense) -> float:
                    return _event_value(limits, kind, dense(t))

                hits.append((brentq(g, t_old, t_new, xtol=4 * np.finfo(float).eps), kind))
        g_old = g_new
        stop = min(hits) if hits else None
        t_last = t_new if stop is None else stop[0]
        j = i + int(np.searchsorted(grid[i:], t_last, side="right"))
        if j > i:
            block = np.atleast_2d(dense(grid[i:j]).T)
            ts.extend(grid[i:j].tolist())
            ys.extend(block)
            i = j
        if stop is not None:
            t_ev, kind = stop
            if not ts or ts[-1] < t_ev:
                ts.append(t_ev)
                ys.append(dense(t_ev))
            marks.at(t_ev)
            return (*_stacked(ts, ys), kind, t_ev, "")
        marks.at(t_new)
    marks.at(T)
    return (*_stacked(ts, ys), COMPLETED, T, "")


def _stacked(ts: list[float], ys: list[FloatArray]) -> tuple[FloatArray, FloatArray]:
    if not ts:
        return np.empty(0), np.empty((0, STATE_SIZE))
    return np.asarray(ts, dtype=float), np.asarray(ys, dtype=float).reshape(-1, STATE_SIZE)


def _fast_flight(
    system: System,
    y0: FloatArray,
    T: float,
    limits: FlightLimits,
    sample_dt: float,
    dt: float | None,
    order: int,
    n_chunks: int,
    marks: _Progress,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, int, float, str]:
    """The fast path in ``n_chunks`` pieces that end on the sample grid, with one fixed step.

    The step is chosen once (``dt`` or the default at ``y0``), so the pieces take the steps
    one flight would take and the samples are the same (times snapped to the grid).
    Returns (t, y, energy, J_z, status, t_end, message).
    """
    from hovertop.fastpath import default_step, fly

    step = default_step(system, y0, order) if dt is None else dt
    n_grid = T / sample_dt
    edges = [sample_dt * round(n_grid * i / n_chunks) for i in range(n_chunks)] + [T]
    edges = sorted({e for e in edges if 0.0 <= e <= T})
    out: list[list[FloatArray]] = [[], [], [], []]
    y_now, t_now, status = y0, 0.0, COMPLETED
    for a, b in itertools.pairwise(edges):
        if b - a <= 0.0:
            continue
        try:
            flight = fly(
                system, y_now, b - a, dt=step, order=order, sample_dt=sample_dt, limits=limits
            )
        except (ArithmeticError, ValueError) as exc:  # the fast path's NaN step counts
            if isinstance(exc, InvalidParameterError):
                raise
            message = f"the integration broke down after t = {t_now:.6g} ({exc})"
            return (*_joined(out), -1, t_now, message)
        t = a + flight.t[1:]
        k = np.rint(t / sample_dt)
        on_grid = np.abs(t - k * sample_dt) <= 1e-9 * sample_dt
        t = np.where(on_grid, k * sample_dt, t)
        if flight.status == COMPLETED or abs(t[-1] - b) <= 1e-9 * sample_dt:
            t[-1] = b if abs(t[-1] - b) <= 1e-9 * sample_dt else t[-1]
        for lst, arr in zip(out, (t, flight.y[1:], flight.energy[1:], flight.jz[1:]), strict=True):
            lst.append(arr)
        y_now, t_now, status = flight.y[-1], float(t[-1]), int(flight.status)
        marks.at(t_now)
        if status != COMPLETED or not np.all(np.isfinite(y_now)):
            break
    return (*_joined(out), status, t_now if status != COMPLETED else T, "")


def _joined(out: list[list[FloatArray]]) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    if not out[0]:
        return np.empty(0), np.empty((0, STATE_SIZE)), np.empty(0), np.empty(0)
    t, y, e, jz = (np.concatenate(lst) for lst in out)
    return t, y, e, jz


def dominant_frequencies(
    t: ArrayLike, signal: ArrayLike, n_peaks: int = 4, *, min_relative: float = 1e-3
) -> tuple[FloatArray, FloatArray]:
    """Strongest spectral lines of a sampled signal, as angular frequencies (sqrt(g/R)).

    A complex signal (e.g. x + i y, or n_x + i n_y) gives signed frequencies: positive for a
    counter-clockwise rotation about +z, the sense of the secular equation's omega (Eq. 15).
    The mean is removed, a Hann window applied, and each peak of |FFT| refined by a parabola
    through the log magnitudes of its three bins (accuracy well below the bin width 2 pi / T).

    Returns
    -------
    frequencies, amplitudes : ndarray, shape (<= n_peaks,)
        Sorted by decreasing amplitude; peaks below ``min_relative`` of the largest are dropped.
    """
    tt = require_finite_array("t", t)
    x = np.asarray(signal)
    if tt.ndim != 1 or x.shape != tt.shape or tt.size < 16:
        raise InvalidParameterError(
            f"t and signal must be 1-D of equal length >= 16; got shapes {tt.shape}, {x.shape}."
        )
    dt = float(np.mean(np.diff(tt)))
    x = x - np.mean(x)
    window = np.hanning(tt.size)
    spectrum = np.fft.fftshift(np.fft.fft(x * window))
    freqs = np.fft.fftshift(np.fft.fftfreq(tt.size, dt)) * 2.0 * np.pi
    mag = np.abs(spectrum)
    if not np.iscomplexobj(x):  # real signal: keep the positive half
        mag = np.where(freqs > 0, mag, 0.0)
    peaks = np.nonzero((mag[1:-1] > mag[:-2]) & (mag[1:-1] >= mag[2:]))[0] + 1
    if peaks.size == 0:
        return np.array([]), np.array([])
    peaks = peaks[np.argsort(mag[peaks])[::-1]]
    peaks = peaks[mag[peaks] >= min_relative * mag[peaks[0]]][:n_peaks]
    dw = freqs[1] - freqs[0]
    out_f, out_a = [], []
    for p in peaks:
        a, b, c = np.log(mag[p - 1] + 1e-300), np.log(mag[p]), np.log(mag[p + 1] + 1e-300)
        denom = a - 2 * b + c
        shift = 0.5 * (a - c) / denom if denom != 0 else 0.0
        out_f.append(freqs[p] + shift * dw)
        out_a.append(mag[p])
    return np.array(out_f), np.array(out_a)


# --------------------------------------------------------------------------------------------
# Spectral lines of a flight and their matching to the linear modes
# --------------------------------------------------------------------------------------------

#: Names of the signals whose spectra are compared with the linear modes: the lateral offset
#: x + i y (units of R), the axis n_x + i n_y (dimensionless) and the height z (units of R).
SIGNALS = ("lateral", "axis", "vertical")
#: Mode label of the vertical oscillation (Eq. 11); the others are hovertop.stability's.
VERTICAL = "vertical"
#: Largest relative difference |omega_line - omega_mode| / |omega_mode| of a match (besides
#: the one-bin limit): a line further away is not reported as the mode, however short the
#: flight.
MATCH_RTOL = 0.05
#: Modes slower than this many FFT bins are "below resolution": the Hann window's main lobe
#: is two bins wide on each side, so such a line merges with the mean (zero frequency).
MIN_BINS = 2.0
#: Label of a growing mode (a complex or real pair of eigenvalues).
GROWING = "unstable pair"
#: Where each kind of linear mode is looked for, in order of preference (the issue's rule:
#: lateral lines to lateral and precession modes, axis lines to precession, z lines to the
#: vertical mode).
MODE_SIGNALS: dict[str, tuple[str, ...]] = {
    "fast precession": ("axis", "lateral"),
    "slow precession": ("axis", "lateral"),
    "vibrational": ("lateral",),
    VERTICAL: ("vertical",),
    GROWING: ("lateral", "axis", "vertical"),
}


@dataclass(frozen=True, slots=True)
class SpectralLine:
    """One peak of the spectrum of a flight signal.

    Attributes
    ----------
    signal : str
        "lateral" (x + i y), "axis" (n_x + i n_y) or "vertical" (z).
    frequency : float
        Angular frequency, sqrt(g/R); signed for the complex signals (positive for a
        counter-clockwise rotation about +z), positive for the vertical one.
    amplitude : float
        Amplitude of the line in the signal's units (R for lateral and vertical, 1 for the
        axis): the Hann-windowed |FFT| peak over the window's gain, N/2 for a complex
        exponential, N/4 for a cosine (exact for a line on a bin, up to 15 % low between
        bins).
    relative : float
        ``amplitude`` over that of the strongest line of the same signal.
    """

    signal: str
    frequency: float
    amplitude: float
    relative: float


@dataclass(frozen=True, slots=True)
class LinearMode:
    """A mode of the linearised model: signed frequency (sqrt(g/R)) and label.

    ``frequency`` carries the sense of rotation of x + i y for the lateral and precession
    modes (as the secular equation's omega, Eq. 15) and is positive for the vertical mode.
    ``label`` is one of hovertop.stability's ("fast precession", "slow precession",
    "vibrational"), "vertical", or "unstable pair" for a growing mode (``growth_rate`` > 0).
    """

    frequency: float
    label: str
    growth_rate: float = 0.0


@dataclass(frozen=True, slots=True)
class ModeMatch:
    """A linear mode and the spectral line of the flight matched to it (or why none is).

    Attributes
    ----------
    mode : LinearMode
    line : SpectralLine or None
        The matched line, None when ``status`` is not "matched" or "unresolved".
    status : str
        "matched"; "unresolved" (the line is shared with another mode closer than the FFT
        resolution, so the FFT cannot tell them apart); "not found" (no line of the mode's
        signals within the tolerance: not excited, or moved by the nonlinear motion);
        "below resolution" (|omega| < MIN_BINS * 2 pi / T: a flight this short cannot show
        the mode).
    close_to : tuple of float
        Signed frequencies (sqrt(g/R)) of the other modes closer than the FFT resolution.
    """

    mode: LinearMode
    line: SpectralLine | None
    status: str
    close_to: tuple[float, ...] = ()

    @property
    def rel_diff(self) -> float | None:
        """(|line| - |mode|) / |mode|, or None when no line is matched."""
        if self.line is None or self.mode.frequency == 0.0:
            return None
        return (abs(self.line.frequency) - abs(self.mode.frequency)) / abs(self.mode.frequency)


def spectral_lines(
    t: ArrayLike,
    signals: dict[str, ArrayLike],
    n_peaks: int = 8,
    *,
    min_relative: float = 1e-3,
) -> list[SpectralLine]:
    """The strongest lines of each signal (see :func:`dominant_frequencies`).

    Parameters
    ----------
    t : array_like, shape (k,)
        Equally spaced sample times, sqrt(R/g).
    signals : dict
        Signal name -> samples, shape (k,) (complex for "lateral" and "axis").
    n_peaks, min_relative :
        At most ``n_peaks`` lines per signal, none weaker than ``min_relative`` of its
        strongest.
    """
    out: list[SpectralLine] = []
    size = np.asarray(t).size
    for name, signal in signals.items():
        freqs, amps = dominant_frequencies(t, signal, n_peaks, min_relative=min_relative)
        if not freqs.size:
            continue
        # Hann's coherent gain is 1/2: A e^{i w t} peaks at A N/2, A cos(w t) at A N/4
        gain = 0.5 * size * (1.0 if np.iscomplexobj(np.asarray(signal)) else 0.5)
        amplitude = amps / gain
        for f, a in zip(freqs, amplitude, strict=True):
            out.append(SpectralLine(name, float(f), float(a), float(a / amplitude[0])))
    return out


def signed_linear_modes(
    eigenvalues: ArrayLike,
    eigenvectors: ArrayLike,
    reference: Sequence[tuple[float, str]],
    *,
    tolerance: float = 1e-7,
) -> list[LinearMode]:
    """Signed, labelled modes from the eigen-decomposition of the full model's Jacobian.

    Parameters
    ----------
    eigenvalues : array_like, shape (10,)
        Eigenvalues of :func:`hovertop.linearize.jacobian`, sqrt(g/R).
    eigenvectors : array_like, shape (10, 10)
        Its eigenvectors as columns, in the reduced coordinates (dr, dv, a, b, alpha, beta)
        of :mod:`hovertop.linearize` (a, b: the axis along e1, e2 perpendicular to it).
    reference : sequence of (float, str)
        Signed frequencies and labels of the secular quartic (Eq. 16) of the axisymmetric
        hover (:func:`hovertop.stability.mode_frequencies`); each lateral mode takes the
        label of the nearest one.
    tolerance : float
        |Re lambda| / max |lambda| above which a mode counts as growing.

    Returns
    -------
    list of LinearMode
        One per oscillation (eigenvalues with Im > 0) and one per real growing pair, fastest
        first.

    Notes
    -----
    For lambda = i omega and eigenvector v, x + i y = [(v_x + i v_y) e^{i omega t} +
    conj(v_x - i v_y) e^{-i omega t}] / 2, so the mode turns counter-clockwise (omega > 0 in
    the secular equation) when |v_x + i v_y| > |v_x - i v_y| (the axis components likewise).
    A mode is vertical when z holds most of its displacement.
    """
    lam = np.asarray(eigenvalues, dtype=complex)
    vec = np.asarray(eigenvectors, dtype=complex)
    scale = float(np.max(np.abs(lam))) if lam.size else 1.0
    modes: list[LinearMode] = []
    for k in np.argsort(-np.abs(lam.imag), kind="stable"):
        w, v = lam[k], vec[:, k]
        growing = abs(w.real) > tolerance * scale
        if w.imag < -tolerance * scale or (abs(w.imag) <= tolerance * scale and w.real <= 0):
            continue  # one of each +-pair (and of each real pair, the growing one)
        if abs(w.imag) <= tolerance * scale:
            modes.append(LinearMode(0.0, GROWING, float(w.real)))
            continue
        dr, ab = v[0:3], v[6:8]
        plus = abs(dr[0] + 1j * dr[1]) ** 2 + abs(ab[0] + 1j * ab[1]) ** 2
        minus = abs(dr[0] - 1j * dr[1]) ** 2 + abs(ab[0] - 1j * ab[1]) ** 2
        omega = float(abs(w.imag))
        if abs(dr[2]) ** 2 > abs(dr[0]) ** 2 + abs(dr[1]) ** 2:
            modes.append(LinearMode(omega, GROWING if growing else VERTICAL, abs(w.real)))
            continue
        signed = omega if plus >= minus else -omega
        label = GROWING
        if not growing and reference:
            label = min(reference, key=lambda fl: abs(fl[0] - signed))[1]
        modes.append(LinearMode(signed, label, float(abs(w.real)) if growing else 0.0))
    return modes


def match_modes(
    lines: Sequence[SpectralLine], modes: Sequence[LinearMode], resolution: float
) -> list[ModeMatch]:
    """Pair each linear mode with a spectral line of the flight.

    Criterion: a line matches a mode when it belongs to one of the mode's signals
    (:data:`MODE_SIGNALS`), has the same sense of rotation (complex signals: the same sign),
    and lies within one FFT bin, ``resolution`` = 2 pi / T, of the linear frequency and
    within :data:`MATCH_RTOL` (5 %) of it. Of several candidates the line of the mode's
    first signal is preferred, then the strongest (by its amplitude relative to its signal's
    strongest line). Each line serves one mode, except that modes closer to each other than
    ``resolution`` may share one ("unresolved"). A mode with |omega| < :data:`MIN_BINS`
    ``* resolution`` is "below resolution"; one with no line within the tolerance is
    "not found" (not excited, or shifted by the nonlinear motion).

    Parameters
    ----------
    lines : sequence of SpectralLine
    modes : sequence of LinearMode
    resolution : float
        2 pi / T for a flight of length T, sqrt(g/R).
    """
    res = require_positive("resolution", resolution, "sqrt(g/R)")
    close = [
        tuple(
            o.frequency
            for j, o in enumerate(modes)
            if j != i and abs(abs(o.frequency) - abs(m.frequency)) < res
        )
        for i, m in enumerate(modes)
    ]
    # strongest modes first get their line: order by the best candidate's strength
    candidates: list[list[tuple[int, float, SpectralLine]]] = []
    for m in modes:
        signals = MODE_SIGNALS.get(m.label, SIGNALS)
        found = []
        for line in lines:
            if line.signal not in signals:
                continue
            target = abs(m.frequency) if line.signal == "vertical" else m.frequency
            if m.label == GROWING:  # a growing mode's sense is not used
                target = float(np.sign(line.frequency)) * abs(m.frequency)
            gap = abs(line.frequency - target)
            if gap <= res and gap <= MATCH_RTOL * abs(m.frequency):
                found.append((signals.index(line.signal), -line.relative, line))
        found.sort(key=lambda c: (c[0], c[1]))
        candidates.append(found)
    order = sorted(range(len(modes)), key=lambda i: candidates[i][0][1] if candidates[i] else 0.0)
    owner: dict[int, int] = {}  # id(line) -> mode index
    result: list[ModeMatch | None] = [None] * len(modes)
    for i in order:
        m = modes[i]
        if abs(m.frequency) < MIN_BINS * res:
            result[i] = ModeMatch(m, None, "below resolution", close[i])
            continue
        free = [c for c in candidates[i] if id(c[2]) not in owner]
        if free:
            owner[id(free[0][2])] = i
            result[i] = ModeMatch(m, free[0][2], "matched", close[i])
            continue
        shared = [c for c in candidates[i] if modes[owner[id(c[2])]].frequency in close[i]]
        if shared:
            result[i] = ModeMatch(m, shared[0][2], "unresolved", close[i])
            j = owner[id(shared[0][2])]
            prev = result[j]
            if prev is not None:
                result[j] = ModeMatch(prev.mode, prev.line, "unresolved", prev.close_to)
            continue
        result[i] = ModeMatch(m, None, "not found", close[i])
    return [r for r in result if r is not None]
