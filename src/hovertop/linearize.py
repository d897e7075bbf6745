"""Numerical linearisation of the full six-degree-of-freedom model about its equilibrium.

This carries the paper's linear analysis (Sec. 2.3) to fields without axial symmetry, such as
a tilted base. Units: g = R = 1, frequencies and spins in sqrt(g/R), masses in m0.

The equilibrium of a spinning symmetric top has its axis along the local field (antiparallel
to it, so no torque) and its angular momentum along the axis, L = I3 Omega_s n; the magnetic
force then balances gravity, mu grad|H| = m g_vec. The spin does not move the equilibrium.

Reduced coordinates. The body's rotation angle about its own axis is cyclic (the potential
depends on the axis n only), so the state is (r, v, n, L). The spin ell = L . n is conserved
exactly; fixing it removes the zero eigenvalue that the family of spins would otherwise give,
and leaves ten coordinates q = (dr, dv, a, b, alpha, beta):

    n = (n0 + a e1 + b e2)/|n0 + a e1 + b e2|,  L = ell n + alpha e1 + beta e2,

with e1, e2 an orthonormal basis perpendicular to n0. Rotations about the vertical move an
off-axis equilibrium of a tilted base (gravity breaks that symmetry) and leave an on-axis one
where it is, so no further zero mode arises. The Jacobian of dq/dt is taken by central finite
differences with Richardson extrapolation (all ten perturbed states in one vectorised field
call). The system is Hamiltonian, so the eigenvalues come in pairs +-lambda: the hover is
linearly stable iff all lie on the imaginary axis, judged against a tolerance on |Re lambda|
relative to the largest |lambda| (finite differences leave real parts ~1e-10).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import root

from hovertop._validation import FloatArray, require_positive, require_real
from hovertop.dynamics import System, field_and_gradient
from hovertop.equilibrium import equilibrium_heights
from hovertop.errors import InvalidParameterError, NoEquilibriumError
from hovertop.stability import Window
from hovertop.top import Top

__all__ = [
    "FullEquilibrium",
    "LinearModes",
    "TiltRow",
    "closing_tilt",
    "default_mass_range",
    "full_equilibrium",
    "jacobian",
    "linear_modes",
    "mass_window_at_spin",
    "numerical_spin_windows",
    "stable_at_mass",
    "tilt_scan",
]

#: |Re lambda| / max|lambda| above which a mode counts as growing. Finite-difference noise in
#: the Jacobian is ~1e-10 relative; genuine instabilities near a window edge grow like
#: sqrt(distance), so this places the edges to ~(1e-7)^2 relative.
STABILITY_TOLERANCE = 1e-7
_FD_STEP = 1e-4  # first step of the Richardson pair, units of R (and of the other coordinates)


@dataclass(frozen=True, slots=True)
class FullEquilibrium:
    """Hover point of the full model: position (R), axis n (unit), force residual (m0 g)."""

    position: FloatArray
    axis: FloatArray
    residual: float

    @property
    def height(self) -> float:
        """z of the equilibrium, units of R."""
        return float(self.position[2])

    @property
    def radial_offset(self) -> float:
        """Distance from the base axis, units of R."""
        return float(np.hypot(self.position[0], self.position[1]))

    @property
    def axis_tilt_deg(self) -> float:
        """Angle between the top's axis and the base axis, degrees."""
        return float(np.degrees(np.arccos(np.clip(self.axis[2], -1.0, 1.0))))


def _force_at(system: System, r: FloatArray) -> FloatArray:
    """Net force (m0 g) on a top aligned antiparallel to the field at r (shape (3,))."""
    H, G = field_and_gradient(system.source, r[np.newaxis, :])
    n = -H[0] / np.linalg.norm(H[0])
    return system.top.moment * (n @ G[0]) + system.top.mass * system.gravity


def full_equilibrium(system: System, guess: ArrayLike | None = None) -> FullEquilibrium:
    """Position where force and torque balance for a top spinning about the local field.

    Parameters
    ----------
    system : System
    guess : array_like, shape (3,), optional
        Starting point (units of R); by default the vertically stable on-axis equilibrium of
        the same mass (which exists for an axisymmetric source).

    Raises
    ------
    NoEquilibriumError
        If the root finder does not converge (the tilt or the mass is too large).
    """
    guesses: list[FloatArray] = []
    if guess is not None:
        guesses.append(np.asarray(guess, dtype=float))
    else:
        guesses.extend(_default_guesses(system))
    best = None
    for x0 in guesses:
        sol = root(lambda r: _force_at(system, r), x0, method="hybr", tol=1e-14)
        residual = float(np.linalg.norm(_force_at(system, sol.x)))
        if best is None or residual < best[1]:
            best = (sol, residual, x0)
        if residual <= _RESIDUAL_TOL * max(1.0, system.top.mass):
            break
    assert best is not None  # guesses is never empty
    sol, residual, x0 = best
    if not residual <= _RESIDUAL_TOL * max(1.0, system.top.mass) and guess is None:
        continued = _continue_in_tilt(system)
        if continued is not None:
            sol, residual = continued
    if not residual <= _RESIDUAL_TOL * max(1.0, system.top.mass):
        raise NoEquilibriumError(
            f"no equilibrium of the full model near {np.round(x0, 6).tolist()} R for mass "
            f"{system.top.mass:.6g} m0 at tilt {system.tilt_deg:g} deg (root finder: "
            f"{sol.message.strip()}; force residual {residual:.3g} m0 g)."
        )
    H = system.source.field(sol.x[np.newaxis, :])[0]
    return FullEquilibrium(position=sol.x, axis=-H / np.linalg.norm(H), residual=residual)


_RESIDUAL_TOL = 1e-11  # force balance, units of m0 g (the root finder reaches ~1e-16)


def _default_guesses(system: System) -> list[FloatArray]:
    """Starting points: the on-axis equilibrium shifted by the linear response to the tilt.

    On the axis the adiabatic lateral stiffness k = mu (H'^2 - 2 H H'')/(4|H|) (Eq. 1) balances
    the lateral part of gravity at x = m g_x / k: downhill below h_c1 (k > 0), uphill above it,
    where the equilibrium is a saddle of E_eff that only the spin can stabilise. The on-axis
    point itself is the fallback guess.
    """
    from hovertop.adiabatic import adiabatic_stiffness

    source = system.source
    heights = equilibrium_heights(source, system.top.mass, system.top.moment)  # type: ignore[arg-type]
    if not heights.stable_heights:
        raise NoEquilibriumError(
            f"no vertically stable on-axis height for mass {system.top.mass:.6g} m0."
        )
    h = heights.stable_heights[0]
    k = adiabatic_stiffness(system.top, source.axial_field(h)).lateral  # type: ignore[attr-defined]
    gx = system.top.mass * system.gravity[0]
    out = []
    if k != 0.0 and abs(gx / k) < 0.5:
        out.append(np.array([gx / k, 0.0, h]))
    out.append(np.array([0.0, 0.0, h]))
    return out


def _continue_in_tilt(system: System, steps: int = 8) -> tuple[object, float] | None:
    """Follow the equilibrium from the untilted base to ``system.tilt_deg`` in small steps.

    Returns None when the branch ends (a fold: no equilibrium continues the on-axis one).
    """
    if system.tilt_deg == 0.0:
        return None
    x = _default_guesses(replace(system, tilt_deg=0.0))[-1]
    sol = None
    residual = float("inf")
    for tilt in np.linspace(0.0, system.tilt_deg, steps + 1)[1:]:
        step_system = replace(system, tilt_deg=float(tilt))
        sol = root(lambda r, s=step_system: _force_at(s, r), x, method="hybr", tol=1e-14)
        residual = float(np.linalg.norm(_force_at(step_system, sol.x)))
        if not residual <= _RESIDUAL_TOL * max(1.0, system.top.mass):
            return None
        x = sol.x
    return sol, residual


def _basis(n0: FloatArray) -> tuple[FloatArray, FloatArray]:
    helper = np.array([1.0, 0.0, 0.0]) if abs(n0[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = helper - (helper @ n0) * n0
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(n0, e1)


def _reduced_rhs(system: System, eq: FullEquilibrium, spin: float, q: FloatArray) -> FloatArray:
    """dq/dt for reduced coordinates q, shape (k, 10), about ``eq`` at spin Omega_s."""
    top = system.top
    n0 = eq.axis
    e1, e2 = _basis(n0)
    ell = top.I3 * spin
    r = eq.position + q[:, 0:3]
    v = q[:, 3:6]
    raw = n0 + q[:, 6:7] * e1 + q[:, 7:8] * e2
    n = raw / np.linalg.norm(raw, axis=1, keepdims=True)
    L = ell * n + q[:, 8:9] * e1 + q[:, 9:10] * e2
    H, G = field_and_gradient(system.source, r)
    force = top.moment * np.einsum("ki,kij->kj", n, G) + top.mass * system.gravity
    n_dot = np.cross(L, n) / top.I1  # omega x n, the n-component of omega drops out
    L_dot = top.moment * np.cross(n, H)
    nn0 = n @ n0
    a_dot = (n_dot @ e1) / nn0 - (n @ e1) * (n_dot @ n0) / nn0**2
    b_dot = (n_dot @ e2) / nn0 - (n @ e2) * (n_dot @ n0) / nn0**2
    ell_term = L_dot - ell * n_dot
    return np.column_stack([v, force / top.mass, a_dot, b_dot, ell_term @ e1, ell_term @ e2])


def jacobian(system: System, spin: float, equilibrium: FullEquilibrium | None = None) -> FloatArray:
    """Jacobian (10, 10) of the reduced equations at the equilibrium (see module notes).

    Central differences at steps h and h/2 combined by Richardson extrapolation
    (truncation O(h^4) ~ 1e-16, rounding ~1e-16/h ~ 1e-12).
    """
    s = require_real("spin", spin, "sqrt(g/R)")
    eq = equilibrium if equilibrium is not None else full_equilibrium(system)
    eye = np.eye(10)

    def central(h: float) -> FloatArray:
        q = np.concatenate([h * eye, -h * eye])
        f = _reduced_rhs(system, eq, s, q)
        return ((f[:10] - f[10:]) / (2.0 * h)).T

    coarse, fine = central(_FD_STEP), central(0.5 * _FD_STEP)
    return fine + (fine - coarse) / 3.0


@dataclass(frozen=True, slots=True)
class LinearModes:
    """Eigenvalues of the linearised full model at one spin (units of sqrt(g/R)).

    ``frequencies`` are the five positive imaginary parts (oscillation frequencies of the
    z mode and the four lateral/tilt modes, largest first); ``growth_rate`` the largest real
    part; ``stable`` whether all eigenvalues lie on the imaginary axis within the tolerance.
    """

    spin: float
    eigenvalues: npt_complex
    frequencies: FloatArray
    growth_rate: float
    stable: bool


npt_complex = np.ndarray


def linear_modes(
    system: System, spin: float, equilibrium: FullEquilibrium | None = None
) -> LinearModes:
    """Eigenvalues and stability of the full model linearised at the equilibrium."""
    eq = equilibrium if equilibrium is not None else full_equilibrium(system)
    lam = np.linalg.eigvals(jacobian(system, spin, eq))
    scale = float(np.max(np.abs(lam)))
    growth = float(np.max(lam.real))
    freqs = np.sort(np.abs(lam.imag))[::-1][::2]  # +-omega pairs: keep one of each
    return LinearModes(
        spin=float(spin),
        eigenvalues=lam,
        frequencies=freqs,
        growth_rate=growth,
        stable=bool(growth <= STABILITY_TOLERANCE * scale),
    )


def _bisect(stable_at: object, inside: float, outside: float, rtol: float) -> float:
    test = stable_at  # callable: spin -> bool
    while abs(outside - inside) > rtol * max(abs(inside), 1e-300):
        middle = 0.5 * (inside + outside)
        if test(middle):  # type: ignore[operator]
            inside = middle
        else:
            outside = middle
    return 0.5 * (inside + outside)


def numerical_spin_windows(
    system: System,
    *,
    spin_max: float = 60.0,
    n_scan: int = 121,
    rtol: float = 1e-10,
    equilibrium: FullEquilibrium | None = None,
) -> tuple[Window, ...]:
    """Stable spin intervals from the eigenvalues of the numerical Jacobian.

    Limitation: the stability test compares real parts with the largest eigenvalue, which for
    tops with I1 << I3 is the fast precession (~ I3 Omega_s / I1); below I1/I3 ~ 1e-3 the
    finite-difference noise then hides slow growth and the edges lose accuracy. Use the exact
    :func:`hovertop.stability.spin_windows` for axisymmetric bases in that limit. A window
    already open at the first scanned spin is reported from that spin.

    Spins in (0, spin_max] are scanned on ``n_scan`` points and each change of stability is
    refined by bisection to ``rtol``. Units of sqrt(g/R). An interval still stable at
    ``spin_max`` is reported with ``upper = spin_max`` and ``upper_open`` semantics are left to
    the caller (the analytic windows of :func:`hovertop.stability.spin_windows` have no such
    limit).
    """
    top_spin = require_positive("spin_max", spin_max, "sqrt(g/R)")
    if n_scan < 3:
        raise InvalidParameterError(f"n_scan must be >= 3; got {n_scan!r}.")
    eq = equilibrium if equilibrium is not None else full_equilibrium(system)

    def stable_at(s: float) -> bool:
        return linear_modes(system, s, eq).stable

    spins = np.linspace(top_spin / n_scan, top_spin, n_scan)
    flags = [stable_at(s) for s in spins]
    windows: list[Window] = []
    lower: float | None = spins[0] if flags[0] else None
    for i in range(1, n_scan):
        if flags[i] and not flags[i - 1]:
            lower = _bisect(stable_at, spins[i], spins[i - 1], rtol)
        elif flags[i - 1] and not flags[i] and lower is not None:
            windows.append(Window(lower, _bisect(stable_at, spins[i - 1], spins[i], rtol)))
            lower = None
    if lower is not None:
        windows.append(Window(lower, float(spins[-1])))
    return tuple(windows)


def with_mass(system: System, mass: float) -> System:
    """The same system with the top's mass changed (shape kept: I1/m, I3/m fixed)."""
    return replace(system, top=system.top.with_mass(mass))


# --------------------------------------------------------------------------------------------
# Mass window against the tilt of the base
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class TiltRow:
    """Mass window (units of m0) at one base tilt (degrees); NaN when none is stable."""

    tilt_deg: float
    mass_min: float
    mass_max: float

    @property
    def tolerance_percent(self) -> float:
        """100 (m_max - m_min)/m_max (Eq. 19), percent; 0 when closed."""
        if np.isnan(self.mass_min):
            return 0.0
        return 100.0 * (self.mass_max - self.mass_min) / self.mass_max


def _top_with_mass(shape: Top, mass: float, fixed_inertia: bool) -> Top:
    if fixed_inertia:
        return Top(mass=mass, I1=shape.I1, I3=shape.I3, moment=shape.moment)
    return shape.with_mass(mass)


def stable_at_mass(
    source: object,
    shape: Top,
    spin: float,
    tilt_deg: float,
    mass: float,
    *,
    fixed_inertia: bool = False,
) -> bool:
    """Whether a top of ``shape`` with ``mass`` (m0) hovers stably at ``spin`` and tilt.

    With ``fixed_inertia`` the moments of inertia of ``shape`` are kept as the mass changes
    (tuning washers at the axis); otherwise they scale with the mass (the shape is kept).
    """
    system = System(source, _top_with_mass(shape, mass, fixed_inertia), tilt_deg)  # type: ignore[arg-type]
    try:
        eq = full_equilibrium(system)
    except (NoEquilibriumError, InvalidParameterError):
        return False
    return linear_modes(system, spin, eq).stable


def default_mass_range(
    source: object, shape: Top, fixed_inertia: bool = False
) -> tuple[float, float]:
    """Masses to scan (m0): the untilted mass window of the linear theory, widened by 1 %.

    A tilt only shrinks the window in the cases studied, so this bracket contains it; pass an
    explicit ``mass_range`` otherwise.
    """
    from hovertop.region import FixedInertia, mass_window

    window = mass_window(source, FixedInertia(shape) if fixed_inertia else shape)  # type: ignore[arg-type]
    return 0.99 * window.lower, min(1.01 * window.upper, _max_lift(source))


def _max_lift(source: object) -> float:
    from hovertop.equilibrium import maximum_lift

    return maximum_lift(source).lift  # type: ignore[arg-type]


def mass_window_at_spin(
    source: object,
    shape: Top,
    spin: float,
    tilt_deg: float = 0.0,
    *,
    mass_range: tuple[float, float] | None = None,
    n_scan: int = 32,
    rtol: float = 1e-9,
    fixed_inertia: bool = False,
) -> TiltRow:
    """Masses (m0) that hover stably at ``spin`` (sqrt(g/R)) on a base tilted by ``tilt_deg``.

    ``shape`` gives I1, I3 and the moment (see :func:`stable_at_mass` for ``fixed_inertia``).
    Masses are scanned on ``n_scan`` points of ``mass_range`` (default
    :func:`default_mass_range`) and the edges refined by bisection to ``rtol``. If the stable
    masses form several intervals, the widest is returned.
    """
    require_real("spin", spin, "sqrt(g/R)")
    require_real("tilt_deg", tilt_deg, "deg")
    lo, hi = (
        mass_range if mass_range is not None else default_mass_range(source, shape, fixed_inertia)
    )
    masses = np.linspace(lo, hi, n_scan)

    def test(m: float) -> bool:
        return stable_at_mass(source, shape, spin, tilt_deg, m, fixed_inertia=fixed_inertia)

    flags = [test(float(m)) for m in masses]
    runs: list[tuple[float, float]] = []
    start: float | None = None
    for i in range(n_scan):
        if flags[i] and (i == 0 or not flags[i - 1]):
            start = float(masses[0]) if i == 0 else _bisect(test, masses[i], masses[i - 1], rtol)
        if flags[i] and (i == n_scan - 1 or not flags[i + 1]) and start is not None:
            last = i == n_scan - 1
            end = float(masses[-1]) if last else _bisect(test, masses[i], masses[i + 1], rtol)
            runs.append((start, end))
            start = None
    if not runs:
        return TiltRow(float(tilt_deg), float("nan"), float("nan"))
    best_run = max(runs, key=lambda r: r[1] - r[0])
    return TiltRow(float(tilt_deg), best_run[0], best_run[1])


def tilt_scan(
    source: object,
    shape: Top,
    spin: float,
    tilts_deg: ArrayLike,
    *,
    fixed_inertia: bool = False,
    progress: object = None,
) -> list[TiltRow]:
    """Mass window (m0) at each tilt (degrees), each scan bracketed by the previous window."""
    rows: list[TiltRow] = []
    bracket = default_mass_range(source, shape, fixed_inertia)
    for i, tilt in enumerate(np.asarray(tilts_deg, dtype=float)):
        row = mass_window_at_spin(
            source, shape, spin, float(tilt), mass_range=bracket, fixed_inertia=fixed_inertia
        )
        rows.append(row)
        if callable(progress):
            progress(i + 1, len(np.atleast_1d(tilts_deg)), row)
    return rows


def closing_tilt(
    source: object,
    shape: Top,
    spin: float,
    *,
    tilt_step: float = 0.05,
    tilt_max: float = 5.0,
    atol: float = 1e-3,
    fixed_inertia: bool = False,
    n_scan: int = 24,
) -> float | None:
    """Smallest tilt (degrees) at which no mass hovers stably at ``spin``; None up to tilt_max.

    The tilt grows in steps of ``tilt_step``; each mass window is scanned inside the previous
    one (widened by its own width), so the narrowing window stays resolved. The last step is
    bisected to ``atol`` degrees.
    """
    bracket = default_mass_range(source, shape, fixed_inertia)
    row = mass_window_at_spin(
        source, shape, spin, 0.0, mass_range=bracket, fixed_inertia=fixed_inertia, rtol=1e-7
    )
    if np.isnan(row.mass_min):
        return 0.0

    def widened(r: TiltRow) -> tuple[float, float]:
        width = r.mass_max - r.mass_min
        return r.mass_min - 0.5 * width - 1e-6, r.mass_max + 0.5 * width + 1e-6

    tilt = 0.0
    while tilt + tilt_step <= tilt_max + 1e-12:
        nxt = tilt + tilt_step
        new = mass_window_at_spin(
            source,
            shape,
            spin,
            nxt,
            mass_range=widened(row),
            fixed_inertia=fixed_inertia,
            rtol=1e-7,
            n_scan=24,
        )
        if np.isnan(new.mass_min):
            inside, outside, open_row = tilt, nxt, row
            while outside - inside > atol:
                middle = 0.5 * (inside + outside)
                trial = mass_window_at_spin(
                    source,
                    shape,
                    spin,
                    middle,
                    mass_range=widened(open_row),
                    fixed_inertia=fixed_inertia,
                    rtol=1e-7,
                    n_scan=24,
                )
                if np.isnan(trial.mass_min):
                    outside = middle
                else:
                    inside, open_row = middle, trial
            return 0.5 * (inside + outside)
        tilt, row = nxt, new
    return None
