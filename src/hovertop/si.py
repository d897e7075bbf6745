"""SI front end for a measured base: the spin window from the local field at the hover point.

A user who measured the on-axis field B, dB/dz and d2B/dz2 of their own base at the hover
height (or has Simon et al.'s B0, S and K, with d2B/dz2 = 2 K:
:meth:`LocalFieldTop.from_simon`), and knows the top's m, mu, I1 and I3, gets the spin window
in rad/s and rpm and the mode frequencies in Hz. The field may have either overall sign (the
top's moment is antiparallel to it). Conversion to the paper's units goes through
:class:`hovertop.units.Scales`, with R = |B / (dB/dz)| (the field's own length scale) and
B0 = m g R / mu, so that the top has mass 1 and moment 1; the results do not depend on this
choice (a tested invariance).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np

from hovertop._validation import FloatArray, require_nonnegative, require_positive, require_real
from hovertop.adiabatic import adiabatic_frequencies
from hovertop.errors import (
    ForceBalanceWarning,
    InvalidParameterError,
    NoEquilibriumError,
    VerticallyUnstableError,
)
from hovertop.fields.base import AxialField
from hovertop.presets import TopSI
from hovertop.stability import (
    Modes,
    Window,
    coefficients_from_arrays,
    mode_frequencies,
    spin_window_kernel,
    spin_windows,
)
from hovertop.top import Top
from hovertop.units import STANDARD_GRAVITY, Quantity, Scales, rad_per_s_to_rpm

__all__ = [
    "FORCE_BALANCE_TOLERANCE",
    "LocalFieldReport",
    "LocalFieldTop",
    "first_window_rpm",
    "local_field_report",
]

#: Relative mismatch between mu |dB/dz| and m g above which a warning is given (the issue's 1 %).
FORCE_BALANCE_TOLERANCE = 0.01


@dataclass(frozen=True, slots=True, kw_only=True)
class LocalFieldTop:
    """A top and the measured on-axis field at its hover point, in SI units.

    Parameters
    ----------
    mass_kg, moment_Am2, I1_kgm2, I3_kgm2 : float
        Mass (kg), magnetic moment (A m^2), transverse and axial moments of inertia (kg m^2).
    field_T, gradient_T_per_m, curvature_T_per_m2 : float
        B (T), dB/dz (T/m) and d2B/dz2 (T/m^2) on the axis at the hover point, any overall sign.
        The curvature is the second derivative itself: Simon, Heflinger & Ridgway write
        B_z = B0 + S z + K z^2 - K r^2/2, so their K is half of it (their Levitron's
        K = 1.12 T/m^2 is ``curvature_T_per_m2 = 2.24``); see :meth:`from_simon`.
    gravity_m_s2 : float
        g (m/s^2).
    """

    mass_kg: float
    moment_Am2: float
    I1_kgm2: float
    I3_kgm2: float
    field_T: float
    gradient_T_per_m: float
    curvature_T_per_m2: float
    gravity_m_s2: float = STANDARD_GRAVITY

    def __post_init__(self) -> None:
        require_positive("mass_kg", self.mass_kg, "kg")
        require_positive("moment_Am2", self.moment_Am2, "A m^2")
        require_nonnegative("I1_kgm2", self.I1_kgm2, "kg m^2")
        require_positive("I3_kgm2", self.I3_kgm2, "kg m^2")
        B = require_real("field_T", self.field_T, "T")
        dB = require_real("gradient_T_per_m", self.gradient_T_per_m, "T/m")
        d2B = require_real("curvature_T_per_m2", self.curvature_T_per_m2, "T/m^2")
        require_positive("gravity_m_s2", self.gravity_m_s2, "m/s^2")
        if B == 0.0:
            raise InvalidParameterError(
                "field_T must be non-zero (units of T): the top's moment aligns against it; "
                "got 0.0."
            )
        lift = -math.copysign(1.0, B) * dB * self.moment_Am2
        if lift <= 0.0:
            raise NoEquilibriumError(
                f"gradient_T_per_m must make |B| decrease upward (opposite sign to field_T) for "
                f"a repulsive lift; got field {B:g} T and gradient {dB:g} T/m, a force of "
                f"{lift:.4g} N on the top."
            )
        if math.copysign(1.0, B) * d2B <= 0.0:
            raise VerticallyUnstableError(
                "curvature_T_per_m2 must have the same sign as field_T (d2|B|/dz2 > 0) for "
                f"vertical stability (Eq. 11); got field {B:g} T and curvature {d2B:g} T/m^2."
            )

    @classmethod
    def from_top(
        cls, top: TopSI, field_T: float, gradient_T_per_m: float, curvature_T_per_m2: float
    ) -> LocalFieldTop:
        """A real top (see :mod:`hovertop.presets`) at a point with this on-axis field (SI)."""
        return cls(
            mass_kg=top.mass_kg,
            moment_Am2=top.moment_Am2,
            I1_kgm2=top.I1_kgm2,
            I3_kgm2=top.I3_kgm2,
            field_T=field_T,
            gradient_T_per_m=gradient_T_per_m,
            curvature_T_per_m2=curvature_T_per_m2,
        )

    @classmethod
    def from_simon(
        cls, top: TopSI, B0_T: float, S_T_per_m: float, K_T_per_m2: float
    ) -> LocalFieldTop:
        """A real top in a field given by Simon et al.'s coefficients (SI).

        Parameters
        ----------
        top : TopSI
        B0_T, S_T_per_m, K_T_per_m2 : float
            B0 (T), S (T/m) and K (T/m^2) of B_z = B0 + S z + K z^2 - K r^2/2 about the hover
            point (Simon, Heflinger & Ridgway, Am. J. Phys. 65, 286 (1997)); the curvature
            d2B/dz2 is 2 K.
        """
        return cls.from_top(top, B0_T, S_T_per_m, 2.0 * require_real("K_T_per_m2", K_T_per_m2))

    @property
    def scales(self) -> Scales:
        """Units with R = |B/B'| and B0 = m g R / mu (so that the top's mass is 1 m0)."""
        R = abs(self.field_T / self.gradient_T_per_m)
        B0 = self.mass_kg * self.gravity_m_s2 * R / self.moment_Am2
        return Scales(
            length_m=R, field_T=B0, moment_Am2=self.moment_Am2, gravity_m_s2=self.gravity_m_s2
        )

    @property
    def force_balance_ratio(self) -> float:
        """mu |dB/dz| / (m g): 1 at an exact equilibrium (Eq. 8)."""
        return self.moment_Am2 * abs(self.gradient_T_per_m) / (self.mass_kg * self.gravity_m_s2)

    def dimensionless(self) -> tuple[Top, AxialField]:
        """The top and the field in the paper's units (see :attr:`scales`)."""
        s = self.scales
        top = Top(
            mass=s.from_si(Quantity.MASS, self.mass_kg),
            I1=s.from_si(Quantity.INERTIA, self.I1_kgm2),
            I3=s.from_si(Quantity.INERTIA, self.I3_kgm2),
            moment=s.from_si(Quantity.MOMENT, self.moment_Am2),
        )
        field = AxialField(
            H=s.from_si(Quantity.FIELD, self.field_T),
            dH=s.from_si(Quantity.FIELD_GRADIENT, self.gradient_T_per_m),
            d2H=s.from_si(Quantity.FIELD_CURVATURE, self.curvature_T_per_m2),
        )
        return top, field


@dataclass(frozen=True, slots=True)
class LocalFieldReport:
    """Spin windows and mode frequencies of a :class:`LocalFieldTop`, in SI units.

    ``windows_rad_s`` in rad/s, ``windows_rpm`` in rpm; ``spin_rad_s`` is the spin at which the
    ``mode_frequencies_Hz`` (signed: the sense of rotation about the axis) were evaluated;
    ``vertical_Hz`` is the vertical mode (Eq. 11) and ``adiabatic_lateral_Hz`` the lateral
    frequency of the adiabatic trap (Eq. 1; NaN where it does not trap).
    """

    windows_rad_s: tuple[tuple[float, float], ...]
    windows_rpm: tuple[tuple[float, float], ...]
    spin_rad_s: float | None
    mode_frequencies_Hz: tuple[float, ...]
    mode_labels: tuple[str, ...]
    modes_stable: bool | None
    vertical_Hz: float
    adiabatic_lateral_Hz: float
    force_balance_ratio: float


def _window_pairs(windows: tuple[Window, ...], factor: float) -> tuple[tuple[float, float], ...]:
    return tuple((w.lower * factor, w.upper * factor) for w in windows)


def local_field_report(problem: LocalFieldTop, spin_rad_s: float | None = None) -> LocalFieldReport:
    """Spin window (rad/s, rpm) and mode frequencies (Hz) from the local field.

    Parameters
    ----------
    problem : LocalFieldTop
    spin_rad_s : float, optional
        Spin at which to give the mode frequencies, rad/s; by default the middle of the first
        window (none if there is no window).

    Warns
    -----
    ForceBalanceWarning
        If mu |dB/dz| and m g differ by more than 1 % (the top would not hover at this point).
    """
    ratio = problem.force_balance_ratio
    if abs(ratio - 1.0) > FORCE_BALANCE_TOLERANCE:
        lift_N = problem.moment_Am2 * abs(problem.gradient_T_per_m)
        weight_N = problem.mass_kg * problem.gravity_m_s2
        warnings.warn(
            f"the magnetic lift mu |dB/dz| = {lift_N:.5g} N differs from the weight "
            f"m g = {weight_N:.5g} N by {100 * (ratio - 1):+.3g} %: the top does not hover at "
            "this point (Eq. 8); the window is computed for the given field anyway.",
            ForceBalanceWarning,
            stacklevel=2,
        )
    top, field = problem.dimensionless()
    scales = problem.scales
    w0 = scales.factor(Quantity.FREQUENCY)
    windows = spin_windows(top, field)
    rad = _window_pairs(windows, w0)
    rpm = tuple((rad_per_s_to_rpm(lo), rad_per_s_to_rpm(hi)) for lo, hi in rad)
    spin = spin_rad_s
    if spin is None and windows:
        first = windows[0]
        spin = w0 * (
            0.5 * (first.lower + first.upper) if math.isfinite(first.upper) else 2.0 * first.lower
        )
    modes: Modes | None = None
    if spin is not None:
        modes = mode_frequencies(top, field, require_real("spin_rad_s", spin, "rad/s") / w0)
    vertical, lateral = adiabatic_frequencies(top, field)
    to_hz = w0 / (2.0 * math.pi)
    return LocalFieldReport(
        windows_rad_s=rad,
        windows_rpm=rpm,
        spin_rad_s=spin,
        mode_frequencies_Hz=tuple(float(np.real(f)) * to_hz for f in modes.frequencies)
        if modes
        else (),
        mode_labels=modes.labels if modes else (),
        modes_stable=modes.stable if modes else None,
        vertical_Hz=vertical * to_hz,
        adiabatic_lateral_Hz=lateral * to_hz,
        force_balance_ratio=ratio,
    )


def first_window_rpm(
    top: TopSI,
    field_T: FloatArray,
    gradient_T_per_m: FloatArray,
    curvature_T_per_m2: FloatArray,
) -> FloatArray:
    """The first spin window (rpm) of ``top`` at many on-axis fields at once (vectorised).

    Row i is ``local_field_report(LocalFieldTop.from_top(top, B[i], dB[i], d2B[i]))``'s
    ``windows_rpm[0]`` (to rounding), from one call of the window kernel for all of them
    instead of one report each (a Monte Carlo over a profile fit's covariance). Every row is
    converted with one :class:`~hovertop.units.Scales`, that of the first row
    :class:`LocalFieldTop` accepts.

    Parameters
    ----------
    top : TopSI
        The top (mass kg, moment A m^2, inertias kg m^2).
    field_T, gradient_T_per_m, curvature_T_per_m2 : ndarray, shape (n,)
        B (T), dB/dz (T/m) and d2B/dz2 (T/m^2) on the axis.

    Returns
    -------
    ndarray, shape (n, 2)
        [lower, upper] of the first window, rpm; NaN where there is none, or where
        :class:`LocalFieldTop` refuses the field (B = 0, no repulsive lift, or
        d2|B|/dz2 <= 0: vertically unstable), or a value is not finite.
    """
    B, dB, d2B = (
        np.asarray(v, dtype=np.float64).ravel()
        for v in (field_T, gradient_T_per_m, curvature_T_per_m2)
    )
    sign = np.copysign(1.0, B)
    with np.errstate(invalid="ignore"):
        ok = (
            np.isfinite(B)
            & np.isfinite(dB)
            & np.isfinite(d2B)
            & (B != 0.0)
            & (-sign * dB * top.moment_Am2 > 0.0)
            & (sign * d2B > 0.0)
        )
    if not np.any(ok):
        return np.full((B.size, 2), np.nan)
    # one unit system for every row (the first accepted row's, as local_field_report would
    # build it): the windows do not depend on the choice of R and B0 (tested invariance)
    first_ok = int(np.argmax(ok))
    s = LocalFieldTop.from_top(top, B[first_ok], dB[first_ok], d2B[first_ok]).scales
    H = s.from_si(Quantity.FIELD, np.where(ok, B, 1.0))
    dH = s.from_si(Quantity.FIELD_GRADIENT, np.where(ok, dB, 1.0))
    d2H = s.from_si(Quantity.FIELD_CURVATURE, np.where(ok, d2B, 1.0))
    flip = np.where(H > 0, -1.0, 1.0)  # the paper's sign, H < 0 (stability._paper_sign)
    coeffs = coefficients_from_arrays(
        s.from_si(Quantity.MASS, top.mass_kg),
        s.from_si(Quantity.MOMENT, top.moment_Am2),
        s.from_si(Quantity.INERTIA, top.I1_kgm2),
        s.from_si(Quantity.INERTIA, top.I3_kgm2),
        flip * H,
        flip * dH,
        flip * d2H,
    )
    first = spin_window_kernel(coeffs).windows[:, 0, :]
    rpm = rad_per_s_to_rpm(s.to_si(Quantity.FREQUENCY, first))
    return np.where(ok[:, None] & ~np.isnan(first[:, :1]), rpm, np.nan)
