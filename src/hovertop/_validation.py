"""Input checks with one message template: ``"{name} must be {requirement}; got {value!r}."``.

Checks never use ``assert`` (asserts vanish under ``python -O``) and reject ``bool`` where a
number is expected, so that no user sees a NumPy traceback for bad input.
"""

from __future__ import annotations

import math
from numbers import Real
from typing import Any

import numpy as np
import numpy.typing as npt

from hovertop.errors import InvalidParameterError

FloatArray = npt.NDArray[np.float64]


def _message(name: str, requirement: str, value: Any, unit: str | None) -> str:
    unit_text = f" (units of {unit})" if unit else ""
    return f"{name} must be {requirement}{unit_text}; got {value!r}."


def require_real(name: str, value: Any, unit: str | None = None) -> float:
    """Return ``value`` as a finite float, or raise :class:`InvalidParameterError`."""
    if isinstance(value, bool) or not isinstance(value, Real | np.floating | np.integer):
        raise InvalidParameterError(_message(name, "a finite real number", value, unit))
    result = float(value)
    if not math.isfinite(result):
        raise InvalidParameterError(_message(name, "a finite real number", value, unit))
    return result


def require_positive(name: str, value: Any, unit: str | None = None) -> float:
    """Return ``value`` as a float if it is finite and > 0."""
    result = require_real(name, value, unit)
    if result <= 0.0:
        raise InvalidParameterError(_message(name, "> 0", value, unit))
    return result


def require_nonnegative(name: str, value: Any, unit: str | None = None) -> float:
    """Return ``value`` as a float if it is finite and >= 0."""
    result = require_real(name, value, unit)
    if result < 0.0:
        raise InvalidParameterError(_message(name, ">= 0", value, unit))
    return result


def require_in_range(
    name: str,
    value: Any,
    low: float,
    high: float,
    unit: str | None = None,
    *,
    closed: bool = True,
) -> float:
    """Return ``value`` as a float if it lies in ``[low, high]`` (or ``(low, high)``)."""
    result = require_real(name, value, unit)
    inside = low <= result <= high if closed else low < result < high
    if not inside:
        brackets = ("[", "]") if closed else ("(", ")")
        requirement = f"in {brackets[0]}{low:g}, {high:g}{brackets[1]}"
        raise InvalidParameterError(_message(name, requirement, value, unit))
    return result


def require_finite_array(name: str, value: Any, unit: str | None = None) -> FloatArray:
    """Return ``value`` as a float64 array if every entry is finite."""
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise InvalidParameterError(
            _message(name, "an array of real numbers", value, unit)
        ) from None
    if not np.all(np.isfinite(array)):
        raise InvalidParameterError(_message(name, "finite everywhere", value, unit))
    return array


def require_points(name: str, value: Any, unit: str | None = None) -> FloatArray:
    """Return ``value`` as a finite (n, 3) array; a single point becomes shape (1, 3)."""
    array = require_finite_array(name, value, unit)
    if array.ndim == 1 and array.shape == (3,):
        array = array[np.newaxis, :]
    if array.ndim != 2 or array.shape[1] != 3:
        raise InvalidParameterError(
            f"{name} must have shape (n, 3) (Cartesian points); got shape {array.shape}."
        )
    return array
