"""Tests of :mod:`hovertop.units`: the SI <-> dimensionless conversions of the paper's units.

What each test checks against:

* **Round trips** -- ``from_si(to_si(x)) == x`` and ``to_si(from_si(y)) == y`` for every
  :class:`~hovertop.units.Quantity`, over random :class:`~hovertop.units.Scales` (hypothesis).
* **Hand values** -- omega0 = sqrt(g/R) and m0 = mu B0/(g R) (Gov, Shtrikman & Thomas, Sec. 3)
  against numbers worked out by hand (exact cases) or in 30-digit decimal arithmetic, and
  every conversion factor of an exactly representable unit system typed out here.
* **Dimensional analysis** -- the factors are consistent with one another (force = mass x
  length / time^2, energy = force x length, mu B0 = m0 g R, ...) for random scales.
* **rpm** -- 60 rpm is 2 pi rad/s, 1 rad/s is 30/pi rpm, and the two functions invert each other.
* **Bad input** -- negative, zero, NaN, infinite, bool and non-numeric scales raise
  :class:`~hovertop.errors.InvalidParameterError` (also a ``ValueError``) naming the parameter.
"""

from __future__ import annotations

import dataclasses
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hovertop.errors import HovertopError, InvalidParameterError
from hovertop.units import (
    STANDARD_GRAVITY,
    Quantity,
    Scales,
    rad_per_s_to_rpm,
    rpm_to_rad_per_s,
)

# ----------------------------------------------------------------------------- tolerances

# One multiplication and one division by the same factor: at most a couple of ulp.
ROUND_TRIP_RTOL = 1e-12
# Hand values: a product/quotient of a few float64 numbers, a few ulp (4.4e-16 each).
HAND_RTOL = 1e-14
# Dimensional identities between factors: products of up to five rounded factors.
IDENTITY_RTOL = 1e-13

HYPOTHESIS = settings(max_examples=30, deadline=None)

# ----------------------------------------------------------------------------- strategies


def _log_uniform(low: float, high: float) -> st.SearchStrategy[float]:
    """Floats spread evenly in log between ``low`` and ``high``."""
    return st.floats(math.log(low), math.log(high)).map(math.exp)


scales_strategy = st.builds(
    Scales,
    length_m=_log_uniform(1e-4, 1e3),
    field_T=_log_uniform(1e-6, 1e2),
    moment_Am2=_log_uniform(1e-4, 1e4),
    gravity_m_s2=_log_uniform(1e-2, 1e3),
)
# |x| below 1e-200 is left out: a factor < 1 takes 2.2e-308 into the subnormals, where a round
# trip loses digits (float64, not the conversion); no physical value comes near it.
values = st.floats(
    min_value=-1e12, max_value=1e12, allow_nan=False, allow_infinity=False, allow_subnormal=False
).filter(lambda v: v == 0.0 or abs(v) > 1e-200)


def _close(a: float, b: float, rtol: float) -> bool:
    return math.isclose(a, b, rel_tol=rtol, abs_tol=0.0)


# ----------------------------------------------------------------------------- round trips


@HYPOTHESIS
@given(scales=scales_strategy, kind=st.sampled_from(list(Quantity)), x=values)
def test_from_si_inverts_to_si(scales: Scales, kind: Quantity, x: float) -> None:
    """from_si(to_si(x)) == x for every kind of quantity."""
    back = scales.from_si(kind, scales.to_si(kind, x))
    assert _close(back, x, ROUND_TRIP_RTOL)


@HYPOTHESIS
@given(scales=scales_strategy, kind=st.sampled_from(list(Quantity)), y=values)
def test_to_si_inverts_from_si(scales: Scales, kind: Quantity, y: float) -> None:
    """to_si(from_si(y)) == y for every kind of quantity."""
    back = scales.to_si(kind, scales.from_si(kind, y))
    assert _close(back, y, ROUND_TRIP_RTOL)


@pytest.mark.parametrize("kind", list(Quantity))
def test_one_unit_is_the_factor(kind: Quantity) -> None:
    """to_si(kind, 1) is the factor, and conversions are linear in the value."""
    s = Scales(length_m=0.05, field_T=0.02, moment_Am2=0.65)
    assert s.to_si(kind, 1.0) == s.factor(kind)
    assert _close(s.to_si(kind, -3.5), -3.5 * s.factor(kind), HAND_RTOL)
    assert s.from_si(kind, 0.0) == 0.0


def test_every_quantity_has_its_si_unit() -> None:
    """Each Quantity carries the SI unit string the docs promise."""
    expected = {
        "LENGTH": "m",
        "TIME": "s",
        "FREQUENCY": "rad/s",
        "MASS": "kg",
        "INERTIA": "kg m^2",
        "MOMENT": "A m^2",
        "FIELD": "T",
        "FIELD_GRADIENT": "T/m",
        "FIELD_CURVATURE": "T/m^2",
        "FORCE": "N",
        "ENERGY": "J",
        "TORQUE": "N m",
        "ANGULAR_MOMENTUM": "kg m^2/s",
        "RATE": "1/s",
        "SPEED": "m/s",
        "SOURCE_DIPOLE": "T m^3",
    }
    assert {q.name: q.value for q in Quantity} == expected


# ----------------------------------------------------------------------------- hand values


def test_standard_gravity_is_the_defined_value() -> None:
    """Default g is the conventional standard gravity, 9.80665 m/s^2 exactly."""
    assert STANDARD_GRAVITY == 9.80665
    assert Scales(length_m=1.0, field_T=1.0, moment_Am2=1.0).gravity_m_s2 == 9.80665


def test_exact_unit_system_by_hand() -> None:
    """R = 0.1 m, g = 10 m/s^2, B0 = 0.05 T, mu = 2 A m^2: every factor worked out by hand.

    omega0 = sqrt(10/0.1) = 10 rad/s, m0 = 2 * 0.05 / (10 * 0.1) = 0.1 kg.
    """
    s = Scales(length_m=0.1, field_T=0.05, moment_Am2=2.0, gravity_m_s2=10.0)
    assert _close(s.omega0, 10.0, HAND_RTOL)
    assert _close(s.mass_kg, 0.1, HAND_RTOL)
    by_hand = {
        Quantity.LENGTH: 0.1,  # R
        Quantity.TIME: 0.1,  # 1/omega0 = sqrt(R/g)
        Quantity.FREQUENCY: 10.0,  # omega0
        Quantity.MASS: 0.1,  # m0
        Quantity.INERTIA: 1e-3,  # m0 R^2
        Quantity.MOMENT: 2.0,  # mu
        Quantity.FIELD: 0.05,  # B0
        Quantity.FIELD_GRADIENT: 0.5,  # B0 / R
        Quantity.FIELD_CURVATURE: 5.0,  # B0 / R^2
        Quantity.FORCE: 1.0,  # m0 g
        Quantity.ENERGY: 0.1,  # m0 g R = mu B0
        Quantity.TORQUE: 0.1,  # m0 g R
        Quantity.ANGULAR_MOMENTUM: 1e-2,  # m0 R^2 omega0
        Quantity.RATE: 10.0,  # omega0
        Quantity.SPEED: 1.0,  # R omega0 = sqrt(g R) = sqrt(10 * 0.1)
        Quantity.SOURCE_DIPOLE: 5e-5,  # B0 R^3 (mu0 m of a base's dipole)
    }
    for kind, value in by_hand.items():
        assert _close(s.factor(kind), value, HAND_RTOL), kind
    # k of T = k Omega^p: m0 g R / omega0^p = 0.1 / 10^p N m s^p
    for p, value in ((1.0, 0.01), (1.5, 0.1 / 10**1.5), (1.8, 0.1 / 10**1.8)):
        assert _close(s.spin_down_factor(p), value, HAND_RTOL), p
    # from_mass_unit: R and m0 given, only mu B0 = m0 g R matters
    t = Scales.from_mass_unit(0.1, 0.1)
    assert _close(t.mass_kg, 0.1, HAND_RTOL)
    assert t.length_m == 0.1


def test_levitron_scale_by_decimal_arithmetic() -> None:
    """The paper's Levitron (h = 0.55 R = 3 cm) with Simon et al.'s mu and B0 = 0.0136 T.

    Reference values in 30-digit decimal arithmetic: R = 0.03/0.55 m,
    omega0 = sqrt(9.80665/R) = 13.4085265161140406842 rad/s,
    m0 = 0.65 * 0.0136 / (9.80665 R) = 0.0165262007583289570513 kg.
    """
    s = Scales(length_m=0.03 / 0.55, field_T=0.0136, moment_Am2=0.65)
    assert _close(s.omega0, 13.4085265161140406842, HAND_RTOL)
    assert _close(s.mass_kg, 0.0165262007583289570513, HAND_RTOL)


@HYPOTHESIS
@given(scales=scales_strategy)
def test_omega0_and_m0_formulas(scales: Scales) -> None:
    """omega0 = sqrt(g/R) and m0 = mu B0/(g R) for any scales."""
    R, B0, mu, g = scales.length_m, scales.field_T, scales.moment_Am2, scales.gravity_m_s2
    assert _close(scales.omega0, math.sqrt(g / R), HAND_RTOL)
    assert _close(scales.mass_kg, mu * B0 / (g * R), HAND_RTOL)
    assert scales.factor(Quantity.FREQUENCY) == scales.omega0
    assert scales.factor(Quantity.MASS) == scales.mass_kg


@HYPOTHESIS
@given(scales=scales_strategy)
def test_factors_obey_dimensional_analysis(scales: Scales) -> None:
    """The factors combine like their units (and mu B0 = m0 g R defines m0)."""
    f = scales.factor
    L, T, M = f(Quantity.LENGTH), f(Quantity.TIME), f(Quantity.MASS)
    identities = [
        (f(Quantity.FREQUENCY), 1.0 / T),
        (f(Quantity.SPEED), L / T),
        (f(Quantity.SPEED), math.sqrt(scales.gravity_m_s2 * L)),  # the free-fall speed sqrt(g R)
        (f(Quantity.INERTIA), M * L * L),
        (f(Quantity.FORCE), M * L / (T * T)),
        (f(Quantity.ENERGY), f(Quantity.FORCE) * L),
        (f(Quantity.ENERGY), f(Quantity.MOMENT) * f(Quantity.FIELD)),  # mu B0 = m0 g R
        (f(Quantity.FIELD_GRADIENT), f(Quantity.FIELD) / L),
        (f(Quantity.FIELD_CURVATURE), f(Quantity.FIELD) / (L * L)),
        (f(Quantity.SOURCE_DIPOLE), f(Quantity.FIELD) * L**3),  # dipole field ~ mu0 m / r^3
        (f(Quantity.FORCE), f(Quantity.MOMENT) * f(Quantity.FIELD_GRADIENT)),  # mu H' = m g
        (M * scales.gravity_m_s2, f(Quantity.FORCE)),
    ]
    for got, expected in identities:
        assert _close(got, expected, IDENTITY_RTOL)


# ----------------------------------------------------------------------------- rpm


def test_rpm_hand_values() -> None:
    """60 rpm = 2 pi rad/s; 1 rad/s = 30/pi = 9.549296585513720 rpm; 0 and signs preserved."""
    assert _close(rpm_to_rad_per_s(60.0), 2.0 * math.pi, HAND_RTOL)
    assert _close(rad_per_s_to_rpm(2.0 * math.pi), 60.0, HAND_RTOL)
    assert _close(rad_per_s_to_rpm(1.0), 9.549296585513720, HAND_RTOL)
    assert _close(rpm_to_rad_per_s(1500.0), 50.0 * math.pi, HAND_RTOL)  # 25 rev/s
    assert rpm_to_rad_per_s(0.0) == 0.0
    assert _close(rad_per_s_to_rpm(-math.pi), -30.0, HAND_RTOL)


@HYPOTHESIS
@given(x=values)
def test_rpm_round_trip(x: float) -> None:
    """rpm -> rad/s -> rpm and rad/s -> rpm -> rad/s are the identity."""
    assert _close(rad_per_s_to_rpm(rpm_to_rad_per_s(x)), x, ROUND_TRIP_RTOL)
    assert _close(rpm_to_rad_per_s(rad_per_s_to_rpm(x)), x, ROUND_TRIP_RTOL)


# ----------------------------------------------------------------------------- bad input

GOOD = {"length_m": 0.05, "field_T": 0.02, "moment_Am2": 0.65, "gravity_m_s2": 9.81}
BAD_VALUES = [-1.0, 0.0, -0.0, math.nan, math.inf, -math.inf, True, False, "1.0", None]


@pytest.mark.parametrize("name", list(GOOD))
@pytest.mark.parametrize("bad", BAD_VALUES, ids=repr)
def test_invalid_scales_raise_naming_the_parameter(name: str, bad: object) -> None:
    """Each field of Scales must be a finite number > 0 (bool rejected); the error names it."""
    kwargs = dict(GOOD, **{name: bad})
    with pytest.raises(InvalidParameterError, match=name) as info:
        Scales(**kwargs)  # type: ignore[arg-type]
    assert isinstance(info.value, ValueError)
    assert isinstance(info.value, HovertopError)
    assert repr(bad) in str(info.value)  # the message quotes the rejected value


def test_scales_accept_good_values_and_are_frozen() -> None:
    """Valid scales build; they are immutable and keyword-only."""
    s = Scales(**GOOD)
    assert s.length_m == GOOD["length_m"]
    with pytest.raises(dataclasses.FrozenInstanceError):
        s.length_m = 1.0  # type: ignore[misc]
    with pytest.raises(TypeError):
        Scales(0.05, 0.02, 0.65)  # type: ignore[call-arg]
