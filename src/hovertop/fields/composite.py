"""Sources built from other sources: sums (:class:`Superposition`) and tilts (:class:`Tilted`).

hovertop has one family of field sources, in the paper's units
(:class:`~hovertop.fields.base.FieldSource`: ``field(points)`` with points in R and fields in
H0). Real magnets and coils are SI specs (:mod:`hovertop.fields.magnets`,
:mod:`hovertop.fields.profile`) that convert into that family at the edge
(:mod:`hovertop.fields.edge`, every factor from :mod:`hovertop.units`).

Both combinators are written once, in the paper's units: ``field``, ``gradient``,
``field_and_gradient`` (and, for a sum of axisymmetric sources, ``axial_derivatives`` and
``axial_field``). A sum or tilt of SI specs is itself an SI spec: its ``in_paper_units(scales)``
is the sum or tilt of its members' paper-units sources, and its ``field_si``/``gradient_si``/...
are the shared SI edge (that source evaluated in :data:`~hovertop.units.SI_UNITS`). The two
families cannot be mixed in one sum (a source in tesla must not be handed by mistake to code
that expects the paper's units): convert the SI members with ``in_paper_units(scales)`` first.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from hovertop._validation import FloatArray, require_finite_array, require_points, require_real
from hovertop.errors import InvalidParameterError
from hovertop.fields.base import AxialField, AxisymmetricSource, FieldSource
from hovertop.fields.edge import (
    InPaperUnits,
    SIAxisymmetricSource,
    SIFieldSource,
    _SIAxialMethods,
    _SIMethods,
    require_order,
    to_paper_units,
)
from hovertop.units import Quantity, Scales

__all__ = [
    "InPaperUnits",
    "SIAxisymmetricSource",
    "SIFieldSource",
    "Superposition",
    "Tilted",
]

# An orthogonal matrix must satisfy |R^T R - 1| below this (rounding of a user-built matrix).
_ORTHOGONALITY_TOL = 1e-10


def _name(source: object) -> str:
    return type(source).__name__


def _family(source: object) -> str | None:
    """The family of a combinator's member: "si", "paper", or None (not a field source)."""
    if isinstance(source, Superposition | Tilted):
        return "si" if source._si else "paper"
    if isinstance(source, FieldSource):
        return "paper"
    if isinstance(source, SIFieldSource):
        return "si"
    return None


def _field_and_gradient(source: Any, pts: FloatArray) -> tuple[FloatArray, FloatArray]:
    both = getattr(source, "field_and_gradient", None)
    if callable(both):
        H, G = both(pts)
        return H, G
    return source.field(pts), source.gradient(pts)


# --------------------------------------------------------------------------------------------
# Superposition
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Superposition(_SIAxialMethods):
    """The sum of several field sources (fields and gradients add: Maxwell's equations are linear).

    Parameters
    ----------
    sources : sequence of sources
        Either all sources of the paper's units (``field``, ``gradient``,
        ``field_and_gradient`` and, when all are axisymmetric, ``axial_derivatives`` and
        ``axial_field`` are offered) or all SI specs (then the sum is an SI spec:
        ``field_si``, ``gradient_si``, ``field_and_gradient_si``, ``axial_derivatives_si``,
        ``size_m`` and ``in_paper_units(scales)``, the sum of the members' paper-units
        sources). A hole is a member with the opposite polarisation. At least one source.

    Notes
    -----
    Axisymmetric members must share the z axis for ``axial_derivatives`` to mean the on-axis
    derivatives of the sum (every source in :mod:`hovertop.fields.magnets` lies on the z axis;
    only :class:`Tilted` moves one off it, and it has no on-axis derivatives).
    """

    sources: tuple[Any, ...]
    _si: bool = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if isinstance(self.sources, str) or not isinstance(self.sources, Sequence):
            raise InvalidParameterError(
                f"sources must be a sequence of field sources; got {_name(self.sources)}."
            )
        members = tuple(self.sources)
        if not members:
            raise InvalidParameterError("sources must hold at least one source; got ().")
        families = [_family(s) for s in members]
        if None in families or len(set(families)) > 1:
            kinds = ", ".join(
                f"{_name(s)} ({'SI' if f == 'si' else 'dimensionless' if f else 'no field'})"
                for s, f in zip(members, families, strict=True)
            )
            raise InvalidParameterError(
                "sources must be all SI sources or all dimensionless sources; got "
                f"{kinds}. Convert the SI sources with source.in_paper_units(scales) to mix "
                "them with dimensionless ones."
            )
        object.__setattr__(self, "sources", members)
        object.__setattr__(self, "_si", families[0] == "si")

    def _require(self, si: bool, method: str) -> None:
        if si != self._si:
            family = "SI" if self._si else "dimensionless"
            raise InvalidParameterError(
                f"{method} needs {'SI' if si else 'dimensionless'} sources; this "
                f"Superposition holds {family} sources."
            )

    def _require_si(self, method: str) -> None:
        self._require(True, method)

    def _to_paper(self, scales: Scales) -> Superposition:
        return Superposition(tuple(to_paper_units(s, scales) for s in self.sources))

    def field(self, points: ArrayLike) -> FloatArray:
        """Field (units of H0) at ``points`` (units of R): the sum of the members' fields."""
        self._require(False, "field")
        pts = require_points("points", points, "R")
        return sum((s.field(pts) for s in self.sources[1:]), self.sources[0].field(pts))

    def gradient(self, points: ArrayLike) -> FloatArray:
        """Gradient (units of H0/R) at ``points``; shape (n, 3, 3)."""
        self._require(False, "gradient")
        pts = require_points("points", points, "R")
        return sum((s.gradient(pts) for s in self.sources[1:]), self.sources[0].gradient(pts))

    def field_and_gradient(self, points: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Field (H0) and gradient (H0/R) in one pass of each member's kernel."""
        self._require(False, "field_and_gradient")
        pts = require_points("points", points, "R")
        H, G = _field_and_gradient(self.sources[0], pts)
        for s in self.sources[1:]:
            h, g = _field_and_gradient(s, pts)
            H, G = H + h, G + g
        return H, G

    def axial_derivatives(self, heights: ArrayLike, order: int = 2) -> FloatArray:
        """Sum of the members' on-axis ``d^k H_z/dz^k`` (H0/R^k); shape (order + 1, n)."""
        self._require(False, "axial_derivatives")
        for i, s in enumerate(self.sources):
            if not isinstance(s, AxisymmetricSource):
                raise InvalidParameterError(
                    f"sources[{i}] must be axisymmetric (give on-axis derivatives) for "
                    f"axial_derivatives of the sum; got {_name(s)}."
                )
        order = require_order(order)
        z = require_finite_array("heights", heights, "R").ravel()
        return sum(
            (s.axial_derivatives(z, order) for s in self.sources[1:]),
            self.sources[0].axial_derivatives(z, order),
        )

    def axial_field(self, height: float) -> AxialField:
        """H, H', H'' on the axis at ``height`` (units of R)."""
        H, dH, d2H = self.axial_derivatives([require_real("height", height, "R")], 2)[:, 0]
        return AxialField(H=float(H), dH=float(dH), d2H=float(d2H))

    @property
    def size_m(self) -> float:
        """The largest member's size, m (SI members only: the natural length unit of the sum)."""
        self._require(True, "size_m")
        return max(float(s.size_m) for s in self.sources)


# --------------------------------------------------------------------------------------------
# Tilted
# --------------------------------------------------------------------------------------------


def _as_rotation_matrix(rotation: Any) -> FloatArray:
    if hasattr(rotation, "as_matrix"):  # scipy.spatial.transform.Rotation
        rotation = rotation.as_matrix()
    matrix = require_finite_array("rotation", rotation)
    if matrix.shape != (3, 3):
        raise InvalidParameterError(
            f"rotation must be a 3x3 rotation matrix or a scipy Rotation; got shape {matrix.shape}."
        )
    deviation = float(np.max(np.abs(matrix.T @ matrix - np.eye(3))))
    if deviation > _ORTHOGONALITY_TOL or np.linalg.det(matrix) <= 0.0:
        raise InvalidParameterError(
            f"rotation must be a proper rotation (R^T R = 1 within {_ORTHOGONALITY_TOL:g}, "
            f"det R = +1); got |R^T R - 1| = {deviation:.3g}, det R = "
            f"{np.linalg.det(matrix):.6g}."
        )
    return matrix


@dataclass(frozen=True, slots=True)
class Tilted(_SIMethods):
    """A source rotated rigidly about a pivot point (a tilted or misaligned base).

    Parameters
    ----------
    source : field source
        A source of the paper's units, or an SI spec (then the tilt is an SI spec:
        ``field_si``, ``gradient_si``, ``field_and_gradient_si`` and ``in_paper_units(scales)``,
        the tilt of the source's paper-units source about the converted pivot).
    rotation : array_like, shape (3, 3), or scipy.spatial.transform.Rotation
        Proper rotation R applied to the source (active: the source's axis ``e_z`` ends up
        along ``R e_z``).
    pivot : array_like, shape (3,)
        Fixed point of the rotation, in the source's length unit (m for SI sources, R for
        dimensionless ones). Default: the origin.

    Notes
    -----
    With ``x' = R^T (x - p) + p`` the tilted source has

    .. math:: B(x) = R\\,B_0(x'), \\qquad G(x) = R\\,G_0(x')\\,R^T,

    where ``G[k, i, j] = dB_i/dx_j``. A tilted source is not axisymmetric about z, so it has no
    ``axial_derivatives``; its linearisation comes from ``gradient`` (numerically).
    """

    source: Any
    rotation: Any
    pivot: Any = (0.0, 0.0, 0.0)
    _matrix: FloatArray = field(init=False, repr=False, compare=False)
    _pivot: FloatArray = field(init=False, repr=False, compare=False)
    _si: bool = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        family = _family(self.source)
        if family is None:
            raise InvalidParameterError(
                f"source must be a field source (SI or dimensionless); got {_name(self.source)}."
            )
        object.__setattr__(self, "_si", family == "si")
        matrix = _as_rotation_matrix(self.rotation)
        pivot = require_finite_array("pivot", self.pivot)
        if pivot.shape != (3,):
            raise InvalidParameterError(f"pivot must have shape (3,); got shape {pivot.shape}.")
        object.__setattr__(self, "rotation", tuple(map(tuple, matrix.tolist())))
        object.__setattr__(self, "pivot", tuple(pivot.tolist()))
        object.__setattr__(self, "_matrix", matrix)
        object.__setattr__(self, "_pivot", pivot)

    @classmethod
    def by_angle(
        cls,
        source: Any,
        angle_rad: float,
        axis: ArrayLike = (1.0, 0.0, 0.0),
        pivot: ArrayLike = (0.0, 0.0, 0.0),
    ) -> Tilted:
        """Tilt ``source`` by ``angle_rad`` (radians) about ``axis`` through ``pivot``.

        The matrix is Rodrigues' ``cos t 1 + sin t [n]_x + (1 - cos t) n n^T`` (right-handed).
        """
        angle = require_real("angle_rad", angle_rad, "rad")
        n = require_finite_array("axis", axis)
        norm = float(np.linalg.norm(n)) if n.shape == (3,) else 0.0
        if norm == 0.0:
            raise InvalidParameterError(f"axis must be a non-zero 3-vector; got {axis!r}.")
        n = n / norm
        cross = np.array([[0.0, -n[2], n[1]], [n[2], 0.0, -n[0]], [-n[1], n[0], 0.0]])
        matrix = (
            math.cos(angle) * np.eye(3)
            + math.sin(angle) * cross
            + (1.0 - math.cos(angle)) * np.outer(n, n)
        )
        return cls(source, matrix, pivot)

    def _local(self, pts: FloatArray) -> FloatArray:
        # x' = R^T (x - p) + p, written for row vectors
        return (pts - self._pivot) @ self._matrix + self._pivot

    def _rotate_field(self, local_field: FloatArray) -> FloatArray:
        return local_field @ self._matrix.T

    def _rotate_gradient(self, local_gradient: FloatArray) -> FloatArray:
        R = self._matrix
        return np.einsum("ia,nab,jb->nij", R, local_gradient, R)

    def _require(self, si: bool, method: str) -> None:
        if si != self._si:
            raise InvalidParameterError(
                f"{method} needs a{'n SI' if si else ' dimensionless'} source; this Tilted "
                f"wraps {_name(self.source)}."
            )

    def _require_si(self, method: str) -> None:
        self._require(True, method)

    def _to_paper(self, scales: Scales) -> Tilted:
        pivot = scales.from_si(Quantity.LENGTH, self._pivot)
        return Tilted(to_paper_units(self.source, scales), self._matrix, pivot)

    def field(self, points: ArrayLike) -> FloatArray:
        """Field (units of H0) at ``points`` (shape (n, 3), units of R)."""
        self._require(False, "field")
        pts = require_points("points", points, "R")
        return self._rotate_field(self.source.field(self._local(pts)))

    def gradient(self, points: ArrayLike) -> FloatArray:
        """Gradient (units of H0/R) at ``points``; shape (n, 3, 3)."""
        self._require(False, "gradient")
        pts = require_points("points", points, "R")
        return self._rotate_gradient(self.source.gradient(self._local(pts)))

    def field_and_gradient(self, points: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Field (H0) and gradient (H0/R) in one pass of the source's kernel."""
        self._require(False, "field_and_gradient")
        pts = require_points("points", points, "R")
        H, G = _field_and_gradient(self.source, self._local(pts))
        return self._rotate_field(H), self._rotate_gradient(G)
