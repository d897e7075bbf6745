"""One statement of the equations of motion: couplings, friction, solver registry (issue 8).

Independent references: the field library's own field and gradient (the offset dipole's force
and lever-arm torque written out here), the finite magnet's separate quadrature
(:func:`hovertop.finite_magnet.force_torque`, :func:`hovertop.finite_magnet.linear_modes`),
closed forms (the damped vertical oscillator's rate -c/2; the spin-down
Omega(t)^(-1/2) = Omega_0^(-1/2) + k t / (2 I3); the energy balance dE/dt = -m c v^2 -
I1 beta omega_perp^2 - k |Omega_3|^(p+1)), Eq. 16 with drag derived here, and rates fitted to
the envelopes of damped flights.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from hovertop import CurrentLoop, Top, equilibrium_mass
from hovertop.cli import main
from hovertop.coupling import OffsetDipole, PointDipole, Quadrature
from hovertop.damping import Damping
from hovertop.dynamics import (
    FlightLimits,
    System,
    axis_of,
    energy,
    initial_state,
    model_params,
    quaternion_from_axis,
    rhs,
)
from hovertop.fastpath import fly
from hovertop.finite_magnet import FiniteMagnet
from hovertop.finite_magnet import force_torque as finite_force_torque
from hovertop.finite_magnet import linear_modes as finite_linear_modes
from hovertop.linearize import coupled_equilibrium, jacobian, linear_modes, mode_growth_rates
from hovertop.model import dissipation, spin_decay
from hovertop.simulate import simulate, spin_of
from hovertop.stability import mode_frequencies, spin_windows

LOOP = CurrentLoop()
H = 0.55
TOP = Top.disk(mass=equilibrium_mass(LOOP, H), radius=0.25)
SPIN = 12.0
FIELD = LOOP.axial_field(H)
#: Finite-difference noise of the Jacobian's entries (Richardson pair, ~1e-12 relative to the
#: largest eigenvalue ~24): rates agree to well below this between formulations.
RATE_ATOL = 1e-7


def _state(r, v, n, L) -> np.ndarray:
    y = np.empty(13)
    y[0:3], y[3:6], y[6:10], y[10:13] = r, v, quaternion_from_axis(n), L
    return y


# ----------------------------------------------------------------------------- couplings


def test_default_coupling_is_the_point_dipole_of_eqs_3_4() -> None:
    """rhs with the default coupling: F = mu grad(n . H) + m g, tau = mu n x H (paper)."""
    n = np.array([0.1, -0.05, 1.0])
    n /= np.linalg.norm(n)
    r = np.array([0.02, -0.01, 0.57])
    y = _state(r, [0.0, 0.0, 0.0], n, [0.01, 0.02, 0.3])
    f = rhs(0.0, y, System(LOOP, TOP))
    Hv, G = LOOP.field(r[None])[0], LOOP.gradient(r[None])[0]
    np.testing.assert_allclose(f[3:6] * TOP.mass, n @ G + TOP.mass * np.array([0, 0, -1.0]))
    np.testing.assert_allclose(f[10:13], np.cross(n, Hv), rtol=1e-13, atol=1e-16)
    assert System(LOOP, TOP).coupling == PointDipole()


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).filter(
        lambda v: sum(x * x for x in v) > 1e-3
    ),
    st.lists(st.floats(-5.0, 5.0), min_size=12, max_size=12),
)
def test_point_dipole_shortcut_is_the_general_coupling_to_the_bit(n, hg) -> None:
    """The fast path's point-dipole shortcut (model.dipole_force_torque, no node arrays) and
    the general coupling sum (model.force_torque) with the point dipole's one node give the
    same force and torque to the last bit (same sums, same order; the zero lever adds +0.0)
    for any axis, field and gradient; and both are Eqs. 3-4 to rounding (a third formula,
    written here)."""
    from hovertop.model import dipole_force_torque, force_torque

    n = np.asarray(n) / np.linalg.norm(n)
    H, G = np.asarray(hg[:3]), np.asarray(hg[3:]).reshape(3, 3)
    params = model_params(System(LOOP, TOP))
    nodes, weights = PointDipole().body_nodes()
    general, shortcut = np.empty(6), np.empty(6)
    force_torque(params, nodes, weights, *n, H[None], G[None], general)
    dipole_force_torque(params, *n, H, G, shortcut)
    assert np.array_equal(general + 0.0, shortcut + 0.0)  # + 0.0: -0.0 and 0.0 are one
    mu, m = params[1], params[0]
    np.testing.assert_allclose(shortcut[:3], mu * n @ G + m * params[4:7], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(shortcut[3:], mu * np.cross(n, H), rtol=1e-12, atol=1e-12)


def test_offset_dipole_force_at_the_dipole_and_lever_arm_torque() -> None:
    d = 0.03
    n = np.array([0.2, 0.1, 1.0])
    n /= np.linalg.norm(n)
    r = np.array([0.01, 0.02, 0.52])
    y = _state(r, [0.0, 0.0, 0.0], n, [0.0, 0.0, 0.0])
    f = rhs(0.0, y, System(LOOP, TOP, coupling=OffsetDipole(d)))
    p = (r + d * n)[None]
    Hv, G = LOOP.field(p)[0], LOOP.gradient(p)[0]
    F_mag = n @ G
    # rounding only: the same field values combined in another order
    np.testing.assert_allclose(f[3:6] * TOP.mass, F_mag + TOP.mass * np.array([0, 0, -1.0]))
    np.testing.assert_allclose(f[10:13], np.cross(n, Hv) + d * np.cross(n, F_mag), rtol=1e-12)


def test_quadrature_coupling_is_the_finite_magnets_force_and_torque() -> None:
    magnet = FiniteMagnet(outer_radius=0.12, thickness=0.05, inner_radius=0.03, offset=-0.02)
    n = np.array([0.1, 0.05, 1.0])
    n /= np.linalg.norm(n)
    r = np.array([0.015, -0.01, 0.53])
    y = _state(r, [0.0, 0.0, 0.0], n, [0.0, 0.0, 0.0])
    f = rhs(0.0, y, System(LOOP, TOP, coupling=Quadrature.of(magnet)))
    F, T = finite_force_torque(LOOP, magnet, r, n)
    # G n vs n G: the same symmetric gradient summed in another order (~1e-15)
    np.testing.assert_allclose(
        f[3:6] * TOP.mass - TOP.mass * np.array([0, 0, -1.0]), F[0], rtol=1e-11, atol=1e-14
    )
    np.testing.assert_allclose(f[10:13], T[0], rtol=1e-11, atol=1e-14)


def test_finite_magnet_coupling_linearisation_matches_finite_magnet_module() -> None:
    """System(coupling=Quadrature) through hovertop.linearize vs finite_magnet's own route."""
    magnet = FiniteMagnet(outer_radius=0.1, thickness=0.04, offset=0.01, azimuthal_order=8)
    system = System(LOOP, TOP, coupling=Quadrature.of(magnet))
    eq = coupled_equilibrium(system)
    assert eq.residual < 1e-10
    ours = linear_modes(system, SPIN, eq).frequencies
    theirs = finite_linear_modes(LOOP, magnet, TOP, eq.height, SPIN).frequencies
    # both Richardson-differenced (~1e-9 on the frequencies); the spin held fixed the same way
    np.testing.assert_allclose(ours, theirs, rtol=1e-7)


def test_offset_dipole_flights_agree_between_integrators() -> None:
    system = System(LOOP, TOP, coupling=OffsetDipole(0.02))
    eq = coupled_equilibrium(system)
    y0 = initial_state(TOP, eq.position + np.array([0.003, 0.0, 0.001]), spin=SPIN)
    fast = simulate(system, y0, 4.0, method="fast", sample_dt=0.5)
    ref = simulate(system, y0, 4.0, method="reference", sample_dt=0.5)
    # fast path's order-4 error ~1e-9 R after a few time units (test_fastpath's AGREE_TOL)
    np.testing.assert_allclose(fast.position, ref.position, atol=1e-8)


def test_finite_magnet_flights_agree_between_integrators() -> None:
    """The compiled splitting with a quadrature coupling against DOP853 on the plain model."""
    magnet = FiniteMagnet(
        outer_radius=0.1,
        thickness=0.04,
        offset=0.01,
        radial_order=2,
        axial_order=2,
        azimuthal_order=4,
    )
    system = System(LOOP, TOP, coupling=Quadrature.of(magnet))
    eq = coupled_equilibrium(system)
    y0 = initial_state(TOP, eq.position + np.array([0.002, 0.0, 0.001]), spin=SPIN)
    fast = simulate(system, y0, 2.0, method="fast", sample_dt=0.5)
    ref = simulate(system, y0, 2.0, method="reference", sample_dt=0.5)
    assert fast.energy_drift < 1e-9  # the splitting stays symplectic with any coupling
    np.testing.assert_allclose(fast.position, ref.position, atol=1e-8)
    np.testing.assert_allclose(fast.axis, ref.axis, atol=1e-7)


# ----------------------------------------------------------------------------- friction


def test_energy_balance_is_the_dissipation() -> None:
    """d/dt E along rhs = -m c v^2 - I1 beta omega_perp^2 - k |Omega_3|^(p+1) (closed form)."""
    damping = Damping(translational=0.03, tilt=0.05, spin=2e-4, spin_exponent=1.5)
    system = System(LOOP, TOP, damping=damping)
    y = initial_state(
        TOP,
        [0.02, 0.01, 0.56],
        velocity=[0.01, -0.02, 0.005],
        axis=[0.05, 0.02, 1.0],
        spin=SPIN,
        transverse_rate=[0.4, -0.3, 0.0],
    )
    f = rhs(0.0, y, system)
    h = 1e-5
    dE = (energy(y + h * f, system) - energy(y - h * f, system)) / (2 * h)
    v, L = y[3:6], y[10:13]
    n = axis_of(y[6:10])
    L3 = L @ n
    expected = -(
        TOP.mass * 0.03 * v @ v + 0.05 * (L @ L - L3 * L3) / TOP.I1 + 2e-4 * abs(L3 / TOP.I3) ** 2.5
    )
    # central difference O(h^2 |E'''|) ~ 1e-10 against a dissipation ~1e-2
    assert dE == pytest.approx(expected, rel=1e-7)
    assert dissipation(model_params(system), y) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("p", [1.0, 0.5, 1.5, 2.0])
def test_spin_decay_is_the_exact_solution(p: float) -> None:
    k, I3, h = 0.3, 0.05, 0.02
    sol = solve_ivp(
        lambda _t, u: [-k * abs(u[0] / I3) ** p * np.sign(u[0])],
        (0, h),
        [0.6],
        rtol=1e-12,
        atol=1e-15,
    )
    assert spin_decay(0.6, k, p, I3, h) == pytest.approx(sol.y[0, -1], rel=1e-9)
    assert spin_decay(-0.6, k, p, I3, h) == pytest.approx(-sol.y[0, -1], rel=1e-9)


@pytest.mark.parametrize("method", ["fast", "reference"])
def test_energy_decreases_monotonically_with_friction(method: str) -> None:
    damping = Damping(translational=0.05, tilt=0.05, spin=1e-4)
    system = System(LOOP, TOP, damping=damping)
    y0 = initial_state(TOP, [0.005, 0.0, H + 0.002], velocity=[0, 0.003, 0], spin=SPIN)
    traj = simulate(system, y0, 6.0, method=method, sample_dt=0.25)
    e = np.array([energy(row, system) for row in traj.y])
    assert traj.status == "completed"
    assert np.all(np.diff(e) < 0.0)


def _spin_closed_form(omega0: float, k: float, t: np.ndarray) -> np.ndarray:
    """Omega(t) of I3 dOmega/dt = -k Omega^(3/2): Omega^(-1/2) = Omega0^(-1/2) + k t/(2 I3)."""
    return (omega0**-0.5 + k * t / (2.0 * TOP.I3)) ** -2.0


@pytest.mark.parametrize("method", ["fast", "reference"])
def test_spin_down_follows_the_closed_form_and_ends_spun_down(method: str) -> None:
    omega1 = 10.0
    t_fall = 3.0
    k = 2.0 * TOP.I3 * (omega1**-0.5 - SPIN**-0.5) / t_fall  # t = (2 I3/k)(W1^-1/2 - W0^-1/2)
    system = System(LOOP, TOP, damping=Damping(spin=k))
    y0 = initial_state(TOP, [0.001, 0.0, H], spin=SPIN)
    limits = FlightLimits().for_top(TOP, omega1)
    traj = simulate(system, y0, 6.0, method=method, sample_dt=0.1, limits=limits)
    assert traj.status == "spun_down"
    # the fast path checks after each step (dt ~ 0.04); the reference path finds the root
    assert traj.t_survived == pytest.approx(t_fall, abs=0.05 if method == "fast" else 1e-6)
    spin = spin_of(traj, TOP)
    # the magnetic torque is perpendicular to n, so only friction changes L . n: the fast
    # path's exact sub-flow leaves rounding (1e-12); DOP853 at rtol 1e-10
    np.testing.assert_allclose(spin, _spin_closed_form(SPIN, k, traj.t), rtol=1e-8)


# ----------------------------------------------------------------------------- damped modes


def test_vertical_mode_decays_at_half_the_translational_rate() -> None:
    """m z'' + m c z' + k z = 0: Re lambda = -c/2 exactly (the vertical mode is decoupled)."""
    c = 0.02
    rates = mode_growth_rates(System(LOOP, TOP, damping=Damping(translational=c)), SPIN)
    freqs = linear_modes(System(LOOP, TOP), SPIN).frequencies
    vertical = int(np.argmin(np.abs(freqs - math.sqrt(-FIELD.d2H / TOP.mass * TOP.moment))))
    assert rates[vertical] == pytest.approx(-c / 2, abs=RATE_ATOL)


def _damped_quartic(top: Top, spin: float, c: float, b: float) -> np.ndarray:
    """Eq. 16 with drag, derived here: 2 (m w^2 - i m c w - mu H''/2)(I1 w^2 - i I1 b w -
    I3 Omega w - mu H) - mu^2 H'^2 / 2 = 0 (paper signs, H < 0); returns -Im w (growth)."""
    sign = -1.0 if FIELD.H > 0 else 1.0
    Hh, dH, d2H = sign * FIELD.H, sign * FIELD.dH, sign * FIELD.d2H
    poly = 2.0 * np.polymul(
        [top.mass, -1j * top.mass * c, -d2H / 2.0],
        [top.I1, -1j * top.I1 * b - top.I3 * spin, -Hh],
    )
    poly[-1] -= dH * dH / 2.0
    roots = np.roots(np.trim_zeros(poly, "f"))
    return np.sort(-roots.imag)


@pytest.mark.parametrize(("c", "b"), [(0.01, 0.0), (0.0, 0.02), (0.01, 0.02)])
def test_linearisation_rates_match_the_damped_secular_equation(c: float, b: float) -> None:
    system = System(LOOP, TOP, damping=Damping(translational=c, tilt=b))
    rates = mode_growth_rates(system, SPIN)
    freqs = linear_modes(system, SPIN).frequencies
    vertical = int(np.argmin(np.abs(freqs - 0.5414)))  # the z mode (Eq. 11), 0.541 here
    lateral = np.sort(np.delete(rates, vertical))
    np.testing.assert_allclose(lateral, _damped_quartic(TOP, SPIN, c, b), atol=RATE_ATOL)


def _fitted_rate(t: np.ndarray, amplitude: np.ndarray) -> float:
    return float(np.polyfit(t, np.log(amplitude), 1)[0])


def test_flight_envelopes_grow_and_decay_at_the_linear_rates() -> None:
    """Small perturbations along the Jacobian's eigenvectors, flown damped on the fast path."""
    c = 0.05
    system = System(LOOP, TOP, damping=Damping(translational=c))
    lam, vec = np.linalg.eig(jacobian(system, SPIN))
    rates = mode_growth_rates(system, SPIN)
    grow = int(np.argmax(lam.real))
    assert lam[grow].real == pytest.approx(np.max(rates), abs=RATE_ATOL)
    q = 1e-4 * np.real(vec[:, grow]) / np.max(np.abs(vec[:, grow]))
    r0 = np.array([0.0, 0.0, H])
    n = np.array([q[6], q[7], 1.0]) / math.sqrt(1 + q[6] ** 2 + q[7] ** 2)
    L = TOP.I3 * SPIN * n + np.array([q[8], q[9], 0.0])
    y0 = _state(r0 + q[0:3], q[3:6], n, L)
    flight = fly(system, y0, 300.0, sample_dt=0.5)
    assert flight.status_name == "completed"
    xi = np.abs(flight.y[:, 0] + 1j * flight.y[:, 1])
    # the precession is circular, so |x + i y| is the envelope; the other modes are not
    # excited (linear order): measured 6e-8 relative, 1e-4 leaves room for the nonlinear terms
    assert _fitted_rate(flight.t, xi) == pytest.approx(lam[grow].real, rel=1e-4)
    assert lam[grow].real > 0
    # vertical: dz alone; local maxima of z - z0 give the envelope of exp(-c t / 2)
    y0 = initial_state(TOP, [0.0, 0.0, H + 1e-3], spin=SPIN)
    flight = fly(system, y0, 120.0, sample_dt=0.05)
    dz = flight.y[:, 2] - H
    peaks = np.nonzero((dz[1:-1] > dz[:-2]) & (dz[1:-1] >= dz[2:]) & (dz[1:-1] > 0))[0] + 1
    # peaks sampled every 0.05 of a period 11.6 and slightly shifted by the decay: measured
    # 7e-4 relative
    assert _fitted_rate(flight.t[peaks], dz[peaks]) == pytest.approx(-c / 2, rel=5e-3)


# ----------------------------------------------------------------------------- GST Sec. 4


def _classical_cubic_growth(spin: float, c: float) -> float:
    """I1 = 0 with translational drag: 2 (m w^2 - i m c w - mu H''/2)(-I3 Omega w - mu H)
    - mu^2 H'^2/2 = 0 (Eq. 16 at I1 = 0, drag as above); the largest -Im w."""
    sign = -1.0 if FIELD.H > 0 else 1.0
    Hh, dH, d2H = sign * FIELD.H, sign * FIELD.dH, sign * FIELD.d2H
    poly = 2.0 * np.polymul([TOP.mass, -1j * TOP.mass * c, -d2H / 2.0], [-TOP.I3 * spin, -Hh])
    poly[-1] -= dH * dH / 2.0
    return float(np.max(-np.roots(poly).imag))


def test_gst_friction_makes_the_classical_spin_unstable_at_every_spin() -> None:
    classical = Top(mass=TOP.mass, I1=0.0, I3=TOP.I3)
    window = spin_windows(classical, FIELD)[0]
    upper = window.upper if math.isfinite(window.upper) else 4 * window.lower
    for spin in np.linspace(window.lower, upper, 9)[1:-1]:
        assert _classical_cubic_growth(spin, 0.0) < 1e-12  # stable without friction
        for c in (1e-6, 1e-4, 1e-2):
            assert _classical_cubic_growth(spin, c) > 0.0


def test_gst_the_slow_precession_grows_linearly_in_the_drag_as_I1_shrinks() -> None:
    """Full model, numerical linearisation: I1 -> 0 at fixed I3, translational drag only."""
    cs = np.array([1e-4, 1e-3, 1e-2])
    for scale in (1.0, 0.1, 0.01):
        top = Top(mass=TOP.mass, I1=TOP.I1 * scale, I3=TOP.I3)
        modes = mode_frequencies(top, FIELD, SPIN)
        slow = float(modes.frequencies[list(modes.labels).index("slow precession")].real)
        growth = []
        for c in cs:
            system = System(LOOP, top, damping=Damping(translational=c))
            rates = mode_growth_rates(system, SPIN)
            freqs = linear_modes(system, SPIN).frequencies
            i = int(np.argmax(rates))
            # the growing mode is the slow precession (the others decay)
            assert freqs[i] == pytest.approx(abs(slow), rel=1e-3)
            growth.append(rates[i])
        slope = np.polyfit(np.log(cs), np.log(growth), 1)[0]
        assert slope == pytest.approx(1.0, abs=1e-3)  # measured 0.99999: linear in c


# ----------------------------------------------------------------------------- the solver


def test_progress_does_not_change_the_samples() -> None:
    y0 = initial_state(TOP, [0.002, 0.0, H + 0.001], spin=SPIN)
    for method, t_end in (("fast", 23.3), ("reference", 1.3)):
        plain = simulate(System(LOOP, TOP), y0, t_end, method=method, sample_dt=0.1)
        seen: list[float] = []
        chunked = simulate(
            System(LOOP, TOP),
            y0,
            t_end,
            method=method,
            sample_dt=0.1,
            progress=seen.append,
            chunks=7,
        )
        assert seen == pytest.approx([i / 7 for i in range(1, 8)])
        np.testing.assert_array_equal(chunked.t, plain.t)
        np.testing.assert_allclose(chunked.y, plain.y, rtol=0, atol=1e-12)
        spacing = np.diff(plain.t[:-1])
        np.testing.assert_allclose(spacing, spacing[0], rtol=1e-9)


class _NumpyLoop:
    """The loop's field through numpy only (not compiled): the fast path refuses it."""

    def field(self, points):
        return LOOP.field(points)

    def gradient(self, points):
        return LOOP.gradient(points)


def test_auto_picks_fast_when_the_source_compiles_else_reference() -> None:
    y0 = initial_state(TOP, [0.002, 0.0, H], spin=SPIN)
    fast = simulate(System(LOOP, TOP), y0, 0.5, method="auto", sample_dt=0.1)
    assert fast.method == "fast"
    assert fast.message.startswith("auto:")
    ref = simulate(System(_NumpyLoop(), TOP), y0, 0.5, method="auto", sample_dt=0.1)
    assert ref.method == "reference"
    assert "cannot" in ref.message
    np.testing.assert_allclose(ref.y[-1][0:3], fast.y[-1][0:3], atol=1e-8)
    assert simulate(System(LOOP, TOP), y0, 0.5, method="splitting").method == "fast"


# ----------------------------------------------------------------------------- CLI


def test_cli_window_loop_mode_growth_rates(capsys) -> None:
    argv = ["window", "--height", "0.55", "--top-radius", "0.25", "--spin", "12", "--json"]
    assert main([*argv, "--drag-translational-per-s", "0.01"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert len(doc["mode_growth_rates"]) == len(doc["mode_frequencies"])
    slow = doc["mode_labels"].index("slow precession")
    full = mode_growth_rates(System(LOOP, TOP, damping=Damping(translational=0.01)), SPIN)
    assert doc["mode_growth_rates"][slow] == pytest.approx(np.max(full), abs=RATE_ATOL)
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    assert np.max(np.abs(doc["mode_growth_rates"])) < 1e-12  # inside the window, no drag


def test_cli_window_si_mode_growth_rates_per_s(capsys) -> None:
    argv = [
        "window",
        "--mass-kg",
        "0.02135",
        "--moment-Am2",
        "0.65",
        "--I1-kgm2",
        "1.32e-6",
        "--I3-kgm2",
        "2.20e-6",
        "--field-T",
        "0.0136",
        "--gradient-T-per-m",
        "-0.322",
        "--curvature-T-per-m2",
        "2.24",
        "--json",
    ]
    rates = []
    for drag in ("0.01", "0.02"):
        assert main([*argv, "--drag-translational-per-s", drag]) == 0
        doc = json.loads(capsys.readouterr().out)
        assert len(doc["mode_growth_rates_per_s"]) == len(doc["mode_frequencies_Hz"])
        rates.append(doc["mode_growth_rates_per_s"])
    slow = doc["mode_labels"].index("slow precession")
    assert rates[0][slow] > 0
    # linear in the drag (the exponent measured above): doubling it doubles the rate
    assert rates[1][slow] == pytest.approx(2 * rates[0][slow], rel=1e-3)
