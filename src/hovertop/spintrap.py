"""Spin traps for neutral particles: the paper's machinery with I1 = I3 = 0 (Sec. 4).

GST close (Sec. 4): "A sufficiently small particle, for example an atom, will only have a finite
life-time in the trap due to quantum-mechanical effects." A neutral atom in a weak-field-seeking
state is a hovering top with no mechanical inertia at all: its moment mu is locked to an
intrinsic angular momentum s (the atom's total angular momentum F, s = |m_F| hbar along the
quantisation axis) and its energy is m g z + mu |B| — the paper's Eq. 1, exactly.

Three results, each from the paper's theory or a cited formula:

1. **Classical stability** (the paper's Eq. 16 with I1 = 0 and I3 Omega_s -> ell = s, see
   :mod:`hovertop.intrinsic`). With I1 = 0 the secular equation is a cubic,
   ``-2 m ell w^3 + 2 m mu |H| w^2 + mu ell H'' w - mu^2 (H'^2/2 - H H'') = 0`` (paper sign,
   H < 0), and the hover is stable when all three roots are real: from ell = 0 up to an upper
   edge ell_max (Simon et al.'s classical-spin limit has no minimum spin). The particle is
   classically stable when |s| < ell_max.
2. **Adiabatic condition**: the Larmor frequency omega_L = mu |B| / |s| (the precession rate of
   s about B; the cubic's fast root) must exceed the trap frequencies by a wide margin. The
   parameter that matters for spin flips is epsilon = (d theta/dt) / omega_L, theta the
   direction of B seen by the moving atom.
3. **Majorana (non-adiabatic) loss**, Landau-Zener-like. A spin-1/2 that moves through a field
   whose direction turns at the rate d theta/dt = beta / B0 (B0 the field at closest approach,
   beta the rate of change of the transverse component) flips with probability
   ``p = exp(-pi mu B0^2 / (hbar beta)) = exp(-(pi/2) omega_L / (d theta/dt))``
   (Majorana, Nuovo Cimento 9, 43 (1932); Landau, Phys. Z. Sowjetunion 2, 46 (1932); Zener,
   Proc. R. Soc. A 137, 696 (1932): p = exp(-2 pi Delta^2/(hbar alpha)) with the half-gap
   Delta = mu B0 and the diabatic slope alpha = 2 mu beta). For spin F Majorana's result is
   that the passage is a rotation by beta_M with sin^2(beta_M/2) = p, so the atom stays in m_F
   with probability |d^F_{m_F m_F}(beta_M)|^2 (Wigner's small d; (1-p)^{2F} for the stretched
   state). Lifetimes follow by counting passages:

   - the **loop trap** (the Levitron's field; an Ioffe-Pritchard-like trap with |B| > 0 at the
     minimum of E_eff): the field direction turns as the atom crosses the axis laterally,
     d theta/dt = v |H'| / (2 |H|) (the near-axis field B_rho = -rho B_z'/2); two crossings per
     lateral period, averaged over a thermal (flux-weighted, 2-D Maxwell) crossing speed;
   - the **spherical quadrupole** (anti-Helmholtz pair, |B| = B'_rho sqrt(rho^2 + 4 z^2)): the
     atom sits at the zero, where adiabaticity fails; an atom passing at impact parameter b with
     speed v sees d theta/dt = v/b and omega_L = mu B'_rho b/|s|, and the loss rate is
     Gamma = n(0)/N * v_mean * sigma_loss, sigma_loss = int 2 pi b P_loss(b) db, with the
     thermal density of a linear trap n(0)/N = a^3/(4 pi), a = mu B'_rho/(k_B T) (the same
     estimate as Petrich et al., PRL 74, 3352 (1995): Gamma ~ hbar/(m sigma^2), sigma the cloud
     size; it scales as T^-2 at fixed gradient).

Units: SI throughout this module (kg, A m^2 = J/T, kg m^2/s, T, T/m, K, s), except the
classical stability check, which converts to the paper's units through
:class:`~hovertop.units.Scales` (the one place that converts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import constants
from scipy.special import logsumexp

from hovertop._validation import require_positive
from hovertop.adiabatic import adiabatic_frequencies, lateral_stability_limit
from hovertop.equilibrium import equilibrium_mass, vertical_stability_height
from hovertop.errors import InvalidParameterError, VerticallyUnstableError
from hovertop.fields.loop import CurrentLoop
from hovertop.intrinsic import BOHR_MAGNETON
from hovertop.scan import refine_root
from hovertop.stability import spin_windows
from hovertop.top import Top
from hovertop.units import Quantity, Scales

__all__ = [
    "ATOMS",
    "Atom",
    "LoopTrap",
    "QuadrupoleTrap",
    "classical_ell_max",
    "loop_radius_for_lifetime",
    "loop_trap",
    "majorana_flip_probability",
    "quadrupole_trap",
    "stay_probability",
]

HBAR: float = constants.hbar  #: reduced Planck constant, J s (CODATA via scipy.constants)
K_B: float = constants.k  #: Boltzmann constant, J/K (CODATA via scipy.constants)
ATOMIC_MASS: float = constants.physical_constants["atomic mass constant"][0]  #: u, kg

# 87Rb ground state data: D. A. Steck, "Rubidium 87 D Line Data" (rev. 2.3.3, 2024), Tables 2
# and 3: mass 86.909 180 531 u; g_J(5S_1/2) = 2.002 331 13; g_I = -0.000 995 141 4; I = 3/2.
_RB87_MASS_U = 86.909180531
_RB87_GJ = 2.00233113
_RB87_GI = -0.0009951414
_RB87_I = 1.5
_RB87_J = 0.5


def _hyperfine_g(F: float, J: float, nuclear: float, g_J: float, g_I: float) -> float:
    """Hyperfine Lande factor g_F (Steck, Eq. 23 without the small nuclear-mass correction)."""
    FF, JJ, II = F * (F + 1), J * (J + 1), nuclear * (nuclear + 1)
    return g_J * (FF - II + JJ) / (2 * FF) + g_I * (FF + II - JJ) / (2 * FF)


@dataclass(frozen=True, slots=True)
class Atom:
    """A neutral atom in one Zeeman state, as a top with only intrinsic angular momentum.

    Parameters
    ----------
    name : str
        Label, e.g. ``"87Rb |F=2, m_F=2>"``.
    mass_kg : float
        Mass, kg.
    F : float
        Total angular momentum quantum number (integer or half-integer).
    m_F : float
        Magnetic quantum number, -F <= m_F <= F.
    g_F : float
        Hyperfine Lande factor (signed). Weak-field seekers (trappable) have g_F m_F > 0.

    Notes
    -----
    In the linear Zeeman regime the energy is ``g_F m_F mu_B |B|``: the atom behaves as a
    moment ``mu = g_F m_F mu_B`` (J/T) antiparallel to B — the Levitron's orientation — with
    angular momentum ``s = |m_F| hbar`` (kg m^2/s) along the quantisation axis.
    """

    name: str
    mass_kg: float
    F: float
    m_F: float
    g_F: float

    def __post_init__(self) -> None:
        require_positive("mass_kg", self.mass_kg, "kg")
        if self.F <= 0 or abs(2 * self.F - round(2 * self.F)) > 1e-12:
            raise InvalidParameterError(
                f"F must be a positive integer or half-integer; got {self.F!r}."
            )
        if abs(self.m_F) > self.F or abs(self.F - self.m_F - round(self.F - self.m_F)) > 1e-12:
            raise InvalidParameterError(
                f"m_F must be one of -F, -F+1, ..., F (F = {self.F:g}); got {self.m_F!r}."
            )
        if self.g_F * self.m_F <= 0.0:
            raise InvalidParameterError(
                f"the state must be weak-field seeking, g_F m_F > 0 (a strong-field seeker has "
                f"no static trap, Wing's theorem); got g_F = {self.g_F:g}, m_F = {self.m_F:g}."
            )

    @property
    def moment_J_T(self) -> float:
        """mu = g_F m_F mu_B, J/T (= A m^2), > 0 for a weak-field seeker."""
        return self.g_F * self.m_F * BOHR_MAGNETON

    @property
    def spin_J_s(self) -> float:
        """s = |m_F| hbar, kg m^2/s (J s)."""
        return abs(self.m_F) * HBAR

    def larmor_rad_s(self, B_T: float) -> float:
        """omega_L = mu |B| / s = |g_F| mu_B |B| / hbar, rad/s."""
        return self.moment_J_T * abs(B_T) / self.spin_J_s


def _rb87(F: float, m_F: float) -> Atom:
    g_F = _hyperfine_g(F, _RB87_J, _RB87_I, _RB87_GJ, _RB87_GI)
    return Atom(f"87Rb |F={F:g}, m_F={m_F:+g}>", _RB87_MASS_U * ATOMIC_MASS, F, m_F, g_F)


#: Trappable 87Rb ground states (Steck's data, see module source).
ATOMS: dict[str, Atom] = {
    "rb87-f2-mf2": _rb87(2, 2),
    "rb87-f2-mf1": _rb87(2, 1),
    "rb87-f1-mf-1": _rb87(1, -1),
}


# --------------------------------------------------------------------------------------------
# Majorana's formula
# --------------------------------------------------------------------------------------------


def majorana_flip_probability(epsilon: float) -> float:
    """Spin-1/2 flip probability p = exp(-pi / (2 epsilon)) of one passage (Majorana 1932).

    Parameters
    ----------
    epsilon : float
        Adiabaticity parameter (d theta/dt) / omega_L at closest approach (dimensionless, > 0).
    """
    eps = require_positive("epsilon", epsilon, "1")
    return math.exp(-0.5 * math.pi / eps)


def _log_stay_loss(F: float, m_F: float, log_p: float) -> float:
    """log of 1 - |d^F_{mm}(beta)|^2 with sin^2(beta/2) = p = exp(log_p) (natural log).

    Written by hand because neither numpy nor scipy has Wigner's small d; the sum is Wigner's
    formula for the diagonal element, d^j_mm = sum_k (-1)^k C(j+m, k) C(j-m, k) c^(2j-2k) s^(2k)
    with c = cos(beta/2), s = sin(beta/2).
    """
    if log_p < -30.0:  # leading order: 1 - |d|^2 = 2 (j(j+1) - m^2) p (+ O(p^2))
        coefficient = 2.0 * (F * (F + 1) - m_F * m_F)
        return math.log(coefficient) + log_p
    p = math.exp(log_p)
    return math.log(max(1.0 - stay_probability(F, m_F, p), 1e-300))


def stay_probability(F: float, m_F: float, p: float) -> float:
    """Probability |d^F_{m_F m_F}(beta)|^2 that spin F stays in m_F after one passage.

    Parameters
    ----------
    F, m_F : float
        Angular momentum and its projection.
    p : float
        The spin-1/2 flip probability of the same passage, 0 <= p <= 1 (Majorana 1932).
    """
    if not 0.0 <= p <= 1.0:
        raise InvalidParameterError(f"p must be in [0, 1]; got {p!r}.")
    c2, s2 = 1.0 - p, p
    jpm, jmm = round(F + m_F), round(F - m_F)
    d = 0.0
    for k in range(min(jpm, jmm) + 1):
        d += (-1) ** k * math.comb(jpm, k) * math.comb(jmm, k) * c2 ** (F - k) * s2**k
    return d * d


# --------------------------------------------------------------------------------------------
# The loop trap (the Levitron's field)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class LoopTrap:
    """An atom hovering above the paper's current loop (SI unless stated).

    Attributes
    ----------
    atom : Atom
    loop_radius_m, height_m : float
        Loop radius R and hover height above its plane, m.
    field_T, gradient_T_m, curvature_T_m2 : float
        |B|, d|B_z|/dz and d^2|B_z|/dz^2 at the hover point (T, T/m, T/m^2).
    loop_centre_field_T : float
        B0, the field at the loop's centre needed for the hover (T).
    ell_max_J_s : float
        Upper edge of the classical stability window in angular momentum (I1 = 0), kg m^2/s;
        ``inf`` where the I1 = 0 window has no upper edge.
    classically_stable : bool
        |s| < ell_max.
    larmor_rad_s : float
        omega_L at the hover point, rad/s.
    vertical_rad_s, lateral_rad_s : float
        Trap frequencies of the adiabatic potential m g z + mu |B| (Eq. 1), rad/s.
    epsilon_thermal : float
        Adiabaticity (d theta/dt)/omega_L for an axis crossing at the thermal speed
        sqrt(2 k_B T / m).
    log10_loss_per_crossing : float
        log10 of the thermally averaged loss probability per axis crossing.
    log10_lifetime_s : float
        log10 of the Majorana lifetime, s (two crossings per lateral period).
    temperature_K : float
    """

    atom: Atom
    loop_radius_m: float
    height_m: float
    field_T: float
    gradient_T_m: float
    curvature_T_m2: float
    loop_centre_field_T: float
    ell_max_J_s: float
    classically_stable: bool
    larmor_rad_s: float
    vertical_rad_s: float
    lateral_rad_s: float
    epsilon_thermal: float
    log10_loss_per_crossing: float
    log10_lifetime_s: float
    temperature_K: float

    @property
    def adiabatic_ratio(self) -> float:
        """omega_L / max(trap frequencies): >> 1 for the adiabatic picture to hold."""
        return self.larmor_rad_s / max(self.vertical_rad_s, self.lateral_rad_s)


def classical_ell_max(top_mass: float, moment: float, H: float, dH: float, d2H: float) -> float:
    """Upper edge of the I1 = 0 window in ell = I3 Omega_s, m0 R^2 sqrt(g/R) (paper units).

    The spin windows of :func:`hovertop.stability.spin_windows` for a top with I1 = 0 and
    I3 = 1, so that spin and ell coincide. Returns 0 when no spin is stable.
    """
    from hovertop.fields.base import AxialField

    top = Top(mass=top_mass, I1=0.0, I3=1.0, moment=moment)
    windows = spin_windows(top, AxialField(H=H, dH=dH, d2H=d2H))
    return max((w.upper for w in windows), default=0.0)


def _thermal_log_loss(atom: Atom, v0: float, v_T: float) -> float:
    """log of <P_loss> over the flux-weighted 2-D Maxwell crossing speed v (density ~ v^2
    exp(-v^2/v_T^2)), with p(v) = exp(-v0/v). Quadrature in log space (the values underflow)."""
    # the integrand peaks where v^3 = v0 v_T^2 / 2; cover that and the thermal bulk
    v_peak = (0.5 * v0 * v_T * v_T) ** (1.0 / 3.0)
    hi = max(8.0 * v_T, 4.0 * v_peak)
    v = np.linspace(hi * 1e-6, hi, 40001)
    dv = v[1] - v[0]
    log_weight = 2.0 * np.log(v) - (v / v_T) ** 2
    log_norm = logsumexp(log_weight) + math.log(dv)
    log_p = -v0 / v
    # leading order 2 (F(F+1) - m^2) p where p is tiny (most of the grid), Wigner's d elsewhere
    log_loss = math.log(2.0 * (atom.F * (atom.F + 1) - atom.m_F**2)) + log_p
    for i in np.flatnonzero(log_p >= -30.0):
        log_loss[i] = _log_stay_loss(atom.F, atom.m_F, float(log_p[i]))
    return float(logsumexp(log_weight + log_loss) + math.log(dv) - log_norm)


def loop_trap(
    atom: Atom,
    *,
    loop_radius_m: float = 0.01,
    height: float = 0.6,
    temperature_K: float = 1e-6,
) -> LoopTrap:
    """An atom spin-stabilised above the paper's current loop, with its Majorana lifetime.

    Parameters
    ----------
    atom : Atom
    loop_radius_m : float
        R, m (> 0).
    height : float
        Hover height above the loop's plane, units of R, between R/2 (vertical stability, Eq.
        11) and sqrt(2/5) R (the adiabatic lateral limit); the loop's current is set so that
        mu |dB/dz| = m g there.
    temperature_K : float
        Temperature of the atom's motion, K (> 0), for the crossing speed.

    Returns
    -------
    LoopTrap
    """
    R = require_positive("loop_radius_m", loop_radius_m, "m")
    h = require_positive("height", height, "R")
    T = require_positive("temperature_K", temperature_K, "K")
    loop = CurrentLoop()
    ax = loop.axial_field(h)
    m_dimless = equilibrium_mass(loop, h)  # m g = mu |H'| in the paper's units, m0
    mu = atom.moment_J_T
    g = constants.g
    # m0 = mu B0 / (g R) and m = m_dimless m0 fix B0
    B0 = atom.mass_kg * g * R / (mu * m_dimless)
    scales = Scales(length_m=R, field_T=B0, moment_Am2=mu)
    top = Top(mass=m_dimless, I1=0.0, I3=1.0, moment=1.0)
    h_lo, h_hi = vertical_stability_height(loop), lateral_stability_limit(loop)
    if not h_lo < h < h_hi:  # outside, one of the adiabatic trap's frequencies is imaginary
        raise VerticallyUnstableError(
            f"height must be where the adiabatic trap (Eq. 1) is stable in both directions, "
            f"between h_min = {h_lo:.4f} R and sqrt(2/5) = {h_hi:.4f} R; got {h:g} R."
        )
    vert, lat = adiabatic_frequencies(top, ax)
    ell_unit = scales.factor(Quantity.INERTIA) * scales.factor(Quantity.FREQUENCY)
    ell_max = classical_ell_max(m_dimless, 1.0, ax.H, ax.dH, ax.d2H) * ell_unit
    B = abs(ax.H) * B0
    dB = abs(ax.dH) * B0 / R
    omega_L = atom.larmor_rad_s(B)
    w0 = scales.factor(Quantity.FREQUENCY)
    vertical, lateral = vert * w0, lat * w0
    # crossing the axis at speed v: d theta/dt = v |B_z'| / (2 |B|), p = exp(-v0 / v)
    v0 = 0.5 * math.pi * omega_L * 2.0 * B / dB
    v_T = math.sqrt(2.0 * K_B * T / atom.mass_kg)
    eps = (v_T * dB / (2.0 * B)) / omega_L
    log_loss = _thermal_log_loss(atom, v0, v_T)
    crossings_per_s = lateral / math.pi
    log10_loss = log_loss / math.log(10.0)
    return LoopTrap(
        atom=atom,
        loop_radius_m=R,
        height_m=h * R,
        field_T=B,
        gradient_T_m=dB,
        curvature_T_m2=abs(ax.d2H) * B0 / R**2,
        loop_centre_field_T=B0,
        ell_max_J_s=ell_max,
        classically_stable=atom.spin_J_s < ell_max,
        larmor_rad_s=omega_L,
        vertical_rad_s=vertical,
        lateral_rad_s=lateral,
        epsilon_thermal=eps,
        log10_loss_per_crossing=log10_loss,
        log10_lifetime_s=-(log10_loss + math.log10(crossings_per_s)),
        temperature_K=T,
    )


def loop_radius_for_lifetime(
    atom: Atom,
    lifetime_s: float = 1.0,
    *,
    height: float = 0.6,
    temperature_K: float = 1e-6,
    radius_range_m: tuple[float, float] = (1e-9, 1.0),
) -> float:
    """The loop radius R (m) at which the Majorana lifetime of :func:`loop_trap` is ``lifetime_s``.

    Smaller loops (same hover height in units of R, so the same gradient m g / mu) have weaker
    fields at the hover point (|B| ~ R) and faster-turning field directions (~ 1/R), so the
    lifetime falls steeply with size: this is the size at which the paper's "finite life-time"
    becomes one that matters. Found by bracketed root finding (brentq) on log10 lifetime.

    Parameters
    ----------
    atom : Atom
    lifetime_s : float
        Target lifetime, s (> 0).
    height, temperature_K :
        As for :func:`loop_trap` (units of R; K).
    radius_range_m : (float, float)
        Bracket of R, m.
    """
    target = math.log10(require_positive("lifetime_s", lifetime_s, "s"))
    lo, hi = radius_range_m

    def f(log_r: float) -> float:
        trap = loop_trap(
            atom, loop_radius_m=10.0**log_r, height=height, temperature_K=temperature_K
        )
        return trap.log10_lifetime_s - target

    a, b = math.log10(lo), math.log10(hi)
    fa, fb = f(a), f(b)
    if fa * fb > 0:
        raise InvalidParameterError(
            f"lifetime_s must be reached for a loop radius in [{lo:g}, {hi:g}] m; the lifetime "
            f"there runs from 10^{fa + target:.3g} to 10^{fb + target:.3g} s, not through "
            f"{lifetime_s:g} s."
        )
    return float(10.0 ** refine_root(f, a, b, xtol=1e-10, fa=fa, fb=fb))


# --------------------------------------------------------------------------------------------
# The spherical quadrupole
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class QuadrupoleTrap:
    """An atom in a spherical quadrupole |B| = B'_rho sqrt(rho^2 + 4 z^2) (SI).

    Attributes
    ----------
    atom : Atom
    radial_gradient_T_m : float
        B'_rho, T/m (the axial gradient is twice this).
    holds_against_gravity : bool
        mu B'_z > m g: the atom sits at the field zero.
    classically_stable : bool
        Always False: at the zero the Larmor frequency vanishes and the I1 = 0 secular equation
        (Eq. 16 with H = H'' = 0) has a complex pair for every ell.
    temperature_K : float
    cloud_radius_m : float
        k_B T / (mu B'_rho), m: the e-folding radius of the thermal density.
    loss_cross_section_m2 : float
        sigma_loss = int 2 pi b P_loss(b) db, m^2.
    loss_rate_per_s : float
        Majorana loss rate Gamma, 1/s.
    petrich_rate_per_s : float
        hbar / (m sigma^2) with sigma = cloud_radius_m: the scale of Petrich et al. (1995).
    """

    atom: Atom
    radial_gradient_T_m: float
    holds_against_gravity: bool
    classically_stable: bool
    temperature_K: float
    cloud_radius_m: float
    loss_cross_section_m2: float
    loss_rate_per_s: float
    petrich_rate_per_s: float

    @property
    def lifetime_s(self) -> float:
        """1 / Gamma, s."""
        return 1.0 / self.loss_rate_per_s


def quadrupole_trap(
    atom: Atom, *, radial_gradient_T_m: float = 0.5, temperature_K: float = 1e-5
) -> QuadrupoleTrap:
    """Majorana loss of an atom held at the zero of a spherical quadrupole.

    Parameters
    ----------
    atom : Atom
    radial_gradient_T_m : float
        B'_rho, T/m (> 0); 0.5 T/m = 50 G/cm radially, 100 G/cm axially.
    temperature_K : float
        Temperature of the cloud, K (> 0).
    """
    Bp = require_positive("radial_gradient_T_m", radial_gradient_T_m, "T/m")
    T = require_positive("temperature_K", temperature_K, "K")
    mu, s, m = atom.moment_J_T, atom.spin_J_s, atom.mass_kg
    v_mean = math.sqrt(8.0 * K_B * T / (math.pi * m))
    # p(b) = exp(-b^2 / b0^2), b0^2 = 2 v s / (pi mu B'): integrate 2 pi b P_loss(b) db
    b0 = math.sqrt(2.0 * v_mean * s / (math.pi * mu * Bp))
    x = np.linspace(0.0, 12.0, 6001)  # b / b0; P_loss ~ e^{-x^2} beyond a few b0
    loss = np.array([1.0 - stay_probability(atom.F, atom.m_F, math.exp(-xi * xi)) for xi in x])
    sigma = 2.0 * math.pi * b0 * b0 * float(np.trapezoid(x * loss, x))
    a = mu * Bp / (K_B * T)
    n0 = a**3 / (4.0 * math.pi)  # peak density / N of exp(-a sqrt(rho^2 + 4 z^2))
    rate = n0 * v_mean * sigma
    # the zero: H = H'' = 0 on the axis, so the cubic of Eq. 16 (I1 = 0) has one real root
    stable = classical_ell_max(1.0, 1.0, 0.0, 2.0, 0.0) > 0.0
    return QuadrupoleTrap(
        atom=atom,
        radial_gradient_T_m=Bp,
        holds_against_gravity=mu * 2.0 * Bp > m * constants.g,
        classically_stable=stable,
        temperature_K=T,
        cloud_radius_m=1.0 / a,
        loss_cross_section_m2=sigma,
        loss_rate_per_s=rate,
        petrich_rate_per_s=HBAR / (m / a**2),
    )
