"""The field-source protocol and the geometry shared by axisymmetric sources.

Units: positions in units of R (the base radius), fields in units of H0 (so that the paper's
loop has H(0) = -H0 at its centre), gradients in H0/R. Arrays of points have shape ``(n, 3)``;
fields come back as ``(n, 3)`` and gradients as ``(n, 3, 3)`` with ``G[k, i, j] = dH_i/dx_j``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from hovertop._validation import FloatArray, require_finite_array, require_points, require_real
from hovertop.errors import InvalidParameterError

__all__ = [
    "AxialField",
    "AxialKernelMethods",
    "AxisymmetricSource",
    "CylindricalField",
    "FieldSource",
    "KernelMethods",
    "cartesian_field",
    "cartesian_gradient",
    "near_axis_field",
]


@dataclass(frozen=True, slots=True)
class AxialField:
    """On-axis field H and its first two axial derivatives at one point (the paper's Eq. 2).

    Attributes
    ----------
    H : float
        Vertical field at the hover point, units of H0 (negative in the paper's convention, where
        the field points down and the top's moment up).
    dH : float
        dH/dz, units of H0/R (positive for an upward magnetic force on the top).
    d2H : float
        d^2H/dz^2, units of H0/R^2 (negative for vertical stability, Eq. 11).
    """

    H: float
    dH: float
    d2H: float

    def __post_init__(self) -> None:
        for name in ("H", "dH", "d2H"):
            object.__setattr__(self, name, require_real(name, getattr(self, name)))

    @property
    def is_homogeneous(self) -> bool:
        """True when H' = H'' = 0 (the paper's homogeneous-field comparison)."""
        return self.dH == 0.0 and self.d2H == 0.0


@runtime_checkable
class FieldSource(Protocol):
    """Anything that gives the magnetic field and its gradient at points (units of H0, R)."""

    def field(self, points: ArrayLike) -> FloatArray:
        """Field H at ``points`` (shape (n, 3)), units of H0; returns shape (n, 3)."""
        ...

    def gradient(self, points: ArrayLike) -> FloatArray:
        """Gradient ``dH_i/dx_j`` at ``points`` (shape (n, 3)), units of H0/R; shape (n, 3, 3)."""
        ...


@runtime_checkable
class AxisymmetricSource(FieldSource, Protocol):
    """A field source symmetric about the z axis, which gives its on-axis derivatives."""

    def axial_derivatives(self, heights: ArrayLike, order: int = 2) -> FloatArray:
        """``d^k H_z/dz^k`` on the axis for ``k = 0..order``; shape (order + 1, n)."""
        ...

    def axial_field(self, height: float) -> AxialField:
        """H, H', H'' at one height on the axis."""
        ...


class KernelMethods:
    """``field``, ``gradient``, ``field_and_gradient`` of a source from its ``_evaluate``.

    Mixin (no state) of the paper-units sources: ``_evaluate(pts, want_field, want_gradient)``
    returns the field (n, 3) in H0 and the gradient (n, 3, 3) in H0/R at validated points in R.
    """

    __slots__ = ()

    def _evaluate(
        self, pts: FloatArray, want_field: bool, want_gradient: bool
    ) -> tuple[FloatArray, FloatArray]:
        raise NotImplementedError

    def field(self, points: ArrayLike) -> FloatArray:
        """Field at ``points`` (shape (n, 3), units of R); shape (n, 3), units of H0."""
        return self._evaluate(require_points("points", points, "R"), True, False)[0]

    def gradient(self, points: ArrayLike) -> FloatArray:
        """Gradient ``dH_i/dx_j`` at ``points`` (units of R); shape (n, 3, 3), units of H0/R."""
        return self._evaluate(require_points("points", points, "R"), False, True)[1]

    def field_and_gradient(self, points: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """``field`` and ``gradient`` from one pass of the kernel."""
        return self._evaluate(require_points("points", points, "R"), True, True)


class AxialKernelMethods(KernelMethods):
    """:class:`KernelMethods` plus ``axial_derivatives``/``axial_field`` from ``_axial``.

    ``_axial(z, order)`` returns ``d^k H_z/dz^k`` (H0/R^k), ``k = 0..order``, at validated
    heights ``z`` (R) on the axis.
    """

    __slots__ = ()

    def _axial(self, z: FloatArray, order: int) -> FloatArray:
        raise NotImplementedError

    def axial_derivatives(self, heights: ArrayLike, order: int = 2) -> FloatArray:
        """On-axis ``d^k H_z/dz^k`` for ``k = 0..order``; shape (order + 1, n), units H0/R^k.

        ``heights`` (shape (n,)) are in units of R, inside a magnet allowed.
        """
        if isinstance(order, bool) or not isinstance(order, int | np.integer) or order < 0:
            raise InvalidParameterError(f"order must be an integer >= 0; got {order!r}.")
        return self._axial(require_finite_array("heights", heights, "R").ravel(), int(order))

    def axial_field(self, height: float) -> AxialField:
        """H, H', H'' on the axis at ``height`` (units of R): the paper's Eq. (2) inputs."""
        H, dH, d2H = self.axial_derivatives([require_real("height", height, "R")], 2)[:, 0]
        return AxialField(H=float(H), dH=float(dH), d2H=float(d2H))


@dataclass(frozen=True, slots=True)
class CylindricalField:
    """Field and first derivatives of an axisymmetric source in cylindrical components.

    ``H_rho_over_rho`` is H_rho/rho, kept separately so that the axis (rho = 0) is regular.
    """

    H_rho: FloatArray
    H_z: FloatArray
    dH_rho_drho: FloatArray
    dH_rho_dz: FloatArray
    dH_z_drho: FloatArray
    dH_z_dz: FloatArray
    H_rho_over_rho: FloatArray


def near_axis_field(rho: FloatArray, derivatives: FloatArray) -> CylindricalField:
    """Field near the axis from the on-axis derivatives (series generalising Eq. 2).

    Parameters
    ----------
    rho : ndarray, shape (n,)
        Distance from the axis, units of R.
    derivatives : ndarray, shape (K, n)
        ``d^k H/dz^k`` on the axis at the points' heights, ``k = 0..K-1``, units of H0/R^k.

    Returns
    -------
    CylindricalField

    Notes
    -----
    Because the Cartesian components of a source-free field are harmonic, the field of an
    axisymmetric source follows from its on-axis profile H(z):

    .. math::
        H_z = \\sum_k \\frac{(-1)^k}{(k!)^2} \\left(\\frac{\\rho}{2}\\right)^{2k} H^{(2k)}, \\qquad
        H_\\rho = \\sum_k \\frac{(-1)^{k+1}}{k!(k+1)!} \\left(\\frac{\\rho}{2}\\right)^{2k+1}
        H^{(2k+1)}.

    Keeping the terms through second order in rho and z gives the paper's Eq. (2). The series
    converges for rho below the distance to the nearest source singularity; the truncation error
    is of the order of the first omitted term.
    """
    n_terms = derivatives.shape[0]
    half = rho / 2.0
    K = n_terms // 2  # number of terms k with H^(2k+1) available
    k = np.arange(K, dtype=float)
    fact = _FACTORIALS[: K + 1]
    c_even = (-1.0) ** k / fact[:K] ** 2  # (-1)^k / (k!)^2
    c_odd = (-1.0) ** (k + 1) / (fact[:K] * fact[1 : K + 1])  # (-1)^(k+1) / (k! (k+1)!)
    powers = half[np.newaxis, :] ** np.arange(2 * K + 1)[:, np.newaxis]  # (rho/2)^j, j = 0..2K
    p2k = powers[0 : 2 * K : 2]  # (rho/2)^(2k)
    d_even = derivatives[0 : 2 * K : 2]  # H^(2k)
    d_odd = derivatives[1 : 2 * K + 1 : 2]  # H^(2k+1)
    H_z = np.einsum("k,kn,kn->n", c_even, p2k, d_even)
    dHz_dz = np.einsum("k,kn,kn->n", c_even, p2k, d_odd)
    # d/drho (rho/2)^(2k) = k (rho/2)^(2k-1); the k = 0 term vanishes
    dHz_drho = np.einsum("k,kn,kn->n", c_even[1:] * k[1:], powers[1 : 2 * K - 1 : 2], d_even[1:])
    H_rho_over_rho = np.einsum("k,kn,kn->n", 0.5 * c_odd, p2k, d_odd)
    dHrho_drho = np.einsum("k,kn,kn->n", 0.5 * c_odd * (2 * k + 1), p2k, d_odd)
    even_next = derivatives[2 : 2 * K + 2 : 2]  # H^(2k+2), may be one shorter than K
    m = even_next.shape[0]
    dHrho_dz = np.einsum("k,kn,kn->n", c_odd[:m], powers[1 : 2 * m : 2], even_next)
    return CylindricalField(
        H_rho=H_rho_over_rho * rho,
        H_z=H_z,
        dH_rho_drho=dHrho_drho,
        dH_rho_dz=dHrho_dz,
        dH_z_drho=dHz_drho,
        dH_z_dz=dHz_dz,
        H_rho_over_rho=H_rho_over_rho,
    )


def _factorial(k: int) -> float:
    result = 1.0
    for i in range(2, k + 1):
        result *= i
    return result


_FACTORIALS = np.array([_factorial(k) for k in range(40)])  # 0! .. 39!


def _azimuth(points: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """rho, cos(phi), sin(phi) of Cartesian points; on the axis phi = 0 by convention."""
    x, y = points[:, 0], points[:, 1]
    rho = np.hypot(x, y)
    on_axis = rho == 0.0
    # scale x, y by their larger magnitude first so that subnormal inputs keep full precision
    big = np.maximum(np.abs(x), np.abs(y))
    safe = np.where(on_axis, 1.0, big)
    xs, ys = x / safe, y / safe
    norm = np.where(on_axis, 1.0, np.hypot(xs, ys))
    cos_phi = np.where(on_axis, 1.0, xs / norm)
    sin_phi = np.where(on_axis, 0.0, ys / norm)
    return rho, cos_phi, sin_phi


def cartesian_field(points: FloatArray, cyl: CylindricalField) -> FloatArray:
    """Cartesian field (n, 3) from cylindrical components at ``points``."""
    _, c, s = _azimuth(points)
    return np.stack([cyl.H_rho * c, cyl.H_rho * s, cyl.H_z], axis=-1)


def cartesian_gradient(points: FloatArray, cyl: CylindricalField) -> FloatArray:
    """Cartesian gradient ``G[k, i, j] = dH_i/dx_j`` (n, 3, 3) from cylindrical derivatives."""
    _, c, s = _azimuth(points)
    a = cyl.dH_rho_drho
    b = cyl.H_rho_over_rho
    grad = np.empty((points.shape[0], 3, 3))
    grad[:, 0, 0] = a * c * c + b * s * s
    grad[:, 0, 1] = (a - b) * c * s
    grad[:, 1, 0] = grad[:, 0, 1]
    grad[:, 1, 1] = a * s * s + b * c * c
    grad[:, 0, 2] = cyl.dH_rho_dz * c
    grad[:, 1, 2] = cyl.dH_rho_dz * s
    grad[:, 2, 0] = cyl.dH_z_drho * c
    grad[:, 2, 1] = cyl.dH_z_drho * s
    grad[:, 2, 2] = cyl.dH_z_dz
    return grad
