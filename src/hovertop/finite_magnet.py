"""The top's magnet as a finite rigid body, off the centre of mass: force, torque, hover, stability.

The point-dipole model (the paper's Eqs. 3-4) puts the top's whole moment at its centre of
mass. A real top's magnet is a ring or disk of finite size, and the spindle and washers put
its centre above or below the centre of mass. This module models the magnet as a rigid,
uniformly axially magnetised annulus (outer radius b, inner radius a, thickness t; total
moment mu along the top's axis n), whose centre sits at ``offset`` along n from the centre of
mass. Units as in :mod:`hovertop.dynamics`: g = R = 1, fields in H0, forces in m0 g =
mu H0/R, torques in m0 g R, masses in m0 (SI only at the edge, through
:class:`hovertop.units.Scales`).

Force and torque by quadrature over the magnet's volume, with the base's field and gradient
at the nodes (magnetisation M = mu n / V, node weights w_q summing to V)::

    F = sum_q w_q (M . grad) B(r_q),
    tau = sum_q w_q [(r_q - r) x (M . grad) B(r_q) + M x B(r_q)]     (about the centre of mass r).

Nodes: Gauss-Legendre in the radius (with the Jacobian rho) and along the axis, the periodic
trapezoid rule in azimuth (spectrally accurate for periodic integrands). As the magnet
shrinks at fixed moment both tend to the point dipole's Eqs. (3)-(4) at the magnet's centre;
with zero offset, at the centre of mass.

The hover on the axis of an axisymmetric base (``AxialCoupling``): the axis is vertical, the
force vertical, and force balance F_z(h) = m g fixes the height h of the centre of mass. The
axial symmetry survives, so the lateral-tilt perturbations obey the paper's Eq. (16) with three
stiffnesses in place of the point dipole's: writing the potential energy near the axis as
U = k_zz dz^2/2 + sum over (x, a) and (y, b) of [k_xx x^2/2 + k_xa x a + k_aa a^2/2], with a, b
the horizontal components of n, the modes exp(i omega t) of xi = x + i y, zeta = a + i b obey

    (k_xx - m omega^2)(k_aa + I3 Omega_s omega - I1 omega^2) - k_xa^2 = 0,

which for the point dipole (k_xx = mu H''/2, k_xa = mu H'/2, k_aa = mu H) is Eq. (16). The
force per tilt equals the torque per displacement (the coupling is conservative, so both are
the mixed second derivative k_xa of U); on the axis, Laplace's equation and the symmetry give
k_xx = -k_zz/2 exactly, as for the point dipole. The stiffnesses come from Richardson
differences of the quadrature's force and torque; ``jacobian`` linearises the full model
(state r, v, n, L as in :mod:`hovertop.linearize`) for an independent check.

References
----------
Gov, Shtrikman & Thomas, "On the Dynamical Stability of the Hovering Magnetic Top":
Eqs. (3)-(4) (force and torque on the point dipole), Eq. (16) (the secular equation).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from hovertop._validation import (
    FloatArray,
    require_nonnegative,
    require_positive,
    require_real,
)
from hovertop.dynamics import field_and_gradient
from hovertop.equilibrium import scanned_roots
from hovertop.errors import InvalidParameterError, NoEquilibriumError
from hovertop.linearize import STABILITY_TOLERANCE, LinearModes, _Linearisation
from hovertop.linearize import _reduced_rhs as _lin_reduced_rhs
from hovertop.scan import bisect_edges, runs
from hovertop.stability import SecularCoefficients, Window, spin_window_kernel
from hovertop.top import Top

__all__ = [
    "AxialCoupling",
    "AxialEquilibrium",
    "FiniteMagnet",
    "FiniteMassWindow",
    "axial_coupling",
    "axial_equilibria",
    "axial_lift",
    "energy",
    "finite_mass_window",
    "force_torque",
    "jacobian",
    "linear_modes",
    "reduced_rhs",
    "secular_coefficients",
    "spin_windows",
    "upright",
]

#: Richardson pair of steps (h, h/2) for the stiffnesses and the Jacobian, units of R and rad:
#: truncation ~ h^4 (size/R)^-4 ~ 1e-10 for a magnet of 0.1 R, rounding ~ 1e-16/h ~ 1e-13.
_STEP = 1e-3
_MAX_ORDER = 256


def _require_order(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 1:
        raise InvalidParameterError(
            f"{name} must be an integer in [1, {_MAX_ORDER}]; got {value!r}."
        )
    if value > _MAX_ORDER:
        raise InvalidParameterError(
            f"{name} must be an integer in [1, {_MAX_ORDER}]; got {value!r}."
        )
    return int(value)


@dataclass(frozen=True, slots=True, kw_only=True)
class FiniteMagnet:
    """A rigid, uniformly axially magnetised annulus (or cylinder) fixed in the top.

    Parameters
    ----------
    outer_radius : float
        Outer radius b, units of R (> 0).
    thickness : float
        Thickness t along the axis, units of R (> 0).
    inner_radius : float
        Radius a of the central hole, units of R (0 <= a < b; 0 for a disk or cylinder).
    moment : float
        Total magnetic moment mu, along the top's axis n, units of mu (> 0).
    offset : float
        Position of the magnet's centre along n from the top's centre of mass, units of R
        (positive: the magnet sits on the side n points to).
    radial_order, axial_order : int
        Gauss-Legendre nodes in the radius and along the axis (>= 1).
    azimuthal_order : int
        Trapezoid nodes in azimuth (>= 1; on the axis of an axisymmetric base one suffices).

    Notes
    -----
    The quadrature is exact for fields linear in position, and converges exponentially in
    each order for the smooth fields outside the base (measured in ``tests/test_finite_magnet.py``).
    """

    outer_radius: float
    thickness: float
    inner_radius: float = 0.0
    moment: float = 1.0
    offset: float = 0.0
    radial_order: int = 8
    axial_order: int = 4
    azimuthal_order: int = 16

    def __post_init__(self) -> None:
        b = require_positive("outer_radius", self.outer_radius, "R")
        object.__setattr__(self, "outer_radius", b)
        object.__setattr__(self, "thickness", require_positive("thickness", self.thickness, "R"))
        a = require_nonnegative("inner_radius", self.inner_radius, "R")
        if not a < b:
            raise InvalidParameterError(
                f"inner_radius must be in [0, outer_radius = {b:g}) (units of R); got {a!r}."
            )
        object.__setattr__(self, "inner_radius", a)
        object.__setattr__(self, "moment", require_positive("moment", self.moment, "mu"))
        object.__setattr__(self, "offset", require_real("offset", self.offset, "R"))
        for name in ("radial_order", "axial_order", "azimuthal_order"):
            object.__setattr__(self, name, _require_order(name, getattr(self, name)))

    def nodes(self, azimuthal_order: int | None = None) -> tuple[FloatArray, FloatArray]:
        """Quadrature nodes in the body frame and their weights.

        Parameters
        ----------
        azimuthal_order : int, optional
            Overrides ``self.azimuthal_order`` (1 for an axisymmetric integrand).

        Returns
        -------
        points : ndarray, shape (N, 3)
            Nodes relative to the centre of mass with the top's axis along +z, units of R.
        weights : ndarray, shape (N,)
            Volume fractions (they sum to 1), so node q carries the moment ``weights[q] mu n``.
        """
        n_phi = self.azimuthal_order if azimuthal_order is None else azimuthal_order
        a, b, t = self.inner_radius, self.outer_radius, self.thickness
        xr, wr = _gauss_legendre(self.radial_order)
        xz, wz = _gauss_legendre(self.axial_order)
        rho = a + (b - a) * (xr + 1.0) / 2.0
        zeta = self.offset + t * xz / 2.0
        phi = 2.0 * np.pi * (np.arange(n_phi) + 0.5) / n_phi
        R_, Z_, P_ = np.meshgrid(rho, zeta, phi, indexing="ij")
        w = np.einsum("i,j,k->ijk", wr * rho, wz, np.full(n_phi, 1.0 / n_phi))
        points = np.column_stack([(R_ * np.cos(P_)).ravel(), (R_ * np.sin(P_)).ravel(), Z_.ravel()])
        weights = w.ravel()
        return points, weights / np.sum(weights)

    def as_point_dipole(self) -> FiniteMagnet:
        """The same moment and offset on a single node on the axis (the point-dipole limit)."""
        return FiniteMagnet(
            outer_radius=1e-300,  # the single node sits at rho = 5e-301: on the axis
            thickness=1e-300,
            inner_radius=0.0,
            moment=self.moment,
            offset=self.offset,
            radial_order=1,
            axial_order=1,
            azimuthal_order=1,
        )


@functools.lru_cache(maxsize=32)
def _gauss_legendre(order: int) -> tuple[FloatArray, FloatArray]:
    """Gauss-Legendre nodes and weights on [-1, 1] (numpy's ``leggauss``), computed once per
    order (the statics ask for the same few orders thousands of times)."""
    x, w = np.polynomial.legendre.leggauss(order)
    x.setflags(write=False)
    w.setflags(write=False)
    return x, w


def _rotations(axes: FloatArray) -> FloatArray:
    """Rotations (k, 3, 3) taking e_z to each unit axis (shortest arc, Rodrigues' formula)."""
    n = axes / np.linalg.norm(axes, axis=1, keepdims=True)
    c = n[:, 2]
    vx, vy = -n[:, 1], n[:, 0]  # v = e_z x n
    out = np.zeros((n.shape[0], 3, 3))
    denom = np.where(c > -1.0 + 1e-12, 1.0 + c, 1.0)
    f = 1.0 / denom
    out[:, 0, 0] = 1.0 - f * vy * vy
    out[:, 0, 1] = f * vx * vy
    out[:, 0, 2] = vy
    out[:, 1, 0] = f * vx * vy
    out[:, 1, 1] = 1.0 - f * vx * vx
    out[:, 1, 2] = -vx
    out[:, 2, 0] = -vy
    out[:, 2, 1] = vx
    out[:, 2, 2] = c
    flipped = c <= -1.0 + 1e-12
    out[flipped] = np.diag([1.0, -1.0, -1.0])  # half turn about x
    return out


def force_torque(
    source: Any,
    magnet: FiniteMagnet,
    positions: ArrayLike,
    axes: ArrayLike,
    *,
    azimuthal_order: int | None = None,
) -> tuple[FloatArray, FloatArray]:
    """Magnetic force and torque about the centre of mass on the finite magnet at k poses.

    Parameters
    ----------
    source : FieldSource
        The base (``field``/``gradient`` or ``field_and_gradient``, units of H0 and H0/R).
    magnet : FiniteMagnet
    positions : array_like, shape (k, 3) or (3,)
        Centre of mass of the top, units of R.
    axes : array_like, shape (k, 3) or (3,)
        The top's axis n (normalised here).
    azimuthal_order : int, optional
        Overrides the magnet's azimuthal order.

    Returns
    -------
    force : ndarray, shape (k, 3)
        Units of m0 g = mu H0/R (gravity not included).
    torque : ndarray, shape (k, 3)
        About the centre of mass, units of m0 g R = mu H0.

    Notes
    -----
    dF = (M . grad) B dV and dtau = (r_q - r) x dF + M x B dV, summed over the nodes; the
    point-dipole limit is the paper's Eqs. (3)-(4).
    """
    r = np.atleast_2d(np.asarray(positions, dtype=float))
    n = np.atleast_2d(np.asarray(axes, dtype=float))
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    body, w = magnet.nodes(azimuthal_order)
    rot = _rotations(n)
    lever = np.einsum("kij,qj->kqi", rot, body)  # (k, N, 3): r_q - r
    pts = (r[:, np.newaxis, :] + lever).reshape(-1, 3)
    H, G = field_and_gradient(source, pts)
    k, N = r.shape[0], body.shape[0]
    H = H.reshape(k, N, 3)
    G = G.reshape(k, N, 3, 3)
    m_q = magnet.moment * n[:, np.newaxis, :] * w[np.newaxis, :, np.newaxis]  # (k, N, 3)
    dF = np.einsum("kqij,kqj->kqi", G, m_q)  # (M . grad) B: dF_i = dB_i/dx_j m_j
    force = dF.sum(axis=1)
    torque = (np.cross(lever, dF) + np.cross(m_q, H)).sum(axis=1)
    return force, torque


def energy(source: Any, magnet: FiniteMagnet, positions: ArrayLike, axes: ArrayLike) -> FloatArray:
    """Magnetic energy -sum_q M . B(r_q) dV of the rigid magnet at k poses, units of m0 g R."""
    r = np.atleast_2d(np.asarray(positions, dtype=float))
    n = np.atleast_2d(np.asarray(axes, dtype=float))
    n = n / np.linalg.norm(n, axis=1, keepdims=True)
    body, w = magnet.nodes()
    lever = np.einsum("kij,qj->kqi", _rotations(n), body)
    H = np.asarray(source.field((r[:, np.newaxis, :] + lever).reshape(-1, 3)))
    H = H.reshape(r.shape[0], body.shape[0], 3)
    return -magnet.moment * np.einsum("kqi,ki,q->k", H, n, w)


# --------------------------------------------------------------------------------------------
# The hover on the axis of an axisymmetric base
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class _Negated:
    """A source with its field reversed (flipping field and top together is a symmetry)."""

    source: Any

    @property
    def height_range(self) -> tuple[float, float] | None:
        """The wrapped source's own heights (units of R), if it is limited."""
        own = getattr(self.source, "height_range", None)
        return None if own is None else (float(own[0]), float(own[1]))

    def field(self, points: ArrayLike) -> FloatArray:
        return -np.asarray(self.source.field(points))

    def gradient(self, points: ArrayLike) -> FloatArray:
        return -np.asarray(self.source.gradient(points))

    def field_and_gradient(self, points: ArrayLike) -> tuple[FloatArray, FloatArray]:
        H, G = field_and_gradient(self.source, np.asarray(points, dtype=float))
        return -H, -G


def upright(source: Any, height: float) -> Any:
    """``source``, or its reversal, so that H_z < 0 at (0, 0, height) (the paper's convention).

    The axial functions below assume the top hovers upright with its moment along +z, against
    a downward field; a base whose field points up is handled by reversing it (the top is
    then assembled with its magnet flipped). ``height`` in units of R.
    """
    h = require_real("height", height, "R")
    Hz = float(np.asarray(source.field([[0.0, 0.0, h]]))[0, 2])
    return _Negated(source) if Hz > 0.0 else source


def axial_lift(source: Any, magnet: FiniteMagnet, heights: ArrayLike) -> FloatArray:
    """Vertical force on the upright magnet with the centre of mass at ``heights`` on the axis.

    Parameters
    ----------
    source : AxisymmetricSource
        The base, with H_z < 0 at the top (see :func:`upright`).
    magnet : FiniteMagnet
    heights : array_like, shape (n,)
        Heights of the centre of mass, units of R.

    Returns
    -------
    ndarray, shape (n,)
        F_z, units of m0 g: the mass that hovers there (the finite-magnet Eq. 8).
    """
    h = np.atleast_1d(np.asarray(heights, dtype=float)).ravel()
    body, w = magnet.nodes(azimuthal_order=1)  # the integrand does not depend on the azimuth
    pts = (np.array([0.0, 0.0, 1.0]) * h[:, np.newaxis])[:, np.newaxis, :] + body[np.newaxis]
    _, G = field_and_gradient(source, pts.reshape(-1, 3))
    dBz_dz = G[:, 2, 2].reshape(h.size, body.shape[0])
    return magnet.moment * dBz_dz @ w


@dataclass(frozen=True, slots=True)
class AxialCoupling:
    """Lift and stiffnesses of the upright magnet on the axis (arrays over heights).

    Attributes
    ----------
    heights : ndarray, shape (n,)
        Centre of mass, units of R.
    lift : ndarray
        F_z, units of m0 g (the mass hovering there).
    k_zz : ndarray
        -dF_z/dz, units of m0 g/R (> 0: vertically stable).
    k_xx : ndarray
        -dF_x/dx, units of m0 g/R (the point dipole's mu H''/2).
    k_xa, k_ax : ndarray
        -dF_x/da (force per tilt) and -dtau_y/dx (torque per displacement), units of m0 g
        (the point dipole's mu H'/2); equal for a conservative coupling.
    k_aa : ndarray
        -dtau_y/da, torque per tilt, units of m0 g R (the point dipole's mu H).
    """

    heights: FloatArray
    lift: FloatArray
    k_zz: FloatArray
    k_xx: FloatArray
    k_xa: FloatArray
    k_ax: FloatArray
    k_aa: FloatArray

    @property
    def vertically_stable(self) -> FloatArray:
        """k_zz > 0 at each height."""
        return np.asarray(self.k_zz > 0.0)


def axial_coupling(
    source: Any, magnet: FiniteMagnet, heights: ArrayLike, *, azimuthal_order: int = 4
) -> AxialCoupling:
    """Lift and the stiffnesses k_zz, k_xx, k_xa, k_ax, k_aa at ``heights`` (see the class).

    Richardson-extrapolated central differences (steps 1e-3 and 5e-4, in R and rad) of the
    quadrature's force and torque; all poses in one field call. ``source`` as in
    :func:`axial_lift`.

    On the axis of an axisymmetric base the first derivatives of the force and torque
    integrands with respect to a lateral displacement or a tilt carry only the azimuthal
    modes 0, 1 and 2 (e.g. d2B_z/dx2 = [Delta_perp B_z + cos(2 phi)(...)]/2), which the
    trapezoid rule with ``azimuthal_order`` >= 3 nodes integrates exactly; the higher modes
    enter the differences at O(step^2) relative and cancel in the extrapolation. Hence the
    default 4, whatever the magnet's own azimuthal order (measured: 4 and 32 nodes agree to
    1e-10 relative in ``tests/test_finite_magnet.py``).
    """
    h = np.atleast_1d(np.asarray(heights, dtype=float)).ravel()
    n_h = h.size
    steps = np.array([_STEP, -_STEP, 0.5 * _STEP, -0.5 * _STEP])
    ez = np.array([0.0, 0.0, 1.0])
    # poses: 4 lateral displacements, then 4 tilts, per height
    pos = np.zeros((n_h, 8, 3))
    pos[:, :, 2] = h[:, np.newaxis]
    pos[:, :4, 0] = steps
    axes = np.tile(ez, (n_h, 8, 1))
    axes[:, 4:, 0] = np.sin(steps)
    axes[:, 4:, 2] = np.cos(steps)
    F, T = force_torque(
        source, magnet, pos.reshape(-1, 3), axes.reshape(-1, 3), azimuthal_order=azimuthal_order
    )
    F = F.reshape(n_h, 8, 3)
    T = T.reshape(n_h, 8, 3)

    def derivative(values: FloatArray) -> FloatArray:
        """Richardson from the four values at +h, -h, +h/2, -h/2 (last axis)."""
        coarse = (values[:, 0] - values[:, 1]) / (2.0 * _STEP)
        fine = (values[:, 2] - values[:, 3]) / _STEP
        return fine + (fine - coarse) / 3.0

    zs = h[:, np.newaxis] + steps[np.newaxis, :]
    Fz = axial_lift(source, magnet, zs.ravel()).reshape(n_h, 4)
    return AxialCoupling(
        heights=h,
        lift=axial_lift(source, magnet, h),
        k_zz=-derivative(Fz),
        k_xx=-derivative(F[:, :4, 0]),
        k_xa=-derivative(F[:, 4:, 0]),
        k_ax=-derivative(T[:, :4, 1]),
        k_aa=-derivative(T[:, 4:, 1]),
    )


def secular_coefficients(
    coupling: AxialCoupling, mass: ArrayLike, I1: ArrayLike, I3: ArrayLike
) -> SecularCoefficients:
    """Eq. (16) with the finite magnet's stiffnesses (see the module notes), vectorised.

    ``A4 = 2 m I1, A2 = -2 (k_xx I1 + m k_aa), A0 = 2 (k_xx k_aa - k_xa^2), B3 = -2 m I3,
    B1 = 2 k_xx I3``; with k_xx = mu H''/2, k_xa = mu H'/2, k_aa = mu H these are the
    paper's. The mixed stiffness is the mean of k_xa and k_ax (equal up to the differences'
    error). Masses in m0, moments of inertia in m0 R^2.
    """
    m = np.asarray(mass, dtype=float)
    i1, i3 = np.asarray(I1, dtype=float), np.asarray(I3, dtype=float)
    kxx, kaa = coupling.k_xx, coupling.k_aa
    kxa = 0.5 * (coupling.k_xa + coupling.k_ax)
    ones = np.ones_like(kxx)  # every coefficient with the shape of the heights
    return SecularCoefficients(
        A4=2.0 * m * i1 * ones,  # omega^4
        A2=-2.0 * (kxx * i1 + m * kaa),  # omega^2
        A0=2.0 * (kxx * kaa - kxa * kxa),  # omega^0
        B3=-2.0 * m * i3 * ones,  # Omega_s omega^3
        B1=2.0 * kxx * i3,  # Omega_s omega
    )


def _windows_from_kernel(rows: FloatArray) -> tuple[Window, ...]:
    return tuple(Window(float(lo), float(hi)) for lo, hi in rows if not np.isnan(lo))


def spin_windows(coupling: AxialCoupling, top: Top, index: int = 0) -> tuple[Window, ...]:
    """Exact spin windows (units of sqrt(g/R)) of ``top`` at ``coupling.heights[index]``.

    The top's mass, I1 and I3 are used as given (its moment is the magnet's). Empty when the
    hover is vertically unstable (k_zz <= 0) or no spin stabilises it.
    """
    one = AxialCoupling(*(np.atleast_1d(getattr(coupling, f))[index : index + 1] for f in _FIELDS))
    if not one.k_zz[0] > 0.0:
        return ()
    result = spin_window_kernel(secular_coefficients(one, top.mass, top.I1, top.I3))
    return _windows_from_kernel(result.windows[0])


_FIELDS = ("heights", "lift", "k_zz", "k_xx", "k_xa", "k_ax", "k_aa")


@dataclass(frozen=True, slots=True)
class AxialEquilibrium:
    """Where the upright finite magnet's lift balances the weight on the axis.

    Attributes
    ----------
    height : float
        Centre of mass, units of R.
    magnet_height : float
        Centre of the magnet (height + offset), units of R.
    vertical_stiffness : float
        k_zz = -dF_z/dz, units of m0 g/R.
    residual : float
        |F_z - m g|, units of m0 g.
    """

    height: float
    magnet_height: float
    vertical_stiffness: float
    residual: float

    @property
    def vertically_stable(self) -> bool:
        """k_zz > 0."""
        return self.vertical_stiffness > 0.0


def _default_range(source: Any, magnet: FiniteMagnet) -> tuple[float, float]:
    """Heights of the centre of mass with every node above z = 0 and inside the source's range."""
    from hovertop.equilibrium import heights_of

    lo, hi = heights_of(source)
    # the nodes reach t/2 + |offset| along the axis, plus the differences' steps (a tilt of
    # 1e-3 rad moves a node at radius b by 1e-3 b)
    reach = 0.5 * magnet.thickness + abs(magnet.offset) + 2.0 * _STEP * (1.0 + magnet.outer_radius)
    return max(lo, 0.0) + reach, hi - reach


def axial_equilibria(
    source: Any,
    magnet: FiniteMagnet,
    mass: float,
    height_range: tuple[float, float] | None = None,
    *,
    n_scan: int = 801,
) -> tuple[AxialEquilibrium, ...]:
    """All heights in ``height_range`` (units of R) where the lift equals ``mass`` (m0).

    Parameters
    ----------
    source : AxisymmetricSource
        The base, H_z < 0 at the top (see :func:`upright`).
    magnet : FiniteMagnet
    mass : float
        Mass of the top, units of m0.
    height_range : (float, float), optional
        Heights of the centre of mass searched; by default the source's own range (or
        hovertop.equilibrium's default), narrowed so that the magnet stays above z = 0.
    n_scan : int
        Scan points; each sign change of F_z - m g is refined by Brent's method (xtol 1e-13 R).

    Raises
    ------
    NoEquilibriumError
        If the lift never reaches the weight in the range (the message gives the largest lift).
    """
    m = require_positive("mass", mass, "m0")
    lo, hi = height_range if height_range is not None else _default_range(source, magnet)
    if not 0.0 < lo < hi:
        raise InvalidParameterError(
            f"height_range must satisfy 0 < low < high (units of R); got {(lo, hi)!r}."
        )
    grid = np.linspace(lo, hi, n_scan)
    residual = axial_lift(source, magnet, grid) - m
    roots = scanned_roots(lambda z: axial_lift(source, magnet, z) - m, grid, xtol=1e-13)
    if not roots:
        best = int(np.argmax(residual))
        raise NoEquilibriumError(
            f"the finite magnet's lift never holds mass {m:.6g} m0 between {lo:.4g} and "
            f"{hi:.4g} R: the largest lift is {residual[best] + m:.6g} m0, at "
            f"{grid[best]:.4g} R."
        )
    coupling = axial_coupling(source, magnet, roots)
    return tuple(
        AxialEquilibrium(
            height=z,
            magnet_height=z + magnet.offset,
            vertical_stiffness=float(coupling.k_zz[i]),
            residual=float(abs(coupling.lift[i] - m)),
        )
        for i, z in enumerate(roots)
    )


@dataclass(frozen=True, slots=True)
class FiniteMassWindow:
    """Masses (m0) that hover stably at some spin, and the heights (R) where they hover."""

    lower: float
    upper: float
    height_lower: float
    height_upper: float

    @property
    def tolerance_percent(self) -> float:
        """100 (m_max - m_min)/m_max (Eq. 19), percent."""
        return 100.0 * (self.upper - self.lower) / self.upper


def _has_window(source: Any, magnet: FiniteMagnet, top: Top, heights: FloatArray) -> FloatArray:
    """Whether a top of ``top``'s I1, I3 with the mass held at each height has a spin window."""
    c = axial_coupling(source, magnet, heights)
    mass = np.where(c.lift > 0.0, c.lift, 1.0)
    result = spin_window_kernel(secular_coefficients(c, mass, top.I1, top.I3))
    return np.asarray((c.lift > 0.0) & (c.k_zz > 0.0) & ~np.isnan(result.windows[:, 0, 0]))


def finite_mass_window(
    source: Any,
    magnet: FiniteMagnet,
    top: Top,
    near_height: float,
    *,
    span: float = 0.5,
    n_scan: int = 41,
    bisections: int = 24,
) -> FiniteMassWindow | None:
    """The mass window of the finite magnet, with I1 and I3 fixed (ballast at the centre of mass).

    At each height h of the centre of mass the mass that hovers is the lift m(h); the hover
    is stable at some spin if the generalised Eq. (16) has a window there. The heights with
    a window that lie closest to ``near_height`` (units of R) form an interval, found on
    ``n_scan`` points of ``near_height (1 -+ span)`` (clipped to the source's range) and
    refined by ``bisections`` bisections (to ~1e-9 R for the defaults); the masses over it
    are the window.
    Returns None when no height in the scan has a window. ``source`` as in :func:`axial_lift`.
    """
    h0 = require_positive("near_height", near_height, "R")
    lo, hi = _default_range(source, magnet)
    grid = np.linspace(max(lo, h0 * (1.0 - span)), min(hi, h0 * (1.0 + span)), n_scan)
    flags = _has_window(source, magnet, top, grid)
    if not np.any(flags):
        return None
    idx = np.nonzero(flags)[0]
    i0 = int(idx[np.argmin(np.abs(grid[idx] - h0))])
    i_lo, i_hi = next((i, j) for i, j in runs(flags) if i <= i0 <= j)

    # both edges bisected together (one field call per step); an edge at the scan's end stays
    inside, _ = bisect_edges(
        lambda h: _has_window(source, magnet, top, h),
        [grid[i_lo], grid[i_hi]],
        [grid[max(i_lo - 1, 0)], grid[min(i_hi + 1, n_scan - 1)]],
        max_rounds=bisections,
    )
    h_lo, h_hi = float(inside[0]), float(inside[1])
    masses = axial_lift(source, magnet, np.linspace(h_lo, h_hi, 201))
    return FiniteMassWindow(
        lower=float(masses.min()),
        upper=float(masses.max()),
        height_lower=h_lo,
        height_upper=h_hi,
    )


# --------------------------------------------------------------------------------------------
# The full model linearised (the independent check of the stiffness route)
# --------------------------------------------------------------------------------------------


def reduced_rhs(
    source: Any,
    magnet: FiniteMagnet,
    top: Top,
    position: FloatArray,
    axis: FloatArray,
    spin: float,
    q: FloatArray,
    gravity: ArrayLike = (0.0, 0.0, -1.0),
) -> FloatArray:
    """dq/dt of the full model in :mod:`hovertop.linearize`'s reduced coordinates, shape (k, 10).

    q = (dr, v, a, b, alpha, beta) about the pose (``position``, ``axis``) at spin Omega_s
    (units of sqrt(g/R)): n = (n0 + a e1 + b e2)/|.|, L = I3 Omega_s n + alpha e1 + beta e2.
    The force is the finite magnet's plus m ``gravity`` (units of g), the torque the finite
    magnet's about the centre of mass; I1, I3 and the mass from ``top``, the moment from
    ``magnet``. The equations are :mod:`hovertop.model`'s with the magnet's quadrature as the
    coupling (:func:`hovertop.linearize._reduced_rhs`, which holds L . n fixed).
    """
    nodes, weights = magnet.nodes()
    lin = _Linearisation(
        source,
        np.asarray(gravity, dtype=float),
        magnet.moment,
        np.array([top.mass]),
        np.array([top.I1]),
        np.array([top.I3]),
        np.asarray(position, dtype=float)[np.newaxis, :],
        np.asarray(axis, dtype=float)[np.newaxis, :],
        np.ascontiguousarray(nodes),
        np.ascontiguousarray(weights),
    )
    return _lin_reduced_rhs(lin, float(spin), np.asarray(q, dtype=float)[np.newaxis])[0]


def jacobian(source: Any, magnet: FiniteMagnet, top: Top, height: float, spin: float) -> FloatArray:
    """Jacobian (10, 10) of :func:`reduced_rhs` about the upright hover at ``height`` (R).

    Richardson-extrapolated central differences (steps 1e-3, 5e-4). ``top.mass`` should be
    the lift at ``height`` (an :class:`AxialEquilibrium`), else the point is no equilibrium.
    """
    s = require_real("spin", spin, "sqrt(g/R)")
    pos = np.array([0.0, 0.0, require_real("height", height, "R")])
    n0 = np.array([0.0, 0.0, 1.0])
    eye = np.eye(10)

    def central(step: float) -> FloatArray:
        q = np.concatenate([step * eye, -step * eye])
        f = reduced_rhs(source, magnet, top, pos, n0, s, q)
        return ((f[:10] - f[10:]) / (2.0 * step)).T

    coarse, fine = central(_STEP), central(0.5 * _STEP)
    return fine + (fine - coarse) / 3.0


def linear_modes(
    source: Any, magnet: FiniteMagnet, top: Top, height: float, spin: float
) -> LinearModes:
    """Eigenvalues of :func:`jacobian` and stability, judged as in :mod:`hovertop.linearize`."""
    lam = np.linalg.eigvals(jacobian(source, magnet, top, height, spin))
    scale = float(np.max(np.abs(lam)))
    growth = float(np.max(lam.real))
    freqs = np.sort(np.abs(lam.imag))[::-1][::2]
    return LinearModes(
        spin=float(spin),
        eigenvalues=lam,
        frequencies=freqs,
        growth_rate=growth,
        stable=bool(growth <= STABILITY_TOLERANCE * scale),
    )
