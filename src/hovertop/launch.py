"""Launch from a rising plate, the trap's escape barrier, capture, and the practical tolerance.

Gov, Shtrikman & Thomas (Sec. 3) note that the top "retains a finite kinetic energy when
launched into the trap", which lowers the mass tolerance from the theoretical 7 % towards the
experimental 1 %. This module makes that statement quantitative.

Units: the paper's (g = R = 1): lengths in R, times in sqrt(R/g), speeds in sqrt(g R), masses
in m0, energies in m0 g R, spins in sqrt(g/R). SI appears only where a
:class:`~hovertop.units.Scales` is passed in.

The launch model (stated assumptions)
-------------------------------------
1. **Plate phase.** The top rests on a horizontal plate that rises at ``plate_speed`` from
   ``start_height`` (below the trap). While in contact the top moves with the plate: its
   lateral position is held by friction and its axis is held at its launch tilt (the plate
   takes the magnetic torque; the spin is kept). The contact is unilateral: the normal force
   ``N = -(F_mag,z + m g_z)`` (the plate moves at constant speed, so it needs no force of its
   own) must be >= 0. The top leaves where N first reaches 0, i.e. where the magnetic lift
   first equals the weight: the lower root of mu dH/dz = m g below the hover point (Eq. 8,
   :func:`hovertop.equilibrium.equilibrium_heights`). It leaves with the plate's velocity (plus
   an optional lateral kick, ``lateral_velocity``).
2. **After release** the plate keeps rising for the maker's ``reaction_time``, stops at
   ``z_stop = z_release + plate_speed * reaction_time`` and stays there for ``hold_time``.
   When the top comes back down onto it, the impact is perfectly inelastic: the vertical
   velocity becomes the plate's (0), the lateral velocity, the axis and the angular momentum
   are kept; if the lift there is below the weight the top rests on the plate (N >= 0).
3. **Withdrawal.** After ``hold_time`` the plate is lowered at ``plate_speed``. A top resting on
   it rides down until N = 0 again (the hover height approached from above) and leaves there;
   a top that floats above the plate never touches it again (the plate moves away).

The plate matters: the release point is itself a saddle of the adiabatic energy on the axis
(the force balance's unstable root), so a top released there carries exactly the energy needed
to fall back through the loop. Without a plate below it, it does (see the tests). The plate
closes that exit, and the trap's other exit, the ring-shaped saddle of E_eff = m g z + mu |H|
(Eq. 1) above and beside the hover point, decides: the top is captured when the energy it
carries from the release, ``E_eff(z_release) - E_eff(h) + m v_plate^2 / 2``, lies below
that saddle's height above the hover point (:func:`capture_criterion`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy import optimize

from hovertop._validation import (
    FloatArray,
    require_in_range,
    require_nonnegative,
    require_positive,
    require_real,
)
from hovertop.compiled_fields import CompiledSource
from hovertop.damping import NO_DAMPING, Damping
from hovertop.dynamics import (
    COMPLETED,
    FELL,
    STATUS_NAMES,
    FlightLimits,
    System,
    axis_of,
    field_and_gradient,
    initial_state,
)
from hovertop.equilibrium import equilibrium_heights, lift
from hovertop.errors import HovertopError, InvalidParameterError, NoEquilibriumError
from hovertop.fastpath import compiled_energy, compiled_field, fly, loop_table
from hovertop.fields.base import AxisymmetricSource, FieldSource
from hovertop.region import FixedInertia, height_windows
from hovertop.scan import refine_root, runs, sign_changes
from hovertop.stability import spin_windows
from hovertop.top import Top

__all__ = [
    "DEFAULT_REACTION_TIME",
    "GENTLE_LAUNCH",
    "GENTLE_LAUNCH_M_S",
    "OUTCOMES",
    "REACTION_TIME_S",
    "CaptureCriterion",
    "CaptureStudy",
    "CoaxialLoop",
    "CoaxialLoops",
    "EscapeBarrier",
    "LaunchConditions",
    "LaunchResult",
    "LaunchWindow",
    "PlatePhase",
    "SampleRanges",
    "capture_criterion",
    "capture_point",
    "capture_study",
    "escape_barrier",
    "launch",
    "launch_mass_window",
    "plate_phase",
    "release_height",
    "trap_scale",
    "wilson_interval",
]

#: Outcomes of a launch: still in the trap at the end, or how it was lost (FlightLimits).
OUTCOMES = ("captured", "escaped", "fell", "flipped")


#: The maker's reaction: the plate keeps rising this long after the top leaves it, sqrt(R/g)
#: (0.14 s for R = 5 cm).
DEFAULT_REACTION_TIME = 2.0

# --------------------------------------------------------------------------------------------
# The adiabatic energy landscape (Eq. 1) in the (rho, z) half-plane
# --------------------------------------------------------------------------------------------


def _points(rho: ArrayLike, z: ArrayLike) -> FloatArray:
    r = np.atleast_1d(np.asarray(rho, dtype=np.float64))
    zz = np.atleast_1d(np.asarray(z, dtype=np.float64))
    r, zz = np.broadcast_arrays(r, zz)
    return np.stack([r.ravel(), np.zeros(r.size), zz.ravel()], axis=1)


def _field_gradient(source: FieldSource, points: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Field (n, 3) and gradient (n, 3, 3): the compiled loop kernel where the source is made
    of current loops (same formulas, ~1e-14 relative, and much faster per call), else the
    source's own."""
    if isinstance(source, CompiledSource):  # compiled already (and loop_table's refusal,
        return source.field_and_gradient(points)  # whose message reprs it, costs ~1 ms)
    try:
        loops = loop_table(source)
    except InvalidParameterError:
        return field_and_gradient(source, points)
    del loops
    return compiled_field(source, points)


def _energy(source: FieldSource, top: Top, rho: ArrayLike, z: ArrayLike) -> FloatArray:
    """E_eff = m g z + mu |H| (Eq. 1) at (rho, z) in the plane y = 0, units of m0 g R."""
    pts = _points(rho, z)
    H, _ = _field_gradient(source, pts)
    return top.mass * pts[:, 2] + top.moment * np.linalg.norm(H, axis=1)


def _energy_gradient(source: FieldSource, top: Top, p: FloatArray) -> FloatArray:
    """(dE/drho, dE/dz) of E_eff at p = (rho, z): d|H|/dx_j = (H/|H|) . dH/dx_j."""
    # the one point of _points(p[0], p[1]), built directly (the root finders' hot call)
    H, G = _field_gradient(source, np.array([[p[0], 0.0, p[1]]], dtype=np.float64))
    n = H[0] / np.linalg.norm(H[0])
    d = n @ G[0]
    return np.array([top.moment * d[0], top.moment * d[2] + top.mass])


def _energy_hessian(source: FieldSource, top: Top, p: FloatArray) -> FloatArray:
    """Hessian of E_eff in (rho, z) by central differences of the analytic gradient."""
    step = 1e-5 * max(1.0, abs(float(p[1])))
    cols = []
    for k in range(2):
        e = np.zeros(2)
        e[k] = step
        cols.append(
            (_energy_gradient(source, top, p + e) - _energy_gradient(source, top, p - e))
            / (2 * step)
        )
    hess = np.array(cols).T
    return np.asarray(0.5 * (hess + hess.T))


@dataclass(frozen=True, slots=True)
class EscapeBarrier:
    """The trap's lateral exit: the saddle of E_eff = m g z + mu |H| (Eq. 1) off the axis.

    Attributes
    ----------
    hover_height : float
        The vertically stable equilibrium on the axis, units of R.
    hover_energy : float
        E_eff there, units of m0 g R.
    saddle_rho, saddle_z : float
        Where the saddle lies (a ring about the axis), units of R.
    saddle_energy : float
        E_eff at the saddle, units of m0 g R.
    """

    hover_height: float
    hover_energy: float
    saddle_rho: float
    saddle_z: float
    saddle_energy: float

    @property
    def barrier(self) -> float:
        """Height of the saddle above the hover point, units of m0 g R."""
        return self.saddle_energy - self.hover_energy


def _hover_height(source: AxisymmetricSource, top: Top, hover_height: float | None) -> float:
    if hover_height is not None:
        return require_positive("hover_height", hover_height, "R")
    stable = equilibrium_heights(source, top.mass, top.moment).stable_heights
    if not stable:
        raise NoEquilibriumError(
            f"mass {top.mass:.6g} m0 has no vertically stable height above this base, so there "
            "is no trap to launch into."
        )
    return stable[0]


#: Grid minima of |grad E|^2 refined into critical points (the lowest ones first).
_SADDLE_CANDIDATES = 4
_SADDLE_GRID = 40


def escape_barrier(
    source: AxisymmetricSource, top: Top, hover_height: float | None = None
) -> EscapeBarrier:
    """The saddle of the adiabatic energy E_eff = m g z + mu |H| (Eq. 1) off the axis.

    Parameters
    ----------
    source : AxisymmetricSource
        The base (axisymmetric; the half-plane y = 0, x = rho >= 0 is searched).
    top : Top
        Mass (m0) and moment (mu); the inertia does not enter the adiabatic energy.
    hover_height : float, optional
        The hover point, units of R (default: the lowest vertically stable root of Eq. 8).

    Returns
    -------
    EscapeBarrier

    Raises
    ------
    NoEquilibriumError
        If there is no hover point, or no saddle off the axis (the adiabatic trap is open
        sideways: above h_c1 = sqrt(2/5) R for the loop the hover point itself is a saddle).

    Notes
    -----
    Candidates: the four lowest local minima of |grad E|^2 on a 40 x 40 grid over 0 < rho <= 1.5 h,
    0.7 h <= z <= 2 h (the gradient from the field and its analytic gradient, d|H|/dx =
    H . dH/dx / |H|), each refined by ``scipy.optimize.root`` on grad E = 0 and kept if its
    Hessian (central differences of the gradient) has one negative and one positive
    eigenvalue; the best-ranked candidate that is a saddle above the hover point is the exit
    (every base tried so far has one such ring saddle; the tests check it against a
    brute-force mountain pass). For the paper's loop it is a ring at
    rho ~ 0.19 R, z ~ 0.62 R (h = 0.55 R), about 1e-3 m0 g R above the hover point.
    """
    h = _hover_height(source, top, hover_height)
    e_hover = float(_energy(source, top, 0.0, h)[0])
    rho = np.linspace(0.02 * h, 1.5 * h, _SADDLE_GRID)
    z = np.linspace(0.7 * h, 2.0 * h, _SADDLE_GRID)
    R, Z = np.meshgrid(rho, z, indexing="ij")
    pts = _points(R.ravel(), Z.ravel())
    H, G = _field_gradient(source, pts)
    n = H / np.linalg.norm(H, axis=1)[:, np.newaxis]
    d = np.einsum("ki,kij->kj", n, G)
    g2 = ((top.moment * d[:, 0]) ** 2 + (top.moment * d[:, 2] + top.mass) ** 2).reshape(R.shape)
    saddles: list[tuple[float, float, float]] = []
    inner = g2[1:-1, 1:-1]
    is_min = np.ones_like(inner, dtype=bool)
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            if di or dj:
                is_min &= inner <= g2[1 + di : g2.shape[0] - 1 + di, 1 + dj : g2.shape[1] - 1 + dj]
    ii, jj = np.nonzero(is_min)
    best = np.argsort(inner[ii, jj])[:_SADDLE_CANDIDATES]
    for i, j in zip(ii[best], jj[best], strict=True):
        start = np.array([R[i + 1, j + 1], Z[i + 1, j + 1]])
        sol = optimize.root(lambda p: _energy_gradient(source, top, p), start, tol=1e-13)
        p = sol.x
        if not sol.success or p[0] <= 1e-3 * h or p[1] <= 0:
            continue
        eig = np.linalg.eigvalsh(_energy_hessian(source, top, p))
        if eig[0] < 0 < eig[1]:
            e = float(_energy(source, top, p[0], p[1])[0])
            if e > e_hover:
                saddles.append((e, float(p[0]), float(p[1])))
                break  # the best-ranked candidate that is a saddle (one per trap so far)
    if not saddles:
        raise NoEquilibriumError(
            f"the adiabatic energy has no saddle off the axis near the hover point h = {h:.6g} R "
            "(for the loop: the adiabatic trap is open sideways above h_c1 = sqrt(2/5) R)."
        )
    e, r, zz = min(saddles)
    return EscapeBarrier(
        hover_height=h, hover_energy=e_hover, saddle_rho=r, saddle_z=zz, saddle_energy=e
    )


def _offset_release(
    source: AxisymmetricSource, top: Top, rho: float, z_axis: float, h: float
) -> float:
    """Where dE_eff/dz turns negative at the lateral offset ``rho`` below h (brentq), R."""
    z = np.linspace(0.5 * z_axis, h, 400)
    pts = _points(np.full(z.size, rho), z)
    H, G = _field_gradient(source, pts)
    n = H / np.linalg.norm(H, axis=1)[:, np.newaxis]
    dEdz = top.mass + top.moment * np.einsum("ki,ki->k", n, G[:, :, 2])
    change = sign_changes(dEdz, direction=-1)
    if change.size == 0:
        raise NoEquilibriumError(
            f"at the offset {rho:.4g} R the lift never exceeds the weight below the hover "
            f"point h = {h:.6g} R."
        )
    k = int(change[-1])
    return refine_root(
        lambda x: float(_energy_gradient(source, top, np.array([rho, x]))[1]),
        float(z[k]),
        float(z[k + 1]),
        xtol=1e-13,
    )


def release_height(
    source: AxisymmetricSource, top: Top, hover_height: float | None = None
) -> float:
    """Where a slowly raised plate lets go of the top on the axis, units of R.

    The highest root of the force balance mu dH/dz = m g (Eq. 8) below the hover point: below
    it the lift is less than the weight (the plate carries the top, N >= 0), above it more.
    """
    h = _hover_height(source, top, hover_height)
    # scan down from just below h (where the lift exceeds the weight) to the first height
    # where it no longer does, then brentq; one vectorised call of the axial field
    z = h * (1.0 - np.geomspace(1e-7, 1.0 - 1e-3, 600))
    excess = lift(source, z, top.moment) - top.mass
    down = sign_changes(excess, direction=-1)
    if down.size == 0 or not excess[0] > 0.0:
        raise NoEquilibriumError(
            f"the lift never falls below the weight under the hover point h = {h:.6g} R: the "
            "plate cannot carry the top up to the trap from below."
        )
    k = int(down[0]) + 1
    return refine_root(
        lambda x: float(lift(source, [x], top.moment)[0]) - top.mass,
        float(z[k]),
        float(z[k - 1]),
        xtol=1e-14,
    )


@dataclass(frozen=True, slots=True)
class CaptureCriterion:
    """The energy budget of a gentle launch on the axis (units of R and m0 g R).

    ``release_energy`` is E_eff(z_release) - E_eff(h) (the potential energy released between
    the release and the hover point), ``plate_energy`` the kinetic energy m v^2/2 the plate
    gave the top, ``carried_energy`` their sum, ``barrier`` the escape saddle's height above
    the hover point. ``margin = barrier - carried_energy`` (the lateral exit); captured when
    it and ``vertical_margin`` are > 0.

    ``vertical_margin`` guards the other exit, down the axis: the release point is the axis
    saddle of E_eff, closed by the plate during the launch. The plate stops at ``plate_stop``
    = z_release + v * reaction_time. Below the hover point, the top's last landing leaves it
    with E_eff(plate_stop) and the margin is E_eff(z_release) - E_eff(plate_stop). At or
    above it, the top rests on the plate, rides it down as it is withdrawn and leaves at the
    hover point with the plate's speed: the margin is E_eff(z_release) - E_eff(h) - m v^2/2.
    """

    mass: float
    hover_height: float
    release_height: float
    release_energy: float
    plate_energy: float
    carried_energy: float
    barrier: float
    saddle_rho: float
    saddle_z: float
    plate_stop: float
    vertical_margin: float

    @property
    def margin(self) -> float:
        """barrier - carried_energy, units of m0 g R (> 0: no lateral escape)."""
        return self.barrier - self.carried_energy

    @property
    def captured(self) -> bool:
        """Whether the top neither escapes sideways nor falls back through the loop."""
        return self.margin > 0.0 and self.vertical_margin > 0.0


def capture_criterion(
    source: AxisymmetricSource,
    top: Top,
    plate_speed: float,
    hover_height: float | None = None,
    reaction_time: float | None = None,
    *,
    offset: float = 0.0,
    lateral_velocity: float = 0.0,
) -> CaptureCriterion:
    """Compare the energy carried from the release with the trap's escape barriers.

    Parameters
    ----------
    source : AxisymmetricSource
    top : Top
    plate_speed : float
        Speed of the plate at release, units of sqrt(g R) (>= 0).
    hover_height : float, optional
        Units of R (default: the lowest vertically stable root of Eq. 8).
    reaction_time : float, optional
        How long the plate keeps rising after the release, sqrt(R/g) (default
        :data:`DEFAULT_REACTION_TIME`, as :class:`LaunchConditions`).
    offset : float
        Lateral offset of the top on the plate, R (>= 0). The top then leaves where
        dE_eff/dz = 0 at that offset, and the energy of its lateral swing,
        E_eff(offset, z) - E_eff(0, z), survives the landings (they take only the vertical
        velocity): it is added to the carried energy and to the energy left after the plate
        stops. The axis's tilt is not part of the criterion.
    lateral_velocity : float
        Lateral kick at release, sqrt(g R): m v^2/2 more carried energy.

    Notes
    -----
    The axis saddle that the plate closes stays the release point on the axis, z_r; the
    vertical margin compares the energy left after the plate stops with E_eff(0, z_r).
    """
    v = require_nonnegative("plate_speed", plate_speed, "sqrt(g R)")
    rho0 = require_nonnegative("offset", offset, "R")
    v_lat = require_real("lateral_velocity", lateral_velocity, "sqrt(g R)")
    t_react = (
        DEFAULT_REACTION_TIME
        if reaction_time is None
        else require_nonnegative("reaction_time", reaction_time, "sqrt(R/g)")
    )
    barrier = escape_barrier(source, top, hover_height)
    h = barrier.hover_height
    z_axis = release_height(source, top, h)
    z_r = z_axis if rho0 == 0.0 else _offset_release(source, top, rho0, z_axis, h)
    e_saddle_axis = float(_energy(source, top, 0.0, z_axis)[0])
    released = float(_energy(source, top, rho0, z_r)[0]) - barrier.hover_energy
    kick = 0.5 * top.mass * v_lat * v_lat
    kinetic = 0.5 * top.mass * v * v + kick
    stop = z_r + v * t_react
    if stop < h:  # the last landing leaves the top at rest vertically, its swing kept
        vertical = e_saddle_axis - float(_energy(source, top, rho0, stop)[0]) - kick
    else:  # it rests on the plate (friction stops the swing) and leaves at h with speed v
        vertical = e_saddle_axis - float(_energy(source, top, rho0, h)[0]) - 0.5 * top.mass * v * v
    return CaptureCriterion(
        mass=top.mass,
        hover_height=h,
        release_height=z_r,
        release_energy=released,
        plate_energy=kinetic,
        carried_energy=released + kinetic,
        barrier=barrier.barrier,
        saddle_rho=barrier.saddle_rho,
        saddle_z=barrier.saddle_z,
        plate_stop=stop,
        vertical_margin=vertical,
    )


# --------------------------------------------------------------------------------------------
# The practical mass window of a gentle launch
# --------------------------------------------------------------------------------------------

#: A gentle launch in SI, for real designs: the plate raised at 7 mm/s, and the maker's
#: reaction 0.14 s (the paper-unit values above for R = 5 cm).
GENTLE_LAUNCH_M_S = 0.007
REACTION_TIME_S = 0.14
#: A gentle launch: the plate raised at 0.01 sqrt(g R) (7 mm/s for R = 5 cm), on the axis.
GENTLE_LAUNCH = 0.01


@dataclass(frozen=True, slots=True)
class LaunchWindow:
    """Masses (m0) and hover heights (R) that a gentle launch delivers into a stable hover.

    ``tolerance_percent`` is 100 (mass_max - mass_min)/mass_max, as the paper's Eq. (19).
    ``h_max`` is the highest hover height reached (the lightest mass), ``h_min`` the lowest.
    """

    mass_min: float
    mass_max: float
    h_min: float
    h_max: float
    plate_speed: float

    @property
    def tolerance_percent(self) -> float:
        """100 (mass_max - mass_min)/mass_max, percent."""
        return 100.0 * (self.mass_max - self.mass_min) / self.mass_max


def _margin_at(
    source: AxisymmetricSource, shape: Top | FixedInertia, h: float, v: float, t_react: float
) -> float:
    """min(lateral, vertical margin) of the criterion for the mass hovering at h (m0 g R)."""
    mass = float(lift(source, [h], _moment(shape))[0])
    top = Top(mass=mass, I1=1.0, I3=1.0, moment=_moment(shape))  # inertia plays no part here
    try:
        crit = capture_criterion(source, top, v, h, t_react)
    except NoEquilibriumError:
        return -math.inf
    return min(crit.margin, crit.vertical_margin)


def _stop_above_hover(
    source: AxisymmetricSource, shape: Top | FixedInertia, h: float, v: float, t_react: float
) -> float:
    """plate_stop - h of the criterion for the mass hovering at h, R: where it changes sign the
    vertical margin jumps by m v^2/2 (the top then rests on the plate and leaves at h with the
    plate's speed)."""
    mass = float(lift(source, [h], _moment(shape))[0])
    top = Top(mass=mass, I1=1.0, I3=1.0, moment=_moment(shape))
    return release_height(source, top, h) + v * t_react - h


def _moment(shape: Top | FixedInertia) -> float:
    return float(shape.top.moment if isinstance(shape, FixedInertia) else shape.moment)


def launch_mass_window(
    source: AxisymmetricSource,
    shape: Top | FixedInertia,
    plate_speed: float = GENTLE_LAUNCH,
    reaction_time: float = DEFAULT_REACTION_TIME,
    n_scan: int = 10,
) -> LaunchWindow:
    """The masses that a gentle launch (slow plate, on the axis) delivers into a stable hover.

    The stable heights are those of :func:`hovertop.region.height_windows` (some spin holds
    the top there; Figs. 4-5); of these, a launch captures the top where
    :func:`capture_criterion` has positive margins. The edges are found by a scan of
    ``n_scan`` heights per window and ``scipy.optimize.brentq``.

    Parameters
    ----------
    source : AxisymmetricSource
    shape : Top or FixedInertia
        The top; a Top keeps I/m as the mass varies (the paper's disk), FixedInertia keeps
        the inertia (washers on a real top).
    plate_speed : float
        Units of sqrt(g R) (default :data:`GENTLE_LAUNCH`).
    reaction_time : float
        How long the plate keeps rising after the release, sqrt(R/g).

    Raises
    ------
    NoEquilibriumError
        If no stable height is reached by a gentle launch.
    """
    v = require_nonnegative("plate_speed", plate_speed, "sqrt(g R)")
    t_react = require_nonnegative("reaction_time", reaction_time, "sqrt(R/g)")

    known: dict[float, float] = {}  # the edges re-ask for the scan's heights: answer those

    def margin(x: float) -> float:
        key = float(x)
        if key not in known:
            known[key] = _margin_at(source, shape, key, v, t_react)
        return known[key]

    def jump(x: float) -> float:
        return _stop_above_hover(source, shape, x, v, t_react)

    heights: list[tuple[float, float]] = []
    for w in height_windows(source, shape):
        span = w.upper - w.lower
        grid = np.linspace(w.lower + 1e-6 * span, w.upper - 1e-6 * span, n_scan)
        inside = np.array([margin(float(x)) for x in grid]) > 0
        for k, j in runs(inside):
            a = float(grid[k]) if k == 0 else _edge(margin, grid[k - 1], grid[k], jump)
            b = float(grid[j]) if j == grid.size - 1 else _edge(margin, grid[j + 1], grid[j], jump)
            heights.append((a, b))
    if not heights:
        raise NoEquilibriumError(
            "no stable hover height is reached by a gentle launch: everywhere in the stability "
            "region the energy carried from the release exceeds the trap's escape barrier."
        )
    masses = [float(m) for a, b in heights for m in lift(source, [a, b], _moment(shape))]
    return LaunchWindow(
        mass_min=min(masses),
        mass_max=max(masses),
        h_min=min(a for a, _ in heights),
        h_max=max(b for _, b in heights),
        plate_speed=v,
    )


#: Half-width (R) of the bracket put round the jump of the margin (below the edges' 1e-10).
_JUMP_HALF_WIDTH = 4e-11


def _edge(
    margin: Callable[[float], float],
    outside: float,
    inside: float,
    jump: Callable[[float], float] | None = None,
) -> float:
    """Height between ``outside`` (margin <= 0) and ``inside`` (> 0) where the margin is 0.

    brentq where the margin is finite at both ends; bisection on its sign where it is -inf
    (no saddle: the adiabatic trap is open) until it is finite, to 1e-10 R
    (:func:`hovertop.scan.refine_root`). ``jump``, where given, is a smooth function whose
    sign change is a jump of the margin (:func:`_stop_above_hover`): if it changes sign in
    the bracket, its root (cheap, to 1e-13 R) splits the bracket into two smooth pieces, and
    two margins +-4e-11 R round it tell whether the edge is the jump itself (as brentq would
    find it, by bisection, in ~40 margins) or a root in one of the pieces.
    """
    outside, inside = float(outside), float(inside)
    if jump is not None:
        try:
            j_out, j_in = jump(outside), jump(inside)
        except HovertopError:
            j_out = j_in = math.nan
        if (j_out < 0.0 < j_in) or (j_in < 0.0 < j_out):
            at = refine_root(jump, outside, inside, xtol=1e-13, fa=j_out, fb=j_in)
            step = math.copysign(_JUMP_HALF_WIDTH, inside - outside)
            near_out, near_in = at - step, at + step
            m_out, m_in = margin(near_out), margin(near_in)
            if m_out <= 0.0 < m_in:
                return at
            if m_in <= 0.0:  # the edge lies beyond the jump, in the inside piece
                return refine_root(margin, near_in, inside, xtol=1e-10, fa=m_in, fb=margin(inside))
            return refine_root(  # m_out > 0: the edge lies in the outside piece
                margin, outside, near_out, xtol=1e-10, fa=margin(outside), fb=m_out
            )
    return refine_root(margin, outside, inside, xtol=1e-10)


# --------------------------------------------------------------------------------------------
# The plate phase and the flight after it
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True, kw_only=True)
class LaunchConditions:
    """One launch from the plate (units: R, sqrt(g R), sqrt(g/R), sqrt(R/g), degrees).

    Parameters
    ----------
    spin : float
        Spin Omega_s, sqrt(g/R).
    plate_speed : float
        Speed at which the plate rises and is lowered, sqrt(g R) (> 0).
    offset : float
        Lateral offset of the top on the plate from the axis, along x, R (>= 0).
    tilt_deg : float
        Tilt of the top's axis from the vertical, towards +x, degrees, in [0, 60].
    lateral_velocity : float
        Extra lateral velocity at release (a wobble of the plate), along +y, sqrt(g R).
    start_height : float, optional
        Height of the top's centre when the plate starts, R (below the release); default
        0.6 h*, h* the height of the base's largest lift (0.3 R for the paper's loop).
    reaction_time : float
        How long the plate keeps rising after the top leaves it, sqrt(R/g) (>= 0).
    hold_time : float
        How long the plate then stays, sqrt(R/g) (>= 0).
    t_end : float
        Duration of the flight after release, sqrt(R/g) (> hold_time).
    """

    spin: float
    plate_speed: float = GENTLE_LAUNCH
    offset: float = 0.0
    tilt_deg: float = 0.0
    lateral_velocity: float = 0.0
    start_height: float | None = None
    reaction_time: float = DEFAULT_REACTION_TIME
    hold_time: float = 60.0
    t_end: float = 300.0

    def __post_init__(self) -> None:
        require_real("spin", self.spin, "sqrt(g/R)")
        require_positive("plate_speed", self.plate_speed, "sqrt(g R)")
        require_nonnegative("offset", self.offset, "R")
        require_in_range("tilt_deg", self.tilt_deg, 0.0, 60.0, "deg")
        require_real("lateral_velocity", self.lateral_velocity, "sqrt(g R)")
        if self.start_height is not None:
            require_positive("start_height", self.start_height, "R")
        require_nonnegative("reaction_time", self.reaction_time, "sqrt(R/g)")
        require_nonnegative("hold_time", self.hold_time, "sqrt(R/g)")
        require_positive("t_end", self.t_end, "sqrt(R/g)")
        if self.t_end <= self.hold_time + self.reaction_time:
            raise InvalidParameterError(
                "t_end must exceed reaction_time + hold_time (units of sqrt(R/g)); got "
                f"t_end {self.t_end!r}, reaction_time {self.reaction_time!r}, hold_time "
                f"{self.hold_time!r}."
            )

    @property
    def axis(self) -> FloatArray:
        """Unit vector of the top's axis."""
        t = math.radians(self.tilt_deg)
        return np.array([math.sin(t), 0.0, math.cos(t)])


def _vertical_force(system: System, x: float, y: float, z: FloatArray, n: FloatArray) -> FloatArray:
    """Magnetic plus gravitational force along z on the top, axis n held, units of m0 g."""
    pts = np.stack([np.full(z.size, x), np.full(z.size, y), z], axis=1)
    _, G = _field_gradient(system.source, pts)
    return system.top.moment * np.einsum("i,kij->kj", n, G)[:, 2] + (
        system.top.mass * system.gravity[2]
    )


@dataclass(frozen=True, slots=True)
class PlatePhase:
    """The ride on the rising plate: the normal force along the way, and the release.

    ``heights`` (R) from the start to the release, ``normal_force`` (m0 g) there (>= 0 by
    construction of the release: the first height where it reaches 0); ``lifted`` is False
    when the top never leaves the plate below ``ceiling`` (too heavy).
    """

    heights: FloatArray
    normal_force: FloatArray
    release_height: float
    lifted: bool


def plate_phase(
    system: System, conditions: LaunchConditions, ceiling: float | None = None
) -> PlatePhase:
    """Ride the top up on the plate until the normal force N = -(F_z) vanishes.

    Parameters
    ----------
    system : System
        Source (any field source with a gradient), top and base tilt.
    conditions : LaunchConditions
        Offset and tilt (held by the plate) and the start height.
    ceiling : float, optional
        Highest plate height considered, R (default 3 start_height + 1).

    Notes
    -----
    The plate moves at constant speed, so while in contact m a_z = 0 = F_z + N: the normal
    force is N = -F_z, F_z the magnetic force along z plus the weight (negative). The top
    leaves at the first root of N above the start (scan of 400 heights, brentq); if N < 0
    already at the start the top is lifted there.
    """
    n = conditions.axis
    x, y = conditions.offset, 0.0
    z0 = (
        0.6 * trap_scale(system.source)
        if conditions.start_height is None
        else float(conditions.start_height)
    )
    top_z = 3.0 * z0 + 1.0 if ceiling is None else require_positive("ceiling", ceiling, "R")
    grid = np.linspace(z0, top_z, 400)
    normal = -_vertical_force(system, x, y, grid, n)
    if normal[0] <= 0.0:
        return PlatePhase(grid[:1], np.zeros(1), z0, True)
    below = sign_changes(normal, direction=-1)
    if below.size == 0:
        return PlatePhase(grid, normal, math.nan, False)
    k = int(below[0]) + 1
    z_rel = refine_root(
        lambda z: float(-_vertical_force(system, x, y, np.array([z]), n)[0]),
        float(grid[k - 1]),
        float(grid[k]),
        xtol=1e-13,
    )
    heights = np.append(grid[:k], z_rel)
    return PlatePhase(heights, np.append(normal[:k], 0.0), z_rel, True)


@dataclass(frozen=True, slots=True)
class LaunchResult:
    """How one launch ended (units: R, sqrt(R/g), m0 g R).

    ``outcome`` is one of :data:`OUTCOMES`; ``t_end`` the time after release at which the
    flight ended (the full duration when captured); ``landings`` how often the top came back
    onto the plate; ``rested`` whether it lay on the plate at the end of the hold;
    ``release_energy`` the total energy just after release and ``energy_drift`` the
    integrator's largest relative energy error over the free segments.
    """

    outcome: str
    t_end: float
    release_height: float
    plate_stop: float
    landings: int
    rested: bool
    release_energy: float
    final_position: tuple[float, float, float]
    energy_drift: float
    reason: str = ""

    def as_dict(self) -> dict[str, Any]:
        """Plain dict (JSON-ready)."""
        d = asdict(self)
        d["final_position"] = list(self.final_position)
        return d


def trap_scale(source: FieldSource) -> float:
    """h*, the height of the largest lift on the axis, R (R/2 for the paper's loop).

    The launch's limits scale with it: the flight is lost below 0.5 h* (fell), beyond 2 h*
    off the axis or above 4 h* (escaped), which for the paper's loop are the defaults of
    :class:`~hovertop.dynamics.FlightLimits` (0.25, 1 and 2 R).
    """
    z = np.geomspace(1e-3, 20.0, 2000)
    H, G = _field_gradient(source, _points(np.zeros(z.size), z))
    n = H / np.linalg.norm(H, axis=1)[:, np.newaxis]
    lifts = -np.einsum("ki,ki->k", n, G[:, :, 2])
    return float(z[int(np.argmax(lifts))])


def _limits(source: FieldSource) -> FlightLimits:
    scale = trap_scale(source)
    return FlightLimits(floor=0.5 * scale, ceiling=4.0 * scale, escape_radius=2.0 * scale)


#: Most landings handled before a bouncing top is taken to rest on the plate.
_MAX_LANDINGS = 400


def _landed(system: System, y: FloatArray, plate: float) -> FloatArray:
    """The state after a perfectly inelastic landing on a resting plate at ``plate``."""
    out = y.copy()
    out[2] = plate
    out[5] = 0.0
    return out


def launch(system: System, conditions: LaunchConditions) -> LaunchResult:
    """Launch the top from the plate and fly it (fast path) until it is lost or t_end.

    Parameters
    ----------
    system : System
        A base of coaxial current loops (the fast path's field), the top, the base tilt.
    conditions : LaunchConditions

    Returns
    -------
    LaunchResult

    Notes
    -----
    The schedule is the module docstring's. The free flight between contacts is
    :func:`hovertop.fastpath.fly` (order 4); a return onto the resting plate is detected
    after the step that crosses it (as the fast path's floor), the top put back on the
    plate with zero vertical velocity, and the flight resumed.
    """
    c = conditions
    limits = _limits(system.source)
    ride = plate_phase(system, c)
    if not ride.lifted:
        return LaunchResult(
            "fell",
            0.0,
            math.nan,
            math.nan,
            0,
            True,
            math.nan,
            (c.offset, 0.0, math.nan),
            0.0,
            "the lift never exceeds the weight: the top stays on the plate (too heavy)",
        )
    z_rel = ride.release_height
    y = initial_state(
        system.top,
        [c.offset, 0.0, z_rel],
        velocity=[0.0, c.lateral_velocity, c.plate_speed],
        axis=c.axis,
        spin=c.spin,
    )
    e_release = float(compiled_energy(system, y)[0])
    drift = 0.0
    t = 0.0
    plate_stop = z_rel + c.plate_speed * c.reaction_time
    landings = 0
    rested = False

    def free(
        y0: FloatArray, duration: float, limits: FlightLimits
    ) -> tuple[int, float, FloatArray]:
        nonlocal drift
        f = fly(system, y0, duration, limits=limits, max_samples=8)
        drift = max(drift, f.energy_drift)
        return f.status, f.t_final, f.y[-1].copy()

    def ended(status: int, time: float, state: FloatArray, reason: str = "") -> LaunchResult:
        name = "captured" if status == COMPLETED else STATUS_NAMES[status]
        pos = (float(state[0]), float(state[1]), float(state[2]))
        return LaunchResult(
            name, time, z_rel, plate_stop, landings, rested, e_release, pos, drift, reason
        )

    # 1. the plate keeps rising for the reaction time; the top, accelerated upwards by the
    #    net lift, stays above it unless it turns back within that time (then it lands).
    if c.reaction_time > 0:
        status, dt_, y = free(y, c.reaction_time, limits)
        t += dt_
        if status != COMPLETED:
            return ended(status, t, y)
        if y[2] < plate_stop:
            landings += 1
            y = _landed(system, y, plate_stop)
    # 2. the plate holds at plate_stop: every return onto it is an inelastic landing
    hold_end = c.reaction_time + c.hold_time
    held = replace(limits, floor=plate_stop)
    while t < hold_end - 1e-12:
        f_z = float(_vertical_force(system, y[0], y[1], np.array([y[2]]), axis_of(y[6:10]))[0])
        if y[2] <= plate_stop and y[5] <= 0.0 and f_z <= 0.0:
            rested = True  # N = -F_z >= 0: the top lies on the plate until the hold ends
            y[3:6] = 0.0  # friction holds it on the plate
            break
        status, dt_, y = free(y, hold_end - t, held)
        t += dt_
        if status == FELL and y[2] > limits.floor:
            landings += 1
            y = _landed(system, y, plate_stop)
            if landings >= _MAX_LANDINGS:
                rested = True
                y[3:6] = 0.0
                break
        elif status != COMPLETED:
            return ended(status, t, y)
    # 3. withdrawal: a resting top rides down until the normal force vanishes
    if rested:
        n = axis_of(y[6:10])
        heights = np.linspace(y[2], limits.floor, 400)
        force = _vertical_force(system, y[0], y[1], heights, n)
        up = np.nonzero(force > 0.0)[0]
        if up.size == 0:
            return ended(FELL, max(t, hold_end), y, "the top rode the plate down out of the trap")
        k = int(up[0])
        z_leave = (
            heights[0]
            if k == 0
            else refine_root(
                lambda z: float(_vertical_force(system, y[0], y[1], np.array([z]), n)[0]),
                float(heights[k - 1]),
                float(heights[k]),
                xtol=1e-13,
            )
        )
        t = hold_end + (y[2] - z_leave) / c.plate_speed
        y[2] = z_leave
        y[3:6] = (0.0, 0.0, -c.plate_speed)
        if t >= c.t_end:
            return ended(COMPLETED, c.t_end, y)
    status, dt_, y = free(y, c.t_end - t, limits)
    return ended(status, t + dt_, y)


@dataclass(frozen=True, slots=True)
class CoaxialLoop:
    """One current loop for the fast path: radius (R), height of its plane z0 (R), centre
    field (H0). See :func:`hovertop.fastpath.loop_table`."""

    radius: float
    z0: float
    center_field: float


@dataclass(frozen=True, slots=True)
class CoaxialLoops:
    """Coaxial current loops (a base of coils in the paper's units) for launch flights."""

    loops: tuple[CoaxialLoop, ...]


# --------------------------------------------------------------------------------------------
# Monte Carlo over launch conditions
# --------------------------------------------------------------------------------------------


def wilson_interval(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval for a share k/n (scipy.stats.binomtest's ``proportion_ci``)."""
    if n <= 0:
        return (0.0, 1.0)
    from scipy import stats  # imported here: scipy.stats costs ~0.7 s of every CLI start

    ci = stats.binomtest(int(k), int(n)).proportion_ci(confidence_level=confidence, method="wilson")
    return float(ci.low), float(ci.high)


@dataclass(frozen=True, slots=True, kw_only=True)
class SampleRanges:
    """Uniform ranges of the Monte Carlo launch conditions (paper units; (lo, hi) each).

    mass (m0), spin (sqrt(g/R)), offset (R), lateral_velocity (sqrt(g R)), tilt_deg (deg),
    plate_speed (sqrt(g R)).
    """

    mass: tuple[float, float]
    spin: tuple[float, float]
    offset: tuple[float, float] = (0.0, 0.03)
    lateral_velocity: tuple[float, float] = (0.0, 0.01)
    tilt_deg: tuple[float, float] = (0.0, 2.0)
    plate_speed: tuple[float, float] = (0.002, 0.03)

    def __post_init__(self) -> None:
        for name in ("mass", "spin", "offset", "lateral_velocity", "tilt_deg", "plate_speed"):
            lo, hi = getattr(self, name)
            require_real(f"{name} range low", lo)
            require_real(f"{name} range high", hi)
            if hi < lo:
                raise InvalidParameterError(
                    f"the {name} range must have low <= high; got ({lo!r}, {hi!r})."
                )
        if self.mass[0] <= 0 or self.plate_speed[0] <= 0:
            raise InvalidParameterError(
                f"the mass and plate_speed ranges must be > 0; got mass {self.mass!r}, "
                f"plate_speed {self.plate_speed!r}."
            )


@dataclass(frozen=True, slots=True)
class CaptureStudy:
    """Monte Carlo of launches: the conditions drawn and each outcome, with shares and CIs.

    ``samples`` maps each parameter name of :class:`SampleRanges` to its array (k,);
    ``outcomes`` holds one name of :data:`OUTCOMES` per launch; ``criterion`` the criterion's
    verdict (True: captured, None: no trap) for each.
    """

    samples: dict[str, FloatArray]
    outcomes: list[str]
    criterion: list[bool | None]
    seed: int
    confidence: float = 0.95
    t_end: float = 300.0
    extra: dict[str, Any] = field(default_factory=dict)

    def counts(self) -> dict[str, int]:
        """Launches per outcome."""
        return {o: sum(1 for x in self.outcomes if x == o) for o in OUTCOMES}

    def shares(self) -> dict[str, dict[str, float]]:
        """Share of each outcome with its Wilson interval: {outcome: {share, low, high}}."""
        n = len(self.outcomes)
        out = {}
        for o, k in self.counts().items():
            lo, hi = wilson_interval(k, n, self.confidence)
            out[o] = {"share": k / n if n else math.nan, "low": lo, "high": hi}
        return out

    def binned(self, name: str, bins: int = 8) -> dict[str, FloatArray]:
        """Capture probability against one parameter: centres, p, CI low/high, counts."""
        x = self.samples[name]
        edges = np.linspace(float(np.min(x)), float(np.max(x)), bins + 1)
        if edges[0] == edges[-1]:
            edges = np.array([edges[0] - 0.5, edges[0] + 0.5])
        idx = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, edges.size - 2)
        captured = np.array([o == "captured" for o in self.outcomes])
        p, lo, hi, n = [], [], [], []
        for b in range(edges.size - 1):
            sel = idx == b
            k, m = int(np.sum(captured[sel])), int(np.sum(sel))
            a, c = wilson_interval(k, m, self.confidence)
            p.append(k / m if m else math.nan)
            lo.append(a)
            hi.append(c)
            n.append(m)
        return {
            "centres": 0.5 * (edges[:-1] + edges[1:]),
            "edges": edges,
            "probability": np.array(p),
            "low": np.array(lo),
            "high": np.array(hi),
            "count": np.array(n, dtype=float),
        }

    def agreement(self) -> dict[str, int]:
        """Criterion vs flight: counts of (criterion captured?, flight captured?)."""
        out = {"both_captured": 0, "both_lost": 0, "criterion_only": 0, "flight_only": 0}
        for crit, o in zip(self.criterion, self.outcomes, strict=True):
            flew = o == "captured"
            crit_ok = bool(crit)
            key = (
                ("both_captured" if flew else "criterion_only")
                if crit_ok
                else ("flight_only" if flew else "both_lost")
            )
            out[key] += 1
        return out


def _draw(ranges: SampleRanges, n: int, rng: np.random.Generator) -> dict[str, FloatArray]:
    out: dict[str, FloatArray] = {}
    for name in ("mass", "spin", "offset", "lateral_velocity", "tilt_deg", "plate_speed"):
        lo, hi = getattr(ranges, name)
        out[name] = rng.uniform(lo, hi, n)
    return out


def capture_study(
    source: AxisymmetricSource,
    shape: Top | FixedInertia,
    ranges: SampleRanges,
    samples: int = 200,
    seed: int = 0,
    *,
    t_end: float = 300.0,
    hold_time: float = 60.0,
    confidence: float = 0.95,
    flight_source: FieldSource | None = None,
    damping: Damping = NO_DAMPING,
) -> CaptureStudy:
    """Monte Carlo of launches over ``ranges``: full nonlinear flights on the fast path.

    Parameters
    ----------
    source : AxisymmetricSource
        A base of coaxial current loops (the fast path).
    shape : Top or FixedInertia
        The top's shape (a Top keeps I/m as the mass varies; FixedInertia keeps I).
    ranges : SampleRanges
    samples : int
        Launches (>= 1).
    seed : int
        Seed of numpy's default generator (the same seed gives the same study).
    t_end, hold_time : float
        Flight duration and plate hold, sqrt(R/g).
    confidence : float
        Level of the Wilson intervals.
    flight_source : FieldSource, optional
        The same base as coaxial loops for the fast path (:class:`CoaxialLoops`), where
        ``source`` is another representation of it (default: ``source`` itself).
    damping : Damping
        Air friction on the flights (paper units; :func:`hovertop.air.air_damping` converts a
        design's air). The criterion's verdict ignores it (it is an energy budget at launch).
    """
    if isinstance(samples, bool) or not isinstance(samples, int) or samples < 1:
        raise InvalidParameterError(f"samples must be an integer >= 1; got {samples!r}.")
    rng = np.random.default_rng(seed)
    drawn = _draw(ranges, samples, rng)
    outcomes: list[str] = []
    verdicts: list[bool | None] = []
    for i in range(samples):
        point = {k: float(v[i]) for k, v in drawn.items()}
        top = _top_of(shape, point["mass"])
        res = _launch_point(flight_source or source, top, point, t_end, hold_time, damping)
        outcomes.append(res.outcome)
        verdicts.append(
            _verdict(
                source,
                top,
                point["plate_speed"],
                point["spin"],
                point["offset"],
                point["lateral_velocity"],
            )
        )
    return CaptureStudy(drawn, outcomes, verdicts, seed, confidence, t_end)


def _verdict(
    source: AxisymmetricSource,
    top: Top,
    plate_speed: float,
    spin: float,
    offset: float = 0.0,
    lateral_velocity: float = 0.0,
) -> bool | None:
    """The criterion's verdict on one launch: the energy budget, and the spin in a window of
    the linear theory at the hover height (Eq. 17); None where the mass has no trap."""
    try:
        crit = capture_criterion(
            source, top, plate_speed, offset=offset, lateral_velocity=lateral_velocity
        )
    except NoEquilibriumError:
        return None
    windows = spin_windows(top, source.axial_field(crit.hover_height))
    return crit.captured and any(w.lower < spin < w.upper for w in windows)


def _top_of(shape: Top | FixedInertia, mass: float) -> Top:
    if isinstance(shape, FixedInertia):
        return replace(shape.top, mass=require_positive("mass", mass, "m0"))
    return shape.with_mass(mass)


def _launch_point(
    source: FieldSource,
    top: Top,
    point: dict[str, float],
    t_end: float,
    hold: float,
    damping: Damping = NO_DAMPING,
) -> LaunchResult:
    conditions = LaunchConditions(
        spin=point["spin"],
        plate_speed=point["plate_speed"],
        offset=point.get("offset", 0.0),
        tilt_deg=point.get("tilt_deg", 0.0),
        lateral_velocity=point.get("lateral_velocity", 0.0),
        hold_time=hold,
        t_end=t_end,
    )
    return launch(System(source, top, damping=damping), conditions)


_POINT_KEYS = (
    "mass",
    "spin",
    "plate_speed",
    "offset",
    "tilt_deg",
    "lateral_velocity",
    "top_radius",
    "t_end",
    "hold_time",
)


def capture_point(params: dict[str, Any]) -> dict[str, Any]:
    """One launch of the paper's disk top above the paper's loop: the sweep's ``capture``.

    Parameters
    ----------
    params : dict
        ``mass`` (m0, required), ``spin`` (sqrt(g/R), required), and optionally
        ``plate_speed`` (sqrt(g R), default :data:`GENTLE_LAUNCH`), ``offset`` (R),
        ``tilt_deg`` (deg), ``lateral_velocity`` (sqrt(g R)), ``top_radius`` (R, default
        0.25), ``t_end`` and ``hold_time`` (sqrt(R/g), default 300 and 60).

    Returns
    -------
    dict
        ``outcome`` (one of :data:`OUTCOMES`), ``t_end`` (sqrt(R/g), when the flight ended),
        ``release_height`` (R), ``landings``, ``rested``, ``energy_drift``,
        ``criterion_captured`` (bool or None where there is no trap), ``carried_energy`` and
        ``barrier`` (m0 g R, None where there is no trap).
    """
    unknown = sorted(set(params) - set(_POINT_KEYS))
    if unknown:
        raise InvalidParameterError(
            f"capture_point got unknown parameter(s) {unknown}; valid: {list(_POINT_KEYS)}."
        )
    for key in ("mass", "spin"):
        if key not in params:
            raise InvalidParameterError(f"capture_point needs {key!r}; got {sorted(params)}.")
    from hovertop.fields.loop import CurrentLoop

    loop = CurrentLoop()
    radius = require_positive("top_radius", params.get("top_radius", 0.25), "R")
    top = Top.disk(mass=require_positive("mass", params["mass"], "m0"), radius=radius)
    point = {
        k: float(params.get(k, d))
        for k, d in (
            ("spin", 0.0),
            ("plate_speed", GENTLE_LAUNCH),
            ("offset", 0.0),
            ("tilt_deg", 0.0),
            ("lateral_velocity", 0.0),
        )
    }
    res = _launch_point(
        loop,
        top,
        point,
        float(params.get("t_end", 300.0)),
        float(params.get("hold_time", 60.0)),
    )
    out = res.as_dict()
    out["criterion_captured"] = _verdict(
        loop,
        top,
        point["plate_speed"],
        point["spin"],
        point["offset"],
        point["lateral_velocity"],
    )
    try:
        crit = capture_criterion(loop, top, point["plate_speed"])
        out.update(carried_energy=crit.carried_energy, barrier=crit.barrier)
    except NoEquilibriumError:
        out.update(carried_energy=None, barrier=None)
    return out


def confirming_flights(
    source: AxisymmetricSource,
    shape: Top | FixedInertia,
    masses: Sequence[float],
    spin: float,
    plate_speed: float = GENTLE_LAUNCH,
    offset: float = 0.002,
) -> list[tuple[float, bool | None, str]]:
    """(mass, criterion's verdict, flight outcome) for gentle launches at ``masses``."""
    out: list[tuple[float, bool | None, str]] = []
    for m in masses:
        top = _top_of(shape, m)
        verdict = _verdict(source, top, plate_speed, spin, offset)
        res = launch(
            System(source, top),
            LaunchConditions(spin=spin, plate_speed=plate_speed, offset=offset),
        )
        out.append((float(m), verdict, res.outcome))
    return out
