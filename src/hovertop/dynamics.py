"""The full six-degree-of-freedom model of the hovering top (the paper's Eqs. 3-6).

State vector, shape (13,), dimensionless (g = R = 1, masses in m0, moments of inertia in m0 R^2):

====== ============================================================================
index  content
====== ============================================================================
0:3    position r of the centre of mass, units of R
3:6    velocity v, units of sqrt(g R)
6:10   unit quaternion q = (w, x, y, z), scalar first, rotating body to space axes;
       the symmetry axis is n = R(q) e3 (no coordinate singularity at the hover)
10:13  angular momentum L about the centre of mass in space axes, units of m0 sqrt(g R^3)
====== ============================================================================

Equations of motion (Eqs. 5 and 6 written with L instead of Omega_s and n):

.. math::
    m \\dot v = \\mu \\nabla(n \\cdot H) + m g_{vec}, \\quad \\dot L = \\mu\\, n \\times H,
    \\quad \\dot q = \\tfrac12 (0, \\omega) \\otimes q,
    \\quad \\omega = L / I_1 + (1/I_3 - 1/I_1) (L \\cdot n)\\, n,

the last being Euler's equations of a symmetric top (I1, I1, I3) in space axes (with an
intrinsic angular momentum s along n, :attr:`System.intrinsic`, omega gains ``-(s/I3) n``:
L is then the total angular momentum, see :mod:`hovertop.model`). Gravity
g_vec = -g (sin tilt, 0, cos tilt) models a base tilted by ``tilt`` about the y axis.

The equations themselves (force, torque, energy, invariants, friction) are written once, in
:mod:`hovertop.model`; this module holds the state layout, the :class:`System` (source, top,
tilt, coupling, damping) and how a flight ends, and evaluates the model in plain Python for
the reference integrator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike

from hovertop import model
from hovertop._validation import FloatArray, require_finite_array, require_nonnegative, require_real
from hovertop.coupling import POINT_DIPOLE, Coupling, nodes_of
from hovertop.damping import NO_DAMPING, Damping
from hovertop.errors import InvalidParameterError
from hovertop.fields.base import FieldSource
from hovertop.top import Top

__all__ = [
    "COMPLETED",
    "ESCAPED",
    "FELL",
    "FLIPPED",
    "SPUN_DOWN",
    "STATE_SIZE",
    "STATUS_NAMES",
    "FlightLimits",
    "System",
    "absolute_drift",
    "angular_velocity",
    "axis_of",
    "energy",
    "initial_state",
    "model_params",
    "quaternion_from_axis",
    "relative_drift",
    "relative_drift_of",
    "rhs",
    "rotation_matrix",
    "vertical_angular_momentum",
]

STATE_SIZE = 13
R_SLICE, V_SLICE, Q_SLICE, L_SLICE = slice(0, 3), slice(3, 6), slice(6, 10), slice(10, 13)


@dataclass(frozen=True, slots=True)
class System:
    """A top in the field of a source, with gravity possibly tilted relative to the base.

    Parameters
    ----------
    source : FieldSource
        Gives ``field`` (units of H0) and ``gradient`` (H0/R) at points (units of R).
    top : Top
        Mass (m0), moment (mu), I1 and I3 (m0 R^2); I1 must be > 0 for the full model.
    tilt_deg : float
        Tilt of the base relative to the horizontal, degrees (gravity leans towards -x).
    coupling : Coupling
        How the top's magnet meets the field (:mod:`hovertop.coupling`): the paper's
        :class:`~hovertop.coupling.PointDipole` at the centre of mass (default), an
        :class:`~hovertop.coupling.OffsetDipole` or a finite magnet's
        :class:`~hovertop.coupling.Quadrature`. Flights, statics and linearisation use it.
    damping : Damping
        Friction coefficients (:class:`hovertop.damping.Damping`, paper units); default none.
    intrinsic : float
        Intrinsic (electronic) angular momentum s of the magnet along the moment, units of
        m0 R^2 sqrt(g/R), signed (negative for electron spin: s = mu/gamma_e, see
        :mod:`hovertop.intrinsic`); default 0, the paper's top. The state's L is then the total
        angular momentum, ``L . n = I3 Omega_3 + s`` with Omega_3 the body's spin, and the
        equations are those of :mod:`hovertop.model` with params[11] = s (flights, energy,
        friction and the linearisation). It lives here, with the other terms of the full
        model, rather than on :class:`~hovertop.top.Top`, whose consumers (the linear theory of
        :mod:`hovertop.stability`, the SI conversions) would silently ignore it; the linear
        theory takes s explicitly (:func:`hovertop.intrinsic.spin_windows_with_intrinsic`).
    """

    source: FieldSource
    top: Top
    tilt_deg: float = 0.0
    coupling: Coupling = POINT_DIPOLE
    damping: Damping = NO_DAMPING
    intrinsic: float = 0.0

    def __post_init__(self) -> None:
        nodes_of(self.coupling)  # refuses what is not a coupling
        if not isinstance(self.damping, Damping):
            raise InvalidParameterError(
                f"damping must be a hovertop.damping.Damping; got {self.damping!r}."
            )
        if self.top.I1 <= 0.0:
            raise InvalidParameterError(
                "I1 must be > 0 (units of m0 R^2) for the full six-degree-of-freedom model "
                "(I1 = 0 is the classical-spin limit of the linear theory only); "
                f"got {self.top.I1!r}."
            )
        tilt = require_real("tilt_deg", self.tilt_deg, "deg")
        if not -90.0 < tilt < 90.0:
            raise InvalidParameterError(
                f"tilt_deg must be in (-90, 90) (units of deg); got {tilt!r}."
            )
        object.__setattr__(self, "tilt_deg", tilt)
        object.__setattr__(
            self, "intrinsic", require_real("intrinsic", self.intrinsic, "m0 R^2 sqrt(g/R)")
        )

    @property
    def gravity(self) -> FloatArray:
        """Gravitational acceleration in base axes, units of g: -(sin tilt, 0, cos tilt)."""
        t = math.radians(self.tilt_deg)
        return np.array([-math.sin(t), 0.0, -math.cos(t)])


def rotation_matrix(q: ArrayLike) -> FloatArray:
    """Rotation matrix (3, 3) of a unit quaternion (w, x, y, z), body to space."""
    w, x, y, z = np.asarray(q, dtype=float)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def axis_of(q: ArrayLike) -> FloatArray:
    """Symmetry axis n = R(q) e3 of the top, shape (3,)."""
    w, x, y, z = np.asarray(q, dtype=float)
    return np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])


def quaternion_from_axis(axis: ArrayLike) -> FloatArray:
    """A unit quaternion whose body axis e3 points along ``axis`` (shortest rotation)."""
    n = require_finite_array("axis", axis)
    norm = float(np.linalg.norm(n))
    if n.shape != (3,) or norm == 0.0:
        raise InvalidParameterError(f"axis must be a non-zero 3-vector; got {axis!r}.")
    n = n / norm
    c = float(n[2])  # cos of the angle between e3 and n
    if c < -1.0 + 1e-15:
        return np.array([0.0, 1.0, 0.0, 0.0])  # half turn about x
    w = math.sqrt(0.5 * (1.0 + c))
    # axis of rotation e3 x n = (-n_y, n_x, 0), scaled by sin(angle/2) / sin(angle)
    s = 0.5 / w
    return np.array([w, -n[1] * s, n[0] * s, 0.0])


def angular_velocity(L: FloatArray, n: FloatArray, top: Top, intrinsic: float = 0.0) -> FloatArray:
    """omega = L/I1 + (1/I3 - 1/I1)(L.n) n - (s/I3) n for a symmetric top (space axes).

    ``intrinsic`` is s, m0 R^2 sqrt(g/R) (see :class:`System`); L in m0 R^2 sqrt(g/R), omega
    in sqrt(g/R).
    """
    return L / top.I1 + ((1.0 / top.I3 - 1.0 / top.I1) * float(L @ n) - intrinsic / top.I3) * n


def initial_state(
    top: Top,
    position: ArrayLike,
    *,
    velocity: ArrayLike = (0.0, 0.0, 0.0),
    axis: ArrayLike = (0.0, 0.0, 1.0),
    spin: float,
    transverse_rate: ArrayLike = (0.0, 0.0, 0.0),
    intrinsic: float = 0.0,
) -> FloatArray:
    """State vector (13,) of a top at ``position`` spinning at ``spin`` about ``axis``.

    Parameters
    ----------
    top : Top
    position, velocity : array_like, shape (3,)
        Units of R and sqrt(g R).
    axis : array_like, shape (3,)
        Direction of the symmetry axis (normalised here).
    spin : float
        Omega_s = omega . n, units of sqrt(g/R) (the paper's spin: the body's rotation).
    transverse_rate : array_like, shape (3,)
        Angular velocity of the axis itself, dn/dt = w_perp x n (its component along n is
        dropped), units of sqrt(g/R).
    intrinsic : float
        Intrinsic angular momentum s along the moment, m0 R^2 sqrt(g/R) (the system's
        :attr:`System.intrinsic`): L = (I3 Omega_s + s) n + I1 w_perp. Default 0.
    """
    q = quaternion_from_axis(axis)
    n = axis_of(q)
    w_perp = require_finite_array("transverse_rate", transverse_rate)
    w_perp = w_perp - float(w_perp @ n) * n
    ell = top.I3 * require_real("spin", spin, "sqrt(g/R)")
    s = require_real("intrinsic", intrinsic, "m0 R^2 sqrt(g/R)")
    L = (ell + s) * n + top.I1 * w_perp
    y = np.empty(STATE_SIZE)
    y[R_SLICE] = require_finite_array("position", position, "R")
    y[V_SLICE] = require_finite_array("velocity", velocity, "sqrt(gR)")
    y[Q_SLICE] = q
    y[L_SLICE] = L
    return y


def field_and_gradient(source: FieldSource, points: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Field (n, 3) and gradient (n, 3, 3), in one evaluation when the source offers it."""
    both = getattr(source, "field_and_gradient", None)
    if callable(both):
        return both(points)
    return source.field(points), source.gradient(points)


def model_params(system: System) -> FloatArray:
    """The ``params`` array of :mod:`hovertop.model` (layout :data:`hovertop.model.PARAMS`)."""
    top, d = system.top, system.damping
    g = system.gravity
    return np.array(
        [
            top.mass,
            top.moment,
            top.I1,
            top.I3,
            g[0],
            g[1],
            g[2],
            d.translational,
            d.tilt,
            d.spin,
            d.spin_exponent,
            system.intrinsic,
        ]
    )


def _points(system: System, nodes: FloatArray, y: FloatArray) -> FloatArray:
    """The coupling's nodes in space (N, 3) for state y (units of R)."""
    q = y[Q_SLICE] / np.linalg.norm(y[Q_SLICE])
    nx, ny, nz = model.axis(*q)
    pts = np.empty((nodes.shape[0], 3))
    model.coupling_points(nodes, y[0], y[1], y[2], nx, ny, nz, pts)
    return pts


def _force_torque(system: System, r: FloatArray, n: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Force (Eq. 3, with gravity; m0 g) and torque about the centre (Eq. 4; m0 g R) at (r, n).

    :func:`hovertop.model.force_torque` with the system's coupling (friction not included).
    """
    nodes, weights = nodes_of(system.coupling)
    n = np.asarray(n, dtype=float)
    pts = np.empty((nodes.shape[0], 3))
    model.coupling_points(nodes, r[0], r[1], r[2], n[0], n[1], n[2], pts)
    H, G = field_and_gradient(system.source, pts)
    ft = np.empty(6)
    model.force_torque(model_params(system), nodes, weights, n[0], n[1], n[2], H, G, ft)
    return ft[0:3], ft[3:6]


def rhs(t: float, y: FloatArray, system: System) -> FloatArray:
    """Time derivative of the state (13,) (Eqs. 5 and 6 with friction); fits ``solve_ivp``.

    :func:`hovertop.model.derivative` in plain Python, with the source's field at the
    coupling's nodes.
    """
    nodes, weights = nodes_of(system.coupling)
    H, G = field_and_gradient(system.source, _points(system, nodes, y))
    out = np.empty(STATE_SIZE)
    model.derivative(model_params(system), nodes, weights, y, H, G, out)
    return out


def energy(y: FloatArray, system: System) -> float:
    """Total energy: kinetic + rotational - mu n.H - m g_vec.r, units of m0 g R.

    :func:`hovertop.model.energy` (n.H summed over the coupling's nodes).
    """
    nodes, weights = nodes_of(system.coupling)
    H = system.source.field(_points(system, nodes, y))
    return float(model.energy(model_params(system), weights, y, np.asarray(H, dtype=float)))


def relative_drift(values: FloatArray) -> float:
    """The one definition of an invariant's drift: max |v - v0| / |v0| over the samples.

    Relative, dimensionless; absolute (in the invariant's units) when v0 = 0; 0 for a single
    sample. Used for ``energy_drift`` and ``jz_drift`` of every flight result (the batch of
    :func:`hovertop.fastpath.fly_batch` through :func:`relative_drift_of`).
    """
    values = np.asarray(values, dtype=float)
    if values.size < 2:
        return 0.0
    return float(relative_drift_of(absolute_drift(values), values[0]))


def relative_drift_of(absolute: ArrayLike, initial: ArrayLike) -> FloatArray:
    """:func:`relative_drift` from its parts: ``absolute / |initial|`` (``absolute`` where 0).

    Parameters
    ----------
    absolute : array_like
        max |v - v0| over the samples (:func:`absolute_drift`), in the invariant's units.
    initial : array_like
        v0, the invariant at the first sample, same units (broadcast against ``absolute``).

    Returns
    -------
    ndarray
        Dimensionless, or in the invariant's units where v0 = 0.
    """
    diff = np.asarray(absolute, dtype=float)
    scale = np.abs(np.asarray(initial, dtype=float))
    diff, scale = np.broadcast_arrays(diff, scale)
    out = np.array(diff, dtype=float)
    np.divide(diff, scale, out=out, where=scale > 0)
    return out


def absolute_drift(values: FloatArray) -> float:
    """max |v - v0| over the samples, in the invariant's own units (0 for a single sample)."""
    values = np.asarray(values, dtype=float)
    return float(np.max(np.abs(values - values[0]))) if values.size > 1 else 0.0


def vertical_angular_momentum(y: FloatArray, system: System) -> float:
    """J_z = m (r x v)_z + L_z about the base axis (conserved when the tilt is 0, undamped)."""
    return float(model.jz(model_params(system), y))


# --------------------------------------------------------------------------------------------
# How a flight ends (shared by every integrator)
# --------------------------------------------------------------------------------------------

COMPLETED, FELL, FLIPPED, ESCAPED, SPUN_DOWN = 0, 1, 2, 3, 4
#: Status names by code, as reported by ``simulate`` and the CLI.
STATUS_NAMES = {
    COMPLETED: "completed",
    FELL: "fell",
    FLIPPED: "flipped",
    ESCAPED: "escaped",
    SPUN_DOWN: "spun_down",
}


@dataclass(frozen=True, slots=True)
class FlightLimits:
    """Where a flight is stopped, and with which status (lengths in R).

    - fell: the centre dropped below ``floor`` (out of the trap, towards the base plane z = 0);
    - flipped: the axis passed the horizontal, up n_z < ``flip_cos`` (the top turned over;
      ``up`` = +1 for a top hovering with its axis up, as in the paper, -1 for one hovering
      upside down above a base whose field points up);
    - escaped: the centre left the cylinder rho < ``escape_radius``, z < ``ceiling``;
    - spun_down: the body's spin |Omega_3| = |L . n - s| / I3 dropped below ``min_spin``
      (units of sqrt(g/R); the lower edge of the spin window for an undriven, damped flight;
      0, the default, never ends a flight). ``I3`` (m0 R^2) is the top's and ``intrinsic``
      (s, m0 R^2 sqrt(g/R)) the system's :attr:`System.intrinsic`, needed only with it
      (:meth:`for_system` sets both).

    Checked in this order: a top that flips and then falls is reported as flipped; one that
    leaves the window and then falls, as spun_down.
    """

    floor: float = 0.25
    ceiling: float = 2.0
    escape_radius: float = 1.0
    flip_cos: float = 0.0
    up: float = 1.0
    min_spin: float = 0.0
    I3: float = 1.0
    intrinsic: float = 0.0

    def __post_init__(self) -> None:
        if self.up not in (1.0, -1.0):
            raise InvalidParameterError(f"up must be +1 or -1; got {self.up!r}.")
        object.__setattr__(
            self, "min_spin", require_nonnegative("min_spin", self.min_spin, "sqrt(g/R)")
        )
        if not (math.isfinite(self.I3) and self.I3 > 0):
            raise InvalidParameterError(f"I3 must be > 0 (units of m0 R^2); got {self.I3!r}.")
        object.__setattr__(
            self, "intrinsic", require_real("intrinsic", self.intrinsic, "m0 R^2 sqrt(g/R)")
        )
        for name in ("floor", "ceiling", "escape_radius", "flip_cos"):
            object.__setattr__(self, name, require_real(name, getattr(self, name), "R"))
        if not self.floor < self.ceiling:
            raise InvalidParameterError(
                f"floor must be below ceiling (units of R); got {self.floor!r} and "
                f"{self.ceiling!r}."
            )
        if self.escape_radius <= 0:
            raise InvalidParameterError(
                f"escape_radius must be > 0 (units of R); got {self.escape_radius!r}."
            )

    def for_top(self, top: Top, min_spin: float) -> FlightLimits:
        """These limits with ``min_spin`` (sqrt(g/R)) and the top's I3 (ends as spun_down)."""
        return replace(self, min_spin=min_spin, I3=top.I3)

    def for_system(self, system: System, min_spin: float) -> FlightLimits:
        """These limits with ``min_spin`` (sqrt(g/R)), the top's I3 and the system's s."""
        return replace(self, min_spin=min_spin, I3=system.top.I3, intrinsic=system.intrinsic)

    def require_matches(self, system: System) -> None:
        """Refuse limits whose ``intrinsic`` differs from the system's when the spin ends a flight.

        Raises
        ------
        InvalidParameterError
            With ``min_spin > 0`` and ``intrinsic != system.intrinsic`` (m0 R^2 sqrt(g/R)).
        """
        if self.min_spin > 0.0 and self.intrinsic != system.intrinsic:
            raise InvalidParameterError(
                f"limits.intrinsic must equal the system's intrinsic angular momentum "
                f"{system.intrinsic!r} (m0 R^2 sqrt(g/R)) when min_spin > 0; got "
                f"{self.intrinsic!r} (use FlightLimits.for_system)."
            )

    def spin_of(self, y: FloatArray) -> float:
        """|Omega_3| = |L . n - s| / I3 of state ``y`` (the body's spin), units of sqrt(g/R)."""
        n = axis_of(y[Q_SLICE] / np.linalg.norm(y[Q_SLICE]))
        return abs(float(y[L_SLICE] @ n) - self.intrinsic) / self.I3

    def classify(self, y: FloatArray) -> int:
        """Status code of ``y``: COMPLETED (still flying), FLIPPED, SPUN_DOWN, FELL or ESCAPED."""
        n_z = axis_of(y[Q_SLICE] / np.linalg.norm(y[Q_SLICE]))[2]
        if self.up * n_z < self.flip_cos:
            return FLIPPED
        if self.min_spin > 0.0 and self.spin_of(y) < self.min_spin:
            return SPUN_DOWN
        if y[2] < self.floor:
            return FELL
        if math.hypot(y[0], y[1]) > self.escape_radius or y[2] > self.ceiling:
            return ESCAPED
        return COMPLETED
