"""Spin traps for atoms (issue 12): each result against an independent formulation.

- Majorana's spin-1/2 flip probability against the Schroedinger equation integrated here;
- the spin-F stay probability against the matrix exponential of the spin-F rotation;
- the classical (I1 = 0) upper edge against the cubic's discriminant written here;
- the loop trap's field against the on-axis Biot-Savart closed form, and its frequencies
  against the near-axis expansion of |B| written here;
- the thermal average against its saddle-point asymptote; the quadrupole rate's scaling laws.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy import constants
from scipy.integrate import solve_ivp
from scipy.linalg import expm
from scipy.optimize import brentq

from hovertop.errors import InvalidParameterError, VerticallyUnstableError
from hovertop.spintrap import (
    ATOMS,
    Atom,
    _thermal_log_loss,
    classical_ell_max,
    loop_radius_for_lifetime,
    loop_trap,
    majorana_flip_probability,
    quadrupole_trap,
    stay_probability,
)

RB = ATOMS["rb87-f2-mf2"]


@pytest.mark.parametrize("eps", [0.5, 1.2])
def test_majorana_formula_against_schroedinger(eps: float) -> None:
    # H/hbar = (1/2) (w sigma_z + a t sigma_x): the field turns at d theta/dt = a/w at t = 0 and
    # the Larmor frequency there is w, so epsilon = a / w^2. Start in the adiabatic state at
    # t = -T and read the population of the other adiabatic state at +T.
    w = 1.0
    a = eps * w * w
    T = 50.0 / a  # a T >> w: the adiabatic states are the sigma_x ones to O(w / (a T))
    sx = np.array([[0, 1], [1, 0]], dtype=complex)
    sz = np.array([[1, 0], [0, -1]], dtype=complex)

    def ham(t: float) -> np.ndarray:
        return 0.5 * (w * sz + a * t * sx)

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        psi = y[:2] + 1j * y[2:]
        d = -1j * ham(t) @ psi
        return np.concatenate([d.real, d.imag])

    _, vecs = np.linalg.eigh(ham(-T))
    psi0 = vecs[:, 0]
    sol = solve_ivp(
        rhs, (-T, T), np.concatenate([psi0.real, psi0.imag]), method="DOP853", rtol=1e-9, atol=1e-11
    )
    psi = sol.y[:2, -1] + 1j * sol.y[2:, -1]
    _, vecs_end = np.linalg.eigh(ham(T))
    stayed_adiabatic = abs(np.vdot(vecs_end[:, 0], psi)) ** 2
    flip = 1.0 - stayed_adiabatic
    # tolerance: the finite sweep leaves O((w/(2 a T))^2) ~ 1e-4 oscillations in the populations
    assert flip == pytest.approx(majorana_flip_probability(eps), rel=1e-2, abs=3e-4)


def _spin_matrices(F: float) -> tuple[np.ndarray, list[float]]:
    ms = [F - k for k in range(round(2 * F) + 1)]
    n = len(ms)
    jp = np.zeros((n, n))
    for i in range(1, n):  # J+ |m> = sqrt(F(F+1) - m(m+1)) |m+1>
        m = ms[i]
        jp[i - 1, i] = math.sqrt(F * (F + 1) - m * (m + 1))
    jy = (jp - jp.T) / 2j
    return jy, ms


@pytest.mark.parametrize(("F", "m_F"), [(0.5, 0.5), (1, -1), (2, 2), (2, 1), (1.5, 0.5)])
@pytest.mark.parametrize("p", [0.0, 0.01, 0.3, 0.8, 1.0])
def test_stay_probability_against_rotation_matrix(F: float, m_F: float, p: float) -> None:
    # Majorana: the passage is a rotation by beta with sin^2(beta/2) = p; the stay probability is
    # |<m| exp(-i beta J_y) |m>|^2, here by scipy's matrix exponential
    beta = 2.0 * math.asin(math.sqrt(p))
    jy, ms = _spin_matrices(F)
    rot = expm(-1j * beta * jy)
    i = ms.index(m_F)
    assert stay_probability(F, m_F, p) == pytest.approx(abs(rot[i, i]) ** 2, abs=1e-12)


def test_stretched_state_is_majoranas_power_law() -> None:
    for p in (1e-3, 0.2, 0.7):  # (1 - p)^(2F), Majorana 1932
        assert stay_probability(2, 2, p) == pytest.approx((1 - p) ** 4, rel=1e-12)


def test_classical_ell_max_against_cubic_discriminant() -> None:
    # I1 = 0, I3 = 1: Eq. 16 is the cubic -2 m ell w^3 - 2 m mu H w^2 + mu ell H'' w
    # - mu^2 (H'^2/2 - H H'') = 0 (paper sign: H < 0, H'' < 0); stable while its discriminant
    # is positive (three real roots). Written here from the paper's Eq. 16.
    from hovertop import CurrentLoop, equilibrium_mass

    loop = CurrentLoop()
    for h in (0.52, 0.56, 0.6):
        ax = loop.axial_field(h)
        H, dH, d2H = -abs(ax.H), abs(ax.dH), -abs(ax.d2H)
        m, mu = equilibrium_mass(loop, h), 1.0

        def disc(ell: float, H=H, dH=dH, d2H=d2H, m=m, mu=mu) -> float:
            a = -2.0 * m * ell
            b = -2.0 * m * mu * H
            c = mu * ell * d2H  # B1 = mu I3 H'', H'' < 0 where the vertical mode is stable
            d = -(mu**2) * (0.5 * dH * dH - H * d2H)
            return (
                18 * a * b * c * d
                - 4 * b**3 * d
                + b * b * c * c
                - 4 * a * c**3
                - 27 * a * a * d * d
            )

        ell_max = classical_ell_max(m, mu, ax.H, ax.dH, ax.d2H)
        assert disc(0.5 * ell_max) > 0 > disc(1.5 * ell_max)
        root = brentq(disc, 0.5 * ell_max, 1.5 * ell_max, xtol=1e-14)
        assert ell_max == pytest.approx(root, rel=1e-8)  # bisection vs kernel, both ~1e-10


def test_quadrupole_zero_is_classically_unstable() -> None:
    # at the zero H = H'' = 0: the cubic -2 m ell w^3 - mu^2 H'^2/2 = 0 has one real root
    assert classical_ell_max(1.0, 1.0, 0.0, 2.0, 0.0) == 0.0
    assert not quadrupole_trap(RB).classically_stable


def test_loop_trap_field_against_biot_savart_axis() -> None:
    R, h = 0.02, 0.57
    trap = loop_trap(RB, loop_radius_m=R, height=h)
    B0 = trap.loop_centre_field_T
    z = h * R

    def Bz(z: float) -> float:  # on-axis field of a loop, B0 R^3 / (R^2 + z^2)^(3/2)
        return B0 * R**3 / (R * R + z * z) ** 1.5

    dB = 3.0 * B0 * R**3 * z / (R * R + z * z) ** 2.5
    d2B = 3.0 * B0 * R**3 * (4 * z * z - R * R) / (R * R + z * z) ** 3.5
    assert trap.field_T == pytest.approx(Bz(z), rel=1e-12)
    assert trap.gradient_T_m == pytest.approx(dB, rel=1e-12)
    assert trap.curvature_T_m2 == pytest.approx(abs(d2B), rel=1e-10)
    # force balance: mu |dB/dz| = m g
    assert RB.moment_J_T * dB == pytest.approx(RB.mass_kg * constants.g, rel=1e-12)
    # adiabatic frequencies from the near-axis |B| = B - (B''/4 - B'^2/(8 B)) rho^2 + ...
    m, mu = RB.mass_kg, RB.moment_J_T
    w_z = math.sqrt(mu * d2B / m)
    w_rho = math.sqrt(mu * (dB * dB / (4.0 * Bz(z)) - d2B / 2.0) / m)
    assert trap.vertical_rad_s == pytest.approx(w_z, rel=1e-9)
    assert trap.lateral_rad_s == pytest.approx(w_rho, rel=1e-9)
    # the Larmor frequency of 87Rb F = 2: g_F mu_B B / hbar ~ 2 pi x 0.7 MHz/G
    assert trap.larmor_rad_s == pytest.approx(RB.g_F * 9.2740100783e-24 * Bz(z) / constants.hbar)
    assert RB.g_F == pytest.approx(0.5, abs=2e-3)  # Steck: g_F(F=2) = 1/2 to leading order


def test_precession_root_is_larmor() -> None:
    # for ell << ell_max the cubic's fast root is the precession w = mu |H| / ell (Larmor)
    from hovertop import CurrentLoop, equilibrium_mass

    loop = CurrentLoop()
    ax = loop.axial_field(0.58)
    H, dH, d2H = -abs(ax.H), abs(ax.dH), abs(ax.d2H)
    m, ell = equilibrium_mass(loop, 0.58), 1e-4
    roots = np.roots([-2 * m * ell, -2 * m * H, ell * d2H, -(0.5 * dH * dH - H * d2H)])
    fast = max(abs(r) for r in roots)
    assert fast == pytest.approx(abs(H) / ell, rel=1e-6)  # next order is O(ell^2)


def test_thermal_average_matches_laplace_asymptote() -> None:
    # <exp(-v0/v)> over v^2 exp(-v^2/v_T^2) dv / (sqrt(pi)/4): with x = v/v_T, c = v0/v_T the
    # exponent f = -x^2 - c/x peaks at x*^3 = c/2 with f = -3 x*^2 and f'' = -6 (Laplace's
    # method); the spin-1/2 loss per passage is p itself
    spin_half = Atom("spin-1/2", 1e-25, 0.5, 0.5, 2.0)
    for c in (1e3, 1e5):
        x = (c / 2.0) ** (1.0 / 3.0)
        laplace = (
            -3.0 * x * x
            + 2.0 * math.log(x)
            + 0.5 * math.log(2.0 * math.pi / 6.0)
            - math.log(math.sqrt(math.pi) / 4.0)
        )
        # Laplace's next order is O(1/x^2): 0.02 in the log at c = 1e3
        assert _thermal_log_loss(spin_half, c, 1.0) == pytest.approx(laplace, abs=0.05)


def test_loop_lifetime_falls_with_size_and_crosses_one_second() -> None:
    big = loop_trap(RB, loop_radius_m=1e-2)
    small = loop_trap(RB, loop_radius_m=1e-5)
    assert big.log10_lifetime_s > small.log10_lifetime_s > 0
    r = loop_radius_for_lifetime(RB, 1.0)
    assert loop_trap(RB, loop_radius_m=r).log10_lifetime_s == pytest.approx(0.0, abs=1e-6)
    # epsilon ~ v |B'| / (2 |B| omega_L) with B ~ R at fixed gradient: epsilon ~ 1/R^2
    ratio = small.epsilon_thermal / big.epsilon_thermal
    assert ratio == pytest.approx((1e-2 / 1e-5) ** 2, rel=1e-9)
    assert big.classically_stable


def test_quadrupole_rate_scaling_laws() -> None:
    # Gamma ~ hbar / (m r^2), r = k T / (mu B'): Gamma ~ B'^2 / T^2 (Petrich et al. 1995)
    base = quadrupole_trap(RB, radial_gradient_T_m=0.5, temperature_K=1e-5)
    hot = quadrupole_trap(RB, radial_gradient_T_m=0.5, temperature_K=4e-5)
    steep = quadrupole_trap(RB, radial_gradient_T_m=1.0, temperature_K=1e-5)
    assert base.loss_rate_per_s / hot.loss_rate_per_s == pytest.approx(16.0, rel=1e-6)
    assert steep.loss_rate_per_s / base.loss_rate_per_s == pytest.approx(4.0, rel=1e-6)
    assert 0.5 < base.loss_rate_per_s / base.petrich_rate_per_s < 5.0  # same scale, O(1) factor
    assert base.holds_against_gravity
    weak = quadrupole_trap(RB, radial_gradient_T_m=0.05)  # mu 2 B' < m g
    assert not weak.holds_against_gravity


def test_bad_input_errors() -> None:
    with pytest.raises(InvalidParameterError, match="weak-field"):
        Atom("bad", 1e-25, 2, -2, 0.5)
    with pytest.raises(InvalidParameterError, match="m_F"):
        Atom("bad", 1e-25, 2, 0.5, 0.5)
    with pytest.raises(VerticallyUnstableError, match="height"):
        loop_trap(RB, height=0.45)
    with pytest.raises(InvalidParameterError, match="p must be"):
        stay_probability(2, 2, 1.5)


def test_cli_spintrap_json() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "hovertop", "spintrap", "--json", "--temperature-uK", "2"],
        capture_output=True,
        text=True,
        check=True,
    )
    doc = json.loads(out.stdout)
    assert doc["temperature_K"] == pytest.approx(2e-6)
    assert doc["loop"]["classically_stable"] is True
    assert doc["quadrupole"]["classically_stable"] is False
    assert doc["quadrupole"]["lifetime_s"] > 0
    bad = subprocess.run(
        [sys.executable, "-m", "hovertop", "spintrap", "--height", "0.3"],
        capture_output=True,
        text=True,
    )
    assert bad.returncode != 0
    assert "height" in bad.stderr
    assert "Traceback" not in bad.stderr
