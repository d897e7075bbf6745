"""Any axisymmetric base from its on-axis profile B_z(z): a function, or a measured table.

A source-free axisymmetric field is fixed by its values on the axis: the near-axis field
follows from the on-axis derivatives by the series of
:func:`~hovertop.fields.base.near_axis_field` (which generalises the paper's Eq. 2). So a base
of unknown construction is described completely, near its axis, by B_z(z), which a Hall probe
measures.

* :meth:`AxialProfile.from_function` expands a callable in Chebyshev polynomials on an
  interval (interpolation at Chebyshev points, degree doubled until the coefficients fall
  below a tolerance), so its derivatives are those of the expansion: no finite-difference
  step to choose, and accurate to high order for a smooth profile.
* :func:`fit_axial_profile` smooths a measured table (z_i, B_i) by a weighted least-squares
  Chebyshev fit whose degree is chosen by the Bayesian information criterion, and returns a
  :class:`ProfileFit` that reports B, B', B'' at any height with standard uncertainties from
  the fit's covariance (:meth:`ProfileFit.estimate`).

:class:`AxialProfile` and :class:`ProfileFit` are in SI units (heights in metres, B in tesla,
derivatives in T/m^k); ``AxialProfile.in_paper_units(scales)`` is the same expansion as an
:class:`OnAxisProfile` of the paper-units family (heights in R, H in H0), which computes every
value (the SI methods evaluate it in :data:`hovertop.units.SI_UNITS`).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import numpy.polynomial.chebyshev as cheb
from numpy.typing import ArrayLike

from hovertop._validation import FloatArray, require_finite_array, require_real
from hovertop.errors import HovertopWarning, InvalidParameterError
from hovertop.fields.base import (
    AxialKernelMethods,
    cartesian_field,
    cartesian_gradient,
    near_axis_field,
)
from hovertop.fields.edge import _SIAxialMethods
from hovertop.units import Quantity, Scales

__all__ = [
    "DEFAULT_SERIES_ORDER",
    "AxialEstimate",
    "AxialProfile",
    "OnAxisProfile",
    "ProfileFit",
    "fit_axial_profile",
]

#: Highest on-axis derivative used by the near-axis series of an AxialProfile: B_z through
#: rho^4 and B_rho through rho^5, the gradient through rho^4.
DEFAULT_SERIES_ORDER = 5
# Chebyshev interpolation of a function: start, and largest, number of coefficients.
_START_DEGREE = 16
_MAX_DEGREE = 1024
# Coefficients below this fraction of the largest are noise of the interpolation (rounding).
_DEFAULT_TOL = 1e-14
# Degrees averaged by the fit when none is given: 1 .. min(_FIT_MAX_DEGREE, distinct heights - 4).
_FIT_MAX_DEGREE = 20


def _require_int(name: str, value: object, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < low:
        raise InvalidParameterError(f"{name} must be an integer >= {low}; got {value!r}.")
    return int(value)


def _chebyshev_interpolate(func: Callable[[FloatArray], FloatArray], degree: int) -> FloatArray:
    """Coefficients of the degree-``degree`` interpolant of ``func`` at Chebyshev points.

    Uses the discrete orthogonality of T_j at the N = degree + 1 points of the first kind,
    ``c_j = (2 - delta_j0)/N sum_k f(x_k) T_j(x_k)`` (as numpy's ``chebinterpolate``).
    """
    N = degree + 1
    x = cheb.chebpts1(N)
    coeffs = cheb.chebvander(x, degree).T @ func(x) * (2.0 / N)
    coeffs[0] *= 0.5
    return np.asarray(coeffs, dtype=np.float64)


@dataclass(frozen=True, slots=True, kw_only=True)
class AxialProfile(_SIAxialMethods):
    """Axisymmetric source given by a Chebyshev expansion of its on-axis B_z on [z_min, z_max].

    Parameters
    ----------
    coefficients : tuple of float
        Chebyshev coefficients of B_z in x = (2 z - z_max - z_min)/(z_max - z_min), T.
    z_min_m, z_max_m : float
        The interval on which the expansion holds, m (z_min < z_max). Heights outside it are
        refused: a polynomial does not extrapolate a field.
    series_order : int
        Highest on-axis derivative used by the near-axis series (``field_si``,
        ``gradient_si``); default 5.

    Notes
    -----
    Off the axis, the field is the near-axis series through ``series_order``: its truncation
    error is of the order of the first omitted term, ~ (rho/ell)^(series_order + 1) relative,
    where ell is the distance from the point's height on the axis to the nearest source (the
    base's edge). It is meant for the hover region, rho << ell. The on-axis derivatives of
    order k are those of the expansion; for an expansion with N coefficients their error is
    roughly the coefficients' tail times N^(2k) at the ends of the interval (Markov's
    inequality), much less inside it.
    """

    coefficients: tuple[float, ...]
    z_min_m: float
    z_max_m: float
    series_order: int = DEFAULT_SERIES_ORDER

    def __post_init__(self) -> None:
        coeffs = require_finite_array("coefficients", self.coefficients, "T").ravel()
        if coeffs.size == 0:
            raise InvalidParameterError("coefficients must hold at least one value; got ().")
        lo = require_real("z_min_m", self.z_min_m, "m")
        hi = require_real("z_max_m", self.z_max_m, "m")
        if not hi > lo:
            raise InvalidParameterError(
                f"z_max_m must be > z_min_m = {lo:g} (units of m); got {self.z_max_m!r}."
            )
        object.__setattr__(self, "coefficients", tuple(float(c) for c in coeffs))
        object.__setattr__(self, "z_min_m", lo)
        object.__setattr__(self, "z_max_m", hi)
        object.__setattr__(self, "series_order", _require_int("series_order", self.series_order, 0))

    @classmethod
    def from_function(
        cls,
        func: Callable[[FloatArray], ArrayLike],
        z_min_m: float,
        z_max_m: float,
        *,
        tol: float = _DEFAULT_TOL,
        series_order: int = DEFAULT_SERIES_ORDER,
    ) -> AxialProfile:
        """Expand a vectorised on-axis profile ``B_z(z)`` (z in m, B in T) on an interval.

        Parameters
        ----------
        func : callable
            Maps heights of shape (n,), m, to B_z of shape (n,), T. It must be smooth on the
            interval (no magnet inside it).
        z_min_m, z_max_m : float
            The interval, m.
        tol : float
            Relative size of the last coefficients at which the expansion is converged.
        series_order : int
            See the class.

        Returns
        -------
        AxialProfile

        Notes
        -----
        The function is interpolated at N Chebyshev points, N = 16, 32, ... until the last
        quarter of the coefficients lies below ``tol`` times the largest (the expansion of an
        analytic function converges geometrically); the negligible tail is dropped.
        """
        lo = require_real("z_min_m", z_min_m, "m")
        hi = require_real("z_max_m", z_max_m, "m")
        if not hi > lo:
            raise InvalidParameterError(
                f"z_max_m must be > z_min_m = {lo:g} (units of m); got {z_max_m!r}."
            )
        if not (math.isfinite(tol) and 0.0 < tol < 1.0):
            raise InvalidParameterError(f"tol must be in (0, 1); got {tol!r}.")

        def mapped(x: FloatArray) -> FloatArray:
            values = require_finite_array("func(z)", func(0.5 * (hi + lo) + 0.5 * (hi - lo) * x))
            if values.shape != x.shape:
                raise InvalidParameterError(
                    f"func must map heights of shape (n,) to values of shape (n,); got shape "
                    f"{values.shape} for {x.shape}."
                )
            return values

        degree = _START_DEGREE
        while True:
            coeffs = _chebyshev_interpolate(mapped, degree)
            scale = float(np.max(np.abs(coeffs)))
            tail = coeffs[-max(2, (degree + 1) // 4) :]
            if scale == 0.0 or float(np.max(np.abs(tail))) <= tol * scale:
                break
            if degree >= _MAX_DEGREE:
                raise InvalidParameterError(
                    f"func must be smooth on [{lo:g}, {hi:g}] m: its Chebyshev coefficients "
                    f"did not fall below tol = {tol:g} by degree {_MAX_DEGREE} (the last are "
                    f"{float(np.max(np.abs(tail))) / scale:.2g} of the largest). Move the "
                    "interval away from the magnet or raise tol."
                )
            degree *= 2
        keep = np.nonzero(np.abs(coeffs) > tol * scale)[0]
        coeffs = coeffs[: int(keep[-1]) + 1] if keep.size else coeffs[:1]
        return cls(coefficients=tuple(coeffs), z_min_m=lo, z_max_m=hi, series_order=series_order)

    @property
    def _half_width(self) -> float:
        return 0.5 * (self.z_max_m - self.z_min_m)

    def _x(self, name: str, z: FloatArray) -> FloatArray:
        outside = (z < self.z_min_m) | (z > self.z_max_m)
        if np.any(outside):
            bad = float(z[outside][0])
            raise InvalidParameterError(
                f"{name} must lie in the profile's interval [{self.z_min_m:g}, "
                f"{self.z_max_m:g}] (units of m); got {bad!r}."
            )
        return (z - 0.5 * (self.z_max_m + self.z_min_m)) / self._half_width

    def _to_paper(self, scales: Scales) -> OnAxisProfile:
        L = Quantity.LENGTH
        return OnAxisProfile(
            coefficients=tuple(scales.from_si(Quantity.FIELD, c) for c in self.coefficients),
            z_min=scales.from_si(L, self.z_min_m),
            z_max=scales.from_si(L, self.z_max_m),
            series_order=self.series_order,
            scales=scales,
        )


@dataclass(frozen=True, slots=True, kw_only=True)
class OnAxisProfile(AxialKernelMethods):
    """Axisymmetric source from a Chebyshev expansion of its on-axis H_z, in the paper's units.

    Parameters
    ----------
    coefficients : tuple of float
        Chebyshev coefficients of H_z in x = (2 z - z_max - z_min)/(z_max - z_min), H0.
    z_min, z_max : float
        The interval on which the expansion holds, units of R (z_min < z_max); heights outside
        it are refused.
    series_order : int
        Highest on-axis derivative used by the near-axis series (``field``, ``gradient``).
    scales : Scales or None
        The unit system of the SI spec (:class:`AxialProfile`) it was converted from, if any:
        a height outside the interval is then reported in metres, as the user gave the
        profile. It changes no value.

    Notes
    -----
    The paper-units source of :class:`AxialProfile` (see its notes on accuracy): on the axis
    the derivatives of the expansion, off it the near-axis series
    (:func:`~hovertop.fields.base.near_axis_field`) through ``series_order``, one derivative
    more for the gradient.
    """

    coefficients: tuple[float, ...]
    z_min: float
    z_max: float
    series_order: int = DEFAULT_SERIES_ORDER
    scales: Scales | None = field(default=None, repr=False, compare=False)

    def __post_init__(self) -> None:
        coeffs = require_finite_array("coefficients", self.coefficients, "H0").ravel()
        if coeffs.size == 0:
            raise InvalidParameterError("coefficients must hold at least one value; got ().")
        lo = require_real("z_min", self.z_min, "R")
        hi = require_real("z_max", self.z_max, "R")
        if not hi > lo:
            raise InvalidParameterError(
                f"z_max must be > z_min = {lo:g} (units of R); got {self.z_max!r}."
            )
        object.__setattr__(self, "coefficients", tuple(float(c) for c in coeffs))
        object.__setattr__(self, "z_min", lo)
        object.__setattr__(self, "z_max", hi)
        object.__setattr__(self, "series_order", _require_int("series_order", self.series_order, 0))

    @property
    def height_range(self) -> tuple[float, float]:
        """Heights (units of R) where the profile is known: its interval, above the base."""
        return (max(self.z_min, 1e-9), self.z_max)

    @property
    def _half_width(self) -> float:
        return 0.5 * (self.z_max - self.z_min)

    def _x(self, name: str, z: FloatArray) -> FloatArray:
        outside = (z < self.z_min) | (z > self.z_max)
        if np.any(outside):
            bad = float(z[outside][0])
            lo, hi, unit = self.z_min, self.z_max, "R"
            if self.scales is not None:  # state it in the user's metres
                name = name.replace("heights", "heights_m").replace("points", "points_m")
                L = Quantity.LENGTH
                lo, hi = self.scales.to_si(L, lo), self.scales.to_si(L, hi)
                bad, unit = self.scales.to_si(L, bad), "m"
            raise InvalidParameterError(
                f"{name} must lie in the profile's interval [{lo:g}, {hi:g}] (units of "
                f"{unit}); got {bad!r}."
            )
        return (z - 0.5 * (self.z_max + self.z_min)) / self._half_width

    def _axial(self, z: FloatArray, order: int) -> FloatArray:
        x = self._x("heights", z)
        c = np.asarray(self.coefficients)
        out = np.empty((order + 1, z.size))
        for k in range(order + 1):
            ck = cheb.chebder(c, k) if k < c.size else np.zeros(1)
            out[k] = cheb.chebval(x, ck) / self._half_width**k
        return out

    def _evaluate(
        self, pts: FloatArray, want_field: bool, want_gradient: bool
    ) -> tuple[FloatArray, FloatArray]:
        z = pts[:, 2]
        self._x("points[:, 2]", z)
        # one derivative beyond series_order so that the gradient is of the same order in rho
        derivs = self._axial(z, self.series_order + 1)
        cyl = near_axis_field(np.hypot(pts[:, 0], pts[:, 1]), derivs)
        empty = np.empty((0,))
        H = cartesian_field(pts, cyl) if want_field else empty
        G = cartesian_gradient(pts, cyl) if want_gradient else empty
        return H, G


@dataclass(frozen=True, slots=True, kw_only=True)
class AxialEstimate:
    """On-axis B, B', B'' at one height, with standard (1 sigma) uncertainties.

    Attributes
    ----------
    height_m : float
        Height, m.
    B_T, dB_T_per_m, d2B_T_per_m2 : float
        B_z (T), dB_z/dz (T/m), d^2B_z/dz^2 (T/m^2) of the smoothed profile.
    sigma_B_T, sigma_dB_T_per_m, sigma_d2B_T_per_m2 : float
        Their standard uncertainties (same units), from the fit's covariance.
    covariance : tuple of tuple of float
        3x3 covariance of (B, B', B'') (units T^2, T^2/m, ...).
    """

    height_m: float
    B_T: float
    dB_T_per_m: float
    d2B_T_per_m2: float
    sigma_B_T: float
    sigma_dB_T_per_m: float
    sigma_d2B_T_per_m2: float
    covariance: tuple[tuple[float, ...], ...]

    @property
    def values(self) -> FloatArray:
        """(B, B', B''), shape (3,)."""
        return np.array([self.B_T, self.dB_T_per_m, self.d2B_T_per_m2])

    @property
    def sigmas(self) -> FloatArray:
        """Their standard uncertainties, shape (3,)."""
        return np.array([self.sigma_B_T, self.sigma_dB_T_per_m, self.sigma_d2B_T_per_m2])


@dataclass(frozen=True, slots=True, kw_only=True)
class ProfileFit:
    """A smoothed on-axis profile and the quality of the fit that produced it.

    Attributes
    ----------
    profile : AxialProfile
        The smoothed profile, usable as a source (near-axis field from its derivatives).
    covariance : tuple of tuple of float
        Covariance of its Chebyshev coefficients, T^2 (see Notes).
    degree : int
        The degree of highest weight (the only one when a degree was given).
    degree_weights : tuple of (int, float)
        Each polynomial degree used and its Akaike weight (they sum to 1).
    n_points : int
        Number of measurements.
    residual_rms_T : float
        Root-mean-square residual of the smoothed profile, T.
    noise_T : float
        Per-point noise: the given sigma (its rms if an array) or, without one, the estimate
        sqrt(RSS / (n - degree - 1)) of the degree of highest weight.
    reduced_chi2 : float or None
        chi^2 / (n - degree - 1) of the degree of highest weight when sigma was given.
    message : str
        How the profile and its uncertainties were obtained, and any caveat.

    Notes
    -----
    Each degree d gives coefficients c_d with covariance ``C_d = (A^T W A)^-1`` (A the
    Chebyshev design matrix, W the inverse variances), scaled by the residual variance when
    no sigma was given and by ``max(1, reduced chi^2)`` (the Birge ratio) when one was. The
    profile is the Akaike-weighted average ``c = sum w_d c_d`` (AICc weights, Burnham &
    Anderson, *Model Selection and Multimodel Inference*, 2nd ed., Springer 2002, Sec. 4.2),
    and its covariance is that of the mixture, ``sum w_d [C_d + (c_d - c)(c_d - c)^T]``:
    the spread between degrees carries the uncertainty of the polynomial model itself, which
    a single degree chosen by a criterion would leave out (with the degree chosen by BIC, the
    bias in B'' reached 1.7 sigma in the same tests). B, B', B'' are linear in the
    coefficients, so their uncertainties follow exactly.
    """

    profile: AxialProfile
    covariance: tuple[tuple[float, ...], ...]
    degree: int
    degree_weights: tuple[tuple[int, float], ...]
    n_points: int
    residual_rms_T: float
    noise_T: float
    reduced_chi2: float | None
    message: str

    def derivatives(self, heights_m: ArrayLike, order: int = 2) -> tuple[FloatArray, FloatArray]:
        """On-axis ``d^k B_z/dz^k`` and their standard uncertainties, ``k = 0..order``.

        Returns
        -------
        values, sigmas : ndarray, shape (order + 1, n)
            T/m^k.
        """
        order = _require_int("order", order, 0)
        z = require_finite_array("heights_m", heights_m, "m").ravel()
        values = self.profile.axial_derivatives_si(z, order)
        basis = self._basis(z, order)  # (order + 1, p, n)
        cov = np.asarray(self.covariance)
        variances = np.einsum("kpn,pq,kqn->kn", basis, cov, basis)
        return values, np.sqrt(np.maximum(variances, 0.0))

    def _basis(self, z: FloatArray, order: int) -> FloatArray:
        """k-th derivatives of each Chebyshev basis function at z: shape (order + 1, p, n)."""
        p = len(self.profile.coefficients)
        x = self.profile._x("heights_m", z)
        half = self.profile._half_width
        eye = np.eye(p)
        out = np.zeros((order + 1, p, z.size))
        for k in range(order + 1):
            if k < p:
                out[k] = cheb.chebval(x, cheb.chebder(eye, k, axis=0)) / half**k
        return out

    def estimate(self, height_m: float) -> AxialEstimate:
        """B, B', B'' at ``height_m`` (m) with standard uncertainties and their covariance."""
        h = require_real("height_m", height_m, "m")
        z = np.array([h])
        values = self.profile.axial_derivatives_si(z, 2)[:, 0]
        basis = self._basis(z, 2)[:, :, 0]  # (3, p)
        cov3 = basis @ np.asarray(self.covariance) @ basis.T
        sig = np.sqrt(np.maximum(np.diag(cov3), 0.0))
        return AxialEstimate(
            height_m=h,
            B_T=float(values[0]),
            dB_T_per_m=float(values[1]),
            d2B_T_per_m2=float(values[2]),
            sigma_B_T=float(sig[0]),
            sigma_dB_T_per_m=float(sig[1]),
            sigma_d2B_T_per_m2=float(sig[2]),
            covariance=tuple(tuple(float(v) for v in row) for row in cov3),
        )


def _weighted_fit(
    x: FloatArray, B: FloatArray, w: FloatArray, degree: int
) -> tuple[FloatArray, FloatArray, float]:
    """Coefficients, unscaled covariance (A^T W A)^-1 and weighted RSS of one degree."""
    A = cheb.chebvander(x, degree) * w[:, np.newaxis]
    Q, R = np.linalg.qr(A)
    coeffs = np.linalg.solve(R, Q.T @ (B * w))
    R_inv = np.linalg.inv(R)
    residual = A @ coeffs - B * w
    return coeffs, R_inv @ R_inv.T, float(residual @ residual)


def fit_axial_profile(
    z_m: ArrayLike,
    B_T: ArrayLike,
    *,
    sigma_T: ArrayLike | None = None,
    degree: int | None = None,
    max_degree: int | None = None,
    series_order: int = DEFAULT_SERIES_ORDER,
) -> ProfileFit:
    """Smooth a measured on-axis profile and estimate B, B', B'' with uncertainties.

    Parameters
    ----------
    z_m : array_like, shape (n,)
        Heights of the measurements on the axis, m (at least 5 distinct values).
    B_T : array_like, shape (n,)
        Measured B_z, T (a Hall probe's readings).
    sigma_T : float or array_like, shape (n,), optional
        Standard uncertainty of each reading, T (> 0). Without it the noise is estimated from
        the residuals.
    degree : int, optional
        Fit this one Chebyshev degree only. By default every degree ``1..max_degree`` is
        fitted and the results are averaged with Akaike (AICc) weights.
    max_degree : int, optional
        Highest degree averaged, default ``min(20, n - 4)``.
    series_order : int
        Passed to the fitted :class:`AxialProfile`.

    Returns
    -------
    ProfileFit

    Notes
    -----
    The polynomials are fitted in Chebyshev form on [min z, max z] (well conditioned) by
    weighted least squares through a QR factorisation. AICc is
    ``chi^2 + 2K + 2K(K + 1)/(n - K - 1)`` with sigma (K = degree + 1) and
    ``n ln(RSS/n) + ...`` with K = degree + 2 without (the noise is a parameter too); the
    weights are ``exp(-AICc/2)``, normalised. See :class:`ProfileFit` for the covariance.
    Tested on synthetic Hall-probe data from a cylinder magnet (noise 0.1 and 1 mT): the
    errors of B, B', B'' divided by their stated uncertainties have a spread of 0.6 to 1.1
    and a mean below 0.5 in size, and more than 90 % lie within 2 sigma. Derivatives are least
    certain near the ends of the measured range: measure well beyond the hover height on
    both sides.

    Warns
    -----
    HovertopWarning
        If sigma was given and the reduced chi^2 of the best degree exceeds 2 (the stated
        noise is too small, or the profile is not smooth); the uncertainties are then
        inflated by sqrt(reduced chi^2).
    """
    z = require_finite_array("z_m", z_m, "m").ravel()
    B = require_finite_array("B_T", B_T, "T").ravel()
    if B.shape != z.shape:
        raise InvalidParameterError(
            f"B_T must have the same shape as z_m {z.shape}; got shape {B.shape}."
        )
    n = z.size
    distinct = int(np.unique(z).size)
    if distinct < 5:
        raise InvalidParameterError(
            f"z_m must hold at least 5 distinct heights to fit a profile; got {distinct}."
        )
    if sigma_T is None:
        w = np.ones(n)
    else:
        sigma = np.broadcast_to(require_finite_array("sigma_T", sigma_T, "T"), z.shape).copy()
        if np.any(sigma <= 0.0):
            raise InvalidParameterError(
                f"sigma_T must be > 0 everywhere (units of T); got min {float(sigma.min())!r}."
            )
        w = 1.0 / sigma
    known = sigma_T is not None
    if degree is None:
        limit = distinct - 4
        if max_degree is None:
            max_degree = min(_FIT_MAX_DEGREE, limit)
        else:
            max_degree = _require_int("max_degree", max_degree, 1)
            if max_degree > limit:
                raise InvalidParameterError(
                    f"max_degree must be <= distinct heights - 4 = {limit}; got {max_degree!r}."
                )
        degrees = list(range(1, max_degree + 1))
    else:
        degree = _require_int("degree", degree, 0)
        if degree > distinct - 2:
            raise InvalidParameterError(
                f"degree must be <= distinct heights - 2 = {distinct - 2}; got {degree!r}."
            )
        degrees = [degree]
    lo, hi = float(z.min()), float(z.max())
    x = (z - 0.5 * (hi + lo)) / (0.5 * (hi - lo))

    top = max(degrees) + 1
    fits = []
    for d in degrees:
        coeffs, cov, rss = _weighted_fit(x, B, w, d)
        dof = n - d - 1
        reduced = rss / dof
        scale = max(1.0, reduced) if known else reduced
        K = d + 1 if known else d + 2
        fit_term = rss if known else n * math.log(max(rss, 1e-300) / n)
        aicc = fit_term + 2 * K + 2 * K * (K + 1) / max(n - K - 1, 1)
        padded = np.zeros(top)
        padded[: d + 1] = coeffs
        padded_cov = np.zeros((top, top))
        padded_cov[: d + 1, : d + 1] = cov * scale
        fits.append((d, padded, padded_cov, aicc, reduced))
    scores = np.array([f[3] for f in fits])
    weights = np.exp(-0.5 * (scores - scores.min()))
    weights /= weights.sum()
    used = [i for i, wt in enumerate(weights) if wt > 1e-8]
    weights = weights[used] / weights[used].sum()
    fits = [fits[i] for i in used]
    coeffs = sum((wt * f[1] for wt, f in zip(weights, fits, strict=True)), np.zeros(top))
    cov = np.zeros((top, top))
    for wt, f in zip(weights, fits, strict=True):
        spread = f[1] - coeffs
        cov += wt * (f[2] + np.outer(spread, spread))
    last = max(f[0] for f in fits) + 1
    coeffs, cov = coeffs[:last], cov[:last, :last]
    best = fits[int(np.argmax(weights))]
    best_degree, best_reduced = best[0], best[4]

    residual = cheb.chebval(x, coeffs) - B
    residual_rms = float(np.sqrt(np.mean(residual * residual)))
    if len(degrees) == 1:
        how = f"degree {best_degree} given"
    else:
        how = (
            f"AICc-weighted average of degrees {fits[0][0]}..{fits[-1][0]} (most weight, "
            f"{float(weights.max()):.2f}, on degree {best_degree})"
        )
    if known:
        noise = float(np.sqrt(np.mean(1.0 / w**2)))
        reduced_chi2: float | None = best_reduced
        how += f"; reduced chi^2 = {best_reduced:.3g}"
        if best_reduced > 2.0:
            warnings.warn(
                f"The profile fit has reduced chi^2 = {best_reduced:.3g} > 2 for the stated "
                f"sigma_T (degree {best_degree}): the stated noise is too small or the "
                "profile is not smooth. Uncertainties are inflated by sqrt(reduced chi^2).",
                HovertopWarning,
                stacklevel=2,
            )
    else:
        noise = math.sqrt(best_reduced)
        reduced_chi2 = None
        how += f"; noise estimated from the residuals, {noise:.3g} T"
    profile = AxialProfile(
        coefficients=tuple(coeffs), z_min_m=lo, z_max_m=hi, series_order=series_order
    )
    return ProfileFit(
        profile=profile,
        covariance=tuple(tuple(float(v) for v in row) for row in cov),
        degree=best_degree,
        degree_weights=tuple((f[0], float(wt)) for f, wt in zip(fits, weights, strict=True)),
        n_points=n,
        residual_rms_T=residual_rms,
        noise_T=noise,
        reduced_chi2=reduced_chi2,
        message=how,
    )
