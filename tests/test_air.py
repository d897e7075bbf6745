"""Air friction (hovertop.air) against independent sources.

Tabulated air properties, von Karman's rotating-disk equations solved here with solve_bvp,
the closed forms against scipy's solve_ivp of I3 dOmega/dt = -k Omega^p, the Levitron's
measured 2 minutes, scaling laws and the regime boundaries.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.integrate import solve_bvp, solve_ivp

import hovertop.air as ha
from hovertop.errors import InvalidParameterError
from hovertop.presets import LEVITRON_TOP_SIMON
from hovertop.units import Quantity, Scales, rpm_to_rad_per_s


def test_dry_air_at_20C_matches_tables() -> None:
    """Dry air, 20 C, 101325 Pa: rho = 1.2041 kg/m^3, mu = 1.813e-5 Pa s, nu = 1.506e-5 m^2/s.

    Tabulated values (e.g. the CRC Handbook, Engineering ToolBox's "Air - density" and
    "Air - dynamic viscosity" tables: 1.204 kg/m^3, 18.13 uPa s at 20 C); tolerance 0.3 %,
    the spread of the tables.
    """
    air = ha.Air()
    assert air.density_kg_m3 == pytest.approx(1.2041, rel=3e-3)
    assert air.viscosity_Pa_s == pytest.approx(1.813e-5, rel=3e-3)
    assert air.kinematic_viscosity_m2_s == pytest.approx(1.506e-5, rel=3e-3)
    # the ideal gas by hand with the textbook R_d = 287.05 J/(kg K) (5 digits)
    assert air.density_kg_m3 == pytest.approx(101325 / (287.05 * 293.15), rel=2e-5)
    # Sutherland's form: 0 C gives mu_ref exactly
    assert ha.Air(temperature_C=0.0).viscosity_Pa_s == pytest.approx(1.716e-5, rel=1e-12)


def test_humid_air_is_lighter_and_vapour_pressure_is_tabulated() -> None:
    """Saturation vapour pressure at 20 C is 2.339 kPa (steam tables; 0.1 % for Buck's
    formula); saturated air is lighter than dry air by (1 - R_d/R_v) p_v/(R_d T)."""
    wet = ha.Air(relative_humidity=1.0)
    assert wet.vapour_pressure_Pa == pytest.approx(2339.0, rel=1e-3)
    dry = ha.Air()
    T = 293.15
    drop = (1 - 287.05 / 461.5) * wet.vapour_pressure_Pa / (287.05 * T)
    assert dry.density_kg_m3 - wet.density_kg_m3 == pytest.approx(drop, rel=1e-3)


def test_von_karman_disk_gives_cochran_constant() -> None:
    """Solve von Karman's rotating-disk equations and recover G'(0) = -0.6159 (Cochran).

    F'' = F^2 - G^2 + H F',  G'' = 2 F G + H G',  H' = -2 F;  F(0) = H(0) = 0, G(0) = 1,
    F, G -> 0 at infinity (eta = 20 here, where the solution has decayed below 1e-6).
    The moment coefficient of both faces is C_M = 2 pi (-G'(0)) Re^(-1/2): Schlichting's
    3.87 to its three digits; and 0.616 pi equals 3.87/2 to the same rounding.
    """

    def rhs(_eta: np.ndarray, y: np.ndarray) -> np.ndarray:
        F, dF, G, dG, H = y
        return np.vstack([dF, F * F - G * G + H * dF, dG, 2 * F * G + H * dG, -2 * F])

    def bc(ya: np.ndarray, yb: np.ndarray) -> np.ndarray:
        return np.array([ya[0], ya[2] - 1.0, ya[4], yb[0], yb[2]])

    eta = np.linspace(0.0, 20.0, 400)
    guess = np.vstack(
        [0.5 * eta * np.exp(-eta), np.zeros_like(eta), np.exp(-eta), -np.exp(-eta), -0.88 + 0 * eta]
    )
    sol = solve_bvp(rhs, bc, eta, guess, tol=1e-8, max_nodes=100000)
    assert sol.success
    g0 = -float(sol.sol(0.0)[3])
    assert g0 == pytest.approx(ha.KARMAN_G0, abs=2e-4)  # Cochran's 4 digits
    assert float(sol.sol(0.0)[1]) == pytest.approx(0.510, abs=1e-3)  # F'(0) = 0.510
    assert 2 * math.pi * g0 == pytest.approx(ha.CM_LAMINAR, abs=5e-3)  # 3.87, 3 digits
    assert 0.616 * math.pi == pytest.approx(3.87 / 2, rel=1e-3)


def _ode_time(I3: float, k: float, p: float, w0: float, w1: float) -> float:
    """Time for I3 dOmega/dt = -k Omega^p to fall from w0 to w1, by solve_ivp's event."""

    def reach(_t: float, y: np.ndarray) -> float:
        return float(y[0] - w1)

    reach.terminal = True  # type: ignore[attr-defined]
    sol = solve_ivp(
        lambda _t, y: -k * y**p / I3,
        (0.0, 1e9),
        [w0],
        method="DOP853",
        events=reach,
        rtol=1e-12,
        atol=1e-12,
    )
    return float(sol.t_events[0][0])


@pytest.mark.parametrize("law", ["laminar", "stokes", "turbulent"])
def test_hover_time_matches_ode(law: str) -> None:
    """Closed form (laminar) and quadrature (others) against solve_ivp's event time; 1e-8
    relative (DOP853 at rtol 1e-12). The law is used out of its regime here on purpose."""
    sd = ha.AirModel(law=law).spin_down(0.0144)
    I3 = 2.2e-6
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ha.AirRegimeWarning)
        h = ha.hover_time(I3, sd, 250.0, 105.0)
    assert h.status == "ok"
    assert h.method == ("closed form" if law == "laminar" else "quadrature")
    assert h.time_s == pytest.approx(_ode_time(I3, sd.k, sd.exponent, 250.0, 105.0), rel=1e-8)


def test_stokes_spin_down_is_exponential() -> None:
    """Stokes: Omega(t) = Omega0 exp(-k t / I3) and t = (I3/k) ln(Omega0/Omega1); 1e-8."""
    sd = ha.AirModel(law="stokes").spin_down(1e-4)
    I3 = 1e-12
    tau = I3 / sd.k
    t = np.linspace(0.0, 3 * tau, 7)
    assert ha.spin_down_curve(I3, sd, 10.0, t) == pytest.approx(10.0 * np.exp(-t / tau), rel=1e-8)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ha.AirRegimeWarning)
        h = ha.hover_time(I3, sd, 10.0, 2.0)
    assert h.time_s == pytest.approx(tau * math.log(5.0), rel=1e-10)


def test_laminar_curve_matches_ode_and_ends_at_hover_time() -> None:
    """Omega(t) of the 3/2 law against solve_ivp (1e-9), and Omega(t_hover) = Omega1."""
    top = LEVITRON_TOP_SIMON
    sd = ha.air_preset("levitron").spin_down(ha.equivalent_radius(top))
    w0, w1 = 240.0, 110.0
    h = ha.hover_time(top.I3_kgm2, sd, w0, w1)
    assert h.time_s is not None
    t = np.linspace(0.0, h.time_s, 9)
    ref = solve_ivp(
        lambda _t, y: -sd.k * y**1.5 / top.I3_kgm2,
        (0.0, h.time_s),
        [w0],
        t_eval=t,
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
    ).y[0]
    curve = ha.spin_down_curve(top.I3_kgm2, sd, w0, t)
    assert curve == pytest.approx(ref, rel=1e-9)
    assert curve[-1] == pytest.approx(w1, rel=1e-12)


def test_levitron_calibration_reproduces_two_minutes() -> None:
    """Simon et al.: over 2 min from the fastest stable spin (254 rad/s) down to 1000 rpm.

    The calibrated preset gives 120 s (1e-12: it was calibrated so), and the shape factor
    agrees to 1e-3 with one computed here from Schlichting's C_M = 3.87 Re^(-1/2) with the
    tabulated air (rho = 1.2041, nu = 1.506e-5), the disk-equivalent radius sqrt(2 I3/m)
    and t = (2 I3 / k)(Omega1^(-1/2) - Omega0^(-1/2)) (0.3 % from the tables' rounding).
    """
    top = LEVITRON_TOP_SIMON
    w1 = 1000 * 2 * math.pi / 60
    sd = ha.air_preset("levitron").spin_down(ha.equivalent_radius(top))
    h = ha.hover_time(top.I3_kgm2, sd, 254.0, w1)
    assert h.time_s == pytest.approx(120.0, rel=1e-12)
    assert h.regime_ok  # Re = 1.4e3 to 3.5e3: laminar
    a = math.sqrt(2 * top.I3_kgm2 / top.mass_kg)
    k_flat = 3.87 / 2 * 1.2041 * math.sqrt(1.506e-5) * a**4
    t_flat = 2 * top.I3_kgm2 / k_flat * (w1**-0.5 - 254.0**-0.5)
    cal = ha.levitron_calibration()
    assert cal.shape_factor == pytest.approx(t_flat / 120.0, rel=3e-3)
    assert cal.k == pytest.approx(sd.k, rel=1e-12)
    assert 1e3 < cal.reynolds[1] < cal.reynolds[0] < 2e4  # the Levitron range


def test_regime_boundaries() -> None:
    """Stokes below Re = 1, intermediate to 100, laminar to 3e5, turbulent above."""
    assert ha.regime_of("stokes", 0.5).ok
    assert ha.regime_of("laminar", 50.0).regime == "intermediate"
    assert not ha.regime_of("laminar", 50.0).ok
    assert ha.regime_of("laminar", 1e3).ok
    assert ha.regime_of("laminar", 3e5).ok
    assert ha.regime_of("turbulent", 3.0001e5).ok
    assert not ha.regime_of("laminar", 1e6).ok
    sd = ha.AirModel(law="laminar").spin_down(0.5)  # a big disk: turbulent at 1000 rad/s
    with pytest.warns(ha.AirRegimeWarning, match="turbulent"):
        h = ha.hover_time(1.0, sd, 1000.0, 900.0)
    assert not h.regime_ok
    assert "turbulent" in h.message


def test_laws_cross_where_their_coefficients_say() -> None:
    """Laminar/Stokes = (0.616 pi / (32/3)) Re^(1/2): equal at Re = ((32/3)/(0.616 pi))^2;
    laminar/turbulent = (3.87/0.146) Re^(-3/10): equal at Re = (3.87/0.146)^(10/3)."""
    a = 0.01
    nu = ha.Air().kinematic_viscosity_m2_s
    lam, sto, tur = (ha.AirModel(law=x).spin_down(a) for x in ("laminar", "stokes", "turbulent"))
    re_ls = (ha.STOKES_DISK_TORQUE / (ha.KARMAN_G0 * math.pi)) ** 2
    w = re_ls * nu / a**2
    assert lam.torque(w) == pytest.approx(sto.torque(w), rel=1e-10)
    re_lt = (2 * ha.KARMAN_G0 * math.pi / ha.CM_TURBULENT) ** (10 / 3)
    w = re_lt * nu / a**2
    assert lam.torque(w) == pytest.approx(tur.torque(w), rel=1e-10)


@pytest.mark.parametrize(("law", "power"), [("laminar", 4.0), ("stokes", 3.0), ("turbulent", 4.6)])
def test_torque_scales_with_radius(law: str, power: float) -> None:
    """k ~ a^4 (laminar), a^3 (Stokes), a^(23/5) (turbulent), linear in the shape factor."""
    m = ha.AirModel(law=law)
    assert m.spin_down(0.02).k / m.spin_down(0.01).k == pytest.approx(2**power, rel=1e-12)
    m3 = ha.AirModel(law=law, shape_factor=3.0)
    assert m3.spin_down(0.01).k == pytest.approx(3 * m.spin_down(0.01).k, rel=1e-12)


def test_damping_in_paper_units_gives_the_same_hover_time() -> None:
    """The Damping's k, in m0 g R / omega0^p, with I3 and spins in paper units, gives the SI
    hover time divided by the time unit (1e-12: the same closed form, other units)."""
    top = LEVITRON_TOP_SIMON
    s = Scales(length_m=0.03 / 0.55, field_T=0.0136, moment_Am2=0.65)
    model = ha.air_preset("levitron")
    d = ha.air_damping(model, top, s)
    assert d.spin_exponent == 1.5
    I3 = s.from_si(Quantity.INERTIA, top.I3_kgm2)
    w0, w1 = (s.from_si(Quantity.FREQUENCY, w) for w in (254.0, 110.0))
    t_paper = 2 * I3 / d.spin * (w1**-0.5 - w0**-0.5)
    sd = model.spin_down(ha.equivalent_radius(top))
    t_si = ha.hover_time(top.I3_kgm2, sd, 254.0, 110.0).time_s
    assert t_paper * s.factor(Quantity.TIME) == pytest.approx(t_si, rel=1e-12)
    a = ha.equivalent_radius(top)
    assert d.translational * s.omega0 == pytest.approx(
        model.translational_drag(a) / top.mass_kg, rel=1e-12
    )
    assert d.tilt * s.omega0 == pytest.approx(model.tilt_drag(a) / top.I1_kgm2, rel=1e-12)


def test_drag_estimates_by_hand() -> None:
    """c_t = 16 mu a + (8/3pi)(1/2) rho 1.17 pi a^2 V and c_r = (32/3) mu a^3 +
    (8/3pi)(4/15) rho 1.17 a^4 V, by hand (1e-12); both small next to the spin-down for the
    Levitron (c_t/m < 1e-3 1/s)."""
    m = ha.AirModel()
    a, V = 0.0144, 0.01
    rho, mu = m.air.density_kg_m3, m.air.viscosity_Pa_s
    lin = 8 / (3 * math.pi)
    assert m.translational_drag(a) == pytest.approx(
        16 * mu * a + lin * 0.5 * rho * 1.17 * math.pi * a * a * V, rel=1e-12
    )
    assert m.tilt_drag(a) == pytest.approx(
        32 / 3 * mu * a**3 + lin * 4 / 15 * rho * 1.17 * a**4 * V, rel=1e-12
    )
    assert m.translational_drag(a) / LEVITRON_TOP_SIMON.mass_kg < 1e-3


def test_launch_outside_the_window() -> None:
    sd = ha.air_preset("levitron").spin_down(0.0144)
    below = ha.hover_time(2.2e-6, sd, 100.0, 110.0, 250.0)
    assert below.status == "below_window"
    assert below.time_s is None
    above = ha.hover_time(2.2e-6, sd, 300.0, 110.0, 250.0)
    assert above.status == "above_window"
    assert "upper edge" in above.message
    assert rpm_to_rad_per_s(60.0) == pytest.approx(2 * math.pi)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"law": "viscous"}, "law must be one of laminar, stokes, turbulent; got 'viscous'"),
        ({"shape_factor": 0.0}, "shape_factor"),
        ({"air": None}, ""),
    ],
)
def test_bad_model_input(kwargs: dict[str, object], match: str) -> None:
    if kwargs.get("air", 1) is None:
        with pytest.raises(InvalidParameterError, match="temperature_C"):
            ha.Air(temperature_C=500.0)
        return
    with pytest.raises(InvalidParameterError, match=match):
        ha.AirModel(**kwargs)  # type: ignore[arg-type]


def test_bad_preset_names_the_valid_ones() -> None:
    with pytest.raises(InvalidParameterError, match="default, levitron, flat-disk; got 'x'"):
        ha.air_preset("x")
