"""How the top's magnet couples to the field: one pluggable piece of the equations of motion.

A coupling is a set of nodes fixed in the top (body frame: axis along +z, relative to the
centre of mass, units of R) with weights that sum to 1; node q carries the moment
``weights[q] mu n``, and the force and torque (about the centre of mass) are summed over the
nodes in :func:`hovertop.model.force_torque`. The flights (both integrators), the statics and
the linearisation of a :class:`~hovertop.dynamics.System` all use the one it holds.

- :class:`PointDipole` (the default): the paper's point dipole at the centre of mass (Eqs. 3-4).
- :class:`OffsetDipole`: a point dipole at ``r + offset n``; the torque gains the lever arm
  ``offset n x F``.
- :class:`Quadrature`: the finite magnet's volume quadrature, e.g.
  ``Quadrature.of(FiniteMagnet(...))`` (:class:`hovertop.finite_magnet.FiniteMagnet`); its
  nodes include the magnet's own offset.

The top's moment is the :class:`~hovertop.top.Top`'s; a coupling carries geometry only.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from hovertop._validation import FloatArray, require_real
from hovertop.errors import InvalidParameterError

__all__ = ["POINT_DIPOLE", "Coupling", "OffsetDipole", "PointDipole", "Quadrature", "nodes_of"]


class Coupling(Protocol):
    """What a coupling provides: body-frame nodes (N, 3), units of R; weights (N,) summing to 1."""

    def body_nodes(self) -> tuple[FloatArray, FloatArray]:
        """(nodes, weights) as C-contiguous float arrays."""
        ...


@dataclass(frozen=True, slots=True)
class PointDipole:
    """The paper's point dipole at the centre of mass (one node at the origin, weight 1)."""

    def body_nodes(self) -> tuple[FloatArray, FloatArray]:
        """One node at (0, 0, 0) with weight 1."""
        return np.zeros((1, 3)), np.ones(1)


#: The paper's coupling, the default of :class:`hovertop.dynamics.System`.
POINT_DIPOLE = PointDipole()


@dataclass(frozen=True, slots=True)
class OffsetDipole:
    """A point dipole at ``offset`` (units of R) along the axis from the centre of mass.

    Positive ``offset``: the dipole sits on the side n points to. The force is evaluated at
    ``r + offset n`` and the torque about the centre of mass is ``mu n x H + offset n x F``.
    """

    offset: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "offset", require_real("offset", self.offset, "R"))

    def body_nodes(self) -> tuple[FloatArray, FloatArray]:
        """One node at (0, 0, offset) with weight 1."""
        return np.array([[0.0, 0.0, self.offset]]), np.ones(1)


@dataclass(frozen=True, slots=True, eq=False)
class Quadrature:
    """Any body-frame quadrature: nodes (N, 3), units of R, and weights (N,) summing to 1.

    Build it from a finite magnet with :meth:`of`. Compared by identity (it holds arrays).
    """

    nodes: FloatArray = field(repr=False)
    weights: FloatArray = field(repr=False)
    label: str = "quadrature"

    def __post_init__(self) -> None:
        nodes = np.ascontiguousarray(np.asarray(self.nodes, dtype=float))
        weights = np.ascontiguousarray(np.asarray(self.weights, dtype=float))
        if nodes.ndim != 2 or nodes.shape[1] != 3 or weights.shape != (nodes.shape[0],):
            raise InvalidParameterError(
                "nodes must have shape (N, 3) and weights shape (N,); got shapes "
                f"{nodes.shape} and {weights.shape}."
            )
        if nodes.shape[0] == 0 or not (np.all(np.isfinite(nodes)) and np.all(np.isfinite(weights))):
            raise InvalidParameterError("nodes and weights must be finite and non-empty.")
        if abs(float(np.sum(weights)) - 1.0) > 1e-12:
            raise InvalidParameterError(
                f"weights must sum to 1 (volume fractions); got sum {float(np.sum(weights))!r}."
            )
        object.__setattr__(self, "nodes", nodes)
        object.__setattr__(self, "weights", weights)

    @classmethod
    def of(cls, magnet: object, azimuthal_order: int | None = None) -> Quadrature:
        """The quadrature of a finite magnet (anything with ``nodes(azimuthal_order)``)."""
        nodes_fn = getattr(magnet, "nodes", None)
        if not callable(nodes_fn):
            raise InvalidParameterError(
                f"magnet must have a nodes() method (a hovertop.finite_magnet.FiniteMagnet); "
                f"got {magnet!r}."
            )
        points, weights = nodes_fn(azimuthal_order)
        return cls(points, weights, label=repr(magnet))

    def body_nodes(self) -> tuple[FloatArray, FloatArray]:
        """The nodes and weights."""
        return self.nodes, self.weights


def nodes_of(coupling: object) -> tuple[FloatArray, FloatArray]:
    """Checked (nodes, weights) of a coupling, as C-contiguous float64 arrays."""
    fn = getattr(coupling, "body_nodes", None)
    if not callable(fn):
        raise InvalidParameterError(
            "coupling must be a hovertop.coupling coupling (PointDipole(), OffsetDipole(d), "
            f"Quadrature.of(magnet)); got {coupling!r}."
        )
    nodes, weights = fn()
    return (
        np.ascontiguousarray(np.asarray(nodes, dtype=np.float64)),
        np.ascontiguousarray(np.asarray(weights, dtype=np.float64)),
    )
