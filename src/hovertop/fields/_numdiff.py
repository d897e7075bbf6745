"""Finite-difference derivatives shared by the field sources: central differences + Richardson.

Every source with a closed-form gradient uses it; this module is for the rest (a wrapped
magpylib object, an arbitrary on-axis profile function) and for the tests that check the
closed forms.

Accuracy. A central difference with step h has error ``c1 h^2 + c2 h^4 + ...`` (only even
powers). With ``levels`` steps ``h, h/2, ..., h/2^(levels-1)``, Richardson's tableau removes
the first ``levels - 1`` of these terms, so the truncation error is about
``(h/d)^(2 levels) |f|/d``, where d is the distance to the nearest singularity of the function
(for a field: the distance to the source). Rounding adds about ``delta / h`` to a first
derivative and ``delta / h^2`` to a second, where delta is the absolute error of f itself
(eps |f| at best; ~1e-13 |f| for the closed-form fields here), amplified by the tableau by a
factor below 2. With the defaults below (h = 1e-3 of the source's size L, 3 levels) and a
field accurate to 1e-13, a gradient at d >= 0.1 L is accurate to about 1e-10 |B|/L (measured:
<= 5e-10 relative to |G| over the magnets of ``tests/test_magnets.py``; 3e-11 relative at a
larger step, h = 1e-2 L, where truncation is still negligible at d >= 0.3 L).

Steps are made exactly representable at each point, ``h = (x + h) - x`` (galpy's trick), so
the difference quotient divides by the step actually taken.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from hovertop._validation import FloatArray
from hovertop.errors import InvalidParameterError

__all__ = ["DEFAULT_LEVELS", "DEFAULT_RELATIVE_STEP", "derivative", "gradient"]

#: Step as a fraction of the source's size (its largest dimension).
DEFAULT_RELATIVE_STEP = 1e-3
#: Richardson levels: steps h, h/2, h/4 -> truncation O(h^6).
DEFAULT_LEVELS = 3


def _check(step: float, levels: int) -> None:
    if not (np.isfinite(step) and step > 0.0):
        raise InvalidParameterError(f"step must be a finite number > 0; got {step!r}.")
    if isinstance(levels, bool) or not isinstance(levels, int) or not 1 <= levels <= 8:
        raise InvalidParameterError(f"levels must be an integer in [1, 8]; got {levels!r}.")


def _richardson(estimates: list[FloatArray]) -> FloatArray:
    """Extrapolate estimates at steps h, h/2, h/4, ... whose errors are even powers of h."""
    tableau = list(estimates)
    factor = 4.0
    for _ in range(1, len(estimates)):
        tableau = [
            tableau[i + 1] + (tableau[i + 1] - tableau[i]) / (factor - 1.0)
            for i in range(len(tableau) - 1)
        ]
        factor *= 4.0
    return tableau[0]


def gradient(
    field: Callable[[FloatArray], FloatArray],
    points: FloatArray,
    step: float,
    levels: int = DEFAULT_LEVELS,
) -> FloatArray:
    """Gradient ``G[k, i, j] = dF_i/dx_j`` of a vector field by Richardson central differences.

    Parameters
    ----------
    field : callable
        Maps points of shape (n, 3) to values of shape (n, 3) (any units).
    points : ndarray, shape (n, 3)
        Where to differentiate (same length unit as ``step``).
    step : float
        Largest step h (> 0); choose it relative to the source's size, e.g.
        ``DEFAULT_RELATIVE_STEP * size``.
    levels : int
        Number of step halvings in the Richardson tableau (1 = plain central difference).

    Returns
    -------
    ndarray, shape (n, 3, 3)
        Units of the field per unit length. Costs ``6 levels`` calls of ``field``.
    """
    _check(step, levels)
    pts = np.asarray(points, dtype=np.float64)
    out = np.empty((pts.shape[0], 3, 3))
    for j in range(3):
        estimates = []
        h = step
        for _ in range(levels):
            plus = pts.copy()
            minus = pts.copy()
            plus[:, j] = pts[:, j] + h
            minus[:, j] = pts[:, j] - h
            taken = plus[:, j] - minus[:, j]  # the step actually taken, exactly representable
            estimates.append((field(plus) - field(minus)) / taken[:, np.newaxis])
            h /= 2.0
        out[:, :, j] = _richardson(estimates)
    return out


def derivative(
    func: Callable[[FloatArray], FloatArray],
    x: FloatArray,
    order: int,
    step: float,
    levels: int = DEFAULT_LEVELS,
) -> FloatArray:
    """First or second derivative of a scalar function by Richardson central differences.

    Parameters
    ----------
    func : callable
        Maps an array of shape (n,) to shape (n,) (vectorised).
    x : ndarray, shape (n,)
        Abscissae (same unit as ``step``).
    order : {1, 2}
        Derivative order.
    step : float
        Largest step h (> 0).
    levels : int
        Richardson levels.

    Returns
    -------
    ndarray, shape (n,)
        ``f'(x)`` or ``f''(x)``. Higher orders are not offered: their rounding error grows
        like ``eps / h^order`` and no step makes them accurate; use a closed form or a
        Chebyshev expansion (:mod:`hovertop.fields.profile`).
    """
    _check(step, levels)
    if order not in (1, 2):
        raise InvalidParameterError(f"order must be 1 or 2 for finite differences; got {order!r}.")
    xs = np.asarray(x, dtype=np.float64)
    centre = func(xs) if order == 2 else np.zeros_like(xs)
    estimates = []
    h = step
    for _ in range(levels):
        plus = xs + h
        taken = plus - xs  # exactly representable step
        minus = xs - taken
        if order == 1:
            estimates.append((func(plus) - func(minus)) / (plus - minus))
        else:
            estimates.append((func(plus) - 2.0 * centre + func(minus)) / (taken * taken))
        h /= 2.0
    return _richardson(estimates)
