"""The compiled fast path: field kernel, exact flows, conservation, order, events, batch API.

Each test compares against something independent of the splitting: the reference field
(:class:`~hovertop.fields.loop.CurrentLoop`, scipy's elliptic integrals), scipy's DOP853 on the
reference right-hand side :func:`hovertop.dynamics.rhs`, conservation laws, the paper's spin
window (7.09 < Omega_s < 19.32 at h = 0.55 R), or the method's own order of convergence.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
import pytest

pytest.importorskip("numba")

from scipy.integrate import solve_ivp
from scipy.special import ellipe, ellipk

from hovertop import CurrentLoop, PointDipole, Top, equilibrium_mass
from hovertop.damping import NO_DAMPING, Damping
from hovertop.dynamics import (
    COMPLETED,
    ESCAPED,
    FELL,
    FLIPPED,
    FlightLimits,
    System,
    axis_of,
    energy,
    initial_state,
    rhs,
    vertical_angular_momentum,
)
from hovertop.errors import InvalidParameterError
from hovertop.fastpath import (
    DEFAULT_SCHEMES,
    SCHEMES,
    _drift,
    _ellipke,
    compiled_energy,
    compiled_field,
    default_step,
    fly,
    fly_batch,
    loop_table,
)
from hovertop.fields.composite import Superposition, Tilted
from hovertop.model import N_PARAMS

#: Compiled field vs CurrentLoop: the same formulas in the same regions, so only rounding
#: differs (measured ~3e-14); 1e-11 leaves room for the cancellation of the elliptic forms.
FIELD_RTOL = 1e-11
#: AGM elliptic integrals vs scipy (cephes): both are accurate to a few ulp for m <= 0.999.
ELLIPTIC_RTOL = 1e-14
#: Exact free rotation vs DOP853 at rtol 1e-13 on Euler's equations: the integrator's error.
FREE_ROTATION_TOL = 1e-11
#: Energy over 500 time units at the default order-4 step: the splitting error is O(dt^4),
#: bounded (measured 1.5e-12 relative); a secular drift would show up as growth beyond this.
LONG_ENERGY_TOL = 2e-11
#: J_z with no tilt: both flows conserve it exactly, so only rounding accumulates (measured
#: ~1e-14 over 500 time units, J_z ~ 0.32).
JZ_TOL = 1e-12
#: Fitted convergence slope vs the scheme's order (diffrax's test_ode_order uses the same idea).
SLOPE_TOL = 0.3
#: Fast path (default order-4 step) vs DOP853 (rtol 1e-10) after 8 time units: measured
#: 8e-10 R in position and 1.4e-8 in the axis direction (splitting error dominates; DOP853's own
#: is ~5e-11); 10x margin.
AGREE_TOL = 1e-8
AGREE_AXIS_TOL = 1e-7

PAPER_HEIGHT = 0.55


@pytest.fixture(scope="module")
def loop() -> CurrentLoop:
    return CurrentLoop()


@pytest.fixture(scope="module")
def top(loop: CurrentLoop) -> Top:
    return Top.disk(mass=equilibrium_mass(loop, PAPER_HEIGHT), radius=0.25)


@pytest.fixture(scope="module")
def system(loop: CurrentLoop, top: Top) -> System:
    return System(loop, top)


@pytest.fixture(scope="module")
def hover(top: Top) -> np.ndarray:
    """The paper's top at spin 12, slightly off the axis (inside the spin window)."""
    return initial_state(top, [0.01, 0.0, PAPER_HEIGHT], spin=12.0)


@pytest.fixture(scope="module")
def excited(top: Top) -> np.ndarray:
    """A state with lateral, vertical and nutation motion, for accuracy tests."""
    return initial_state(
        top,
        [0.03, 0.0, 0.57],
        velocity=[0.0, 0.03, 0.01],
        spin=12.0,
        transverse_rate=[1.0, 0.0, 0.0],
    )


def _features(y: np.ndarray) -> np.ndarray:
    """r, v, L and the axis n of a state (the quaternion's sign and spin phase left out)."""
    return np.concatenate([y[0:6], y[10:13], axis_of(y[6:10])])


# --------------------------------------------------------------------------------------------
# Field kernel
# --------------------------------------------------------------------------------------------


def _test_points(seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    cloud = rng.uniform([-2.5, -2.5, -2.5], [2.5, 2.5, 2.5], (600, 3))
    axis = np.column_stack([np.zeros(25), np.zeros(25), np.linspace(-3.0, 3.0, 25)])
    near_axis = np.column_stack(
        [rng.uniform(-0.1, 0.1, (150, 2)), rng.uniform(0.3, 0.8, 150)]
    )  # where the top flies
    switch = []  # both sides of the series/elliptic switch rho = 0.25 sqrt(1 + z^2)
    for z in (-1.0, 0.0, 0.55, 2.0):
        for factor in (0.999, 1.001):
            rho = 0.25 * math.sqrt(1.0 + z * z) * factor
            switch.append([rho * math.cos(0.3), rho * math.sin(0.3), z])
    far = np.array([[30.0, 10.0, -20.0], [0.0, 50.0, 40.0]])
    pts = np.concatenate([cloud, axis, near_axis, np.array(switch), far])
    rho = np.hypot(pts[:, 0], pts[:, 1])
    return pts[np.hypot(rho - 1.0, pts[:, 2]) > 0.05]  # keep away from the wire


@pytest.mark.parametrize(
    "source",
    [CurrentLoop(), CurrentLoop(radius=0.7, center_field=2.5)],
    ids=["paper-loop", "scaled-loop"],
)
def test_compiled_field_matches_current_loop(source: CurrentLoop) -> None:
    pts = _test_points() * source.radius
    H, G = compiled_field(source, pts)
    H_ref, G_ref = source.field(pts), source.gradient(pts)
    h_scale = np.max(np.abs(H_ref), axis=1, keepdims=True)
    # G vanishes at the loop's centre: measure it against |H| / radius there
    g_scale = np.maximum(
        np.max(np.abs(G_ref), axis=(1, 2)), np.max(np.abs(H_ref), axis=1) / source.radius
    )[:, np.newaxis, np.newaxis]
    assert np.max(np.abs(H - H_ref) / h_scale) < FIELD_RTOL
    assert np.max(np.abs(G - G_ref) / g_scale) < FIELD_RTOL


def test_compiled_field_on_axis_is_eq_18(loop: CurrentLoop) -> None:
    heights = np.linspace(-2.0, 2.0, 41)
    pts = np.column_stack([np.zeros_like(heights), np.zeros_like(heights), heights])
    H, G = compiled_field(loop, pts)
    H_axis, dH_axis, _ = loop.axial_derivatives(heights, 2)
    np.testing.assert_allclose(H[:, 2], H_axis, rtol=1e-14)
    np.testing.assert_allclose(G[:, 2, 2], dH_axis, rtol=1e-14)
    np.testing.assert_array_equal(H[:, :2], 0.0)
    np.testing.assert_allclose(G[:, 0, 0], -0.5 * dH_axis, rtol=1e-14)  # div H = 0


def test_superposition_of_shifted_loops() -> None:
    """Loops with z0 offsets: the kernel's sum equals CurrentLoop at shifted points."""
    parts = [
        SimpleNamespace(radius=1.0, center_field=-1.0, z0=0.0),
        SimpleNamespace(radius=0.5, center_field=0.3, z0=-0.2),
        SimpleNamespace(radius=1.4, center_field=-0.2, z0=0.1),
    ]
    source = SimpleNamespace(loops=parts)
    pts = np.array([[0.01, 0.02, 0.55], [0.3, -0.2, 0.6], [0.0, 0.0, 0.4], [1.1, 0.4, 1.0]])
    H, G = compiled_field(source, pts)
    H_ref = np.zeros_like(H)
    G_ref = np.zeros_like(G)
    for part in parts:
        single = CurrentLoop(radius=part.radius, center_field=part.center_field)
        shifted = pts - np.array([0.0, 0.0, part.z0])
        H_ref += single.field(shifted)
        G_ref += single.gradient(shifted)
    np.testing.assert_allclose(H, H_ref, rtol=FIELD_RTOL, atol=1e-14)
    np.testing.assert_allclose(G, G_ref, rtol=FIELD_RTOL, atol=1e-14)
    np.testing.assert_array_equal(loop_table(source)[:, 1], [0.0, -0.2, 0.1])


def test_agm_elliptic_integrals_match_scipy() -> None:
    for m in np.concatenate([[0.0, 1e-12, 1e-6], np.linspace(0.01, 0.999, 60)]):
        k_agm, e_agm = _ellipke(float(m))
        assert k_agm == pytest.approx(ellipk(m), rel=ELLIPTIC_RTOL)
        assert e_agm == pytest.approx(ellipe(m), rel=ELLIPTIC_RTOL)


def test_non_loop_source_is_refused(top: Top) -> None:
    # a tilted loop has no compiled form (compiled_fields serves axisymmetric sources only)
    system = System(Tilted.by_angle(CurrentLoop(), 0.05), top)
    with pytest.raises(InvalidParameterError, match=r'no compiled form.*method="reference"'):
        fly(system, initial_state(top, [0.0, 0.0, 0.55], spin=12.0), 1.0)
    with pytest.raises(InvalidParameterError, match="supports current loops"):
        loop_table(SimpleNamespace(loops=[object()]))
    with pytest.raises(InvalidParameterError, match="supports current loops"):
        loop_table(Superposition((CurrentLoop(), PointDipole(moment=1.0))))
    with pytest.raises(InvalidParameterError, match="at least one current loop"):
        loop_table(SimpleNamespace(loops=[]))


def test_superposition_of_current_loops_is_accepted() -> None:
    both = Superposition((CurrentLoop(), CurrentLoop(radius=0.5, center_field=0.4)))
    np.testing.assert_array_equal(loop_table(both), [[1.0, 0.0, -1.0], [0.5, 0.0, 0.4]])
    pts = np.array([[0.01, 0.0, 0.55], [0.4, 0.3, 0.2]])
    H, G = compiled_field(both, pts)
    np.testing.assert_allclose(H, both.field(pts), rtol=FIELD_RTOL, atol=1e-14)
    np.testing.assert_allclose(G, both.gradient(pts), rtol=FIELD_RTOL, atol=1e-14)


def test_compiled_energy_matches_reference(system: System, excited: np.ndarray) -> None:
    assert compiled_energy(system, excited)[0] == pytest.approx(energy(excited, system), rel=1e-13)


# --------------------------------------------------------------------------------------------
# The exact flows and one step
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _NoField:
    """A source with H = 0 everywhere: the top rotates freely (gravity only moves r, v)."""

    def field(self, points: np.ndarray) -> np.ndarray:
        return np.zeros((np.atleast_2d(points).shape[0], 3))

    def gradient(self, points: np.ndarray) -> np.ndarray:
        return np.zeros((np.atleast_2d(points).shape[0], 3, 3))


def test_drift_is_the_exact_free_symmetric_top(top: Top) -> None:
    y0 = initial_state(
        top, [0.1, 0.0, 0.5], axis=[0.3, 0.1, 1.0], spin=12.0, transverse_rate=[2.0, -1.0, 0.5]
    )
    h = 0.7  # many nutation periods' worth of angle (|L| h / I1 ~ 20)
    # every entry of the model's parameter vector (hovertop.model.PARAMS): no gravity, no
    # friction, no intrinsic angular momentum (numba does not bound-check a short array)
    params = np.zeros(N_PARAMS)
    params[:4] = [top.mass, top.moment, top.I1, top.I3]
    y = y0.copy()
    _drift(params, y, h)
    ref = solve_ivp(
        rhs, (0.0, h), y0, method="DOP853", rtol=1e-13, atol=1e-15, args=(System(_NoField(), top),)
    ).y[:, -1]
    np.testing.assert_allclose(y[6:10], ref[6:10], rtol=0, atol=FREE_ROTATION_TOL)
    np.testing.assert_array_equal(y[10:13], y0[10:13])  # L is fixed in space
    np.testing.assert_allclose(y[0:3], y0[0:3] + h * y0[3:6], rtol=1e-15)


@pytest.mark.parametrize("scheme", sorted(SCHEMES))
def test_one_step_local_error(system: System, excited: np.ndarray, scheme: str) -> None:
    """One step of size h = 0.01 against DOP853 (rtol 1e-13): local error below C h^(p+1).

    C = 1000 covers the largest error constant (Yoshida's, measured ~400 here); the floor
    1e-12 is the reference's own accuracy.
    """
    h = 0.01
    ref = solve_ivp(
        rhs, (0.0, h), excited, method="DOP853", rtol=1e-13, atol=1e-15, args=(system,)
    ).y[:, -1]
    flight = fly(system, excited, h, dt=h, scheme=scheme)
    assert flight.steps == 1
    order = SCHEMES[scheme].order
    error = np.max(np.abs(_features(flight.y[-1]) - _features(ref)))
    assert error < max(1000.0 * h ** (order + 1), 1e-12)


def test_schemes_are_symmetric_and_consistent() -> None:
    for scheme in SCHEMES.values():
        assert math.fsum(scheme.kick) == pytest.approx(1.0, abs=1e-14)
        assert math.fsum(scheme.drift) == pytest.approx(1.0, abs=1e-14)
        np.testing.assert_allclose(scheme.kick, scheme.kick[::-1], rtol=0, atol=1e-15)
        np.testing.assert_allclose(scheme.drift, scheme.drift[::-1], rtol=0, atol=1e-15)
    assert {SCHEMES[name].order for name in DEFAULT_SCHEMES.values()} == {2, 4, 6}


# --------------------------------------------------------------------------------------------
# Conservation and order
# --------------------------------------------------------------------------------------------


def test_long_flight_energy_bounded_and_jz_conserved(system: System, hover: np.ndarray) -> None:
    flight = fly(system, hover, 500.0, sample_dt=0.5)
    assert flight.status == COMPLETED
    assert flight.order == 4
    assert flight.dt == pytest.approx(default_step(system, hover))
    assert flight.energy_drift < LONG_ENERGY_TOL
    assert flight.jz_drift < JZ_TOL
    # the energy error does not grow: the second half is no worse than twice the first
    e = np.abs(flight.energy - flight.energy[0])
    half = e.size // 2
    assert np.max(e[half:]) < 2.0 * np.max(e[:half]) + 1e-15
    # sampled energies and J_z agree with the reference formulas
    assert flight.energy[-1] == pytest.approx(energy(flight.y[-1], system), rel=1e-13)
    assert flight.jz[-1] == pytest.approx(vertical_angular_momentum(flight.y[-1], system))


def test_jz_not_conserved_on_a_tilted_base(loop: CurrentLoop, top: Top, hover: np.ndarray) -> None:
    flight = fly(System(loop, top, tilt_deg=2.0), hover, 5.0, sample_dt=0.5)
    assert flight.jz_drift > 1e-6  # gravity now has a torque about the base axis


@pytest.mark.parametrize(
    ("scheme", "steps"),
    [
        ("strang", [0.02, 0.01, 0.005, 0.0025]),
        ("yoshida4", [0.05, 0.025, 0.0125, 0.00625]),
        # the Blanes-Moan h^4 term is small: its asymptotic range starts at |L| dt / I1 ~ 0.3
        ("blanes-moan4", [0.0125, 0.01, 0.0078125, 0.00625, 0.005]),
        ("blanes-moan6", [0.1, 0.0625, 0.05, 0.03125]),
    ],
)
def test_order_of_convergence(
    system: System, excited: np.ndarray, scheme: str, steps: list[float]
) -> None:
    """Error at t = 0, 0.5, ..., 4 vs dt: fitted slope within 0.3 of the order.

    The reference is the order-6 scheme at dt = 1/1024 (error ~1e-18 by its own rate, far
    below the smallest error fitted, 2e-11); it is itself checked against DOP853 in
    test_fast_path_agrees_with_reference_path.
    """
    t_end, sample = 4.0, 0.5
    fine = fly(system, excited, t_end, dt=1.0 / 1024, scheme="blanes-moan6", sample_dt=sample)
    ref = np.array([_features(y) for y in fine.y])
    errors = []
    for dt in steps:
        flight = fly(system, excited, t_end, dt=dt, scheme=scheme, sample_dt=sample)
        np.testing.assert_allclose(flight.t, fine.t, rtol=1e-12)
        errors.append(np.max(np.abs(np.array([_features(y) for y in flight.y]) - ref)))
    slope = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert abs(slope - SCHEMES[scheme].order) < SLOPE_TOL, (slope, errors)


def test_fast_path_agrees_with_reference_path(system: System, excited: np.ndarray) -> None:
    """Default fast path vs scipy DOP853 on dynamics.rhs (numpy field) over 8 time units."""
    t_end = 8.0
    times = np.linspace(0.0, t_end, 9)
    ref = solve_ivp(
        rhs,
        (0.0, t_end),
        excited,
        method="DOP853",
        rtol=1e-10,
        atol=1e-12,
        args=(system,),
        t_eval=times,
    )
    flight = fly(system, excited, t_end, sample_dt=1.0)
    np.testing.assert_allclose(flight.t, times, rtol=1e-12)
    np.testing.assert_allclose(flight.y[:, 0:3], ref.y[0:3].T, rtol=0, atol=AGREE_TOL)
    axes = np.array([axis_of(q) for q in flight.y[:, 6:10]])
    axes_ref = np.array([axis_of(q) for q in ref.y[6:10].T])
    np.testing.assert_allclose(axes, axes_ref, rtol=0, atol=AGREE_AXIS_TOL)


# --------------------------------------------------------------------------------------------
# Events: the paper's spin window at h = 0.55 R is 7.09 < Omega_s < 19.32
# --------------------------------------------------------------------------------------------


def test_slow_top_flips(system: System, top: Top) -> None:
    flight = fly(system, initial_state(top, [0.01, 0.0, PAPER_HEIGHT], spin=3.0), 50.0)
    assert flight.status == FLIPPED
    assert flight.status_name == "flipped"
    assert flight.t_final < 50.0
    assert flight.t[-1] == flight.t_final
    assert axis_of(flight.y[-1, 6:10])[2] < 0.0  # the axis passed the horizontal


def test_fast_top_leaves_laterally(system: System, top: Top) -> None:
    flight = fly(system, initial_state(top, [0.01, 0.0, PAPER_HEIGHT], spin=30.0), 200.0)
    assert flight.status in (ESCAPED, FELL)
    assert flight.t_final < 200.0


def test_top_inside_the_window_keeps_flying(system: System, hover: np.ndarray) -> None:
    flight = fly(system, hover, 300.0, sample_dt=1.0)
    assert flight.status == COMPLETED
    assert flight.t_final == pytest.approx(300.0)
    assert np.max(np.hypot(flight.y[:, 0], flight.y[:, 1])) < 0.1


def test_custom_limits_stop_the_flight(system: System, excited: np.ndarray) -> None:
    # launched upwards from z = 0.57: crosses a ceiling at 0.575 early (reported as escaped)
    flight = fly(system, excited, 100.0, limits=FlightLimits(ceiling=0.575))
    assert flight.status == ESCAPED
    assert 0.0 < flight.t_final < 100.0
    assert flight.y[-1, 2] > 0.575
    assert np.all(flight.y[:-1, 2] <= 0.575)


def test_flight_that_starts_outside_the_limits(system: System, hover: np.ndarray) -> None:
    flight = fly(system, hover, 10.0, limits=FlightLimits(escape_radius=0.005))
    assert flight.status == ESCAPED
    assert flight.steps == 0
    assert flight.t_final == 0.0
    assert flight.t.size == 1


# --------------------------------------------------------------------------------------------
# Batch API
# --------------------------------------------------------------------------------------------


def _launches(top: Top) -> np.ndarray:
    spins = [3.0, 8.0, 12.0, 16.0, 30.0, 12.0]
    offsets = [0.01, 0.02, 0.0, 0.015, 0.01, 0.04]
    return np.array(
        [
            initial_state(top, [x, 0.005, PAPER_HEIGHT], spin=s, velocity=[0.0, 0.01, 0.0])
            for s, x in zip(spins, offsets, strict=True)
        ]
    )


def test_batch_equals_individual_flights(system: System, top: Top) -> None:
    y0s = _launches(top)
    batch = fly_batch(system, y0s, 30.0)
    assert batch.status.shape == (6,)
    assert batch.y_final.shape == (6, 13)
    assert batch.status[0] == FLIPPED
    assert sum(batch.counts().values()) == 6
    for i, y0 in enumerate(y0s):
        single = fly(system, y0, 30.0, dt=batch.dt, sample_dt=30.0)
        assert batch.status[i] == single.status
        assert batch.t_final[i] == single.t_final
        np.testing.assert_allclose(batch.y_final[i], single.y[-1], rtol=0, atol=1e-13)
    assert batch.status_names[0] == "flipped"


#: Batch drifts vs fly's over every step: the same steps and the same definition
#: (dynamics.relative_drift); the batch reuses the step's field where fly re-evaluates it at
#: the renormalised axis, so only rounding (~1e-16 of E, J_z) may differ.
BATCH_DRIFT_TOL = 1e-12


@pytest.mark.parametrize("scheme", ["strang", DEFAULT_SCHEMES[4], DEFAULT_SCHEMES[6]])
@pytest.mark.parametrize("damped", [False, True])
def test_batch_drifts_are_those_of_single_flights(
    loop: CurrentLoop, top: Top, scheme: str, damped: bool
) -> None:
    # the one definition of FastFlight (max over the samples of |X - X0| / |X0|), not the
    # signed end-point change the batch used to report; with friction, energy and J_z fall
    damping = Damping(translational=0.02, tilt=0.01, spin=1e-3) if damped else NO_DAMPING
    system = System(loop, top, damping=damping)
    y0s = _launches(top)
    batch = fly_batch(system, y0s, 12.0, scheme=scheme)
    for i, y0 in enumerate(y0s):
        single = fly(system, y0, 12.0, dt=batch.dt, scheme=scheme)
        assert single.t.size == single.steps + 1  # every step is a sample
        assert batch.steps[i] == single.steps
        for got, want in (
            (batch.energy_drift[i], single.energy_drift),
            (batch.jz_drift[i], single.jz_drift),
            (batch.jz_drift_absolute[i], single.jz_drift_absolute),
        ):
            assert got == pytest.approx(want, rel=BATCH_DRIFT_TOL, abs=BATCH_DRIFT_TOL)
    if damped:  # the drifts are the friction's losses, far above the splitting error
        assert np.min(batch.energy_drift) > 1e-4
    else:  # untilted, undamped: J_z is conserved by both flows (to rounding)
        assert np.max(batch.jz_drift_absolute) < JZ_TOL


def test_batch_same_result_on_one_and_two_threads(system: System, top: Top) -> None:
    y0s = _launches(top)
    one = fly_batch(system, y0s, 10.0, threads=1)
    two = fly_batch(system, y0s, 10.0, threads=2)
    assert one.threads == 1
    assert two.threads == 2
    np.testing.assert_array_equal(one.y_final, two.y_final)
    np.testing.assert_array_equal(one.status, two.status)


def test_batch_default_step_is_the_smallest(system: System, top: Top) -> None:
    y0s = _launches(top)
    batch = fly_batch(system, y0s, 1.0)
    steps = [default_step(system, y0) for y0 in y0s]
    fastest = int(np.argmin(steps))
    assert batch.dt <= steps[fastest] * (1.0 + 1e-12)
    assert batch.dt == fly(system, y0s[fastest], 1.0).dt


# --------------------------------------------------------------------------------------------
# Sampling and bad input
# --------------------------------------------------------------------------------------------


def test_sampling(system: System, hover: np.ndarray) -> None:
    flight = fly(system, hover, 2.0, dt=0.01, sample_dt=0.25)
    np.testing.assert_allclose(flight.t, np.arange(9) * 0.25, rtol=1e-12)
    assert flight.y.shape == (9, 13)
    assert flight.steps == 200
    capped = fly(system, hover, 2.0, dt=0.01, max_samples=10)
    assert capped.t.size == 11  # t = 0 and every 20th step
    every = fly(system, hover, 0.1, dt=0.01)
    assert every.t.size == 11


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"t_end": 0.0}, r"t_end must be > 0"),
        ({"t_end": float("nan")}, r"t_end must be a finite real number"),
        ({"dt": -0.1}, r"dt must be > 0"),
        ({"order": 3}, r"order must be one of 2, 4, 6; got 3"),
        ({"order": True}, r"order must be one of"),
        ({"scheme": "rk4"}, r"scheme must be one of"),
        ({"scheme": "strang", "order": 4}, r"order must match scheme"),
        ({"sample_dt": 0.0}, r"sample_dt must be > 0"),
        ({"max_samples": 0}, r"max_samples must be an integer >= 1"),
        ({"limits": (0.2, 2.0)}, r"limits must be a hovertop\.dynamics\.FlightLimits"),
    ],
)
def test_bad_arguments(
    system: System, hover: np.ndarray, kwargs: dict[str, object], match: str
) -> None:
    args: dict[str, object] = {"t_end": 1.0, **kwargs}
    t_end = args.pop("t_end")
    with pytest.raises(InvalidParameterError, match=match):
        fly(system, hover, t_end, **args)  # type: ignore[arg-type]


def test_bad_states(system: System, hover: np.ndarray) -> None:
    with pytest.raises(InvalidParameterError, match=r"y0 must have shape \(13,\)"):
        fly(system, hover[:12], 1.0)
    with pytest.raises(InvalidParameterError, match=r"y0 must have shape \(13,\)"):
        fly(system, np.stack([hover, hover]), 1.0)
    bad = hover.copy()
    bad[4] = np.inf
    with pytest.raises(InvalidParameterError, match="y0 must be finite everywhere"):
        fly(system, bad, 1.0)
    zero_q = hover.copy()
    zero_q[6:10] = 0.0
    with pytest.raises(InvalidParameterError, match="non-zero quaternion"):
        fly(system, zero_q, 1.0)
    with pytest.raises(InvalidParameterError, match=r"y0s must have shape"):
        fly_batch(system, np.zeros((3, 12)), 1.0)
    with pytest.raises(InvalidParameterError, match=r"threads must be an integer in \[1, "):
        fly_batch(system, hover[np.newaxis], 1.0, threads=0)
    with pytest.raises(InvalidParameterError, match=r"system must be a hovertop\.dynamics\.System"):
        fly(object(), hover, 1.0)  # type: ignore[arg-type]


def test_quaternion_is_normalised(system: System, hover: np.ndarray) -> None:
    scaled = hover.copy()
    scaled[6:10] *= 3.0
    a = fly(system, scaled, 1.0, sample_dt=1.0)
    b = fly(system, hover, 1.0, sample_dt=1.0)
    np.testing.assert_allclose(a.y, b.y, rtol=0, atol=1e-15)
    assert np.linalg.norm(a.y[-1, 6:10]) == pytest.approx(1.0, abs=1e-15)
