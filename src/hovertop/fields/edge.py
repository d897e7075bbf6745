"""The SI edge of the field sources: SI specs, and the one place their units are converted.

hovertop has one family of field sources, in the paper's units
(:class:`~hovertop.fields.base.FieldSource`: positions in R, fields in H0 = B0). Real magnets
and coils are described by **SI specs** (dimensions in metres, polarisation in tesla, current
in amperes) whose ``in_paper_units(scales)`` builds the source of that family with every
number converted by :class:`hovertop.units.Scales`; the kernels, the combinators
(:class:`~hovertop.fields.composite.Superposition`, :class:`~hovertop.fields.composite.Tilted`)
and the compiled tables exist once, in the paper's units.

An SI spec's own SI methods (``field_si``, ``gradient_si``, ``field_and_gradient_si``,
``axial_derivatives_si``) are a thin edge written once here (:class:`_SIMethods`): they build
the spec's paper-units source in :data:`~hovertop.units.SI_UNITS` (R = 1 m, B0 = 1 T, where
every factor is exactly 1, so the SI values are those of the kernel bit for bit), evaluate it,
and convert with ``Scales.from_si``/``to_si``. No other module converts a field source's units.

Sources that exist only in SI (a magpylib object, a user's own class with ``field_si``) are
seen in the paper's units through :class:`InPaperUnits`, which converts points and fields the
same way.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike

from hovertop._validation import FloatArray, require_finite_array, require_points, require_real
from hovertop.errors import InvalidParameterError
from hovertop.fields.base import AxialField, AxisymmetricSource
from hovertop.units import SI_UNITS, Quantity, Scales

__all__ = [
    "InPaperUnits",
    "SIAxisymmetricSource",
    "SIFieldSource",
    "require_order",
    "to_paper_units",
]


@runtime_checkable
class SIFieldSource(Protocol):
    """A source in SI units: points in metres, flux density B in tesla, gradients in T/m."""

    def field_si(self, points_m: ArrayLike) -> FloatArray:
        """B at ``points_m`` (shape (n, 3), m); shape (n, 3), T."""
        ...

    def gradient_si(self, points_m: ArrayLike) -> FloatArray:
        """``dB_i/dx_j`` at ``points_m`` (shape (n, 3), m); shape (n, 3, 3), T/m."""
        ...

    def field_and_gradient_si(self, points_m: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Both at once (one pass of the kernel): shapes (n, 3) in T and (n, 3, 3) in T/m."""
        ...


@runtime_checkable
class SIAxisymmetricSource(SIFieldSource, Protocol):
    """An SI source that gives the on-axis derivatives ``d^k B_z/dz^k`` (T/m^k)."""

    def axial_derivatives_si(self, heights_m: ArrayLike, order: int = 2) -> FloatArray:
        """``d^k B_z/dz^k`` at ``(0, 0, heights_m)`` for ``k = 0..order``; shape (order + 1, n)."""
        ...


def require_order(order: Any) -> int:
    """``order`` as an int >= 0, or one clear line."""
    if isinstance(order, bool) or not isinstance(order, int | np.integer) or order < 0:
        raise InvalidParameterError(f"order must be an integer >= 0; got {order!r}.")
    return int(order)


def _name(source: object) -> str:
    return type(source).__name__


def require_scales(scales: Any) -> Scales:
    """``scales`` if it is a :class:`~hovertop.units.Scales`, else one clear line."""
    if not isinstance(scales, Scales):
        raise InvalidParameterError(f"scales must be a hovertop.units.Scales; got {_name(scales)}.")
    return scales


def to_paper_units(source: Any, scales: Scales) -> Any:
    """An SI source in the paper's units of ``scales``: the spec's own paper-units source, or,
    for a source known only through ``field_si`` (magpylib, a user's class), its
    :class:`InPaperUnits` view."""
    if isinstance(source, _SIMethods):
        return source._to_paper(require_scales(scales))
    return InPaperUnits(source, scales)


# --------------------------------------------------------------------------------------------
# The SI methods of an SI spec, written once
# --------------------------------------------------------------------------------------------


class _SIMethods:
    """``field_si``/``gradient_si``/``field_and_gradient_si``/``in_paper_units`` of an SI spec.

    A spec implements ``_to_paper(scales)`` (its source in the paper's units of ``scales``);
    everything here is that source evaluated in :data:`~hovertop.units.SI_UNITS`. Mixin, no
    state. ``_require_si(method)`` lets a combinator refuse the SI methods when its members are
    not SI specs.
    """

    __slots__ = ()

    def _to_paper(self, scales: Scales) -> Any:
        raise NotImplementedError

    def _require_si(self, method: str) -> None:
        """Raise if ``method`` (an SI method) does not apply (default: it always does)."""

    def _si_source(self, method: str) -> Any:
        self._require_si(method)
        return self._to_paper(SI_UNITS)

    def field_si(self, points_m: ArrayLike) -> FloatArray:
        """Flux density B at ``points_m``.

        Parameters
        ----------
        points_m : array_like, shape (n, 3) or (3,)
            Cartesian points, m.

        Returns
        -------
        ndarray, shape (n, 3)
            B, T.
        """
        source = self._si_source("field_si")
        pts = require_points("points_m", points_m, "m")
        H = source.field(SI_UNITS.from_si(Quantity.LENGTH, pts))
        return SI_UNITS.to_si(Quantity.FIELD, np.asarray(H, dtype=np.float64))

    def gradient_si(self, points_m: ArrayLike) -> FloatArray:
        """Gradient ``G[k, i, j] = dB_i/dx_j`` at ``points_m`` (shape (n, 3), m).

        Returns
        -------
        ndarray, shape (n, 3, 3)
            T/m.
        """
        source = self._si_source("gradient_si")
        pts = require_points("points_m", points_m, "m")
        G = source.gradient(SI_UNITS.from_si(Quantity.LENGTH, pts))
        return SI_UNITS.to_si(Quantity.FIELD_GRADIENT, np.asarray(G, dtype=np.float64))

    def field_and_gradient_si(self, points_m: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """B (shape (n, 3), T) and ``dB_i/dx_j`` (shape (n, 3, 3), T/m) in one kernel pass."""
        source = self._si_source("field_and_gradient_si")
        pts = require_points("points_m", points_m, "m")
        H, G = source.field_and_gradient(SI_UNITS.from_si(Quantity.LENGTH, pts))
        return (
            SI_UNITS.to_si(Quantity.FIELD, np.asarray(H, dtype=np.float64)),
            SI_UNITS.to_si(Quantity.FIELD_GRADIENT, np.asarray(G, dtype=np.float64)),
        )

    def in_paper_units(self, scales: Scales) -> Any:
        """This source in the paper's units of ``scales`` (lengths in R, fields in B0).

        Returns the source of the paper-units family (a ``MagnetizedCylinder`` for a
        ``CylinderMagnet``, a ``CurrentLoop`` for a ``CircularCoil``, a ``Superposition`` of the
        members' sources for a ``Superposition``, ...), every number converted by ``scales``.
        """
        self._require_si("in_paper_units")
        return self._to_paper(require_scales(scales))


class _SIAxialMethods(_SIMethods):
    """:class:`_SIMethods` plus ``axial_derivatives_si`` (for specs that lie on the z axis)."""

    __slots__ = ()

    def axial_derivatives_si(self, heights_m: ArrayLike, order: int = 2) -> FloatArray:
        """On-axis ``d^k B_z/dz^k`` at ``(0, 0, heights_m)`` for ``k = 0..order``.

        Parameters
        ----------
        heights_m : array_like, shape (n,)
            Heights, m (inside a magnet is allowed).
        order : int
            Highest derivative.

        Returns
        -------
        ndarray, shape (order + 1, n)
            T/m^k (closed form, or a profile's expansion).
        """
        source = self._si_source("axial_derivatives_si")
        order = require_order(order)
        z = require_finite_array("heights_m", heights_m, "m").ravel()
        derivs = source.axial_derivatives(SI_UNITS.from_si(Quantity.LENGTH, z), order)
        return SI_UNITS.axial_derivatives_to_si(np.asarray(derivs, dtype=np.float64))


# --------------------------------------------------------------------------------------------
# Any SI source seen in the paper's units
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class InPaperUnits:
    """An SI source seen in the paper's units: positions in R, fields in B0 (Scales).

    Parameters
    ----------
    source : SIFieldSource
        Any source with ``field_si``/``gradient_si`` (metres, tesla).
    scales : Scales
        The unit system: ``R = scales.length_m`` and ``B0 = scales.field_T``.

    Notes
    -----
    For an SI spec of hovertop (every class in :mod:`hovertop.fields.magnets` and
    :mod:`hovertop.fields.profile`, and their superpositions and tilts) this is its
    ``in_paper_units(scales)`` source (:attr:`paper`), and every method delegates to it. For a
    source known only in SI (a magpylib object, a user's class), ``field(x) = field_si(x R) /
    B0``, ``gradient(x) = gradient_si(x R) R / B0`` and ``axial_derivatives(h)[k] =
    axial_derivatives_si(h R)[k] R^k / B0``, with every factor from ``scales``. Outside magnets
    B = mu0 H, so ``field`` is the paper's H in units of H0 = B0/mu0. The paper's sign convention
    (H < 0 above the base, the top's moment up) holds for a base whose polarisation points down.

    ``axial_derivatives`` and ``axial_field`` exist only for an axisymmetric source; otherwise
    they raise :class:`InvalidParameterError`.
    """

    source: SIFieldSource
    scales: Scales
    paper: Any = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.source, SIFieldSource):
            raise InvalidParameterError(
                "source must be an SI field source (with field_si, gradient_si and "
                f"field_and_gradient_si); got {_name(self.source)}. Dimensionless sources "
                "are already in the paper's units."
            )
        require_scales(self.scales)
        paper = self.source._to_paper(self.scales) if isinstance(self.source, _SIMethods) else None
        object.__setattr__(self, "paper", paper)

    @property
    def height_range(self) -> tuple[float, float] | None:
        """Heights (units of R) where the wrapped source is defined, if it is limited (a
        measured profile is known only between its lowest and highest reading)."""
        if self.paper is not None:
            return getattr(self.paper, "height_range", None)
        lo = getattr(self.source, "z_min_m", None)
        hi = getattr(self.source, "z_max_m", None)
        if lo is None or hi is None:
            return None
        length = Quantity.LENGTH
        return (
            self.scales.from_si(length, max(float(lo), 1e-9)),
            self.scales.from_si(length, float(hi)),
        )

    def field(self, points: ArrayLike) -> FloatArray:
        """Field at ``points`` (shape (n, 3), units of R); shape (n, 3), units of H0."""
        pts = require_points("points", points, "R")
        if self.paper is not None:
            return np.asarray(self.paper.field(pts), dtype=np.float64)
        B = self.source.field_si(self.scales.to_si(Quantity.LENGTH, pts))
        return self.scales.from_si(Quantity.FIELD, np.asarray(B, dtype=np.float64))

    def gradient(self, points: ArrayLike) -> FloatArray:
        """Gradient ``dH_i/dx_j`` at ``points`` (units of R); shape (n, 3, 3), units of H0/R."""
        pts = require_points("points", points, "R")
        if self.paper is not None:
            return np.asarray(self.paper.gradient(pts), dtype=np.float64)
        G = self.source.gradient_si(self.scales.to_si(Quantity.LENGTH, pts))
        return self.scales.from_si(Quantity.FIELD_GRADIENT, np.asarray(G, dtype=np.float64))

    def field_and_gradient(self, points: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """``field`` and ``gradient`` from one pass of the kernel."""
        pts = require_points("points", points, "R")
        if self.paper is not None:
            H, G = self.paper.field_and_gradient(pts)
            return np.asarray(H, dtype=np.float64), np.asarray(G, dtype=np.float64)
        B, G = self.source.field_and_gradient_si(self.scales.to_si(Quantity.LENGTH, pts))
        return (
            self.scales.from_si(Quantity.FIELD, np.asarray(B, dtype=np.float64)),
            self.scales.from_si(Quantity.FIELD_GRADIENT, np.asarray(G, dtype=np.float64)),
        )

    def axial_derivatives(self, heights: ArrayLike, order: int = 2) -> FloatArray:
        """On-axis ``d^k H_z/dz^k`` for ``k = 0..order``; shape (order + 1, n), H0/R^k."""
        axisymmetric = (
            isinstance(self.paper, AxisymmetricSource)
            if self.paper is not None
            else isinstance(self.source, SIAxisymmetricSource)
        )
        if not axisymmetric:
            raise InvalidParameterError(
                f"source must be axisymmetric (have axial_derivatives_si) for on-axis "
                f"derivatives; got {_name(self.source)}."
            )
        order = require_order(order)
        z = require_finite_array("heights", heights, "R").ravel()
        if self.paper is not None:
            return np.asarray(self.paper.axial_derivatives(z, order), dtype=np.float64)
        si = self.source.axial_derivatives_si(  # type: ignore[attr-defined]
            self.scales.to_si(Quantity.LENGTH, z), order
        )
        return self.scales.axial_derivatives_from_si(np.asarray(si, dtype=np.float64))

    def axial_field(self, height: float) -> AxialField:
        """H, H', H'' on the axis at ``height`` (units of R): the paper's Eq. (2) inputs."""
        H, dH, d2H = self.axial_derivatives([require_real("height", height, "R")], 2)[:, 0]
        return AxialField(H=float(H), dH=float(dH), d2H=float(d2H))
