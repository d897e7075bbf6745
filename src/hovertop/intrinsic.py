"""Intrinsic (electronic) angular momentum of the top: the left-right asymmetry (Sec. 4).

Gov, Shtrikman & Thomas close (Sec. 4) by noting that they disregard the angular momentum of
the electrons that carry the top's ferromagnetic moment. A moment mu is accompanied by an
intrinsic angular momentum ``S = mu / gamma`` (gamma the gyromagnetic ratio), fixed in the
magnet and so directed along the symmetry axis n:

.. math::
    \\mathbf L = (I_3 \\Omega_s + s)\\,\\hat{\\mathbf n}
    + I_1 \\hat{\\mathbf n} \\times \\dot{\\hat{\\mathbf n}}, \\qquad s = \\mu / \\gamma.

Derivation (the paper's Sec. 2.3 with this L). The force (Eq. 3) and torque (Eq. 2) do not
involve L, so Eq. 9.1 and 9.2 are unchanged. The axial component obeys
``d(L . n)/dt = (mu n x H) . n + L . dn/dt = 0``, so ``ell = I3 Omega_s + s`` is conserved
(Eq. 9.3 with s constant: the magnetisation is rigid). Linearising Eq. 4,
``d/dt[(I3 Omega_s + s) n]`` gives ``ell d(delta n)/dt`` where the paper has
``I3 Omega_s d(delta n)/dt`` (Eq. 9.4). In the secular equation (Eq. 16) the spin appears only
in its two Omega_s-linear terms, ``-2 m I3 Omega_s omega^3`` and ``+mu I3 Omega_s H'' omega``,
both through the product I3 Omega_s; so with intrinsic angular momentum Eq. 16 (and Eq. 17) hold
with ``I3 Omega_s -> ell = I3 Omega_s + s``. The stable set in ell is therefore the paper's,
``I3 x`` its windows in Omega_s (and their mirror for ell < 0, since Eq. 16 is invariant under
``omega -> -omega, ell -> -ell``), and each window edge in Omega_s moves by exactly ``-s/I3``.

Sign convention. ``gamma`` is signed, with ``mu = gamma S`` as vectors; the moment is
``mu n`` with mu > 0 (n is defined along the moment), so ``s = mu/gamma`` has the sign of gamma.
For electron spin, CODATA's g-factor is negative (g_e = -2.00231930436..., the spin is
antiparallel to its moment), so gamma_e = g_e mu_B / hbar < 0 and s < 0: the electronic
angular momentum points against the moment. ``Omega_s > 0`` is rotation about n in the right-
handed sense (mechanical angular momentum along the moment): there ell = I3 Omega_s - |s| and
the top needs a slightly larger spin; for ``Omega_s < 0`` a slightly smaller one.

The full model. ``hovertop.dynamics.System(..., intrinsic=s)`` (paper units) carries s into
the equations of motion of :mod:`hovertop.model` (gyrostat: omega = L_perp/I1 +
(L . n - s)/I3 n, T_rot = |L_perp|^2/(2 I1) + (L . n - s)^2/(2 I3)), and so into both
integrators and the numerical linearisation; the edges of
:func:`hovertop.linearize.numerical_spin_windows` (``sense=+1/-1``) match
:func:`spin_windows_with_intrinsic` to ~1e-9 sqrt(g/R) (tests/test_intrinsic.py).

Units: the functions in SI say so (kg m^2/s, rad/(s T)); :func:`spin_windows_with_intrinsic`
works in the paper's units (spins in sqrt(g/R), s in m0 R^2 sqrt(g/R), see
:func:`angular_momentum_unit`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy import constants

from hovertop._validation import require_positive, require_real
from hovertop.errors import InvalidParameterError
from hovertop.fields.base import AxialField
from hovertop.stability import Window, spin_windows
from hovertop.top import Top
from hovertop.units import Quantity, Scales

__all__ = [
    "BOHR_MAGNETON",
    "ELECTRON_GYROMAGNETIC_RATIO",
    "ELECTRON_G_FACTOR",
    "IntrinsicWindows",
    "angular_momentum_unit",
    "gyromagnetic_ratio",
    "intrinsic_angular_momentum",
    "spin_windows_with_intrinsic",
]

#: Electron spin g-factor, CODATA (scipy.constants "electron g factor"); negative: the
#: electron's moment is antiparallel to its spin. |g_e| = 2.00231930436...
ELECTRON_G_FACTOR: float = constants.physical_constants["electron g factor"][0]

#: Bohr magneton mu_B, J/T, CODATA (scipy.constants "Bohr magneton").
BOHR_MAGNETON: float = constants.physical_constants["Bohr magneton"][0]


def gyromagnetic_ratio(g: float = ELECTRON_G_FACTOR) -> float:
    """Gyromagnetic ratio gamma = g mu_B / hbar, rad/(s T), signed like ``g``.

    Parameters
    ----------
    g : float
        Dimensionless g-factor, signed (mu = g mu_B S / hbar). The default is the electron
        spin's, g_e = -2.00231930436... (CODATA, via scipy.constants), which gives
        gamma_e = -1.76086e11 rad/(s T). A ferromagnet's moment is mostly spin (orbital moment
        quenched): its magnetomechanical ratio g' from Einstein-de Haas and Barnett experiments
        is close to 2 (about 1.9 for Fe, Co and Ni), so g' ~ 2, i.e. the electron-spin value,
        is used by default; pass another g to use a measured g'.

    Returns
    -------
    float
        gamma, rad/(s T) (equivalently C/kg).
    """
    value = require_real("g", g, "dimensionless g-factor")
    if value == 0.0:
        raise InvalidParameterError("g must be non-zero (dimensionless g-factor); got 0.0.")
    return value * BOHR_MAGNETON / constants.hbar


#: gamma_e = g_e mu_B / hbar, rad/(s T); negative (see :func:`gyromagnetic_ratio`).
ELECTRON_GYROMAGNETIC_RATIO: float = gyromagnetic_ratio()


def intrinsic_angular_momentum(moment: float, gamma: float = ELECTRON_GYROMAGNETIC_RATIO) -> float:
    """Intrinsic angular momentum along the axis, s = mu / gamma, kg m^2/s (SI).

    Parameters
    ----------
    moment : float
        Magnetic moment mu, A m^2 (> 0; its direction defines n).
    gamma : float
        Gyromagnetic ratio, rad/(s T), signed (default: electron spin, negative).

    Returns
    -------
    float
        s, kg m^2/s; the component of S along the moment, so negative for electron spin.
        Simon et al.'s Levitron top (mu = 0.65 A m^2) has s = -3.7e-12 kg m^2/s.
    """
    mu = require_positive("moment", moment, "A m^2")
    gam = require_real("gamma", gamma, "rad/(s T)")
    if gam == 0.0:
        raise InvalidParameterError("gamma must be non-zero (rad/(s T)); got 0.0.")
    return mu / gam


def angular_momentum_unit(scales: Scales) -> float:
    """The paper's unit of angular momentum, m0 R^2 sqrt(g/R), in kg m^2/s."""
    return scales.factor(Quantity.INERTIA) * scales.factor(Quantity.FREQUENCY)


@dataclass(frozen=True, slots=True)
class IntrinsicWindows:
    """Spin windows with intrinsic angular momentum s, both senses (paper's units).

    Attributes
    ----------
    s : float
        Intrinsic angular momentum along the moment, m0 R^2 sqrt(g/R) (signed).
    ell_windows : tuple of Window
        Stable intervals of ell = I3 Omega_s + s for ell > 0, m0 R^2 sqrt(g/R) (the mirror,
        ell < 0, is stable too); independent of s.
    positive : tuple of Window
        Stable intervals of Omega_s > 0 (rotation along the moment), sqrt(g/R).
    negative : tuple of Window
        Stable intervals of |Omega_s| for Omega_s < 0 (rotation against the moment),
        sqrt(g/R), given as magnitudes so that they compare directly with ``positive``.
    edge_shift : float
        -s/I3, sqrt(g/R): every edge of ``positive`` is the s = 0 edge plus this, every edge of
        ``negative`` the s = 0 edge minus it (where the interval does not reach 0); the two
        senses' minimum spins differ by 2 |s| / I3.
    relative_asymmetry : float
        |s| / ell_ref, with ell_ref = I3 times the first s = 0 window's lower edge (its upper
        edge when the lower is 0, as for I1 = 0): the fractional shift of that edge (the
        left-right difference is twice this). NaN when there is no window.
    alone_stable : bool
        True when Omega_s = 0 is stable, i.e. |s| lies in an ell window: levitation by the
        electronic angular momentum alone.
    """

    s: float
    ell_windows: tuple[Window, ...]
    positive: tuple[Window, ...]
    negative: tuple[Window, ...]
    edge_shift: float
    relative_asymmetry: float
    alone_stable: bool


def spin_windows_with_intrinsic(top: Top, field: AxialField, s: float) -> IntrinsicWindows:
    """Spin windows of ``top`` for both senses of rotation, with intrinsic angular momentum.

    Eq. (16)/(17) with I3 Omega_s replaced by ell = I3 Omega_s + s (see the module
    docstring): the windows in ell are ``I3 x`` :func:`hovertop.stability.spin_windows` and
    their mirror, mapped back by Omega_s = ell/I3 - s/I3.

    Parameters
    ----------
    top : Top
        Mass (m0), moment (mu), I1 and I3 (m0 R^2).
    field : AxialField
        H (H0), H' (H0/R), H'' (H0/R^2) at the hover point.
    s : float
        Intrinsic angular momentum along the moment, m0 R^2 sqrt(g/R) (signed; negative for
        electron spin, see :func:`intrinsic_angular_momentum` and
        :func:`angular_momentum_unit`).

    Returns
    -------
    IntrinsicWindows
        Windows in sqrt(g/R); ``s = 0`` gives ``positive == negative ==`` the paper's windows
        exactly.
    """
    s_val = require_real("s", s, "m0 R^2 sqrt(g/R)")
    base = spin_windows(top, field)
    I3 = top.I3
    shift = s_val / I3
    # Omega_s intervals from ell in (lo, hi) and its mirror (-hi, -lo), written as
    # edge -/+ s/I3 so that s = 0 returns the s = 0 edges bit for bit.
    positive: list[Window] = []
    negative: list[Window] = []
    for w in base:
        # ell > 0: Omega_s in (lo - s/I3, hi - s/I3)
        lo, hi = w.lower - shift, w.upper - shift
        if hi > 0.0:
            positive.append(Window(lower=max(lo, 0.0), upper=hi))
        if lo < 0.0:
            negative.append(Window(lower=max(-hi, 0.0), upper=-lo))
        # ell < 0: Omega_s in (-hi - s/I3, -lo - s/I3); magnitudes (lo + s/I3, hi + s/I3)
        lo_m, hi_m = w.lower + shift, w.upper + shift
        if hi_m > 0.0:
            negative.append(Window(lower=max(lo_m, 0.0), upper=hi_m))
        if lo_m < 0.0:
            positive.append(Window(lower=max(-hi_m, 0.0), upper=-lo_m))
    positive.sort(key=lambda x: (x.lower, x.upper))
    negative.sort(key=lambda x: (x.lower, x.upper))
    ell_windows = tuple(Window(w.lower * I3, w.upper * I3, "ell", "m0 R^2 sqrt(g/R)") for w in base)
    relative = math.nan
    if base:
        ref = base[0].lower if base[0].lower > 0.0 else base[0].upper
        relative = abs(shift) / ref
    alone = any(abs(s_val) in w for w in ell_windows)
    return IntrinsicWindows(
        s=s_val,
        ell_windows=ell_windows,
        positive=tuple(positive),
        negative=tuple(negative),
        edge_shift=-shift,
        relative_asymmetry=relative,
        alone_stable=alone,
    )
