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
from collections.abc import Callable
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import solve_ivp

from hovertop._validation import FloatArray, require_finite_array, require_positive
from hovertop.dynamics import (
    COMPLETED,
    ESCAPED,
    FELL,
    FLIPPED,
    STATE_SIZE,
    STATUS_NAMES,
    FlightLimits,
    System,
    axis_of,
    energy,
    rhs,
    vertical_angular_momentum,
)
from hovertop.errors import InvalidParameterError

__all__ = ["Trajectory", "dominant_frequencies", "simulate"]

Method = Literal["fast", "reference"]
#: Largest number of stored samples of one flight (13 floats each: 4e6 samples ~ 0.4 GB).
MAX_SAMPLES = 4_000_000


@dataclass(frozen=True, slots=True)
class Trajectory:
    """A flight: samples, how it ended, and how well the integrator held the invariants.

    Attributes
    ----------
    t : ndarray, shape (k,)
        Sample times, units of sqrt(R/g).
    y : ndarray, shape (k, 13)
        States (see :mod:`hovertop.dynamics` for the layout).
    status : str
        "completed", "fell", "flipped" or "escaped".
    t_survived : float
        Time at which the flight ended (t_end when completed), sqrt(R/g).
    energy_drift : float
        max |E(t) - E(0)| / |E(0)| over the samples (E includes the spin energy).
    jz_drift : float
        max |J_z(t) - J_z(0)| / |J_z(0)|, J_z = m (r x v)_z + L_z (conserved when untilted).
    method : str
        "fast" or "reference".
    """

    t: FloatArray
    y: FloatArray
    status: str
    t_survived: float
    energy_drift: float
    jz_drift: float
    method: str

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


def _event(limits: FlightLimits, kind: int) -> Callable[[float, FloatArray, System], float]:
    """A terminal solve_ivp event that crosses zero when ``kind`` happens."""

    def fn(t: float, y: FloatArray, system: System) -> float:
        if kind == FLIPPED:
            n_z = axis_of(y[6:10] / np.linalg.norm(y[6:10]))[2]
            return float(limits.up * n_z - limits.flip_cos)
        if kind == FELL:
            return float(y[2] - limits.floor)
        return float(min(limits.escape_radius - np.hypot(y[0], y[1]), limits.ceiling - y[2]))

    fn.terminal = True  # type: ignore[attr-defined]
    fn.direction = -1  # type: ignore[attr-defined]
    return fn


def _invariants(system: System, y: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Energy and J_z at each state (the reference path's samples)."""
    e = np.array([energy(row, system) for row in y])
    jz = np.array([vertical_angular_momentum(row, system) for row in y])
    return e, jz


def _relative_drift(values: FloatArray) -> float:
    """max |v - v0| / |v0| (absolute when v0 = 0)."""
    scale = abs(float(values[0]))
    return float(np.max(np.abs(values - values[0])) / (scale if scale > 0 else 1.0))


def simulate(
    system: System,
    y0: ArrayLike,
    t_end: float,
    *,
    method: Method = "fast",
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
    y0 : array_like, shape (13,)
        Initial state (see :func:`hovertop.dynamics.initial_state`).
    t_end : float
        Length of the flight, units of sqrt(R/g).
    method : {"fast", "reference"}
        Compiled symplectic splitting, or scipy ``solve_ivp`` DOP853 (``rtol``, ``atol``).
    limits : FlightLimits, optional
        Where the flight is stopped and with which status.
    sample_dt : float
        Spacing of the returned samples, sqrt(R/g) (resolve the fastest mode you analyse).
    dt, order :
        Step and order (2, 4 or 6) of the fast path; ``dt`` defaults to its own choice.
    progress : callable, optional
        Called with the fraction done after each of ``chunks`` pieces of the flight; finished
        pieces are kept if a later one fails.

    Returns
    -------
    Trajectory
    """
    y_start = require_finite_array("y0", y0)
    if y_start.shape != (STATE_SIZE,):
        raise InvalidParameterError(f"y0 must have shape (13,); got shape {y_start.shape}.")
    T = require_positive("t_end", t_end, "sqrt(R/g)")
    require_positive("sample_dt", sample_dt, "sqrt(R/g)")
    if method not in ("fast", "reference"):
        raise InvalidParameterError(f"method must be one of 'fast', 'reference'; got {method!r}.")
    if limits is None:  # upright is the sense the top starts in (down above an upward field)
        n_z0 = axis_of(y_start[6:10] / np.linalg.norm(y_start[6:10]))[2]
        limits = FlightLimits(up=1.0 if n_z0 >= 0 else -1.0)
    lim = limits
    n_samples = T / sample_dt
    if n_samples > MAX_SAMPLES:
        raise InvalidParameterError(
            f"t_end / sample_dt must be <= {MAX_SAMPLES:.0e} samples (memory); got "
            f"{T:g} / {sample_dt:g} = {n_samples:.3g}. Raise sample_dt."
        )
    n_chunks = max(1, int(chunks)) if progress is not None else 1
    edges = np.linspace(0.0, T, n_chunks + 1)
    times: list[FloatArray] = [np.array([0.0])]
    states: list[FloatArray] = [y_start[np.newaxis, :]]
    e0, jz0 = _invariants(system, y_start[np.newaxis, :])
    energies: list[FloatArray] = [e0]
    momenta: list[FloatArray] = [jz0]
    status = COMPLETED
    t_now = 0.0
    y_now = y_start
    for a, b in itertools.pairwise(edges):
        if method == "reference":
            t_seg, y_seg, status, t_now = _reference_segment(
                system, y_now, a, b, lim, sample_dt, rtol, atol
            )
            e_seg, jz_seg = _invariants(system, y_seg)
        else:
            t_seg, y_seg, e_seg, jz_seg, status, t_now = _fast_segment(
                system, y_now, a, b, lim, sample_dt, dt, order
            )
        if t_seg.size:
            times.append(t_seg)
            states.append(y_seg)
            energies.append(e_seg)
            momenta.append(jz_seg)
            y_now = y_seg[-1]
        if progress is not None:
            progress(float(t_now / T))
        if status != COMPLETED:
            break
    return Trajectory(
        t=np.concatenate(times),
        y=np.concatenate(states),
        status=STATUS_NAMES[status],
        t_survived=float(t_now if status != COMPLETED else T),
        energy_drift=_relative_drift(np.concatenate(energies)),
        jz_drift=_relative_drift(np.concatenate(momenta)),
        method=method,
    )


def _reference_segment(
    system: System,
    y0: FloatArray,
    t0: float,
    t1: float,
    limits: FlightLimits,
    sample_dt: float,
    rtol: float,
    atol: float,
) -> tuple[FloatArray, FloatArray, int, float]:
    kinds = (FLIPPED, FELL, ESCAPED)
    events = [_event(limits, k) for k in kinds]
    n = max(1, round((t1 - t0) / sample_dt))
    t_eval = np.linspace(t0, t1, n + 1)[1:]
    sol = solve_ivp(
        rhs,
        (t0, t1),
        y0,
        method="DOP853",
        rtol=rtol,
        atol=atol,
        t_eval=t_eval,
        events=events,
        args=(system,),
    )
    if sol.status == -1:
        raise InvalidParameterError(f"the reference integration failed: {sol.message}")
    status, t_end = COMPLETED, t1
    ts, ys = sol.t, sol.y.T
    for kind, t_ev, y_ev in zip(kinds, sol.t_events, sol.y_events, strict=True):
        if t_ev.size:
            status, t_end = kind, float(t_ev[0])
            ts = np.append(ts[ts < t_end], t_end)
            ys = np.vstack([ys[: ts.size - 1], y_ev[0]])
            break
    return ts, ys, status, t_end


def _fast_segment(
    system: System,
    y0: FloatArray,
    t0: float,
    t1: float,
    limits: FlightLimits,
    sample_dt: float,
    dt: float | None,
    order: int,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, int, float]:
    from hovertop.fastpath import fly

    flight = fly(system, y0, t1 - t0, dt=dt, order=order, sample_dt=sample_dt, limits=limits)
    t = flight.t + t0
    keep = t > t0
    return (
        t[keep],
        flight.y[keep],
        flight.energy[keep],
        flight.jz[keep],
        int(flight.status),
        float(t0 + flight.t_final),
    )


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
