"""Air friction on the hovering top, in SI: air properties, spin-down torque, hover time.

A Levitron flight ends because air slows the spin until it leaves the window: the top "will
float for over 2 min until air drag slows the spin to about 1000 rpm" (Simon, Heflinger &
Ridgway, Am. J. Phys. 65, 286 (1997)). This module gives, in SI units,

- the air: density from temperature and pressure (ideal gas, optional humidity), dynamic
  viscosity by Sutherland's law, kinematic viscosity;
- the spin-down torque of the top about its axis, T = k |Omega|^p, for three regimes of the
  Reynolds number Re = Omega a^2 / nu (a: the top's radius):

  ========== ====================================== ===== =====================================
  law        torque (both faces)                     p     regime
  ========== ====================================== ===== =====================================
  laminar    0.616 pi rho nu^(1/2) a^4 Omega^(3/2)   3/2   100 <= Re <= 3e5 (boundary layer)
  stokes     (32/3) mu a^3 Omega                     1     Re <= 1 (creeping flow)
  turbulent  0.073 rho nu^(1/5) a^(23/5) Omega^(9/5)  9/5   Re >= 3e5
  ========== ====================================== ===== =====================================

  each multiplied by a shape factor for a top that is not a flat disk;
- the linear translational drag c_t and tilt drag c_r on the transverse angular velocity
  (documented estimates, :meth:`AirModel.translational_drag`, :meth:`AirModel.tilt_drag`);
- :func:`air_damping`: those coefficients as a :class:`~hovertop.damping.Damping` in the
  paper's units, through :class:`~hovertop.units.Scales` only;
- :func:`hover_time` and :func:`spin_down_curve`: the quasi-static spin-down
  I3 dOmega/dt = -T(Omega) from a launch spin to the lower edge of the spin window.

Sources of the coefficients
---------------------------
- Dry air: R_d = R / M_d with R = 8.314462618 J/(mol K) (CODATA, ``scipy.constants.R``) and
  M_d = 28.9647 g/mol (U.S. Standard Atmosphere 1976; ISO 2533); water vapour
  M_w = 18.01528 g/mol. Moist air: rho = (p - p_v)/(R_d T) + p_v/(R_v T), p_v = RH p_sat(T),
  p_sat by Buck's formula, p_sat = 611.21 exp((18.678 - t/234.5) t/(257.14 + t)) Pa, t in
  degrees C (A. L. Buck, J. Appl. Meteor. 20, 1527 (1981); 0.05 % from -40 to 50 C). Humidity
  changes the viscosity by under 2 % at room temperature; it is neglected there.
- Sutherland's law mu = mu_ref (T/T_ref)^(3/2) (T_ref + S)/(T + S), mu_ref = 1.716e-5 Pa s,
  T_ref = 273.15 K, S = 110.4 K (F. M. White, *Viscous Fluid Flow*, 3rd ed., Table 1-2;
  about 2 % from 170 to 1900 K).
- Laminar: von Karman's similarity solution of the rotating disk (T. von Karman, Z. angew.
  Math. Mech. 1, 233 (1921)), solved accurately by W. G. Cochran, Proc. Camb. Phil. Soc. 30,
  365 (1934): the azimuthal wall shear is tau = mu r Omega sqrt(Omega/nu) G'(0) with
  G'(0) = -0.6159, so one face carries (pi/2) 0.6159 rho nu^(1/2) a^4 Omega^(3/2) and both
  faces T = 0.616 pi rho nu^(1/2) a^4 Omega^(3/2). Check against H. Schlichting,
  *Boundary-Layer Theory* (7th ed., Ch. V; Schlichting & Gersten, 8th ed., Sec. 5.3.2): the
  free disk's moment coefficient C_M = T / ((1/2) rho Omega^2 a^5) = 3.87 Re^(-1/2) (both
  faces), so T = (3.87/2) rho nu^(1/2) a^4 Omega^(3/2); 0.6159 pi = 1.9349 and
  3.87/2 = 1.935: the two agree to 1e-4, the rounding of 3.87 (tests/test_air.py solves
  von Karman's equations and recovers G'(0)). The boundary-layer picture needs a thin layer,
  sqrt(nu/Omega) << a, i.e. Re >> 1 (edge effects are O(Re^(-1/2)): below 10 % for
  Re > 100); a free disk's boundary layer turns turbulent near Re = 3e5 (Theodorsen &
  Regier, NACA Rep. 793 (1944); Schlichting, Ch. XXI).
- Stokes: a thin disk turning about its axis in creeping flow, T = (32/3) mu a^3 Omega
  (G. B. Jeffery, Proc. London Math. Soc. 14, 327 (1915); Happel & Brenner, *Low Reynolds
  number hydrodynamics* (1965)); the same for a thin disk turning about a diameter.
- Turbulent: C_M = 0.146 Re^(-1/5) (both faces; von Karman 1921 with the 1/7-power law,
  Schlichting, Ch. XXI, the free disk in turbulent flow), i.e.
  T = 0.073 rho nu^(1/5) a^(23/5) Omega^(9/5).
- Translational drag on a disk: Stokes, 16 mu a broadside (along the axis) and (32/3) mu a
  edgewise (Lamb, *Hydrodynamics*, 6th ed., Sec. 339; Happel & Brenner), plus pressure drag
  (1/2) rho C_D pi a^2 v^2 with C_D = 1.17 for a flat disk broadside (S. F. Hoerner,
  *Fluid-Dynamic Drag* (1965), Ch. 3), linearised at a reference speed (below).

Linearising a quadratic drag: a force c v|v| on a harmonic motion v = V sin(w t) dissipates
per cycle what a linear force c_eq v does with c_eq = (8/(3 pi)) c V (equal work per cycle).
The hover's oscillations are slow and small (about 1 mm at 1-2 Hz: V ~ 1 cm/s), so the
default reference speed is 0.01 m/s; with it the quadratic and Stokes parts of the Levitron's
c_t are comparable, and c_t/m ~ 4e-4 1/s: slow next to the spin-down.

Every function takes and returns SI (m, s, kg, K, Pa, rad/s, N m); only :func:`air_damping`
returns the paper's units.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field, replace
from functools import cache
from typing import Literal

import numpy as np
from scipy import constants

from hovertop._validation import require_in_range, require_nonnegative, require_positive
from hovertop.damping import Damping
from hovertop.errors import HovertopWarning, InvalidParameterError
from hovertop.presets import LEVITRON_TOP_SIMON, TopSI
from hovertop.units import Quantity, Scales, rad_per_s_to_rpm, rpm_to_rad_per_s

__all__ = [
    "AIR_PRESETS",
    "LAWS",
    "Air",
    "AirModel",
    "AirRegimeWarning",
    "HoverTime",
    "LevitronCalibration",
    "SpinDown",
    "air_damping",
    "air_from_table",
    "air_preset",
    "equivalent_radius",
    "hover_time",
    "levitron_calibration",
    "load_air",
    "regime_of",
    "spin_down_curve",
]

#: Molar mass of dry air, kg/mol (U.S. Standard Atmosphere 1976; ISO 2533).
M_DRY_AIR: float = 28.9647e-3
#: Molar mass of water, kg/mol.
M_WATER: float = 18.01528e-3
#: Specific gas constant of dry air, J/(kg K): R / M_d = 287.05.
R_DRY_AIR: float = constants.R / M_DRY_AIR
#: Specific gas constant of water vapour, J/(kg K): 461.5.
R_WATER_VAPOUR: float = constants.R / M_WATER
#: Sutherland's law for air (White, Viscous Fluid Flow, Table 1-2): mu_ref (Pa s), T_ref (K),
#: S (K).
SUTHERLAND_MU_REF: float = 1.716e-5
SUTHERLAND_T_REF: float = 273.15
SUTHERLAND_S: float = 110.4
#: -G'(0) of von Karman's rotating disk, Cochran (1934).
KARMAN_G0: float = 0.6159
#: Free-disk moment coefficients (both faces), Schlichting: laminar C_M = 3.87 Re^(-1/2),
#: turbulent C_M = 0.146 Re^(-1/5).
CM_LAMINAR: float = 3.87
CM_TURBULENT: float = 0.146
#: Stokes torque of a thin disk (axis or diameter), T = (32/3) mu a^3 Omega (Jeffery 1915).
STOKES_DISK_TORQUE: float = 32.0 / 3.0
#: Stokes drag of a thin disk moving broadside, F = 16 mu a v (Lamb, Sec. 339).
STOKES_DISK_BROADSIDE: float = 16.0
#: Pressure drag coefficient of a flat disk broadside (Hoerner 1965).
DISK_DRAG_COEFFICIENT: float = 1.17
#: Equal-work linearisation of c v|v| on a harmonic motion of amplitude V: c_eq = (8/3pi) c V.
QUADRATIC_TO_LINEAR: float = 8.0 / (3.0 * math.pi)
#: Reynolds numbers (Re = Omega a^2 / nu) bounding the laws: Stokes below RE_STOKES_MAX,
#: the laminar boundary layer from RE_LAMINAR_MIN to RE_TRANSITION, turbulent above.
RE_STOKES_MAX: float = 1.0
RE_LAMINAR_MIN: float = 100.0
RE_TRANSITION: float = 3e5

#: Standard sea-level atmosphere: 101 325 Pa, and a room at 20 C.
STANDARD_PRESSURE_PA: float = constants.atm
ROOM_TEMPERATURE_C: float = 20.0

Law = Literal["laminar", "stokes", "turbulent"]
#: The spin-down laws and their exponents p in T = k |Omega|^p.
LAWS: dict[str, float] = {"laminar": 1.5, "stokes": 1.0, "turbulent": 1.8}


class AirRegimeWarning(HovertopWarning):
    """A spin-down law used outside the Reynolds numbers where it holds."""


# --------------------------------------------------------------------------------------------
# Air
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, kw_only=True)
class Air:
    """Still air at a temperature, pressure and relative humidity.

    Parameters
    ----------
    temperature_C : float
        Temperature, degrees Celsius (-50 to 100).
    pressure_Pa : float
        Absolute pressure, Pa (1e3 to 2e5; 101325 at sea level).
    relative_humidity : float
        0 (dry, the default) to 1 (saturated); enters the density only.
    """

    temperature_C: float = ROOM_TEMPERATURE_C
    pressure_Pa: float = STANDARD_PRESSURE_PA
    relative_humidity: float = 0.0

    def __post_init__(self) -> None:
        require_in_range("temperature_C", self.temperature_C, -50.0, 100.0, "C")
        require_in_range("pressure_Pa", self.pressure_Pa, 1e3, 2e5, "Pa")
        require_in_range("relative_humidity", self.relative_humidity, 0.0, 1.0, "1")
        if self.vapour_pressure_Pa >= self.pressure_Pa:
            raise InvalidParameterError(
                f"relative_humidity {self.relative_humidity!r} at {self.temperature_C!r} C "
                f"needs a vapour pressure {self.vapour_pressure_Pa:.4g} Pa below the pressure "
                f"{self.pressure_Pa!r} Pa; lower one of them."
            )

    @property
    def temperature_K(self) -> float:
        """Absolute temperature, K."""
        return self.temperature_C + constants.zero_Celsius

    @property
    def vapour_pressure_Pa(self) -> float:
        """Partial pressure of water vapour, RH p_sat(T) (Buck 1981), Pa."""
        t = self.temperature_C
        return self.relative_humidity * 611.21 * math.exp((18.678 - t / 234.5) * t / (257.14 + t))

    @property
    def density_kg_m3(self) -> float:
        """rho = (p - p_v)/(R_d T) + p_v/(R_v T), kg/m^3 (ideal gases; 1.204 at 20 C, dry)."""
        T, pv = self.temperature_K, self.vapour_pressure_Pa
        return (self.pressure_Pa - pv) / (R_DRY_AIR * T) + pv / (R_WATER_VAPOUR * T)

    @property
    def viscosity_Pa_s(self) -> float:
        """Dynamic viscosity mu by Sutherland's law, Pa s (1.81e-5 at 20 C)."""
        T = self.temperature_K
        return (
            SUTHERLAND_MU_REF
            * (T / SUTHERLAND_T_REF) ** 1.5
            * (SUTHERLAND_T_REF + SUTHERLAND_S)
            / (T + SUTHERLAND_S)
        )

    @property
    def kinematic_viscosity_m2_s(self) -> float:
        """nu = mu / rho, m^2/s (1.51e-5 at 20 C, dry, sea level)."""
        return self.viscosity_Pa_s / self.density_kg_m3


# --------------------------------------------------------------------------------------------
# Spin-down torque
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Regime:
    """Whether a spin-down law holds at a Reynolds number.

    ``reynolds`` = Omega a^2 / nu (pure number); ``regime`` the flow there ("stokes",
    "intermediate", "laminar" or "turbulent"); ``ok`` whether ``law`` applies; ``note`` one
    line saying so.
    """

    law: str
    reynolds: float
    regime: str
    ok: bool
    note: str


def regime_of(law: str, reynolds: float) -> Regime:
    """The flow regime at ``reynolds`` (= Omega a^2/nu) and whether ``law`` holds there."""
    re_ = require_nonnegative("reynolds", reynolds, "1")
    if re_ <= RE_STOKES_MAX:
        regime = "stokes"
    elif re_ < RE_LAMINAR_MIN:
        regime = "intermediate"
    elif re_ <= RE_TRANSITION:
        regime = "laminar"
    else:
        regime = "turbulent"
    ok = regime == law
    if ok:
        note = f"Re = {re_:.3g}: the {law} law holds"
    elif regime == "intermediate":
        note = (
            f"Re = {re_:.3g} lies between the Stokes ({RE_STOKES_MAX:g}) and boundary-layer "
            f"({RE_LAMINAR_MIN:g}) regimes: the {law} law is only an estimate there"
        )
    else:
        note = f"Re = {re_:.3g} is in the {regime} regime: the {law} law does not hold there"
    return Regime(law, re_, regime, ok, note)


@dataclass(frozen=True, slots=True)
class SpinDown:
    """The spin-down torque T = k |Omega|^p of one top in one air.

    ``k`` in N m s^p, ``exponent`` p, ``law`` its name, ``radius_m`` the top's radius a (m),
    ``kinematic_viscosity_m2_s`` nu (for the Reynolds number Omega a^2/nu).
    """

    law: str
    k: float
    exponent: float
    radius_m: float
    kinematic_viscosity_m2_s: float

    def torque(self, omega_rad_s: float) -> float:
        """Torque opposing the spin, N m, at ``omega_rad_s`` (rad/s, >= 0)."""
        return self.k * abs(omega_rad_s) ** self.exponent

    def reynolds(self, omega_rad_s: float) -> float:
        """Re = |Omega| a^2 / nu (pure number)."""
        return abs(omega_rad_s) * self.radius_m**2 / self.kinematic_viscosity_m2_s

    def regime(self, omega_rad_s: float) -> Regime:
        """:func:`regime_of` this law at ``omega_rad_s`` (rad/s)."""
        return regime_of(self.law, self.reynolds(omega_rad_s))


@dataclass(frozen=True, slots=True, kw_only=True)
class AirModel:
    """Air and the laws of its friction on a top.

    Parameters
    ----------
    air : Air
        Temperature, pressure, humidity.
    law : {"laminar", "stokes", "turbulent"}
        Spin-down law (module docstring); "laminar" for every real hovering top.
    shape_factor : float
        Multiplies the flat disk's spin-down torque (rim, stem, a curved face); > 0.
    oscillation_speed_m_s : float
        Reference speed V at which the quadratic drags are linearised, m/s (> 0).
    launch_spin_rpm : float or None
        Launch spin for a design's report, rpm (None: the middle of the window).
    radius_m : float or None
        The top's radius a, m (None: :func:`equivalent_radius` of the top).
    name : str
        Where the model came from (a preset's name, "file", ...).
    """

    air: Air = field(default_factory=Air)
    law: str = "laminar"
    shape_factor: float = 1.0
    oscillation_speed_m_s: float = 0.01
    launch_spin_rpm: float | None = None
    radius_m: float | None = None
    name: str = "flat-disk"

    def __post_init__(self) -> None:
        if self.law not in LAWS:
            raise InvalidParameterError(f"law must be one of {', '.join(LAWS)}; got {self.law!r}.")
        require_in_range("shape_factor", self.shape_factor, 1e-3, 1e3, "1")
        require_in_range("oscillation_speed_m_s", self.oscillation_speed_m_s, 1e-6, 10.0, "m/s")
        if self.launch_spin_rpm is not None:
            require_in_range("launch_spin_rpm", self.launch_spin_rpm, 1e-3, 1e6, "rpm")
        if self.radius_m is not None:
            require_in_range("radius_m", self.radius_m, 1e-6, 100.0, "m")

    def spin_down(self, radius_m: float) -> SpinDown:
        """Spin-down torque of a top of radius ``radius_m`` (m) in this air (both faces)."""
        a = require_positive("radius_m", radius_m, "m")
        rho, mu = self.air.density_kg_m3, self.air.viscosity_Pa_s
        nu = mu / rho
        if self.law == "laminar":  # von Karman / Cochran: 0.616 pi rho nu^1/2 a^4
            k = KARMAN_G0 * math.pi * rho * math.sqrt(nu) * a**4
        elif self.law == "stokes":  # Jeffery: (32/3) mu a^3
            k = STOKES_DISK_TORQUE * mu * a**3
        else:  # C_M (1/2) rho Omega^2 a^5 with C_M = 0.146 (Omega a^2/nu)^(-1/5)
            k = 0.5 * CM_TURBULENT * rho * nu**0.2 * a**4.6
        return SpinDown(self.law, self.shape_factor * k, LAWS[self.law], a, nu)

    def translational_drag(self, radius_m: float) -> float:
        """c_t of the drag force -c_t v on a disk of radius ``radius_m``, kg/s.

        Stokes broadside, 16 mu a (Lamb Sec. 339), plus the pressure drag
        (1/2) rho C_D pi a^2 v^2 (C_D = 1.17, Hoerner) linearised at ``oscillation_speed_m_s``
        by equal work per cycle, (8/3pi) (1/2) rho C_D pi a^2 V. The broadside value holds for
        the vertical motion; the lateral one (edgewise, Stokes (32/3) mu a, no pressure drag)
        is slower: this is an upper estimate of it.
        """
        a = require_positive("radius_m", radius_m, "m")
        rho, mu, V = self.air.density_kg_m3, self.air.viscosity_Pa_s, self.oscillation_speed_m_s
        stokes = STOKES_DISK_BROADSIDE * mu * a
        quadratic = QUADRATIC_TO_LINEAR * 0.5 * rho * DISK_DRAG_COEFFICIENT * math.pi * a * a * V
        return stokes + quadratic

    def tilt_drag(self, radius_m: float) -> float:
        """c_r of the torque -c_r omega_perp on a disk turning about a diameter, N m s.

        Stokes, (32/3) mu a^3 (Jeffery 1915), plus the pressure drag of the flapping faces,
        integral of (1/2) rho C_D (w x)^2 |x| dA = (4/15) rho C_D a^5 w^2 (x: distance from
        the diameter; integral of |x|^3 over the disk = 8 a^5/15), linearised at the angular
        speed w = V/a of the reference speed V: (8/3pi) (4/15) rho C_D a^4 V.
        """
        a = require_positive("radius_m", radius_m, "m")
        rho, mu, V = self.air.density_kg_m3, self.air.viscosity_Pa_s, self.oscillation_speed_m_s
        stokes = STOKES_DISK_TORQUE * mu * a**3
        quadratic = QUADRATIC_TO_LINEAR * (4.0 / 15.0) * rho * DISK_DRAG_COEFFICIENT * a**4 * V
        return stokes + quadratic


def equivalent_radius(top: TopSI) -> float:
    """Radius a of the uniform disk with the top's mass and I3: sqrt(2 I3 / m), m.

    Exact for a disk top; for a ring, a stem or washers the true outer radius differs, and
    the shape factor absorbs the difference (or give ``radius_m``).
    """
    return math.sqrt(2.0 * top.I3_kgm2 / top.mass_kg)


def _radius(model: AirModel, top: TopSI, radius_m: float | None) -> float:
    if radius_m is not None:
        return require_positive("radius_m", radius_m, "m")
    return model.radius_m if model.radius_m is not None else equivalent_radius(top)


def air_damping(
    model: AirModel, top: TopSI, scales: Scales, radius_m: float | None = None
) -> Damping:
    """The friction of ``model`` on ``top`` as a :class:`Damping` in the paper's units.

    ``translational`` = c_t/m and ``tilt`` = c_r/I1 (0 when I1 = 0) are rates, converted with
    ``Quantity.RATE``; ``spin`` = k converted with :meth:`Scales.spin_down_factor` (p =
    ``spin_exponent``). ``radius_m`` (m) overrides the model's and :func:`equivalent_radius`.
    """
    a = _radius(model, top, radius_m)
    sd = model.spin_down(a)
    rate_t = model.translational_drag(a) / top.mass_kg
    rate_r = model.tilt_drag(a) / top.I1_kgm2 if top.I1_kgm2 > 0 else 0.0
    return Damping(
        translational=scales.from_si(Quantity.RATE, rate_t),
        tilt=scales.from_si(Quantity.RATE, rate_r),
        spin=sd.k / scales.spin_down_factor(sd.exponent),
        spin_exponent=sd.exponent,
    )


# --------------------------------------------------------------------------------------------
# Hover time
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class HoverTime:
    """Quasi-static spin-down from a launch spin to the lower edge of the window (SI).

    ``time_s``: seconds until the spin falls to ``fall_rad_s`` (None when the launch is
    outside the window); ``status``: "ok", "below_window" (launched at or below the lower
    edge: it does not hover) or "above_window" (above the upper edge: unstable there);
    ``method``: "closed form" or "quadrature"; ``regime_launch``/``regime_fall``: the
    Reynolds numbers and whether the law holds at both ends; ``message``: one line.
    """

    launch_rad_s: float
    fall_rad_s: float
    upper_rad_s: float
    time_s: float | None
    status: str
    method: str
    spin_down: SpinDown
    I3_kgm2: float
    regime_launch: Regime
    regime_fall: Regime
    message: str

    @property
    def regime_ok(self) -> bool:
        """Whether the law holds at the launch and at the fall spin."""
        return self.regime_launch.ok and self.regime_fall.ok


def _closed_form_time(I3: float, sd: SpinDown, w0: float, w1: float) -> float:
    """t from I3 dOmega/dt = -k Omega^p, Omega0 -> Omega1, s (closed form for any p)."""
    p, k = sd.exponent, sd.k
    if p == 1.0:
        return I3 / k * math.log(w0 / w1)
    return I3 / (k * (p - 1.0)) * (w1 ** (1.0 - p) - w0 ** (1.0 - p))


def hover_time(
    I3_kgm2: float,
    spin_down: SpinDown,
    launch_rad_s: float,
    fall_rad_s: float,
    upper_rad_s: float = math.inf,
    *,
    warn: bool = True,
) -> HoverTime:
    """Time for the spin to fall from ``launch_rad_s`` to ``fall_rad_s`` (rad/s), s.

    Quasi-static: I3 dOmega/dt = -T(Omega) (the nutation and precession carry a negligible
    share of the angular momentum). For the laminar law (p = 3/2) the closed form

        t = (2 I3 / k) (Omega_1^(-1/2) - Omega_0^(-1/2));

    for the other laws the quadrature t = integral from Omega_1 to Omega_0 of I3 / T(Omega)
    (scipy.integrate.quad). The regime (Reynolds number) is checked at both ends; with
    ``warn`` an :class:`AirRegimeWarning` says where the law does not hold.
    """
    I3 = require_positive("I3_kgm2", I3_kgm2, "kg m^2")
    w0 = require_positive("launch_rad_s", launch_rad_s, "rad/s")
    w1 = require_positive("fall_rad_s", fall_rad_s, "rad/s")
    sd = spin_down
    reg0, reg1 = sd.regime(w0), sd.regime(w1)
    rpm0, rpm1 = rad_per_s_to_rpm(w0), rad_per_s_to_rpm(w1)
    time: float | None
    if w0 <= w1:
        status, time, method = "below_window", None, "none"
        message = (
            f"launched at {rpm0:.1f} rpm, at or below the window's lower edge {rpm1:.1f} rpm: "
            "the top does not hover"
        )
    elif w0 > upper_rad_s:
        status, time, method = "above_window", None, "none"
        message = (
            f"launched at {rpm0:.1f} rpm, above the window's upper edge "
            f"{rad_per_s_to_rpm(upper_rad_s):.1f} rpm: the top is unstable there and does "
            "not hover"
        )
    else:
        status = "ok"
        if sd.exponent == 1.5:  # the laminar boundary layer: closed form
            time, method = 2.0 * I3 / sd.k * (w1**-0.5 - w0**-0.5), "closed form"
        else:
            from scipy.integrate import quad  # here: scipy.integrate costs ~0.1 s to import

            value, _err = quad(lambda w: I3 / sd.torque(w), w1, w0, epsabs=0.0, epsrel=1e-12)
            time, method = float(value), "quadrature"
        message = f"launched at {rpm0:.0f} rpm: hovers {time:.4g} s, falls at {rpm1:.0f} rpm"
    if not (reg0.ok and reg1.ok):
        bad = reg1 if not reg1.ok else reg0
        message += f" ({bad.note})"
        if warn:
            warnings.warn(bad.note, AirRegimeWarning, stacklevel=2)
    return HoverTime(
        launch_rad_s=w0,
        fall_rad_s=w1,
        upper_rad_s=upper_rad_s,
        time_s=time,
        status=status,
        method=method,
        spin_down=sd,
        I3_kgm2=I3,
        regime_launch=reg0,
        regime_fall=reg1,
        message=message,
    )


def spin_down_curve(
    I3_kgm2: float, spin_down: SpinDown, launch_rad_s: float, times_s: np.ndarray
) -> np.ndarray:
    """Omega(t) (rad/s) at ``times_s`` (s, >= 0, increasing) from ``launch_rad_s`` (rad/s).

    Laminar (p = 3/2): Omega(t) = (Omega_0^(-1/2) + k t / (2 I3))^(-2); other laws by
    scipy's solve_ivp (LSODA, rtol 1e-10) of I3 dOmega/dt = -k Omega^p.
    """
    I3 = require_positive("I3_kgm2", I3_kgm2, "kg m^2")
    w0 = require_positive("launch_rad_s", launch_rad_s, "rad/s")
    t = np.asarray(times_s, dtype=float)
    if t.ndim != 1 or t.size == 0 or np.any(~np.isfinite(t)) or np.any(t < 0):
        raise InvalidParameterError(
            "times_s must be a non-empty 1-D array of finite times >= 0 (s)."
        )
    if np.any(np.diff(t) < 0):
        raise InvalidParameterError("times_s must be increasing (s).")
    sd = spin_down
    if sd.exponent == 1.5:
        return np.asarray((w0**-0.5 + sd.k * t / (2.0 * I3)) ** -2.0)
    from scipy.integrate import solve_ivp  # here: scipy.integrate costs ~0.1 s to import

    sol = solve_ivp(
        lambda _t, y: -sd.k * np.abs(y) ** sd.exponent / I3,
        (0.0, float(t[-1]) if t[-1] > 0 else 1.0),
        [w0],
        method="LSODA",
        t_eval=t,
        rtol=1e-10,
        atol=1e-12 * w0,
    )
    return np.asarray(sol.y[0])


# --------------------------------------------------------------------------------------------
# The Levitron's calibration and the presets
# --------------------------------------------------------------------------------------------

#: Simon, Heflinger & Ridgway (1997): "over 2 min until air drag slows the spin to about
#: 1000 rpm". The launch is taken at their measured upper spin limit, 254 rad/s (the fastest
#: stable spin, so the longest flight: "over 2 min" is the flight that starts there).
LEVITRON_HOVER_S: float = 120.0
LEVITRON_FALL_RPM: float = 1000.0
LEVITRON_LAUNCH_RAD_S: float = 254.0
LEVITRON_MIDDLE_RAD_S: float = 0.5 * (114.0 + 254.0)  # middle of their measured window


@dataclass(frozen=True, slots=True)
class LevitronCalibration:
    """The laminar law calibrated to the Levitron's measured 2 minutes (SI).

    ``shape_factor``: the factor on the flat disk's torque that gives 120 s from 254 rad/s
    to 1000 rpm; ``shape_factor_middle_launch``: the same from the middle of the measured
    window (184 rad/s); ``k_flat``/``k``: k of T = k Omega^(3/2), N m s^1.5, for the flat
    disk and calibrated; ``flat_disk_time_s``: the flat disk's hover time over the same
    spins; ``radius_m``: the disk-equivalent radius of Simon's top; ``reynolds``: Re at the
    launch and at the fall spin.
    """

    shape_factor: float
    shape_factor_middle_launch: float
    k_flat: float
    k: float
    flat_disk_time_s: float
    radius_m: float
    reynolds: tuple[float, float]


@cache
def levitron_calibration(air: Air | None = None) -> LevitronCalibration:
    """Calibrate the laminar law's shape factor to the Levitron's measured flight."""
    air = air or Air()
    top = LEVITRON_TOP_SIMON
    a = equivalent_radius(top)
    flat = AirModel(air=air).spin_down(a)
    w1 = rpm_to_rad_per_s(LEVITRON_FALL_RPM)
    t_flat = _closed_form_time(top.I3_kgm2, flat, LEVITRON_LAUNCH_RAD_S, w1)
    t_mid = _closed_form_time(top.I3_kgm2, flat, LEVITRON_MIDDLE_RAD_S, w1)
    factor = t_flat / LEVITRON_HOVER_S  # t scales as 1/k
    return LevitronCalibration(
        shape_factor=factor,
        shape_factor_middle_launch=t_mid / LEVITRON_HOVER_S,
        k_flat=flat.k,
        k=factor * flat.k,
        flat_disk_time_s=t_flat,
        radius_m=a,
        reynolds=(flat.reynolds(LEVITRON_LAUNCH_RAD_S), flat.reynolds(w1)),
    )


#: Preset names: "levitron" (laminar, shape factor calibrated to the Levitron's 2 minutes;
#: the default), "flat-disk" (laminar, shape factor 1: the bare theory).
AIR_PRESETS: tuple[str, ...] = ("levitron", "flat-disk")


def air_preset(name: str, air: Air | None = None) -> AirModel:
    """The :class:`AirModel` of preset ``name`` (:data:`AIR_PRESETS`; "default" = "levitron")."""
    key = "levitron" if name == "default" else name
    if key not in AIR_PRESETS:
        raise InvalidParameterError(
            f"air preset must be one of default, {', '.join(AIR_PRESETS)}; got {name!r}."
        )
    air = air or Air()
    if key == "flat-disk":
        return AirModel(air=air, name="flat-disk")
    # the calibration is done at room conditions: the shape factor is geometry, kept
    return AirModel(air=air, shape_factor=levitron_calibration().shape_factor, name="levitron")


def with_air(model: AirModel, air: Air) -> AirModel:
    """``model`` in other air (same law and shape)."""
    return replace(model, air=air)


# --------------------------------------------------------------------------------------------
# An [air] table (design files, ``--air FILE.toml``)
# --------------------------------------------------------------------------------------------

#: Keys of an [air] table, with their units and ranges.
AIR_KEYS: dict[str, tuple[float, float, str]] = {
    "temperature_C": (-50.0, 100.0, "C"),
    "pressure_Pa": (1e3, 2e5, "Pa"),
    "relative_humidity": (0.0, 1.0, "1"),
    "shape_factor": (1e-3, 1e3, "1"),
    "launch_spin_rpm": (1e-3, 1e6, "rpm"),
    "radius_m": (1e-6, 100.0, "m"),
    "oscillation_speed_m_s": (1e-6, 10.0, "m/s"),
}
_TEXT_KEYS = ("preset", "law")


def _fail(message: str) -> InvalidParameterError:
    return InvalidParameterError(" ".join(message.split()))


def air_from_table(table: dict[str, object], where: str = "air") -> AirModel:
    """An :class:`AirModel` from an [air] table; every key checked.

    Keys: ``preset`` ("default" = "levitron", or "flat-disk"), or ``law`` ("laminar",
    "stokes", "turbulent") with ``shape_factor``; and ``temperature_C``, ``pressure_Pa``,
    ``relative_humidity`` (0-1), ``launch_spin_rpm``, ``radius_m``, ``oscillation_speed_m_s``.
    A preset sets the law and the shape factor: giving either with a preset is an error.
    Without ``preset``, ``law`` or ``shape_factor``, the default preset. A misspelt key names
    the nearest valid one.
    """
    import difflib

    allowed = (*_TEXT_KEYS, *AIR_KEYS)
    for key in table:
        if key not in allowed:
            close = difflib.get_close_matches(str(key), list(allowed), n=1, cutoff=0.6)
            hint = f"did you mean {close[0]!r}?" if close else f"valid keys: {', '.join(allowed)}."
            raise _fail(f"unknown key {str(key)!r} in [{where}]; {hint}")
    values: dict[str, float] = {}
    for key, (low, high, unit) in AIR_KEYS.items():
        if key not in table:
            continue
        v = table[key]
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise _fail(f"{where}.{key} must be a finite number ({unit}); got {v!r}.")
        if not low <= float(v) <= high:
            raise _fail(f"{where}.{key} must be in [{low:g}, {high:g}] {unit}; got {v!r}.")
        values[key] = float(v)
    for key in _TEXT_KEYS:
        if key in table and not isinstance(table[key], str):
            raise _fail(f"{where}.{key} must be a string; got {table[key]!r}.")
    air = Air(
        temperature_C=values.get("temperature_C", ROOM_TEMPERATURE_C),
        pressure_Pa=values.get("pressure_Pa", STANDARD_PRESSURE_PA),
        relative_humidity=values.get("relative_humidity", 0.0),
    )
    extra = {
        "launch_spin_rpm": values.get("launch_spin_rpm"),
        "radius_m": values.get("radius_m"),
        "oscillation_speed_m_s": values.get("oscillation_speed_m_s", 0.01),
    }
    own = [k for k in ("law", "shape_factor") if k in table]
    if "preset" in table:
        if own:
            raise _fail(
                f"{where}.preset sets the law and the shape factor; remove {', '.join(own)} "
                "(or drop the preset)."
            )
        name = str(table["preset"])
        if name != "default" and name not in AIR_PRESETS:
            raise _fail(
                f"{where}.preset must be one of default, {', '.join(AIR_PRESETS)}; got {name!r}."
            )
        return replace(air_preset(name, air), **extra)  # type: ignore[arg-type]
    if not own:
        return replace(air_preset("default", air), **extra)  # type: ignore[arg-type]
    law = str(table.get("law", "laminar"))
    if law not in LAWS:
        raise _fail(f"{where}.law must be one of {', '.join(LAWS)}; got {law!r}.")
    return AirModel(
        air=air,
        law=law,
        shape_factor=values.get("shape_factor", 1.0),
        name="file",
        **extra,  # type: ignore[arg-type]
    )


def load_air(spec: str) -> AirModel | None:
    """``--air`` value: "none" (None), "default", a preset name, or a TOML file whose [air]
    table (or top level) holds the keys of :func:`air_from_table`."""
    import tomllib
    from pathlib import Path

    if spec == "none":
        return None
    if spec == "default" or spec in AIR_PRESETS:
        return air_preset(spec)
    path = Path(spec)
    if not path.suffix == ".toml" and not path.exists():
        raise _fail(
            f"--air must be none, default, {', '.join(AIR_PRESETS)} or a FILE.toml; got {spec!r}."
        )
    try:
        with path.open("rb") as fh:
            doc = tomllib.load(fh)
    except OSError as exc:
        raise _fail(
            f"--air FILE must be a readable TOML file; got {spec!r} ({exc.strerror})."
        ) from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise _fail(f"--air FILE {spec!r} is not valid UTF-8 TOML: {exc}.") from None
    table = doc.get("air", doc)
    if not isinstance(table, dict):
        raise _fail(f"--air FILE {spec!r}: [air] must be a table; got {table!r}.")
    return air_from_table(table, "air")
