"""Linear stability of the hovering top: the secular quartic and the spin window.

This implements Sec. 2.3 and Sec. 3 of Gov, Shtrikman & Thomas. Units are the paper's: g = R = 1,
frequencies and spins in sqrt(g/R), masses in m0 = mu H0/(g R), moments of inertia in m0 R^2,
fields in H0 (see :mod:`hovertop.fields`).

The lateral and tilt perturbations rotating as ``exp(i omega t)`` about the axis obey the
secular equation (Eq. 16)

.. math::
    2 m I_1 \\omega^4 - 2 m I_3 \\Omega_s \\omega^3 - \\mu (I_1 H'' + 2 m H) \\omega^2
    + \\mu I_3 \\Omega_s H'' \\omega - \\mu^2 (H'^2/2 - H H'') = 0,

written here as ``A4 w^4 + A2 w^2 + A0 + Omega_s (B3 w^3 + B1 w) = 0``. It is linear in the
spin, so ``Omega_s(omega) = -(A4 w^4 + A2 w^2 + A0) / (B3 w^3 + B1 w)`` (Eq. 17 once m g = mu H'
is used). The top is stable at a spin when all roots omega are real, that is when the
horizontal line ``Omega_s`` cuts the graph of ``Omega_s(omega)`` as many times as the degree
(4, or 3 when I1 = 0). The count changes only at the extrema of ``Omega_s(omega)``, which are
the positive roots u = omega^2 of a cubic: the window edges are these extremal values, exactly,
with no scan over spins.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from numpy.typing import ArrayLike

from hovertop._validation import FloatArray, require_nonnegative, require_real
from hovertop.errors import InvalidParameterError
from hovertop.fields.base import AxialField
from hovertop.top import Top

__all__ = [
    "BoundaryBranches",
    "Modes",
    "SecularCoefficients",
    "Window",
    "boundary_branches",
    "compiled_kernel",
    "damped_mode_growth_rates",
    "damped_secular_roots",
    "homogeneous_minimum_spin",
    "mode_frequencies",
    "secular_coefficients",
    "spin_of_frequency",
    "spin_window_kernel",
    "spin_windows",
]

BoolArray = npt.NDArray[np.bool_]
ComplexArray = npt.NDArray[np.complex128]

FAST_PRECESSION = "fast precession"
SLOW_PRECESSION = "slow precession"
VIBRATIONAL = "vibrational"
UNSTABLE = "unstable pair"


@dataclass(frozen=True, slots=True)
class Window:
    """Interval ``(lower, upper)`` of a control parameter for which hovering is stable.

    ``upper`` may be ``inf`` (e.g. the homogeneous field has no maximum spin) and ``lower`` may
    be 0 (the classical spin I1 = 0 has no minimum spin).
    """

    lower: float
    upper: float
    quantity: str = "spin"
    unit: str = "sqrt(g/R)"

    @property
    def width(self) -> float:
        """upper - lower, in ``unit``."""
        return self.upper - self.lower

    def __contains__(self, value: object) -> bool:
        return isinstance(value, int | float) and self.lower < float(value) < self.upper


@dataclass(frozen=True, slots=True)
class SecularCoefficients:
    """Coefficients of Eq. (16): ``A4 w^4 + A2 w^2 + A0 + Omega_s (B3 w^3 + B1 w) = 0``.

    Attributes may be floats or arrays of one shape (vectorised sweeps). Paper convention:
    H < 0 (the field at the top points down, the moment up).
    """

    A4: FloatArray
    A2: FloatArray
    A0: FloatArray
    B3: FloatArray
    B1: FloatArray

    def polynomial(self, spin: float) -> FloatArray:
        """Coefficients of the polynomial in omega at ``spin``, highest power first.

        Needs scalar coefficients (one hover point); the cubic when A4 = 0 (I1 = 0).
        """
        if np.ndim(self.A4) != 0:
            raise InvalidParameterError(
                "SecularCoefficients.polynomial needs scalar coefficients (one hover point); "
                f"got arrays of shape {np.shape(self.A4)}."
            )
        coeffs = np.array(
            [self.A4, self.B3 * spin, self.A2, self.B1 * spin, self.A0], dtype=np.float64
        )
        return coeffs[1:] if coeffs[0] == 0.0 else coeffs


def _paper_sign(field: AxialField) -> tuple[float, float, float]:
    """H, H', H'' flipped if needed so that H < 0 (flipping field and top is a symmetry)."""
    s = -1.0 if field.H > 0 else 1.0
    return s * field.H, s * field.dH, s * field.d2H


def secular_coefficients(top: Top, field: AxialField) -> SecularCoefficients:
    """Coefficients of the secular equation (Eq. 16) for ``top`` at a point with ``field``.

    Parameters
    ----------
    top : Top
        Mass (m0), moment (mu), I1 and I3 (m0 R^2).
    field : AxialField
        H (H0), H' (H0/R), H'' (H0/R^2) at the hover point; any overall sign (the top's moment
        is antiparallel to the field).
    """
    H, dH, d2H = _paper_sign(field)
    return coefficients_from_arrays(top.mass, top.moment, top.I1, top.I3, H, dH, d2H)


def coefficients_from_arrays(
    mass: ArrayLike,
    moment: ArrayLike,
    I1: ArrayLike,
    I3: ArrayLike,
    H: ArrayLike,
    dH: ArrayLike,
    d2H: ArrayLike,
) -> SecularCoefficients:
    """Vectorised Eq. (16) coefficients from arrays (paper sign convention, H < 0)."""
    m, mu = np.asarray(mass, dtype=float), np.asarray(moment, dtype=float)
    i1, i3 = np.asarray(I1, dtype=float), np.asarray(I3, dtype=float)
    h0, h1, h2 = (np.asarray(v, dtype=float) for v in (H, dH, d2H))
    return SecularCoefficients(
        A4=2.0 * m * i1,  # Eq. (16), omega^4
        A2=-mu * (i1 * h2 + 2.0 * m * h0),  # omega^2
        A0=-(mu**2) * (0.5 * h1 * h1 - h0 * h2),  # omega^0
        B3=-2.0 * m * i3,  # Omega_s omega^3
        B1=mu * i3 * h2,  # Omega_s omega
    )


def spin_of_frequency(coeffs: SecularCoefficients, omega: ArrayLike) -> FloatArray:
    """The spin at which ``omega`` is a mode frequency (Eq. 16 solved for Omega_s; Eq. 17).

    Parameters
    ----------
    coeffs : SecularCoefficients
    omega : array_like
        Mode frequency, units of sqrt(g/R) (either sign: the sense of rotation).

    Returns
    -------
    ndarray
        Omega_s, units of sqrt(g/R); odd in omega.
    """
    w = np.asarray(omega, dtype=float)
    w2 = w * w
    with np.errstate(divide="ignore", invalid="ignore"):
        return -((coeffs.A4 * w2 + coeffs.A2) * w2 + coeffs.A0) / (w * (coeffs.B3 * w2 + coeffs.B1))


def homogeneous_minimum_spin(top: Top, field: AxialField) -> float:
    """Minimum spin of a top in a homogeneous field, sqrt(4 mu |H| I1)/I3 (Sec. 3).

    This is the classical "sleeping top" bound, with the magnetic torque in place of gravity;
    units of sqrt(g/R).
    """
    return float(np.sqrt(4.0 * top.moment * abs(field.H) * top.I1) / top.I3)


# --------------------------------------------------------------------------------------------
# The vectorised kernel
# --------------------------------------------------------------------------------------------


def _real_cubic_roots(c3: FloatArray, c2: FloatArray, c1: FloatArray, c0: FloatArray) -> FloatArray:
    """Real roots of c3 u^3 + c2 u^2 + c1 u + c0, vectorised; shape (n, 3), NaN where absent.

    Written by hand because numpy and scipy have no vectorised polynomial root finder:
    ``numpy.roots`` takes one polynomial at a time. Closed forms (trigonometric for three real
    roots, Cardano's in its cancellation-free form for one) are polished by two Newton steps on
    the original cubic. Rows with c3 = 0 are solved as quadratics (the I1 = 0 limit).
    """
    n = c3.shape[0]
    out = np.full((n, 3), np.nan)
    cubic = c3 != 0.0
    if np.any(cubic):
        a = c3[cubic]
        b, c, d = c2[cubic] / a, c1[cubic] / a, c0[cubic] / a
        p = c - b * b / 3.0
        q = 2.0 * b**3 / 27.0 - b * c / 3.0 + d
        shift = -b / 3.0
        disc = (q / 2.0) ** 2 + (p / 3.0) ** 3
        roots = np.full((b.size, 3), np.nan)
        three = disc < 0.0
        if np.any(three):
            pt, qt = p[three], q[three]
            r = 2.0 * np.sqrt(-pt / 3.0)
            arg = np.clip(3.0 * qt / (pt * r), -1.0, 1.0)
            theta = np.arccos(arg) / 3.0
            trig = (
                np.stack([r * np.cos(theta - 2.0 * np.pi * k / 3.0) for k in range(3)], axis=1)
                + shift[three, None]
            )
            # The trigonometric roots are accurate to ~eps * max|root| in absolute terms, which
            # ruins the small roots when their sizes differ by many decades (I1 -> 0). Keep the
            # largest root, polish it, and get the other two from Vieta's relations
            # (r2 r3 = -d / r1, r2 + r3 = (c - r2 r3) / r1), solved without cancellation.
            bt, ct, dt = b[three], c[three], d[three]
            r1 = trig[np.arange(trig.shape[0]), np.argmax(np.abs(trig), axis=1)]
            for _ in range(3):
                f1 = ((r1 + bt) * r1 + ct) * r1 + dt
                fp1 = (3.0 * r1 + 2.0 * bt) * r1 + ct
                with np.errstate(divide="ignore", invalid="ignore"):
                    r1 = np.where(fp1 != 0.0, r1 - f1 / fp1, r1)
            with np.errstate(divide="ignore", invalid="ignore"):
                prod = -dt / r1
                total = (ct - prod) / r1
                disc2 = np.maximum(total * total - 4.0 * prod, 0.0)
                r2 = 0.5 * (total + np.copysign(np.sqrt(disc2), total))
                r3 = np.where(r2 != 0.0, prod / r2, 0.0)
            ok = r1 != 0.0
            trig[ok] = np.column_stack([r1, r2, r3])[ok]
            roots[three] = trig - shift[three, None]
        one = ~three
        if np.any(one):
            qo, po = q[one], p[one]
            big = -np.copysign(np.cbrt(np.abs(qo) / 2.0 + np.sqrt(disc[one])), qo)
            with np.errstate(divide="ignore", invalid="ignore"):
                t = np.where(big != 0.0, big - po / (3.0 * big), 0.0)
            roots[one, 0] = t
        roots = roots + shift[:, None]
        for _ in range(2):  # Newton polish on the monic cubic
            f = ((roots + b[:, None]) * roots + c[:, None]) * roots + d[:, None]
            fp = (3.0 * roots + 2.0 * b[:, None]) * roots + c[:, None]
            with np.errstate(divide="ignore", invalid="ignore"):
                step = np.where(fp != 0.0, f / fp, 0.0)
            roots = roots - step
        out[cubic] = roots
    quad = ~cubic & (c2 != 0.0)
    if np.any(quad):
        a, b, c = c2[quad], c1[quad], c0[quad]
        disc = b * b - 4.0 * a * c
        ok = disc >= 0.0
        sq = np.sqrt(np.where(ok, disc, 0.0))
        big = -0.5 * (b + np.copysign(sq, b))
        with np.errstate(divide="ignore", invalid="ignore"):
            r1 = np.where(ok, big / a, np.nan)
            r2 = np.where(ok & (big != 0.0), c / big, np.nan)
        out[quad, 0] = r1
        out[quad, 1] = r2
    return out


@dataclass(frozen=True, slots=True)
class KernelResult:
    """Raw output of :func:`spin_window_kernel` for n points (units of sqrt(g/R)).

    Attributes
    ----------
    windows : ndarray, shape (n, 2, 2)
        Up to two disjoint stable spin intervals ``[lower, upper]`` per point, NaN-padded, in
        increasing order. ``upper`` may be inf.
    extrema_omega, extrema_spin : ndarray, shape (n, 3)
        Positive frequencies where Omega_s(omega) is extremal and the extremal spins there,
        ordered by omega, NaN-padded.
    extrema_is_max : ndarray of bool, shape (n, 3)
        Whether each extremum is a local maximum.
    vertically_stable : ndarray of bool, shape (n,)
        H'' < 0 (B1 < 0); no window is reported where this fails.
    """

    windows: FloatArray
    extrema_omega: FloatArray
    extrema_spin: FloatArray
    extrema_is_max: BoolArray
    vertically_stable: BoolArray


def _limit_at_zero(c: SecularCoefficients) -> FloatArray:
    """lim Omega_s(omega) as omega -> 0+."""
    inf = np.inf
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(
            c.A0 != 0.0,
            np.sign(c.A0) * inf,  # -A0 / (B1 w) with B1 < 0, or -A0/(B3 w^3) with B3 < 0
            np.where(c.B1 != 0.0, -c.A2 / c.B1, np.where(c.A2 != 0.0, np.sign(c.A2) * inf, 0.0)),
        )


def _limit_at_infinity(c: SecularCoefficients) -> FloatArray:
    """lim Omega_s(omega) as omega -> inf: +inf for I1 > 0 (fast precession), else 0."""
    return np.where(c.A4 > 0.0, np.inf, 0.0)


#: Batches of at least this many points go to the compiled kernel
#: (:mod:`hovertop.compiled_windows`): there the time saved (about 1 us per point) pays for
#: importing numba and loading the cached kernel; smaller ones stay in numpy.
COMPILED_MIN_POINTS = 10_000

_EVERY_BATCH_COMPILED: ContextVar[bool] = ContextVar("every_batch_compiled", default=False)


@contextmanager
def compiled_kernel() -> Iterator[None]:
    """Within this context every batch, however small, goes to the compiled kernel.

    For callers that load numba anyway and call the kernel hundreds of times on a few points
    (``hovertop design``: the hover, the mass and temperature windows, the finite magnet),
    where the numpy kernel's ~1.5 ms of per-call overhead dominates and the compiled one
    takes microseconds. The two agree to rounding (1e-12 relative, tests/test_stability.py).
    The setting is per thread/context (a :class:`contextvars.ContextVar`) and restored on exit.
    """
    token = _EVERY_BATCH_COMPILED.set(True)
    try:
        yield
    finally:
        _EVERY_BATCH_COMPILED.reset(token)


def _crossings(ends: FloatArray, level: FloatArray) -> FloatArray:
    """Number of monotone pieces (between consecutive ``ends``) that cross ``level``."""
    lo = np.minimum(ends[:, :-1], ends[:, 1:])
    hi = np.maximum(ends[:, :-1], ends[:, 1:])
    lv = level[:, None]
    return np.sum((lo < lv) & (lv < hi), axis=1)


def spin_window_kernel(c: SecularCoefficients) -> KernelResult:
    """Exact spin windows for arrays of secular coefficients (vectorised).

    Parameters
    ----------
    c : SecularCoefficients
        Arrays of shape (n,) (paper sign convention; B3 < 0 always, B1 <= 0 when vertically
        stable).

    Returns
    -------
    KernelResult

    Notes
    -----
    ``dOmega_s/domega = 0`` reduces to the cubic in u = omega^2

    .. math:: -A_4 B_3 u^3 + (A_2 B_3 - 3 A_4 B_1) u^2 + (3 A_0 B_3 - A_2 B_1) u + A_0 B_1 = 0.

    Its positive roots split omega > 0 into monotone pieces. Because Omega_s(omega) is odd, the
    number of real modes at a spin S is the number of pieces that cross S plus the number that
    cross -S. That number is constant between the distinct values |Omega_s| at the extrema, so
    one test point per interval classifies it; the edges themselves are the extremal values.

    From :data:`COMPILED_MIN_POINTS` points on, the same method runs as a compiled per-point
    loop (:mod:`hovertop.compiled_windows`, numba), several times faster on large sweeps; the
    two agree to rounding. Below it, whole-array numpy (no compilation or numba import),
    except inside :func:`compiled_kernel`.
    """
    A4, A2, A0 = (np.atleast_1d(np.asarray(v, dtype=float)) for v in (c.A4, c.A2, c.A0))
    B3, B1 = (np.atleast_1d(np.asarray(v, dtype=float)) for v in (c.B3, c.B1))
    A4, A2, A0, B3, B1 = np.broadcast_arrays(A4, A2, A0, B3, B1)
    n = A4.shape[0]
    if (n >= COMPILED_MIN_POINTS or _EVERY_BATCH_COMPILED.get()) and A4.ndim == 1:
        from hovertop.compiled_windows import window_kernel

        windows, omega, spin, is_max, vertical = window_kernel(A4, A2, A0, B3, B1)
        return KernelResult(
            windows=windows,
            extrema_omega=omega,
            extrema_spin=spin,
            extrema_is_max=is_max,
            vertically_stable=vertical,
        )
    cc = SecularCoefficients(A4=A4, A2=A2, A0=A0, B3=B3, B1=B1)
    u = _real_cubic_roots(-A4 * B3, A2 * B3 - 3.0 * A4 * B1, 3.0 * A0 * B3 - A2 * B1, A0 * B1)
    u = np.where(u > 0.0, u, np.nan)
    u.sort(axis=1)  # NaN last
    omega = np.sqrt(u)
    spin = spin_of_frequency(
        SecularCoefficients(
            A4=A4[:, None], A2=A2[:, None], A0=A0[:, None], B3=B3[:, None], B1=B1[:, None]
        ),
        omega,
    )
    f0 = _limit_at_zero(cc)
    finf = _limit_at_infinity(cc)
    present = ~np.isnan(spin)
    ends = np.column_stack([f0, np.where(present, spin, finf[:, None]), finf])
    previous = np.column_stack([f0, ends[:, 1:3]])
    is_max = present & (spin > previous)

    # real roots needed: 4 (3 when I1 = 0), less the roots pinned at omega = 0 when A0 = 0
    # (and B1 = 0: the homogeneous field, whose lateral translation is neutral)
    degree = np.where(A4 > 0.0, 4, 3) - (A0 == 0.0) - ((A0 == 0.0) & (B1 == 0.0))
    breaks = np.where(present, np.abs(spin), np.nan)
    breaks = np.where(breaks > 0.0, breaks, np.nan)
    breaks.sort(axis=1)
    # interval test points: (0, b1), (b1, b2), (b2, b3), (b_last, inf)
    edges = np.column_stack([np.zeros(n), breaks, np.full(n, np.nan)])
    count_b = np.sum(~np.isnan(breaks), axis=1)
    edges[np.arange(n), count_b + 1] = np.inf
    windows = np.full((n, 2, 2), np.nan)
    n_windows = np.zeros(n, dtype=int)
    open_lower = np.full(n, np.nan)
    vertical = (B1 < 0.0) | ((B1 == 0.0) & (A0 == 0.0))  # homogeneous field counts as neutral
    for k in range(4):
        lo, hi = edges[:, k], edges[:, k + 1]
        valid = ~np.isnan(hi) & ~np.isnan(lo)
        test = np.where(np.isinf(hi), np.where(lo > 0, 2.0 * lo, 1.0), 0.5 * (lo + hi))
        test = np.where(valid, test, 1.0)
        count = _crossings(ends, test) + _crossings(ends, -test)
        stable = valid & (count == degree) & vertical
        # open a window where a stable run starts, close it where it ends
        starting = stable & np.isnan(open_lower)
        open_lower = np.where(starting, lo, open_lower)
        closing = ~stable & ~np.isnan(open_lower) & valid
        idx = np.minimum(n_windows, 1)
        rows = np.nonzero(closing)[0]
        windows[rows, idx[rows], 0] = open_lower[rows]
        windows[rows, idx[rows], 1] = lo[rows]
        n_windows = np.where(closing, n_windows + 1, n_windows)
        open_lower = np.where(closing, np.nan, open_lower)
        # last interval: close at its upper end
        last = stable & np.isinf(hi)
        rows = np.nonzero(last)[0]
        idx = np.minimum(n_windows, 1)
        windows[rows, idx[rows], 0] = open_lower[rows]
        windows[rows, idx[rows], 1] = np.inf
        n_windows = np.where(last, n_windows + 1, n_windows)
        open_lower = np.where(last, np.nan, open_lower)
    return KernelResult(
        windows=windows,
        extrema_omega=omega,
        extrema_spin=spin,
        extrema_is_max=is_max,
        vertically_stable=vertical,
    )


# --------------------------------------------------------------------------------------------
# Scalar front ends
# --------------------------------------------------------------------------------------------


def spin_windows(top: Top, field: AxialField) -> tuple[Window, ...]:
    """Stable spin intervals of ``top`` hovering where the axial field is ``field``.

    Parameters
    ----------
    top : Top
    field : AxialField
        On-axis H, H', H'' at the hover point (units H0, H0/R, H0/R^2).

    Returns
    -------
    tuple of Window
        Disjoint windows in increasing order, in units of sqrt(g/R); empty when no spin is
        stable (for example when H'' >= 0: the vertical mode, Eq. 11, is unstable).

    Examples
    --------
    The paper's Levitron-like disk (a = 0.25 R) at h = 0.55 R above the loop (Sec. 3):

    >>> from hovertop import CurrentLoop, Top, equilibrium_mass, spin_windows
    >>> loop = CurrentLoop()
    >>> top = Top.disk(mass=equilibrium_mass(loop, 0.55), radius=0.25)
    >>> [(round(w.lower, 2), round(w.upper, 2)) for w in spin_windows(top, loop.axial_field(0.55))]
    [(7.09, 19.32)]
    """
    result = spin_window_kernel(secular_coefficients(top, field))
    return tuple(
        Window(lower=float(lo), upper=float(hi)) for lo, hi in result.windows[0] if not np.isnan(lo)
    )


@dataclass(frozen=True, slots=True)
class BoundaryBranches:
    """The extrema of Omega_s(omega) that bound the stability region (Fig. 4), sqrt(g/R).

    Attributes are arrays over heights (NaN where a branch does not exist):

    - ``min1``: the minimum from the coupling of the two precession modes (largest omega);
    - ``min2``: the minimum from the coupling of the two vibrational modes, present above h_c1;
    - ``max``: the maximum from the coupling of slow precession with a vibrational mode.
    """

    min1: FloatArray
    min2: FloatArray
    max: FloatArray


def branches_from_kernel(result: KernelResult, has_fast_precession: FloatArray) -> BoundaryBranches:
    """Label the extrema of a kernel result as min1, min2 and max (see BoundaryBranches)."""
    spin, is_max = result.extrema_spin, result.extrema_is_max
    present = ~np.isnan(spin)
    is_min = present & ~is_max
    n = spin.shape[0]
    rows = np.arange(n)
    # the maximum: the largest local maximum
    max_spin = np.where(is_max, spin, -np.inf).max(axis=1)
    max_spin = np.where(np.isfinite(max_spin), max_spin, np.nan)
    max_index = np.where(is_max, np.arange(3)[None, :], -1).max(axis=1)
    # min1: the last extremum, if it is a minimum, for tops with a fast-precession mode
    last_index = np.sum(present, axis=1) - 1
    last_is_min = (last_index >= 0) & is_min[rows, np.maximum(last_index, 0)]
    min1 = np.where(
        last_is_min & has_fast_precession, spin[rows, np.maximum(last_index, 0)], np.nan
    )
    # min2: a minimum at smaller omega than the maximum
    before_max = is_min & (np.arange(3)[None, :] < max_index[:, None])
    min2 = np.where(before_max, spin, np.inf).min(axis=1)
    min2 = np.where(np.isfinite(min2), min2, np.nan)
    return BoundaryBranches(min1=min1, min2=min2, max=max_spin)


def boundary_branches(top: Top, field: AxialField) -> BoundaryBranches:
    """The branches Omega_min1, Omega_min2, Omega_max at one hover point (arrays of size 1)."""
    c = secular_coefficients(top, field)
    return branches_from_kernel(spin_window_kernel(c), np.atleast_1d(c.A4 > 0))


@dataclass(frozen=True, slots=True)
class Modes:
    """Mode frequencies at one spin (units of sqrt(g/R)), largest real part first.

    ``labels[i]`` names mode i: "fast precession", "slow precession", "vibrational", or
    "unstable pair" for a complex-conjugate pair (an exponentially growing mode). ``stable`` is
    True when every root is real (and H'' < 0, so the vertical mode is stable too).
    """

    spin: float
    frequencies: ComplexArray
    labels: tuple[str, ...]
    stable: bool


def mode_frequencies(top: Top, field: AxialField, spin: float) -> Modes:
    """Roots of the secular equation (Eq. 16) at one spin, labelled as in the paper (Fig. 2).

    Parameters
    ----------
    top : Top
    field : AxialField
        H, H', H'' at the hover point.
    spin : float
        Omega_s, units of sqrt(g/R).

    Returns
    -------
    Modes

    Notes
    -----
    Labels follow the monotone pieces of Omega_s(omega): beyond the minimum Omega_min1 lies the
    fast precession (omega -> (I3/I1) Omega_s), between the maximum and Omega_min1 the slow
    precession (omega ~ mu |H| / (I3 Omega_s)), and below the maximum (or at negative omega)
    the two vibrational modes.
    """
    s = require_real("spin", spin, "sqrt(g/R)")
    c = secular_coefficients(top, field)
    roots = np.roots(c.polynomial(s)).astype(np.complex128)
    order = np.argsort(-roots.real, kind="stable")
    roots = roots[order]
    kernel = spin_window_kernel(c)
    branches = branches_from_kernel(kernel, np.atleast_1d(c.A4 > 0))
    omega, spins = kernel.extrema_omega[0], kernel.extrema_spin[0]
    w_top = np.inf
    w_bottom = 0.0
    if not np.isnan(branches.min1[0]):
        w_top = float(omega[np.nanargmin(np.abs(spins - branches.min1[0]))])
    if not np.isnan(branches.max[0]):
        w_bottom = float(omega[np.nanargmin(np.abs(spins - branches.max[0]))])
    sense = 1.0 if s >= 0 else -1.0  # Omega_s(omega) is odd: a negative spin mirrors omega
    labels = []
    scale = max(1.0, float(np.max(np.abs(roots)))) if roots.size else 1.0
    for r in roots:
        if abs(r.imag) > 1e-9 * scale:
            labels.append(UNSTABLE)
            continue
        w = sense * r.real
        if w > w_top:
            labels.append(FAST_PRECESSION)
        elif w > w_bottom:
            labels.append(SLOW_PRECESSION)
        else:
            labels.append(VIBRATIONAL)
    stable = bool(UNSTABLE not in labels and kernel.vertically_stable[0])
    return Modes(spin=s, frequencies=roots, labels=tuple(labels), stable=stable)


# --------------------------------------------------------------------------------------------
# Eq. (16) with friction
# --------------------------------------------------------------------------------------------


def damped_secular_roots(
    top: Top, field: AxialField, spin: float, translational: float = 0.0, tilt: float = 0.0
) -> ComplexArray:
    """Roots omega of the secular equation (Eq. 16) with translational and tilt drag.

    Parameters
    ----------
    top : Top
    field : AxialField
        H, H', H'' at the hover point.
    spin : float
        Omega_s, units of sqrt(g/R).
    translational, tilt : float
        c_t/m and the tilt drag / I1 (:class:`hovertop.damping.Damping`), units of sqrt(g/R)
        (>= 0).

    Returns
    -------
    ndarray of complex, shape (4,) (3 when I1 = 0)
        Modes xi, zeta ~ exp(i omega t); Re omega is the signed frequency, -Im omega the
        growth rate (sqrt(g/R), positive = growing).

    Notes
    -----
    Eq. (16) factorises as 2 (m w^2 - mu H''/2)(I1 w^2 - I3 Omega_s w - mu H) - mu^2 H'^2/2 = 0
    (paper signs, H < 0). The drag -m c v on xi = x + i y and the torque -I1 beta omega_perp
    on zeta = n_x + i n_y enter as m xi'' + m c xi' and I1 zeta'' + I1 beta zeta', i.e.
    m w^2 -> m w^2 - i m c w and I1 w^2 -> I1 w^2 - i I1 beta w.
    """

    s = require_real("spin", spin, "sqrt(g/R)")
    c = require_nonnegative("translational", translational, "sqrt(g/R)")
    b = require_nonnegative("tilt", tilt, "sqrt(g/R)")
    H, dH, d2H = _paper_sign(field)
    m, mu, I1, I3 = top.mass, top.moment, top.I1, top.I3
    lateral = np.array([m, -1j * m * c, -mu * d2H / 2.0])
    tilting = np.array([I1, -1j * I1 * b - I3 * s, -mu * H])
    poly = 2.0 * np.polymul(lateral, tilting)
    poly[-1] -= mu * mu * dH * dH / 2.0
    return np.roots(np.trim_zeros(poly, "f")).astype(np.complex128)


def damped_mode_growth_rates(
    top: Top, field: AxialField, spin: float, translational: float = 0.0, tilt: float = 0.0
) -> FloatArray:
    """Growth rates -Im omega of the damped Eq. (16), in the order of :func:`mode_frequencies`.

    Each undamped root (``mode_frequencies(top, field, spin).frequencies``) is paired with a
    damped root so that the total distance is least (all pairings of the 4 roots are tried).
    Units of sqrt(g/R); positive = growing.
    """
    undamped = mode_frequencies(top, field, spin).frequencies
    damped = damped_secular_roots(top, field, spin, translational, tilt)
    if damped.size != undamped.size:  # pragma: no cover - same degree by construction
        raise ValueError("the damped and undamped secular equations differ in degree")
    best = min(
        itertools.permutations(range(damped.size)),
        key=lambda p: float(np.sum(np.abs(damped[list(p)] - undamped))),
    )
    return np.asarray(-damped[list(best)].imag, dtype=float)
