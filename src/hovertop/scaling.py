"""Scaling with size: the Levitron's spin window for geometrically similar tops (issue 12).

Every length of the design (top and base) is multiplied by lambda, with the magnetisation
fixed. Then the moment mu scales as lambda^3, the base's field at the scaled points is
unchanged (B fixed: the field of a magnet of fixed magnetisation depends only on ratios of
lengths), dB/dz scales as 1/lambda and d2B/dz2 as 1/lambda^2; the paper's length
R = |B/B'| scales as lambda.

Mass. The paper's mass unit m0 = mu H0/(g R) scales as lambda^2 (H0 fixed), while a similar
top of fixed density has m ~ lambda^3: its m/m0 scales as lambda, and the mass window (0.803 to
0.859 m0 for the loop field; force balance mu |B'| = m g in the local-field model) is left
within a few percent of lambda = 1. The study therefore retunes the mass to keep m/m0 (the
force balance) fixed: m = m_1 lambda^2, by rescaling the density of the top uniformly by
1/lambda (equivalently, ballast distributed like the top's own mass), so that the inertia
scales as m lambda^2 = lambda^4. This is the choice that keeps the problem similar: with it
every dimensionless quantity of the paper (m/m0, mu, H, H', H'', I1/(m0 R^2), I3/(m0 R^2))
is fixed and only s changes. (Ballast concentrated at the centre of mass would leave I ~
lambda^5, so I/(m0 R^2) ~ lambda, and the window would not scale as a power law.) The inertia
is nevertheless computed from the scaled SI top, not assumed.

Power laws (derived; checked numerically in the tests): the spin unit sqrt(g/R) ~
lambda^(-1/2), so every window edge in rad/s ~ lambda^(-1/2); ell = I3 Omega_s ~
lambda^(4 - 1/2) = lambda^(7/2); s = mu/gamma ~ lambda^3; so s/ell_window ~ lambda^(-1/2)
and the electrons' angular momentum alone lies in the ell window (lower edge ell_lo, upper
ell_hi) for lambda between (|s_1|/ell_hi,1)^2 and (|s_1|/ell_lo,1)^2. The upper of these is
:attr:`ScalingStudy.scale_alone_closed_form`; for Simon's Levitron it is ~1e-16, a top of
about 1e-17 m, far below the atomic scale (Bohr radius 5.3e-11 m) and the single-domain
size of a ferromagnet (~10 to 100 nm: :data:`SINGLE_DOMAIN_SIZE_M`), where the classical
rigid-magnet model has long failed.

Units: SI throughout (rad/s, kg m^2/s, m).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from scipy import constants

from hovertop._validation import require_positive
from hovertop.errors import InvalidParameterError
from hovertop.intrinsic import (
    ELECTRON_GYROMAGNETIC_RATIO,
    angular_momentum_unit,
    intrinsic_angular_momentum,
    spin_windows_with_intrinsic,
)
from hovertop.presets import LEVITRON_TOP_SIMON, TopSI
from hovertop.scan import refine_root
from hovertop.si import LocalFieldTop
from hovertop.stability import spin_windows
from hovertop.units import Quantity

__all__ = [
    "BOHR_RADIUS_M",
    "SIMON_FIELD",
    "SINGLE_DOMAIN_SIZE_M",
    "ScaledWindows",
    "ScalingStudy",
    "scale_alone",
    "scaled_problem",
    "scaled_windows",
]

#: Simon, Heflinger & Ridgway, Am. J. Phys. 65, 286 (1997): B (T), dB/dz (T/m), d2B/dz2
#: (T/m^2, = 2 K with their K = 1.12 T/m^2) on the axis at the Levitron's hover point.
SIMON_FIELD: tuple[float, float, float] = (0.0136, -0.322, 2.24)

#: Bohr radius a0, m, CODATA (scipy.constants "Bohr radius"): the atomic scale.
BOHR_RADIUS_M: float = constants.physical_constants["Bohr radius"][0]

#: Critical single-domain diameter of common ferromagnetic particles, m: order 10 to 100 nm
#: (Cullity & Graham, Introduction to Magnetic Materials, 2nd ed., Wiley-IEEE 2009, the
#: chapter on fine particles). Below it a magnet is one domain; far below, not a magnet.
SINGLE_DOMAIN_SIZE_M: tuple[float, float] = (1e-8, 1e-7)
SINGLE_DOMAIN_SOURCE = (
    "Cullity & Graham, Introduction to Magnetic Materials, 2nd ed. (Wiley-IEEE 2009), "
    "fine particles"
)

#: Exponents of the power laws (derived in the module docstring).
SPIN_EXPONENT = -0.5
ANGULAR_MOMENTUM_EXPONENT = 3.5
INTRINSIC_EXPONENT = 3.0


def scaled_problem(
    lam: float,
    top: TopSI = LEVITRON_TOP_SIMON,
    field: tuple[float, float, float] = SIMON_FIELD,
) -> LocalFieldTop:
    """The top and local field scaled by ``lam`` (module docstring), in SI.

    Parameters
    ----------
    lam : float
        Scale factor on every length, dimensionless (> 0).
    top : TopSI
        The lambda = 1 top (kg, A m^2, kg m^2).
    field : tuple of float
        B (T), dB/dz (T/m), d2B/dz2 (T/m^2) at its hover point.

    Returns
    -------
    LocalFieldTop
        mu ~ lam^3; mass retuned to m_1 lam^2 (density / lam, keeping m/m0); inertia
        (m / m_1) lam^2 I_1 ~ lam^4; B fixed, dB/dz ~ 1/lam, d2B/dz2 ~ 1/lam^2.
    """
    lam = require_positive("lambda", lam, "dimensionless scale factor")
    mass = top.mass_kg * lam**2
    inertia_factor = (mass / top.mass_kg) * lam**2  # same mass distribution, lengths x lam
    B, dB, d2B = field
    return LocalFieldTop(
        mass_kg=mass,
        moment_Am2=top.moment_Am2 * lam**3,
        I1_kgm2=top.I1_kgm2 * inertia_factor,
        I3_kgm2=top.I3_kgm2 * inertia_factor,
        field_T=B,
        gradient_T_per_m=dB / lam,
        curvature_T_per_m2=d2B / lam**2,
    )


@dataclass(frozen=True, slots=True)
class ScaledWindows:
    """The windows at one scale factor (SI).

    Attributes
    ----------
    lam : float
        Scale factor, dimensionless.
    length_m : float
        R = |B/B'|, m (the hover point's field length; 4.2 cm at lambda = 1).
    positive_rad_s, negative_rad_s : tuple of (float, float)
        Stable Omega_s > 0 and |Omega_s| for Omega_s < 0, rad/s, with s included.
    spin_window_s0_rad_s : tuple of (float, float)
        The s = 0 windows, rad/s.
    angular_momentum_window_kg_m2_s : tuple of (float, float)
        Stable ell = I3 Omega_s + s > 0, kg m^2/s (mirror ell < 0 stable too).
    intrinsic_angular_momentum_kg_m2_s : float
        s = mu/gamma, kg m^2/s (signed; negative for electron spin).
    alone_stable : bool
        |s| lies in an ell window (Omega_s = 0 stable).
    """

    lam: float
    length_m: float
    positive_rad_s: tuple[tuple[float, float], ...]
    negative_rad_s: tuple[tuple[float, float], ...]
    spin_window_s0_rad_s: tuple[tuple[float, float], ...]
    angular_momentum_window_kg_m2_s: tuple[tuple[float, float], ...]
    intrinsic_angular_momentum_kg_m2_s: float
    alone_stable: bool


def _one(lam: float, top: TopSI, field: tuple[float, float, float], gamma: float) -> ScaledWindows:
    problem = scaled_problem(lam, top, field)
    scales = problem.scales
    top_d, field_d = problem.dimensionless()
    s_si = intrinsic_angular_momentum(problem.moment_Am2, gamma)
    unit_L = angular_momentum_unit(scales)
    result = spin_windows_with_intrinsic(top_d, field_d, s_si / unit_L)
    w0 = scales.factor(Quantity.FREQUENCY)
    base = spin_windows(top_d, field_d)
    return ScaledWindows(
        lam=lam,
        length_m=scales.factor(Quantity.LENGTH),
        positive_rad_s=tuple((w.lower * w0, w.upper * w0) for w in result.positive),
        negative_rad_s=tuple((w.lower * w0, w.upper * w0) for w in result.negative),
        spin_window_s0_rad_s=tuple((w.lower * w0, w.upper * w0) for w in base),
        angular_momentum_window_kg_m2_s=tuple(
            (w.lower * unit_L, w.upper * unit_L) for w in result.ell_windows
        ),
        intrinsic_angular_momentum_kg_m2_s=s_si,
        alone_stable=result.alone_stable,
    )


def scaled_windows(
    lambdas: Sequence[float],
    top: TopSI = LEVITRON_TOP_SIMON,
    field: tuple[float, float, float] = SIMON_FIELD,
    gamma: float = ELECTRON_GYROMAGNETIC_RATIO,
) -> list[ScaledWindows]:
    """Spin windows (rad/s, both senses), ell windows (kg m^2/s) and s for each lambda.

    Parameters
    ----------
    lambdas : sequence of float
        Scale factors, dimensionless (> 0).
    top, field
        The lambda = 1 design (see :func:`scaled_problem`).
    gamma : float
        Gyromagnetic ratio, rad/(s T) (default electron spin, negative).

    Returns
    -------
    list of ScaledWindows
    """
    return [_one(float(lam), top, field, gamma) for lam in lambdas]


@dataclass(frozen=True, slots=True)
class ScalingStudy:
    """Where the intrinsic angular momentum alone is stable (dimensionless scale factors).

    Attributes
    ----------
    scale_alone : float or None
        Largest lambda in the searched range at which |s| reaches the lower edge of the first
        ell window (brentq on log lambda); None if it is not crossed there.
    scale_alone_closed_form : float
        (|s_1| / ell_lo,1)^2 from the power law s/ell ~ lambda^(-1/2).
    scale_alone_upper_edge_closed_form : float
        (|s_1| / ell_hi,1)^2: below this |s| exceeds the window again (0 if unbounded).
    length_alone_m : float
        R at ``scale_alone_closed_form``, m.
    """

    scale_alone: float | None
    scale_alone_closed_form: float
    scale_alone_upper_edge_closed_form: float
    length_alone_m: float


def scale_alone(
    lambda_min: float,
    lambda_max: float,
    top: TopSI = LEVITRON_TOP_SIMON,
    field: tuple[float, float, float] = SIMON_FIELD,
    gamma: float = ELECTRON_GYROMAGNETIC_RATIO,
) -> ScalingStudy:
    """The scale factor at which s alone lies in the window, by root finding and closed form.

    Parameters
    ----------
    lambda_min, lambda_max : float
        Search range, dimensionless, 0 < lambda_min < lambda_max.
    top, field, gamma
        As for :func:`scaled_windows`.

    Returns
    -------
    ScalingStudy
    """
    lo = require_positive("lambda_min", lambda_min, "dimensionless scale factor")
    hi = require_positive("lambda_max", lambda_max, "dimensionless scale factor")
    if lo >= hi:
        raise InvalidParameterError(
            f"lambda_min must be below lambda_max; got lambda_min {lo:g} and lambda_max {hi:g}."
        )

    def gap(log_lam: float) -> float:
        row = _one(math.exp(log_lam), top, field, gamma)
        if not row.angular_momentum_window_kg_m2_s:
            raise InvalidParameterError("the design has no spin window at lambda = 1.")
        ell_lo = row.angular_momentum_window_kg_m2_s[0][0]
        return math.log(abs(row.intrinsic_angular_momentum_kg_m2_s)) - math.log(ell_lo)

    one = _one(1.0, top, field, gamma)
    if not one.angular_momentum_window_kg_m2_s:
        raise InvalidParameterError("the design has no spin window at lambda = 1.")
    s1 = abs(one.intrinsic_angular_momentum_kg_m2_s)
    ell_lo, ell_hi = one.angular_momentum_window_kg_m2_s[0]
    closed = (s1 / ell_lo) ** 2
    closed_hi = (s1 / ell_hi) ** 2 if math.isfinite(ell_hi) else 0.0
    a, b = math.log(lo), math.log(hi)
    ga, gb = gap(a), gap(b)
    root: float | None = None
    if ga == 0.0:
        root = lo
    elif gb == 0.0:
        root = hi
    elif ga * gb < 0.0:
        root = math.exp(refine_root(gap, a, b, xtol=1e-12, rtol=1e-13, fa=ga, fb=gb))
    return ScalingStudy(
        scale_alone=root,
        scale_alone_closed_form=closed,
        scale_alone_upper_edge_closed_form=closed_hi,
        length_alone_m=one.length_m * closed,
    )
