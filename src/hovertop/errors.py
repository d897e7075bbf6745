"""Exceptions and warnings raised by hovertop.

Every exception derives from :class:`HovertopError` *and* from the matching builtin, so that
both ``except ValueError`` and ``except HovertopError`` work.
"""

from __future__ import annotations

__all__ = [
    "AdiabaticApproximationWarning",
    "ForceBalanceWarning",
    "HovertopError",
    "HovertopWarning",
    "InvalidParameterError",
    "NoEquilibriumError",
    "VerticallyUnstableError",
]


class HovertopError(Exception):
    """Base class of every error hovertop raises on purpose."""


class InvalidParameterError(HovertopError, ValueError):
    """A parameter is outside its valid range (the message names it, its value and the range)."""


class NoEquilibriumError(HovertopError, ValueError):
    """No height exists at which the magnetic lift balances gravity (Eq. 8)."""


class VerticallyUnstableError(HovertopError, ValueError):
    """The hover point has H'' >= 0, so the vertical mode (Eq. 11) is unstable."""


class HovertopWarning(UserWarning):
    """Base class of hovertop's warnings."""


class ForceBalanceWarning(HovertopWarning):
    """The magnetic lift mu |dB/dz| differs from the weight m g by more than the tolerance."""


class AdiabaticApproximationWarning(HovertopWarning):
    """The conditions of the adiabatic approximation (spin >> precession >> lateral) fail."""
