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

Tilted base. The equilibria of a top aligned with the field are the points of the plane
y = 0 where mu grad|H| balances the tilted gravity; at a fixed tilt they form curves
(:func:`equilibrium_branches`, traced by pseudo-arclength continuation from seeds on a grid, so
that every branch crossing the search region is found and folds in the mass are passed). Each
traced point is judged by the linearisation above (all of a branch's Jacobians in one batched
field call), and the mass window at a spin and tilt is the set of masses of its stable arcs
(:func:`mass_window_at_spin`), with no cap at the level base's lift: off the axis a tilted base
lifts more. Each edge is classified as a fold of the statics or a spin-window boundary
(:data:`EdgeKind`). For the paper's loop and disk top both edges are folds for tilts above
~0.05 deg, and the window closes where they meet, a cusp of the statics
(:func:`closing_tilt_analysis`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import root

from hovertop._validation import FloatArray, require_positive, require_real
from hovertop.compiled_fields import CompiledSource, compiled_source, field_gradient, lift_many
from hovertop.compiled_model import reduced_poses, reduced_rates
from hovertop.coupling import nodes_of
from hovertop.dynamics import System, field_and_gradient
from hovertop.equilibrium import equilibrium_heights
from hovertop.errors import InvalidParameterError, NoEquilibriumError
from hovertop.model import N_PARAMS
from hovertop.scan import bisect_edge, indicator_intervals
from hovertop.stability import Window
from hovertop.top import Top

__all__ = [
    "EDGE_KINDS",
    "ClosingTilt",
    "EdgeKind",
    "EquilibriumBranch",
    "FullEquilibrium",
    "LinearModes",
    "MassInterval",
    "SearchRegion",
    "TiltRow",
    "closing_tilt",
    "closing_tilt_analysis",
    "continues_from_level",
    "coupled_equilibrium",
    "default_mass_range",
    "default_search_region",
    "equilibrium_branches",
    "full_equilibrium",
    "jacobian",
    "linear_modes",
    "mass_window_at_spin",
    "mode_growth_rates",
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
    source = system.source
    if isinstance(source, CompiledSource):  # one compiled point (~1 us), no array checks
        H = np.empty(3)
        G = np.empty((3, 3))
        field_gradient(source.table, float(r[0]), float(r[1]), float(r[2]), H, G)
    else:
        Hs, Gs = field_and_gradient(source, r[np.newaxis, :])
        H, G = Hs[0], Gs[0]
    n = -H / np.linalg.norm(H)
    return system.top.moment * (n @ G) + system.top.mass * system.gravity


def _compiled(system: System) -> System:
    """``system`` with its source's compiled form where it has one (:mod:`compiled_fields`)."""
    source = compiled_source(system.source)
    return system if source is system.source else replace(system, source=source)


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
    system = _compiled(system)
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
    position = sol.x
    if not residual <= _RESIDUAL_TOL * max(1.0, system.top.mass) and guess is None:
        on_branch = _equilibrium_on_branches(system, x0)
        if on_branch is not None:
            position, residual = on_branch, float(np.linalg.norm(_force_at(system, on_branch)))
    if not residual <= _RESIDUAL_TOL * max(1.0, system.top.mass):
        raise NoEquilibriumError(
            f"no equilibrium of the full model near {np.round(x0, 6).tolist()} R for mass "
            f"{system.top.mass:.6g} m0 at tilt {system.tilt_deg:g} deg (root finder: "
            f"{' '.join(str(sol.message).split())}; force residual {residual:.3g} m0 g)."
        )
    H = system.source.field(position[np.newaxis, :])[0]
    return FullEquilibrium(position=position, axis=-H / np.linalg.norm(H), residual=residual)


def continues_from_level(system: System, equilibrium: FullEquilibrium) -> bool:
    """Whether ``equilibrium`` is the hover of the level base continued to this tilt.

    False when the branch that starts at the on-axis hover folds before ``system.tilt_deg``
    (the equilibrium then lies on another branch of the tilted statics), or when it ends
    elsewhere. Positions are compared to 1e-6 R.
    """
    if system.tilt_deg == 0.0:
        return True
    continued = _continue_in_tilt(system)
    if continued is None:
        return False
    x: FloatArray = np.asarray(getattr(continued[0], "x"), dtype=np.float64)  # noqa: B009
    return bool(np.linalg.norm(x - equilibrium.position) < 1e-6)


def _equilibrium_on_branches(system: System, near: FloatArray) -> FloatArray | None:
    """The equilibrium of this mass nearest ``near`` on every branch of the tilted statics.

    For a tilt at which the equilibrium continued from the axis has turned back (a fold),
    another branch may still hold this mass. None if no branch does (or the base is not
    mirror-symmetric about y = 0).
    """
    try:
        region = default_search_region(system.source, system.top, fixed_inertia=True)
        branches = equilibrium_branches(
            system.source, system.tilt_deg, moment=system.top.moment, region=region
        )
    except (NoEquilibriumError, InvalidParameterError):
        return None
    best: FloatArray | None = None
    for br in branches:
        d = br.masses - system.top.mass
        for k in np.nonzero(d[1:] * d[:-1] <= 0.0)[0]:
            w = d[k] / (d[k] - d[k + 1]) if d[k] != d[k + 1] else 0.0
            x0 = br.positions[k] + w * (br.positions[k + 1] - br.positions[k])
            sol = root(lambda r: _force_at(system, r), x0, method="hybr", tol=1e-14)
            if not np.linalg.norm(_force_at(system, sol.x)) <= _RESIDUAL_TOL * max(
                1.0, system.top.mass
            ):
                continue
            if best is None or np.linalg.norm(sol.x - near) < np.linalg.norm(best - near):
                best = sol.x
    return best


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
    """Orthonormal e1, e2 perpendicular to the unit vectors n0, shape (k, 3) each."""
    n0 = np.atleast_2d(n0)
    use_y = np.abs(n0[:, 0]) >= 0.9
    helper = np.where(use_y[:, None], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0])
    e1 = helper - np.sum(helper * n0, axis=1, keepdims=True) * n0
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e2 = np.empty_like(e1)  # n0 x e1, written out (np.cross costs more than the product)
    for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        e2[:, i] = n0[:, j] * e1[:, k] - n0[:, k] * e1[:, j]
    return e1, e2


@dataclass(frozen=True, slots=True)
class _Linearisation:
    """Equilibria to linearise about, k of them, with their tops: arrays of shape (k,) or (k, 3).

    ``moment`` and ``gravity`` (base axes, units of g) are shared, and so are the coupling's
    body-frame ``nodes`` (N, 3) and ``weights`` (N,) (default: the point dipole) and the
    friction ``damping`` (translational, tilt, spin, spin_exponent; paper units, default none)
    and the intrinsic angular momentum ``intrinsic`` (s, m0 R^2 sqrt(g/R), default 0).
    """

    source: object
    gravity: FloatArray
    moment: float
    mass: FloatArray
    I1: FloatArray
    I3: FloatArray
    position: FloatArray
    axis: FloatArray
    nodes: FloatArray = field(default_factory=lambda: np.zeros((1, 3)))
    weights: FloatArray = field(default_factory=lambda: np.ones(1))
    damping: FloatArray = field(default_factory=lambda: np.array([0.0, 0.0, 0.0, 1.5]))
    intrinsic: float = 0.0

    @classmethod
    def of(cls, system: System, eq: FullEquilibrium) -> _Linearisation:
        top = system.top
        nodes, weights = nodes_of(system.coupling)
        d = system.damping
        return cls(
            system.source,
            system.gravity,
            top.moment,
            np.array([top.mass]),
            np.array([top.I1]),
            np.array([top.I3]),
            eq.position[np.newaxis, :],
            eq.axis[np.newaxis, :],
            nodes,
            weights,
            np.array([d.translational, d.tilt, d.spin, d.spin_exponent]),
            system.intrinsic,
        )

    def params(self, p: int) -> FloatArray:
        """:mod:`hovertop.model` params, one row per state: shape (k * p, 12)."""
        k = self.mass.shape[0]
        rows = np.empty((k, N_PARAMS))
        rows[:, 0] = self.mass
        rows[:, 1] = self.moment
        rows[:, 2] = self.I1
        rows[:, 3] = self.I3
        rows[:, 4:7] = self.gravity
        rows[:, 7:11] = self.damping
        rows[:, 11] = self.intrinsic
        return np.repeat(rows, p, axis=0)


def _reduced_rhs(lin: _Linearisation, spin: float, q: FloatArray) -> FloatArray:
    """dq/dt for reduced coordinates q, shape (k, p, 10), about the k equilibria of ``lin``.

    The equations are :func:`hovertop.model.physical_derivative` (force, torque, friction;
    compiled). The spin ell = L . n is held at I3 Omega_s + s (``spin`` is the body's
    Omega_s, s the intrinsic angular momentum, see :mod:`hovertop.intrinsic`): the torque
    along n (the spin-down friction, and the finite magnet's quadrature remainder) changes
    ell only, a slow drift of the spin that the quasi-static linearisation leaves out, so it
    is removed here (dL/dt - (dL/dt . n) n drives alpha and beta). The chart (q -> states
    and back) is compiled (:func:`hovertop.compiled_model.reduced_poses` and
    :func:`~hovertop.compiled_model.reduced_rates`); only the field comes from ``lin.source``.
    """
    k, p = q.shape[:2]
    e1, e2 = _basis(lin.axis)
    ell = lin.I3 * spin + lin.intrinsic
    r, n, L, pts = reduced_poses(lin.position, lin.axis, e1, e2, ell, q, lin.nodes)
    N = lin.nodes.shape[0]
    H, G = field_and_gradient(lin.source, pts.reshape(k * p * N, 3))  # type: ignore[arg-type]
    return reduced_rates(
        lin.params(1),
        lin.nodes,
        lin.weights,
        lin.axis,
        e1,
        e2,
        ell,
        q,
        r,
        n,
        L,
        np.asarray(H, dtype=float).reshape(k, p, N, 3),
        np.asarray(G, dtype=float).reshape(k, p, N, 3, 3),
    )


def _jacobians(lin: _Linearisation, spin: float) -> FloatArray:
    """Jacobians (k, 10, 10) at the equilibria of ``lin`` (see :func:`jacobian`)."""
    k = lin.mass.shape[0]
    eye = np.eye(10)

    steps = (_FD_STEP, 0.5 * _FD_STEP)
    # both steps' +-h perturbations in one call (one field pass for all of them)
    q = np.concatenate([s * e for s in steps for e in (eye, -eye)])
    f = _reduced_rhs(lin, spin, np.broadcast_to(q, (k, 40, 10)))

    def central(i: int, h: float) -> FloatArray:
        plus, minus = f[:, 20 * i : 20 * i + 10], f[:, 20 * i + 10 : 20 * i + 20]
        return np.transpose((plus - minus) / (2.0 * h), (0, 2, 1))

    coarse, fine = central(0, steps[0]), central(1, steps[1])
    return fine + (fine - coarse) / 3.0


def jacobian(system: System, spin: float, equilibrium: FullEquilibrium | None = None) -> FloatArray:
    """Jacobian (10, 10) of the reduced equations at the equilibrium (see module notes).

    Central differences at steps h and h/2 combined by Richardson extrapolation
    (truncation O(h^4) ~ 1e-16, rounding ~1e-16/h ~ 1e-12).
    """
    s = require_real("spin", spin, "sqrt(g/R)")
    eq = equilibrium if equilibrium is not None else _equilibrium_of(system)
    return _jacobians(_Linearisation.of(system, eq), s)[0]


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
    eq = equilibrium if equilibrium is not None else _equilibrium_of(system)
    return _modes_of(np.linalg.eigvals(jacobian(system, spin, eq)), float(spin))


def _mode_order(lam: npt_complex) -> npt_complex:
    """The eigenvalues in the order of :attr:`LinearModes.frequencies`: one of each conjugate
    pair (the one with Im >= 0), largest |Im| first."""
    order = np.argsort(-np.abs(lam.imag), kind="stable")
    picked = []
    used = np.zeros(lam.size, dtype=bool)
    for i in order:
        if used[i]:
            continue
        used[i] = True
        # its partner: the unused eigenvalue nearest to the conjugate
        rest = np.nonzero(~used)[0]
        if rest.size:
            j = rest[np.argmin(np.abs(lam[rest] - np.conj(lam[i])))]
            used[j] = True
        picked.append(lam[i] if lam[i].imag >= 0 else np.conj(lam[i]))
    return np.array(picked)


def mode_growth_rates(
    system: System, spin: float, equilibrium: FullEquilibrium | None = None
) -> FloatArray:
    """Real parts of the modes of the linearised full model, with friction, at one spin.

    Parameters
    ----------
    system : System
        Its ``damping`` (translational and tilt drag) enters the linearisation through
        :mod:`hovertop.model`; the spin-down torque changes only the spin, which the
        linearisation holds fixed (see :func:`_reduced_rhs`).
    spin : float
        Omega_s, units of sqrt(g/R).
    equilibrium : FullEquilibrium, optional
        Default: the system's hover (for its coupling).

    Returns
    -------
    ndarray, shape (5,)
        Re(lambda) of each mode, units of sqrt(g/R), positive = growing, in the order of
        ``linear_modes(...).frequencies`` (largest oscillation frequency first).

    Notes
    -----
    Without friction the model is Hamiltonian and the rates are 0 to the finite-difference
    noise (~1e-10) inside the window. With friction GST (Sec. 4) state that the hover is
    always unstable: at least one rate is > 0 for any drag > 0.
    """
    s = require_real("spin", spin, "sqrt(g/R)")
    eq = equilibrium if equilibrium is not None else _equilibrium_of(system)
    lam = np.linalg.eigvals(jacobian(system, s, eq))
    return np.asarray(_mode_order(lam).real, dtype=float)


def _equilibrium_of(system: System) -> FullEquilibrium:
    """The hover of ``system`` for its coupling (:func:`coupled_equilibrium` unless a point
    dipole at the centre, whose statics are :func:`full_equilibrium`)."""
    nodes, _ = nodes_of(system.coupling)
    if nodes.shape[0] == 1 and not np.any(nodes):
        return full_equilibrium(system)
    return coupled_equilibrium(system)


def coupled_equilibrium(system: System, guess: FullEquilibrium | None = None) -> FullEquilibrium:
    """The hover of a top with any coupling: force and transverse torque balance.

    Unknowns: the position r (R) and the tilt (a, b) of the axis about the point dipole's
    hover (or ``guess``); equations: the net force (m0 g, gravity included) and the torque
    about the centre of mass perpendicular to the axis (m0 g R), from
    :func:`hovertop.model.force_torque` with the system's coupling. Solved by
    ``scipy.optimize.root`` (hybr) to a residual <= 1e-11 max(1, m).
    """
    start = guess if guess is not None else full_equilibrium(system)
    # statics: no angular momentum at all (L = 0), so the intrinsic s is left out here
    lin = replace(_Linearisation.of(system, start), intrinsic=0.0)
    e1, e2 = (e[0] for e in _basis(start.axis))

    def residual(u: FloatArray) -> FloatArray:
        q = np.zeros((1, 1, 10))
        q[0, 0, 0:3] = u[0:3]
        q[0, 0, 6:8] = u[3:5]
        f = _reduced_rhs(lin, 0.0, q)[0, 0]
        # at zero spin and L = 0: f[3:6] = force/m, f[8:10] = transverse torque (e1, e2)
        return np.concatenate([f[3:6], f[8:10]])

    sol = root(residual, np.zeros(5), method="hybr", tol=1e-14)
    res = residual(sol.x)
    norm = float(np.linalg.norm(res[0:3]) * system.top.mass + np.linalg.norm(res[3:5]))
    if not (sol.success or norm <= _RESIDUAL_TOL * max(1.0, system.top.mass)):
        raise NoEquilibriumError(
            f"no hover found for the coupling {system.coupling!r} near the point dipole's "
            f"(residual {norm:.3g}): {sol.message}"
        )
    raw = start.axis + sol.x[3] * e1 + sol.x[4] * e2
    return FullEquilibrium(start.position + sol.x[0:3], raw / np.linalg.norm(raw), norm)


def _modes_of(lam: npt_complex, spin: float) -> LinearModes:
    scale = float(np.max(np.abs(lam)))
    growth = float(np.max(lam.real))
    freqs = np.sort(np.abs(lam.imag))[::-1][::2]  # +-omega pairs: keep one of each
    return LinearModes(
        spin=spin,
        eigenvalues=lam,
        frequencies=freqs,
        growth_rate=growth,
        stable=bool(growth <= STABILITY_TOLERANCE * scale),
    )


def _linear_modes_many(lin: _Linearisation, spin: float) -> list[LinearModes]:
    """:func:`linear_modes` at k equilibria at once (one field call for all Jacobians)."""
    lam = np.linalg.eigvals(_jacobians(lin, spin))
    # _modes_of for every row at once
    scale = np.max(np.abs(lam), axis=1)
    growth = np.max(lam.real, axis=1)
    freqs = np.sort(np.abs(lam.imag), axis=1)[:, ::-1][:, ::2]
    stable = growth <= STABILITY_TOLERANCE * scale
    return [
        LinearModes(float(spin), lam[i], freqs[i], float(growth[i]), bool(stable[i]))
        for i in range(lam.shape[0])
    ]


class _StencilField:
    """``source`` with its ``field_and_gradient`` remembered per array of points.

    A scan over spins at one equilibrium asks for the field at the same stencil points
    (the Jacobian's central differences) every time; this answers the repeats from memory,
    copies of the first answer (identical numbers).
    """

    def __init__(self, source: object) -> None:
        self.source = source
        self._memo: dict[bytes, tuple[FloatArray, FloatArray]] = {}

    def field_and_gradient(self, points: ArrayLike) -> tuple[FloatArray, FloatArray]:
        pts = np.ascontiguousarray(points, dtype=np.float64)
        key = pts.tobytes() + bytes(str(pts.shape), "ascii")
        hit = self._memo.get(key)
        if hit is None:
            H, G = field_and_gradient(self.source, pts)  # type: ignore[arg-type]
            hit = (np.asarray(H, dtype=np.float64), np.asarray(G, dtype=np.float64))
            if len(self._memo) < 64:
                self._memo[key] = hit
        return hit[0].copy(), hit[1].copy()

    def field(self, points: ArrayLike) -> FloatArray:
        return self.field_and_gradient(points)[0]

    def gradient(self, points: ArrayLike) -> FloatArray:
        return self.field_and_gradient(points)[1]


def numerical_spin_windows(
    system: System,
    *,
    spin_max: float = 60.0,
    n_scan: int = 121,
    rtol: float = 1e-10,
    equilibrium: FullEquilibrium | None = None,
    sense: int = 1,
) -> tuple[Window, ...]:
    """Stable spin intervals from the eigenvalues of the numerical Jacobian.

    ``sense`` = +1 (default) scans Omega_s > 0, rotation along the moment; -1 scans
    Omega_s < 0 and reports the intervals of |Omega_s|. The two differ only when the system
    has intrinsic angular momentum (:attr:`hovertop.dynamics.System.intrinsic`): the edges
    move by -s/I3 and +s/I3 (:mod:`hovertop.intrinsic`).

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
    system = _compiled(system)
    if sense not in (1, -1):
        raise InvalidParameterError(f"sense must be +1 or -1; got {sense!r}.")
    eq = equilibrium if equilibrium is not None else full_equilibrium(system)
    sign = float(sense)
    # the Jacobian's stencil points do not depend on the spin: the field there is computed
    # once for the whole scan (the same numbers; a non-compiled base saves ~2 calls a spin)
    system = replace(system, source=_StencilField(system.source))

    def stable_at(s: float) -> bool:
        return linear_modes(system, s if sense == 1 else sign * s, eq).stable

    def stable_many(spins: FloatArray) -> list[bool]:
        return [stable_at(float(s)) for s in spins]

    spins = np.linspace(top_spin / n_scan, top_spin, n_scan)
    edges = indicator_intervals(stable_many, spins, flags=stable_many(spins), rtol=rtol)
    return tuple(Window(float(lo), float(hi)) for lo, hi in edges)


def with_mass(system: System, mass: float) -> System:
    """The same system with the top's mass changed (shape kept: I1/m, I3/m fixed)."""
    return replace(system, top=system.top.with_mass(mass))


# --------------------------------------------------------------------------------------------
# Equilibrium branches of a tilted base
# --------------------------------------------------------------------------------------------
#
# A top aligned antiparallel to the local field is in equilibrium where mu grad|H| = m g_vec
# (the force of _force_at vanishes). For an axisymmetric base tilted about the y axis the
# horizontal part of grad|H| is radial, so every equilibrium lies in the plane y = 0, and a
# point (x, z) of that plane is an equilibrium for exactly one tilt and one mass:
#
#     tan(tilt) = d|H|/dx / d|H|/dz,   m = mu |grad|H||   (gravity -g (sin tilt, 0, cos tilt)).
#
# At a fixed tilt the equilibria are therefore the curves f(x, z) = 0 with
# f = d|H|/dx cos(tilt) - d|H|/dz sin(tilt), each traced below by pseudo-arclength
# continuation (it passes the folds of the mass, where dm/ds = 0, without trouble), and the
# mass varies along them. Seeds come from the sign changes of f on a grid over the search
# region, so every branch that crosses the region is found, not only the one continued from
# the on-axis equilibrium.

#: Kinds of window edge. ``fold``: the equilibrium branch turns back in mass (saddle-node of
#: the statics; a real eigenvalue pair passes through zero). ``spin``: a loss of linear
#: stability on the branch at a non-zero frequency (a Krein collision of two modes, where the
#: spin window of that equilibrium ends). ``search_boundary``: the stable branch leaves the
#: search region. ``mass_range``: the caller's ``mass_range`` cuts the interval.
EdgeKind = Literal["fold", "spin", "search_boundary", "mass_range"]
EDGE_KINDS: tuple[str, ...] = ("fold", "spin", "search_boundary", "mass_range")

_NEWTON_TOL = 1e-13  # |f| on the branch, units of H0/R (f is ~0.1-1 in the trap)
_NEWTON_EPS = 1e-7  # FD step of the corrector's derivative, units of R
_EDGE_XTOL = 1e-9  # bisection of an edge along the branch, units of R


@dataclass(frozen=True, slots=True)
class SearchRegion:
    """Rectangle |x| <= x_max, z_min <= z <= z_max of the plane y = 0 (units of R)."""

    x_max: float
    z_min: float
    z_max: float

    def __post_init__(self) -> None:
        require_positive("x_max", self.x_max, "R")
        require_real("z_min", self.z_min, "R")
        require_real("z_max", self.z_max, "R")
        if not self.z_max > self.z_min:
            raise InvalidParameterError(
                f"z_max must be > z_min (units of R); got z_min={self.z_min!r}, "
                f"z_max={self.z_max!r}."
            )

    def contains(self, p: FloatArray) -> bool:
        """Whether the point (x, z) lies inside (boundary included)."""
        return bool(abs(p[0]) <= self.x_max and self.z_min <= p[1] <= self.z_max)


def default_search_region(
    source: object, shape: Top, fixed_inertia: bool = False, height: float | None = None
) -> SearchRegion:
    """Region searched for equilibria (R): the untilted stable heights widened on all sides.

    With h1..h2 the heights at which some spin is stable on the untilted base (the paper's
    0.5..0.658 R for the loop; with ``height`` (R) only the interval that holds it, or the
    nearest one, else all of them) and d = h2 - h1: z in [h1 - d/2, h2 + d/2],
    |x| <= 1.5 d. A stable branch that reaches the rim is reported (edge kind
    ``search_boundary``).
    """
    from hovertop.region import FixedInertia, height_windows

    windows = height_windows(source, FixedInertia(shape) if fixed_inertia else shape)  # type: ignore[arg-type]
    if not windows:
        raise NoEquilibriumError(
            "this top has no stable hover at any height above the untilted base, so there is "
            "no mass window to follow into the tilt."
        )
    if height is not None:
        h = require_real("height", height, "R")
        windows = (min(windows, key=lambda w: max(w.lower - h, h - w.upper, 0.0)),)
    h1 = min(w.lower for w in windows)
    h2 = max(w.upper for w in windows)
    d = h2 - h1
    return SearchRegion(x_max=1.5 * d, z_min=max(h1 - 0.5 * d, 1e-3), z_max=h2 + 0.5 * d)


@dataclass(frozen=True, slots=True)
class EquilibriumBranch:
    """One curve of equilibria at a fixed tilt, in the plane y = 0.

    Attributes
    ----------
    tilt_deg : float
        Base tilt, degrees.
    positions : ndarray, shape (k, 3)
        Equilibrium points in order along the branch, units of R (y = 0).
    masses : ndarray, shape (k,)
        Mass that hovers at each point, units of m0 (moment ``moment``).
    closed : bool
        Whether the branch is a closed loop inside the region (else it ends on the rim).
    """

    tilt_deg: float
    positions: FloatArray
    masses: FloatArray
    closed: bool

    @property
    def folds(self) -> FloatArray:
        """Masses (m0) at the turning points of the mass along the branch (sampled)."""
        d = np.diff(self.masses)
        turn = np.nonzero(d[1:] * d[:-1] < 0.0)[0] + 1
        return self.masses[turn]


def _lift(source: object, moment: float, pts: FloatArray) -> tuple[FloatArray, FloatArray]:
    """u = moment grad|H| (k, 2: x and z parts, units of m0 g) and H (k, 3) at (x, 0, z)."""
    if isinstance(source, CompiledSource):  # one compiled pass, no temporaries
        u = np.empty((len(pts), 2))
        Hc = np.empty((len(pts), 3))
        lift_many(source.table, float(moment), np.ascontiguousarray(pts, dtype=np.float64), u, Hc)
        return u, Hc
    points = np.column_stack([pts[:, 0], np.zeros(len(pts)), pts[:, 1]])
    H, G = field_and_gradient(source, points)  # type: ignore[arg-type]
    grad_abs = np.einsum("ki,kij->kj", H / np.linalg.norm(H, axis=1, keepdims=True), G)
    return moment * grad_abs[:, [0, 2]], H


def _balance(
    u: FloatArray, gravity: FloatArray | tuple[float, float, float, float]
) -> tuple[FloatArray, FloatArray]:
    """Force balance residual f (across gravity) and the mass m (along it), for u = m g_vec.

    ``gravity`` is (g_x, g_z) of :attr:`System.gravity` (units of g), or its
    :func:`_gravity_terms`: f = (u x g)_y / |g|, m = u.g / |g|^2.
    """
    gx, gz, norm, norm2 = gravity if isinstance(gravity, tuple) else _gravity_terms(gravity)
    return (u[:, 1] * gx - u[:, 0] * gz) / norm, (u[:, 0] * gx + u[:, 1] * gz) / norm2


def _gravity_terms(gravity: FloatArray) -> tuple[float, float, float, float]:
    """(g_x, g_z, |g|, |g|^2) of (g_x, g_z), for :func:`_balance`."""
    gx, gz = float(gravity[0]), float(gravity[1])
    norm2 = gx * gx + gz * gz
    return gx, gz, math.sqrt(norm2), norm2


def _gravity_xz(source: object, tilt_deg: float) -> FloatArray:
    """(g_x, g_z) of the dynamics' gravity on a base tilted by ``tilt_deg`` (units of g)."""
    g = System(source, Top(mass=1.0, I1=1.0, I3=1.0), tilt_deg).gravity  # type: ignore[arg-type]
    if abs(g[1]) > 0.0:
        raise InvalidParameterError("the tilted-base analysis needs gravity in the x-z plane.")
    return np.array([g[0], g[2]])


class _Statics:
    """The planar force balance at one tilt (degrees), moment in mu, gravity of System."""

    def __init__(self, source: object, moment: float, tilt_deg: float) -> None:
        source = compiled_source(source)  # the kernel of compiled_fields where it has one
        self.source, self.moment, self.tilt_deg = source, moment, tilt_deg
        self.gravity = _gravity_xz(source, tilt_deg)
        self.terms = _gravity_terms(self.gravity)  # once, not at every balance

    def f_and_mass(self, pts: FloatArray) -> tuple[FloatArray, FloatArray]:
        return _balance(_lift(self.source, self.moment, pts)[0], self.terms)

    def project(self, p: FloatArray, normal: FloatArray) -> FloatArray | None:
        """Newton along ``normal`` from p onto f = 0 (None if it does not converge)."""
        q = p.copy()
        for _ in range(12):
            f, _m = self.f_and_mass(np.array([q, q + _NEWTON_EPS * normal]))
            if abs(f[0]) < _NEWTON_TOL:
                return q
            slope = (f[1] - f[0]) / _NEWTON_EPS
            if slope == 0.0 or not math.isfinite(slope):
                return None
            q = q - (f[0] / slope) * normal
        f, _m = self.f_and_mass(q[np.newaxis, :])
        return q if abs(f[0]) < 1e3 * _NEWTON_TOL else None

    def project_many(self, pts: FloatArray, normal: FloatArray) -> FloatArray:
        """:meth:`project` for points (k, 2) along one normal; NaN rows where it fails."""
        q = pts.copy()
        done = np.zeros(len(q), dtype=bool)
        for _ in range(12):
            f, _m = self.f_and_mass(np.concatenate([q, q + _NEWTON_EPS * normal]))
            f0, f1 = f[: len(q)], f[len(q) :]
            done = np.abs(f0) < _NEWTON_TOL
            if done.all():
                break
            slope = (f1 - f0) / _NEWTON_EPS
            with np.errstate(divide="ignore", invalid="ignore"):
                delta = np.where(done, 0.0, f0 / slope)
            q = q - delta[:, None] * normal
        f, _m = self.f_and_mass(q)
        q[~(np.abs(f) < 1e3 * _NEWTON_TOL)] = np.nan
        return q

    def tangent(self, p: FloatArray) -> FloatArray:
        h = 1e-6
        steps = np.array([[h, 0.0], [-h, 0.0], [0.0, h], [0.0, -h]])
        f, _m = self.f_and_mass(p + steps)
        grad = np.array([f[0] - f[1], f[2] - f[3]]) / (2 * h)
        t = np.array([-grad[1], grad[0]])
        return t / np.linalg.norm(t)


def _normal(t: FloatArray) -> FloatArray:
    return np.array([-t[1], t[0]])


def _trace(
    statics: _Statics,
    seed: FloatArray,
    direction: FloatArray,
    step: float,
    region: SearchRegion,
    stop: object = None,
    max_points: int = 4000,
) -> tuple[list[FloatArray], bool]:
    """Points from ``seed`` along the branch (pseudo-arclength; secant predictor).

    Returns the points (seed first) and whether the branch came back to the seed (closed).
    ``stop(points)`` may end the trace early.
    """
    pts = [seed]
    t = direction / np.linalg.norm(direction)
    h = step
    travelled = 0.0
    while len(pts) < max_points:
        p = pts[-1]
        q = statics.project(p + h * t, _normal(t))
        if q is None or np.linalg.norm(q - p) > 2.0 * h or np.dot(q - p, t) <= 0.0:
            if h < 1e-4 * step:
                break  # the branch ends (singular point the corrector cannot pass)
            h *= 0.5
            continue
        travelled += float(np.linalg.norm(q - p))
        if not region.contains(q):
            break
        if travelled > 3.0 * step and np.linalg.norm(q - seed) < 0.75 * step:
            return pts, True
        t = (q - p) / np.linalg.norm(q - p)
        pts.append(q)
        h = min(step, 1.5 * h)
        if callable(stop) and stop(pts):
            break
    return pts, False


def equilibrium_branches(
    source: object,
    tilt_deg: float,
    *,
    moment: float = 1.0,
    region: SearchRegion,
    step: float | None = None,
    n_grid: int = 48,
) -> tuple[EquilibriumBranch, ...]:
    """All branches of equilibria on a base tilted by ``tilt_deg`` (degrees) in ``region``.

    Parameters
    ----------
    source : FieldSource
        Axisymmetric about z (the equilibria then lie in the plane y = 0).
    tilt_deg : float
        Base tilt, degrees.
    moment : float
        Magnetic moment of the top, units of mu.
    region : SearchRegion
        Rectangle of the plane y = 0 searched (units of R).
    step : float, optional
        Arclength step of the continuation, units of R (default: region height / 80).
    n_grid : int
        Seeds: sign changes of the balance on an ``n_grid`` x ``n_grid`` grid; branches that
        cross the region are all found when their features are larger than a grid cell.

    Notes
    -----
    Points with a negative mass (the force pointing down) are not equilibria and end a branch.
    """
    require_real("tilt_deg", tilt_deg, "deg")
    statics = _Statics(source, moment, float(tilt_deg))
    ds = step if step is not None else (region.z_max - region.z_min) / 80.0
    # even point count: no grid column on the axis, where f vanishes identically at zero tilt
    n = n_grid + (n_grid % 2)
    xs = np.linspace(-region.x_max, region.x_max, n)
    zs = np.linspace(region.z_min, region.z_max, n)
    X, Z = np.meshgrid(xs, zs)
    grid = np.column_stack([X.ravel(), Z.ravel()])
    _check_mirror_symmetry(statics.source, grid)
    f, m = statics.f_and_mass(grid)
    f, m = f.reshape(X.shape), m.reshape(X.shape)
    seeds: list[FloatArray] = []
    for F, M, along_x in ((f, m, True), (f.T, m.T, False)):
        change = (np.sign(F[:, 1:]) != np.sign(F[:, :-1])) & (M[:, 1:] > 0) & (M[:, :-1] > 0)
        for i, j in zip(*np.nonzero(change), strict=True):
            w = F[i, j] / (F[i, j] - F[i, j + 1])
            if along_x:
                seeds.append(np.array([xs[j] + w * (xs[j + 1] - xs[j]), zs[i]]))
            else:
                seeds.append(np.array([xs[i], zs[j] + w * (zs[j + 1] - zs[j])]))
    branches: list[EquilibriumBranch] = []
    traced = np.empty((0, 2))  # every point traced so far (a seed near one is skipped)
    for seed in seeds:
        if traced.size and np.min(np.linalg.norm(traced - seed, axis=1)) < ds:
            continue
        tangent = statics.tangent(seed)
        start = statics.project(seed, _normal(tangent))
        if start is None or not region.contains(start):
            continue
        forward, closed = _trace(statics, start, tangent, ds, region)
        if closed:
            pts = forward
        else:
            backward, _ = _trace(statics, start, -tangent, ds, region)
            pts = backward[::-1] + forward[1:]
        arr = np.array(pts)
        _f, mass = statics.f_and_mass(arr)
        traced = np.concatenate([traced, arr])
        # split at non-positive masses (not equilibria)
        good = mass > 0.0
        for run in _runs(good):
            if run[1] - run[0] < 1:
                continue
            sl = slice(run[0], run[1] + 1)
            branches.append(
                EquilibriumBranch(
                    tilt_deg=float(tilt_deg),
                    positions=np.column_stack(
                        [arr[sl, 0], np.zeros(run[1] - run[0] + 1), arr[sl, 1]]
                    ),
                    masses=mass[sl],
                    closed=closed and bool(np.all(good)),
                )
            )
    return tuple(branches)


#: |d|H|/dy| / |grad|H|| in the plane y = 0 above which a source counts as not mirror-symmetric
#: (rounding of the field kernels is ~1e-12; a real asymmetry is orders larger).
_MIRROR_TOLERANCE = 1e-8


def _check_mirror_symmetry(source: object, grid: FloatArray) -> None:
    """Raise unless grad|H| has no y part on the plane y = 0 (else equilibria leave it)."""
    points = np.column_stack([grid[:, 0], np.zeros(len(grid)), grid[:, 1]])
    H, G = field_and_gradient(source, points)  # type: ignore[arg-type]
    grad_abs = np.einsum("ki,kij->kj", H / np.linalg.norm(H, axis=1, keepdims=True), G)
    worst = float(np.max(np.abs(grad_abs[:, 1]) / np.linalg.norm(grad_abs, axis=1)))
    if not worst <= _MIRROR_TOLERANCE:
        raise InvalidParameterError(
            "the tilted-base analysis needs a base that is mirror-symmetric about the plane "
            f"y = 0 (the tilt axis); this one pushes the top out of it (|dH/dy|/|grad H| up to "
            f"{worst:.2g})."
        )


def _runs(flags: np.ndarray) -> list[tuple[int, int]]:
    """Index ranges [i, j] (inclusive) of consecutive True values."""
    out: list[tuple[int, int]] = []
    start: int | None = None
    for k, v in enumerate(flags):
        if v and start is None:
            start = k
        if not v and start is not None:
            out.append((start, k - 1))
            start = None
    if start is not None:
        out.append((start, len(flags) - 1))
    return out


# --------------------------------------------------------------------------------------------
# Mass window against the tilt of the base
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class MassInterval:
    """One interval of stable masses (m0) at a fixed spin and tilt, with the kind of each edge.

    ``lower_position`` and ``upper_position`` (shape (3,), units of R) are the equilibria at
    the edges; the kinds are those of :data:`EdgeKind`.
    """

    mass_min: float
    mass_max: float
    lower_kind: str
    upper_kind: str
    lower_position: FloatArray
    upper_position: FloatArray


@dataclass(frozen=True, slots=True)
class TiltRow:
    """Mass window (units of m0) at one base tilt (degrees); NaN when none is stable.

    ``mass_min``/``mass_max`` are the widest stable interval; ``intervals`` lists every
    disjoint interval of stable masses (several equilibrium branches may be stable), each
    with the kinds of its edges.
    """

    tilt_deg: float
    mass_min: float
    mass_max: float
    intervals: tuple[MassInterval, ...] = ()

    @property
    def tolerance_percent(self) -> float:
        """100 (m_max - m_min)/m_max (Eq. 19), percent; 0 when closed."""
        if np.isnan(self.mass_min):
            return 0.0
        return 100.0 * (self.mass_max - self.mass_min) / self.mass_max

    @property
    def lower_kind(self) -> str | None:
        """Edge kind of ``mass_min`` (see :data:`EdgeKind`); None when closed or unknown."""
        widest = self._widest()
        return None if widest is None else widest.lower_kind

    @property
    def upper_kind(self) -> str | None:
        """Edge kind of ``mass_max`` (see :data:`EdgeKind`); None when closed or unknown."""
        widest = self._widest()
        return None if widest is None else widest.upper_kind

    def _widest(self) -> MassInterval | None:
        if not self.intervals:
            return None
        return max(self.intervals, key=lambda iv: iv.mass_max - iv.mass_min)


def _top_with_mass(shape: Top, mass: float, fixed_inertia: bool) -> Top:
    if fixed_inertia:
        return Top(mass=mass, I1=shape.I1, I3=shape.I3, moment=shape.moment)
    return shape.with_mass(mass)


class _Judge:
    """Linear stability (:func:`linear_modes`) of the equilibria of one tilt at one spin."""

    def __init__(
        self, source: object, shape: Top, spin: float, tilt_deg: float, fixed_inertia: bool
    ) -> None:
        source = compiled_source(source)  # statics and linearisation on the compiled kernel
        self.source, self.shape, self.spin = source, shape, spin
        self.tilt_deg, self.fixed = tilt_deg, fixed_inertia
        self.statics = _Statics(source, shape.moment, tilt_deg)
        self.gravity = System(source, shape, tilt_deg).gravity  # type: ignore[arg-type]
        # modes by point: a trace judges its points as it goes and the arcs judge them again
        self._known: dict[tuple[float, float], LinearModes | None] = {}

    def modes_many(self, pts: FloatArray) -> list[LinearModes | None]:
        """Modes at the equilibria (x, z) = pts (k, 2); None where the mass is not positive.

        Each point is linearised once per judge (the rows of a batch are independent, so a
        point's modes do not depend on the batch it came in).
        """
        keys = [(float(x), float(z)) for x, z in pts]
        todo = [i for i, key in enumerate(keys) if key not in self._known]
        if todo:
            for i, modes in zip(todo, self._modes_many(pts[todo]), strict=True):
                self._known[keys[i]] = modes
        return [self._known[key] for key in keys]

    def _modes_many(self, pts: FloatArray) -> list[LinearModes | None]:
        u, H = _lift(self.source, self.shape.moment, pts)
        mass = _balance(u, self.statics.terms)[1]
        ok = np.isfinite(mass) & (mass > 0.0)
        out: list[LinearModes | None] = [None] * len(pts)
        if not ok.any():
            return out
        m = mass[ok]
        scale = np.ones_like(m) if self.fixed else m / self.shape.mass
        lin = _Linearisation(
            self.source,
            self.gravity,
            self.shape.moment,
            m,
            self.shape.I1 * scale,
            self.shape.I3 * scale,
            np.column_stack([pts[ok, 0], np.zeros(int(ok.sum())), pts[ok, 1]]),
            -H[ok] / np.linalg.norm(H[ok], axis=1, keepdims=True),
        )
        for k, modes in zip(np.nonzero(ok)[0], _linear_modes_many(lin, self.spin), strict=True):
            out[int(k)] = modes
        return out

    def stable_many(self, pts: FloatArray) -> np.ndarray:
        return np.array([m is not None and m.stable for m in self.modes_many(pts)], dtype=bool)

    def stable(self, p: FloatArray) -> bool:
        return bool(self.stable_many(p[np.newaxis, :])[0])

    def mass(self, p: FloatArray) -> float:
        return float(self.statics.f_and_mass(p[np.newaxis, :])[1][0])

    def edge(self, inside: FloatArray, outside: FloatArray, rtol: float) -> tuple[FloatArray, str]:
        """Locate the loss of stability between two branch points; its position and kind.

        Multisection: 16 points between the current pair, projected onto the branch and
        judged at once, until the pair is closer than ``rtol`` in mass or 1e-9 R apart.
        The kind comes from the growing eigenvalue just past the edge: real (a pair through
        zero: a fold of the statics) or complex (a collision of two modes: a spin boundary).
        """
        a, b = inside, outside
        lam = np.linspace(0.0, 1.0, 18)[1:-1]
        for _ in range(12):
            ma, mb = self.mass(a), self.mass(b)
            if np.linalg.norm(b - a) < _EDGE_XTOL or abs(mb - ma) <= rtol * abs(ma):
                break
            normal = _normal((b - a) / np.linalg.norm(b - a))
            pts = self.statics.project_many(a + lam[:, None] * (b - a), normal)
            good = np.all(np.isfinite(pts), axis=1)
            pts = pts[good]
            if len(pts) == 0:
                break
            flags = self.stable_many(pts)
            if flags.all():
                a = pts[-1]
            elif not flags[0]:
                b = pts[0]
            else:
                first_bad = int(np.argmin(flags))
                a, b = pts[first_bad - 1], pts[first_bad]
        modes = self.modes_many(b[np.newaxis, :])[0]
        kind = "spin"
        if modes is not None:
            ev = modes.eigenvalues[np.argmax(modes.eigenvalues.real)]
            if abs(ev.imag) <= 1e-6 * float(np.max(np.abs(modes.eigenvalues))):
                kind = "fold"  # a real pair through zero: the statics are singular here
        return a, kind


def _stable_intervals(
    judge: _Judge, branches: tuple[EquilibriumBranch, ...], rtol: float
) -> list[MassInterval]:
    """Stable arcs of every branch, as mass intervals with edge kinds (not yet merged).

    The mass is monotonic along a stable arc (a turning point of the mass is a fold, where
    stability is lost), so the arc's end points are the interval's edges.
    """
    out: list[MassInterval] = []
    for br in branches:
        pts = br.positions[:, [0, 2]]
        flags = judge.stable_many(pts)
        if br.closed and flags.all():
            k_lo, k_hi = int(np.argmin(br.masses)), int(np.argmax(br.masses))
            out.append(
                MassInterval(
                    float(br.masses[k_lo]),
                    float(br.masses[k_hi]),
                    "fold",
                    "fold",
                    br.positions[k_lo],
                    br.positions[k_hi],
                )
            )
            continue
        if br.closed and flags.any():
            k = int(np.argmin(flags))  # rotate so that the loop starts on an unstable point
            pts = np.concatenate([pts[k:], pts[: k + 1]])
            flags = np.concatenate([flags[k:], flags[: k + 1]])
        for i, j in _runs(flags):
            if i > 0:
                lo_p, lo_kind = judge.edge(pts[i], pts[i - 1], rtol)
            else:
                lo_p, lo_kind = pts[0], "search_boundary"
            if j < len(pts) - 1:
                hi_p, hi_kind = judge.edge(pts[j], pts[j + 1], rtol)
            else:
                hi_p, hi_kind = pts[-1], "search_boundary"
            low, high = sorted(
                [(judge.mass(lo_p), lo_kind, lo_p), (judge.mass(hi_p), hi_kind, hi_p)],
                key=lambda e: e[0],
            )
            out.append(
                MassInterval(
                    mass_min=low[0],
                    mass_max=high[0],
                    lower_kind=low[1],
                    upper_kind=high[1],
                    lower_position=np.array([low[2][0], 0.0, low[2][1]]),
                    upper_position=np.array([high[2][0], 0.0, high[2][1]]),
                )
            )
    return out


def _merge(intervals: list[MassInterval]) -> tuple[MassInterval, ...]:
    """Union of overlapping intervals (bistable masses), sorted by mass."""
    merged: list[MassInterval] = []
    for iv in sorted(intervals, key=lambda v: v.mass_min):
        if merged and iv.mass_min <= merged[-1].mass_max:
            last = merged[-1]
            if iv.mass_max > last.mass_max:
                merged[-1] = replace(
                    last,
                    mass_max=iv.mass_max,
                    upper_kind=iv.upper_kind,
                    upper_position=iv.upper_position,
                )
        else:
            merged.append(iv)
    return tuple(merged)


def _clip(intervals: tuple[MassInterval, ...], lo: float, hi: float) -> tuple[MassInterval, ...]:
    out = []
    for iv in intervals:
        if iv.mass_max < lo or iv.mass_min > hi:
            continue
        if iv.mass_min < lo:
            iv = replace(iv, mass_min=lo, lower_kind="mass_range")
        if iv.mass_max > hi:
            iv = replace(iv, mass_max=hi, upper_kind="mass_range")
        out.append(iv)
    return tuple(out)


def _row(tilt_deg: float, intervals: tuple[MassInterval, ...]) -> TiltRow:
    if not intervals:
        return TiltRow(float(tilt_deg), float("nan"), float("nan"), ())
    widest = max(intervals, key=lambda iv: iv.mass_max - iv.mass_min)
    return TiltRow(float(tilt_deg), widest.mass_min, widest.mass_max, intervals)


def stable_at_mass(
    source: object,
    shape: Top,
    spin: float,
    tilt_deg: float,
    mass: float,
    *,
    fixed_inertia: bool = False,
    region: SearchRegion | None = None,
) -> bool:
    """Whether a top of ``shape`` with ``mass`` (m0) hovers stably at ``spin`` and tilt.

    Every equilibrium of that mass on the branches of :func:`equilibrium_branches` in
    ``region`` (default :func:`default_search_region`) is judged; True if any is stable.
    With ``fixed_inertia`` the moments of inertia of ``shape`` are kept as the mass changes
    (tuning washers at the axis); otherwise they scale with the mass (the shape is kept).
    Units: spin sqrt(g/R), tilt degrees.
    """
    m = require_positive("mass", mass, "m0")
    tilt = require_real("tilt_deg", tilt_deg, "deg")
    region = region or default_search_region(source, shape, fixed_inertia)
    judge = _Judge(source, shape, require_real("spin", spin, "sqrt(g/R)"), tilt, fixed_inertia)
    for br in equilibrium_branches(source, tilt, moment=shape.moment, region=region):
        pts = br.positions[:, [0, 2]]
        d = br.masses - m
        for k in np.nonzero(d[1:] * d[:-1] <= 0.0)[0]:
            a, b = pts[k], pts[k + 1]
            normal = _normal((b - a) / np.linalg.norm(b - a))
            da = d[k]

            def on_a_side(t: float) -> bool | None:
                """Whether the mass at t along the chord is on a's side of m (None: off)."""
                q = judge.statics.project(a + t * (b - a), normal)  # noqa: B023
                return None if q is None else bool((judge.mass(q) - m) * da > 0.0)  # noqa: B023

            t = bisect_edge(on_a_side, 0.0, 1.0, max_rounds=60)  # the mass along the branch
            p = judge.statics.project(a + t * (b - a), normal)
            if p is not None and judge.stable(p):
                return True
    return False


def default_mass_range(
    source: object, shape: Top, fixed_inertia: bool = False
) -> tuple[float, float]:
    """The untilted mass window of the linear theory widened by 1 % (m0), for plots and scans.

    Informative only: :func:`mass_window_at_spin` no longer caps its search with it (a tilted
    base holds stable masses above the untilted maximum lift, see
    :func:`equilibrium_branches`).
    """
    from hovertop.region import FixedInertia, mass_window

    window = mass_window(source, FixedInertia(shape) if fixed_inertia else shape)  # type: ignore[arg-type]
    return 0.99 * window.lower, 1.01 * window.upper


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
    region: SearchRegion | None = None,
) -> TiltRow:
    """Masses (m0) that hover stably at ``spin`` (sqrt(g/R)) on a base tilted by ``tilt_deg``.

    Parameters
    ----------
    source : FieldSource
        Axisymmetric base (units of H0, R).
    shape : Top
        Gives I1, I3 and the moment (see :func:`stable_at_mass` for ``fixed_inertia``).
    spin : float
        Spin Omega_s, units of sqrt(g/R).
    tilt_deg : float
        Base tilt, degrees.
    mass_range : (float, float), optional
        Report only masses in this range (m0); edges it cuts are of kind ``mass_range``.
        By default nothing is cut.
    n_scan : int
        Resolution: the continuation step is the region height / (1.25 n_scan).
    rtol : float
        Relative tolerance of the edges in mass (bisection along the branch).
    region : SearchRegion, optional
        Default :func:`default_search_region`.

    Returns
    -------
    TiltRow
        The widest stable interval in ``mass_min``/``mass_max`` and all of them (with edge
        kinds) in ``intervals``.

    Notes
    -----
    Every equilibrium branch in the region is traced (:func:`equilibrium_branches`) and each
    traced point judged with :func:`linear_modes`; a stable arc shorter than the step can be
    missed.
    """
    s = require_real("spin", spin, "sqrt(g/R)")
    tilt = require_real("tilt_deg", tilt_deg, "deg")
    if isinstance(n_scan, bool) or not isinstance(n_scan, int) or n_scan < 4:
        raise InvalidParameterError(f"n_scan must be an integer >= 4; got {n_scan!r}.")
    region = region or default_search_region(source, shape, fixed_inertia)
    step = (region.z_max - region.z_min) / (1.25 * n_scan)
    judge = _Judge(source, shape, s, tilt, fixed_inertia)
    branches = equilibrium_branches(source, tilt, moment=shape.moment, region=region, step=step)
    intervals = _merge(_stable_intervals(judge, branches, rtol))
    if mass_range is not None:
        intervals = _clip(intervals, float(mass_range[0]), float(mass_range[1]))
    return _row(tilt, intervals)


def tilt_scan(
    source: object,
    shape: Top,
    spin: float,
    tilts_deg: ArrayLike,
    *,
    fixed_inertia: bool = False,
    progress: object = None,
    n_scan: int = 32,
    region: SearchRegion | None = None,
) -> list[TiltRow]:
    """Mass window (m0) at each tilt (degrees) at ``spin`` (sqrt(g/R)), all branches each.

    ``region`` (units of R) defaults to :func:`default_search_region`.
    """
    from hovertop.forked import Background

    tilts = np.atleast_1d(np.asarray(tilts_deg, dtype=float))
    region = region or default_search_region(source, shape, fixed_inertia)

    def row(tilt: float) -> TiltRow:
        return mass_window_at_spin(
            source,
            shape,
            spin,
            float(tilt),
            fixed_inertia=fixed_inertia,
            region=region,
            n_scan=n_scan,
        )

    # the tilts are independent: on a second core a forked worker takes the second half
    # (hovertop.forked; the same rows, in the same order, as one process computes them)
    half = (len(tilts) + 1) // 2
    rest = Background(lambda: [row(t) for t in tilts[half:]], enabled=len(tilts) >= 4)
    if not rest.forked:
        half = len(tilts)
    rows: list[TiltRow] = []
    for tilt in tilts[:half]:
        rows.append(row(tilt))
        if callable(progress):
            progress(len(rows), len(tilts), rows[-1])
    for later in rest.result() if rest.forked else []:
        rows.append(later)
        if callable(progress):
            progress(len(rows), len(tilts), later)
    return rows


@dataclass(frozen=True, slots=True)
class ClosingTilt:
    """Where the mass window at one spin closes as the base tilts.

    Attributes
    ----------
    tilt_deg : float or None
        Closing tilt, degrees: None when ``status`` is not ``"closes"``.
    status : str
        ``"closes"``; ``"open"`` (still open at ``tilt_max``); ``"no_window"`` (no mass is
        stable at this spin even on the level base).
    last_open : TiltRow or None
        The window just below the closing tilt (within ``atol``), with its edge kinds, or at
        the last tilt searched.
    untilted : TiltRow
        The window on the level base.
    tilt_max : float
        Largest tilt searched, degrees.
    """

    tilt_deg: float | None
    status: str
    last_open: TiltRow | None
    untilted: TiltRow
    tilt_max: float

    @property
    def edge_kinds(self) -> tuple[str | None, str | None]:
        """Kinds (lower, upper) of the edges that meet where the window closes."""
        if self.last_open is None:
            return (None, None)
        return (self.last_open.lower_kind, self.last_open.upper_kind)


def _local_row(
    judge: _Judge, previous: TiltRow, tilt_deg: float, region: SearchRegion, rtol: float
) -> TiltRow:
    """Continuation in tilt: the window at ``tilt_deg`` traced near each arc of ``previous``.

    Each stable arc of the previous tilt is carried over: its midpoint is projected onto the
    new equilibrium curve, which is traced both ways in steps of 1/12 of the arc until
    stability is lost. This resolves an arc that shrinks far below the global step.
    """
    statics = judge.statics
    found: list[MassInterval] = []
    for iv in previous.intervals:
        a = iv.lower_position[[0, 2]]
        b = iv.upper_position[[0, 2]]
        length = float(np.linalg.norm(b - a))
        ds = max(length / 12.0, 1e-7)
        mid = 0.5 * (a + b)
        tangent = statics.tangent(mid)
        start = statics.project(mid, _normal(tangent))
        if start is None:
            continue

        def stop(pts: list[FloatArray], reach: float = 3.0 * length + 4.0 * ds) -> bool:
            far = np.linalg.norm(pts[-1] - pts[0]) > reach
            return bool(far or not judge.stable(pts[-1]))

        fwd, _ = _trace(statics, start, tangent, ds, region, stop=stop, max_points=200)
        bwd, _ = _trace(statics, start, -tangent, ds, region, stop=stop, max_points=200)
        pts = np.array(bwd[::-1] + fwd[1:])
        _f, masses = statics.f_and_mass(pts)
        found.extend(
            _stable_intervals(
                judge,
                (
                    EquilibriumBranch(
                        tilt_deg,
                        np.column_stack([pts[:, 0], 0 * pts[:, 0], pts[:, 1]]),
                        masses,
                        False,
                    ),
                ),
                rtol,
            )
        )
    return _row(tilt_deg, _merge(found))


def closing_tilt_analysis(
    source: object,
    shape: Top,
    spin: float,
    *,
    tilt_step: float = 0.2,
    tilt_max: float = 5.0,
    atol: float = 1e-3,
    fixed_inertia: bool = False,
    n_scan: int = 32,
    rtol: float = 1e-7,
    region: SearchRegion | None = None,
) -> ClosingTilt:
    """Smallest tilt (degrees) at which no mass hovers stably at ``spin`` (sqrt(g/R)).

    The level base's window comes from every equilibrium branch in the region
    (:func:`mass_window_at_spin`, no cap on the mass). The tilt then grows in steps of
    ``tilt_step``: the stable arcs of the previous step are continued in tilt (which keeps
    resolving an arc that shrinks far below the global step), and when they vanish every
    branch is traced again, so that an arc elsewhere keeps the window open. The step where
    the window vanishes is bisected to ``atol`` degrees. The edge kinds of the last open
    window say what closes it (fold or spin boundary).
    """
    s = require_real("spin", spin, "sqrt(g/R)")
    step_ = require_positive("tilt_step", tilt_step, "deg")
    top_ = require_positive("tilt_max", tilt_max, "deg")
    if not top_ < 90.0:
        raise InvalidParameterError(
            f"tilt_max must be in (0, 90) (units of deg); got {tilt_max!r}."
        )
    require_positive("atol", atol, "deg")
    region = region or default_search_region(source, shape, fixed_inertia)

    def full(t: float) -> TiltRow:
        return mass_window_at_spin(
            source,
            shape,
            s,
            t,
            n_scan=n_scan,
            rtol=rtol,
            fixed_inertia=fixed_inertia,
            region=region,
        )

    def window(t: float, previous: TiltRow) -> TiltRow:
        judge = _Judge(source, shape, s, t, fixed_inertia)
        local = _local_row(judge, previous, t, region, rtol)
        ends = {k for iv in local.intervals for k in (iv.lower_kind, iv.upper_kind)}
        if local.intervals and "search_boundary" not in ends:
            return local
        return full(t)  # gone, or grown past the local trace: every branch again

    untilted = full(0.0)
    if not untilted.intervals:
        return ClosingTilt(None, "no_window", None, untilted, top_)
    tilt, row = 0.0, untilted
    while tilt < top_ - 1e-12:
        nxt = min(tilt + step_, top_)
        new = window(nxt, row)
        if not new.intervals:
            inside, outside, open_row = tilt, nxt, row
            while outside - inside > atol:
                middle = 0.5 * (inside + outside)
                trial = window(middle, open_row)
                if trial.intervals:
                    inside, open_row = middle, trial
                else:
                    outside = middle
            return ClosingTilt(0.5 * (inside + outside), "closes", open_row, untilted, top_)
        tilt, row = nxt, new
    return ClosingTilt(None, "open", row, untilted, top_)


def closing_tilt(
    source: object,
    shape: Top,
    spin: float,
    *,
    tilt_step: float = 0.2,
    tilt_max: float = 5.0,
    atol: float = 1e-3,
    fixed_inertia: bool = False,
    n_scan: int = 32,
) -> float | None:
    """Smallest tilt (degrees) at which no mass hovers stably at ``spin`` (sqrt(g/R)).

    None if the window stays open up to ``tilt_max``; 0.0 if no mass is stable at this spin
    even on the level base (use :func:`closing_tilt_analysis` to tell the cases apart and to
    get the edge kinds).
    """
    result = closing_tilt_analysis(
        source,
        shape,
        spin,
        tilt_step=tilt_step,
        tilt_max=tilt_max,
        atol=atol,
        fixed_inertia=fixed_inertia,
        n_scan=n_scan,
    )
    if result.status == "no_window":
        return 0.0
    return result.tilt_deg
