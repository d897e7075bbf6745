"""Tests of the SI field sources (magnets, coils, dipole rings, profiles) and composites.

Every check compares hovertop with something independent of the kernel under test:

* **magpylib** -- the field of every source against magpylib objects built here from the same
  numbers (``Cylinder``, ``CylinderSegment``, ``Cuboid``, ``misc.Dipole``, ``current.Circle``),
  off the axis, inside the magnets and on the axis;
* **Cauchy's integral formula** -- on-axis derivatives of orders 0..12 against the closed
  on-axis profiles typed out below, differentiated in the complex plane;
* **finite differences** -- every closed-form gradient against Richardson differences of the
  field (:mod:`hovertop.fields._numdiff`), and div B = 0, curl B = 0 from differences of the
  field alone;
* **limits** -- a thin disk is a current loop of current M t at its rim; far away every source
  is a dipole of its moment (J V / mu0 for a magnet);
* **linearity and symmetry** -- superpositions add, a ring is a cylinder minus a cylinder, a
  tilted source rotates covariantly, an azimuthal average of the plate is the axisymmetric
  field of its on-axis derivatives;
* **units** -- the paper's-units view of an SI source round-trips through ``Scales`` and turns
  a coil into the paper's ``CurrentLoop``;
* **profiles** -- a Chebyshev expansion of a known profile and fits of synthetic noisy
  Hall-probe data recover B, B', B'' within their stated uncertainties;
* **bad input** -- every constructor names the offending parameter.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from hovertop.errors import HovertopWarning, InvalidParameterError
from hovertop.fields import CurrentLoop, PointDipole, _numdiff
from hovertop.fields.base import near_axis_field
from hovertop.fields.composite import (
    InPaperUnits,
    SIAxisymmetricSource,
    SIFieldSource,
    Superposition,
    Tilted,
)
from hovertop.fields.loop import loop_cylindrical_field
from hovertop.fields.magnets import (
    _SERIES_RADIUS,
    _SERIES_RADIUS_NEAR,
    MU_0,
    CircularCoil,
    CuboidMagnet,
    CylinderMagnet,
    DipoleRing,
    MagnetizedCylinder,
    MagpylibSource,
    _cylinder_elliptic,
    coil_cylindrical_field,
    cylinder_axial_derivatives,
)
from hovertop.fields.profile import AxialProfile, fit_axial_profile
from hovertop.units import Scales

magpy: Any = pytest.importorskip("magpylib", minversion="6")

# ----------------------------------------------------------------------------- tolerances

# Two closed-form implementations (Derby/Bulirsch, charged faces) in float64; measured
# <= 3e-13 relative to |B| within 1.5 sizes of the magnets, inside them too.
MAGPYLIB_RTOL = 1e-10
# On the axis: hovertop's on-axis closed forms vs magpylib's off-axis formula at r = 0;
# measured 4e-14 within 2 sizes. Further out both subtract nearly equal face terms and lose
# digits like (r/size)^3 (1e-12 at 4 sizes for a plate with a hole), so the tolerance is
# AXIS_RTOL * max(1, (r/size)^3).
AXIS_RTOL = 1e-12
# Cauchy's formula on a circle of half the distance to the nearest complex singularity
# (trapezoid error ~2^-nodes), relative to the natural scale n! max|f| / r^n; measured 1e-14.
CAUCHY_RTOL = 1e-12
CAUCHY_NODES = 128
CAUCHY_MAX_ORDER = 12
# Richardson differences (step h = 1e-3 size, 3 levels) at clearance >= 0.1 size from every
# surface: truncation (h/d)^6 <~ 1e-12 of |B|/d; rounding, the field's own ~1e-13 error over h,
# ~1e-10 of |B|/size, which dominates (the error grows like 1/h). Measured <= 5e-10 relative
# to |G| (div B and curl B alike), largest where |G| << |B|/size.
FD_RTOL = 2e-9
FD_CLEARANCE = 0.1
# Points closer than this (in units of the source's size) to a surface or wire are excluded
# from the comparisons with magpylib (both kernels are singular on edges).
CLEARANCE = 0.02
# |B_disk - B_loop| / |B_loop| <= C (t/d)^2 for a disk of thickness t at distance d from the
# rim: the first correction is second order in t (the disk is symmetric about its mid-plane);
# measured C = 0.33 (field) and 0.51 (gradient).
THIN_DISK_C = 1.0
# Far field: |B - B_dipole| / |B| <= C (size/r)^2 (the first correction is the octupole);
# measured C <= 0.75 (field) and 1.25 (gradient) over the sources here, at r = 30..300 sizes.
FAR_FIELD_C = 1.0
FAR_GRADIENT_C = 2.0
# Linear combinations, rotations and unit conversions only reorder float64 operations.
LINEARITY_RTOL = 1e-13
ROTATION_RTOL = 1e-12
# x (m) -> x / R -> x R moves a point by an ulp, amplified near the surfaces; measured 1.3e-13.
UNITS_RTOL = 1e-12
# Fitted log-log slope of the dipole ring's deviation from its axisymmetric part over
# rho = 0.04..0.08 a: the next term is smaller by (rho/a)^2 ~ 1e-2; measured 5.96.
SLOPE_TOL = 0.1
# Cylinder kernel: on-axis series (through order 31, truncation < 1e-19) and elliptic forms at
# the switch; the elliptic forms lose ~eps (1 + z^2)/(16 c^2 h) there (K, E and the two faces
# cancel); measured <= 7e-12 relative (a thin disk, h = 0.05 radii, 10 radii above it).
SWITCH_RTOL = 1e-10
# The coil's kernel (series switch moved towards the axis) vs loop.py's, which has the same
# elliptic forms and series but switches elsewhere: both are ~1e-13; measured 1.6e-13.
COIL_KERNEL_RTOL = 1e-12
# Azimuthal average by the M-point trapezoid rule (exact for harmonics below M) vs the
# near-axis series of the plate's on-axis derivatives through order 21; measured 3e-15.
AVERAGE_RTOL = 1e-12
AVERAGE_NODES = 64
# Chebyshev expansion of a smooth profile (coefficients to 1e-14) inside its interval:
# derivative k loses ~ k digits; measured 3e-15, 7e-14, 2e-12 for k = 0, 1, 2.
PROFILE_RTOL = (1e-13, 1e-12, 1e-10)
# Near-axis series through order 5 at rho = 0.1 ell (ell = 3 cm, the magnet's radius): first
# omitted term ~ 0.1^6 ~ 1e-6 of the field; measured 3.2e-7 (field) and 1.3e-5 (gradient).
PROFILE_SERIES_RTOL = 1e-5
PROFILE_SERIES_GRAD_RTOL = 5e-5
# Pull statistics of the fit, (estimate - truth)/sigma, over PROFILE_TRIALS synthetic data sets:
# ideal pulls have mean 0, spread 1 and 95.4 % within 2 sigma. The averaged polynomial keeps a
# small bias, measured |mean| <= 0.46 and spread 0.6..1.1, coverage >= 0.92.
PROFILE_TRIALS = 100
PULL_MEAN_MAX = 0.7
PULL_SPREAD = (0.5, 1.4)
PULL_COVERAGE_MIN = 0.85
# MagpylibSource's finite-difference gradient vs the closed form (FD_CLEARANCE); measured 4e-11.
MAGPYLIB_SOURCE_FD_RTOL = 2e-9


# ----------------------------------------------------------------------------- geometry


def box_sdf(points: np.ndarray, center: np.ndarray, half: np.ndarray) -> np.ndarray:
    """Signed distance to an axis-aligned box (negative inside)."""
    q = np.abs(points - center) - half
    outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
    inside = np.minimum(np.max(q, axis=-1), 0.0)
    return np.asarray(outside + inside)


def cylinder_clearance(points: np.ndarray, src: CylinderMagnet) -> np.ndarray:
    """Distance to the magnet's surfaces (lateral, faces, hole), in the (rho, z) plane."""
    rz = np.stack([np.hypot(points[:, 0], points[:, 1]), points[:, 2]], axis=-1)
    lo = src.inner_radius_m if src.inner_radius_m > 0 else -src.radius_m
    center = np.array([0.5 * (src.radius_m + lo), src.z_center_m])
    half = np.array([0.5 * (src.radius_m - lo), 0.5 * src.thickness_m])
    return np.asarray(np.abs(box_sdf(rz, center, half)))


def cuboid_clearance(points: np.ndarray, src: CuboidMagnet) -> np.ndarray:
    center = np.array([0.0, 0.0, src.z_center_m])
    half = 0.5 * np.array([src.length_m, src.width_m, src.thickness_m])
    d = np.abs(box_sdf(points, center, half))
    if src.hole_radius_m > 0:
        hole = CylinderMagnet(
            radius_m=src.hole_radius_m,
            thickness_m=src.thickness_m,
            polarization_T=1.0,
            z_center_m=src.z_center_m,
        )
        d = np.minimum(d, cylinder_clearance(points, hole))
    if src.hole_length_m > 0:
        hole_half = 0.5 * np.array([src.hole_length_m, src.hole_width_m, src.thickness_m])
        d = np.minimum(d, np.abs(box_sdf(points, center, hole_half)))
    return np.asarray(d)


def ring_clearance(points: np.ndarray, src: DipoleRing) -> np.ndarray:
    sep = points[:, None, :] - src.positions_m[None, :, :]
    return np.asarray(np.min(np.linalg.norm(sep, axis=-1), axis=1))


def coil_clearance(points: np.ndarray, src: CircularCoil) -> np.ndarray:
    rho = np.hypot(points[:, 0], points[:, 1])
    return np.asarray(np.hypot(rho - src.radius_m, points[:, 2] - src.z_m))


# ----------------------------------------------------------------------------- cases


@dataclass(frozen=True)
class Case:
    """A source, the same source built in magpylib here, and its geometry for sampling."""

    name: str
    source: Any
    magpylib: Callable[[], Any]
    clearance: Callable[[np.ndarray], np.ndarray]
    center_z: float
    # the exact on-axis B_z(z) in complex arithmetic (z in m), for Cauchy's formula
    axis_profile: Callable[[np.ndarray], np.ndarray]
    # distance from a real height to the nearest complex singularity of axis_profile
    singularity_distance: Callable[[float], float]


def _cyl_profile(J: float, a: float, z_bot: float, z_top: float) -> Callable[..., np.ndarray]:
    def f(z: np.ndarray) -> np.ndarray:
        ub, ut = z - z_bot, z - z_top
        return 0.5 * J * (ub / np.sqrt(ub * ub + a * a) - ut / np.sqrt(ut * ut + a * a))

    return f


def _cuboid_profile(
    J: float, a: float, b: float, z_bot: float, z_top: float
) -> Callable[..., np.ndarray]:
    def theta(u: np.ndarray) -> np.ndarray:
        return np.asarray(np.arctan(a * b / (u * np.sqrt(a * a + b * b + u * u))))

    def f(z: np.ndarray) -> np.ndarray:
        return np.asarray(J / np.pi * (theta(z - z_top) - theta(z - z_bot)))

    return f


CYL = CylinderMagnet(radius_m=0.03, thickness_m=0.012, polarization_T=-1.21, z_center_m=-0.006)
RING = CylinderMagnet(
    radius_m=0.04, thickness_m=0.015, polarization_T=0.38, inner_radius_m=0.015, z_center_m=0.01
)
PLATE = CuboidMagnet(
    length_m=0.1, width_m=0.07, thickness_m=0.02, polarization_T=-0.4, z_center_m=-0.01
)
SQUARE_HOLE_PLATE = CuboidMagnet(
    length_m=0.08, width_m=0.08, thickness_m=0.015, polarization_T=0.5, hole_radius_m=0.012
)
RECT_HOLE_PLATE = CuboidMagnet(
    length_m=0.09,
    width_m=0.06,
    thickness_m=0.01,
    polarization_T=1.1,
    hole_length_m=0.02,
    hole_width_m=0.03,
    z_center_m=0.005,
)
DIPOLES = DipoleRing(count=7, radius_m=0.025, moment_Am2=-1.5, z_m=-0.004, phase_rad=0.3)
COIL = CircularCoil(radius_m=0.035, current_A=120.0, turns=5, z_m=0.002)


def _plate_profile(src: CuboidMagnet) -> Callable[..., np.ndarray]:
    zb, zt = src.z_center_m - src.thickness_m / 2, src.z_center_m + src.thickness_m / 2
    outer = _cuboid_profile(src.polarization_T, src.length_m / 2, src.width_m / 2, zb, zt)
    if src.hole_radius_m > 0:
        hole = _cyl_profile(src.polarization_T, src.hole_radius_m, zb, zt)
        return lambda z: outer(z) - hole(z)
    if src.hole_length_m > 0:
        inner = _cuboid_profile(
            src.polarization_T, src.hole_length_m / 2, src.hole_width_m / 2, zb, zt
        )
        return lambda z: outer(z) - inner(z)
    return outer


def _plate_singularity(src: CuboidMagnet) -> Callable[[float], float]:
    # theta is singular at u = +-i a, +-i b (and the branch point u = 0 of this arctan form)
    smallest = min(
        src.length_m, src.width_m, src.hole_length_m or np.inf, src.hole_width_m or np.inf
    )
    if src.hole_radius_m > 0:
        smallest = min(smallest, 2 * src.hole_radius_m)
    zb, zt = src.z_center_m - src.thickness_m / 2, src.z_center_m + src.thickness_m / 2

    def distance(z: float) -> float:
        u = min(abs(z - zb), abs(z - zt))
        return min(math.hypot(u, smallest / 2), u)

    return distance


def _cyl_singularity(src: CylinderMagnet) -> Callable[[float], float]:
    radius = src.inner_radius_m or src.radius_m

    def distance(z: float) -> float:
        u = min(abs(z - src.z_bottom_m), abs(z - src.z_top_m))
        return math.hypot(u, radius)

    return distance


def _ring_profile(z: np.ndarray) -> np.ndarray:
    u, a = z - DIPOLES.z_m, DIPOLES.radius_m
    k = MU_0 * DIPOLES.count * DIPOLES.moment_Am2 / (4 * np.pi)
    return k * (2 * u * u - a * a) / (u * u + a * a) ** 2.5


def _coil_profile(z: np.ndarray) -> np.ndarray:
    u = (z - COIL.z_m) / COIL.radius_m
    return MU_0 * COIL.turns * COIL.current_A / (2 * COIL.radius_m) * (1 + u * u) ** -1.5


CASES = [
    Case(
        "cylinder",
        CYL,
        lambda: magpy.magnet.Cylinder(
            dimension=(0.06, 0.012), polarization=(0, 0, -1.21), position=(0, 0, -0.006)
        ),
        lambda p: cylinder_clearance(p, CYL),
        CYL.z_center_m,
        _cyl_profile(-1.21, 0.03, -0.012, 0.0),
        _cyl_singularity(CYL),
    ),
    Case(
        "ring",
        RING,
        lambda: magpy.magnet.CylinderSegment(
            dimension=(0.015, 0.04, 0.015, 0, 360), polarization=(0, 0, 0.38), position=(0, 0, 0.01)
        ),
        lambda p: cylinder_clearance(p, RING),
        RING.z_center_m,
        lambda z: (
            _cyl_profile(0.38, 0.04, 0.0025, 0.0175)(z)
            - _cyl_profile(0.38, 0.015, 0.0025, 0.0175)(z)
        ),
        _cyl_singularity(RING),
    ),
    Case(
        "plate",
        PLATE,
        lambda: magpy.magnet.Cuboid(
            dimension=(0.1, 0.07, 0.02), polarization=(0, 0, -0.4), position=(0, 0, -0.01)
        ),
        lambda p: cuboid_clearance(p, PLATE),
        PLATE.z_center_m,
        _plate_profile(PLATE),
        _plate_singularity(PLATE),
    ),
    Case(
        "plate_round_hole",
        SQUARE_HOLE_PLATE,
        lambda: magpy.Collection(
            magpy.magnet.Cuboid(dimension=(0.08, 0.08, 0.015), polarization=(0, 0, 0.5)),
            magpy.magnet.Cylinder(dimension=(0.024, 0.015), polarization=(0, 0, -0.5)),
        ),
        lambda p: cuboid_clearance(p, SQUARE_HOLE_PLATE),
        0.0,
        _plate_profile(SQUARE_HOLE_PLATE),
        _plate_singularity(SQUARE_HOLE_PLATE),
    ),
    Case(
        "plate_square_hole",
        RECT_HOLE_PLATE,
        lambda: magpy.Collection(
            magpy.magnet.Cuboid(
                dimension=(0.09, 0.06, 0.01), polarization=(0, 0, 1.1), position=(0, 0, 0.005)
            ),
            magpy.magnet.Cuboid(
                dimension=(0.02, 0.03, 0.01), polarization=(0, 0, -1.1), position=(0, 0, 0.005)
            ),
        ),
        lambda p: cuboid_clearance(p, RECT_HOLE_PLATE),
        RECT_HOLE_PLATE.z_center_m,
        _plate_profile(RECT_HOLE_PLATE),
        _plate_singularity(RECT_HOLE_PLATE),
    ),
    Case(
        "dipole_ring",
        DIPOLES,
        lambda: magpy.Collection(
            *(
                magpy.misc.Dipole(
                    moment=(0, 0, -1.5),
                    position=(
                        0.025 * math.cos(0.3 + 2 * math.pi * i / 7),
                        0.025 * math.sin(0.3 + 2 * math.pi * i / 7),
                        -0.004,
                    ),
                )
                for i in range(7)
            )
        ),
        lambda p: ring_clearance(p, DIPOLES),
        DIPOLES.z_m,
        _ring_profile,
        lambda z: math.hypot(z - DIPOLES.z_m, DIPOLES.radius_m),
    ),
    Case(
        "coil",
        COIL,
        lambda: magpy.current.Circle(diameter=0.07, current=600.0, position=(0, 0, 0.002)),
        lambda p: coil_clearance(p, COIL),
        COIL.z_m,
        _coil_profile,
        lambda z: math.hypot(z - COIL.z_m, COIL.radius_m),
    ),
]
IDS = [c.name for c in CASES]
AXISYMMETRIC = [c for c in CASES]  # every source here gives on-axis derivatives


def sample(case: Case, n: int, clearance: float, seed: int, scale: float = 1.5) -> np.ndarray:
    """Random points in a box of +-scale sizes around the source, clear of its surfaces."""
    rng = np.random.default_rng(seed)
    size = case.source.size_m
    pts = rng.uniform(-scale * size, scale * size, (4 * n, 3))
    pts[:, 2] += case.center_z
    keep = case.clearance(pts) > clearance * size
    return np.asarray(pts[keep][:n])


def rel_norm(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a - b| / |b| per point (vector or matrix norm over the trailing axes)."""
    axes = tuple(range(1, a.ndim))
    return np.asarray(np.sqrt(np.sum((a - b) ** 2, axis=axes) / np.sum(b**2, axis=axes)))


def axis_heights(case: Case) -> np.ndarray:
    size = case.source.size_m
    return np.asarray(
        case.center_z + size * np.array([-1.3, -0.6, -0.05, 0.02, 0.35, 0.8, 1.7, 4.0])
    )


# ----------------------------------------------------------------------------- magpylib


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_field_matches_magpylib(case: Case) -> None:
    pts = sample(case, 500, CLEARANCE, seed=1)
    reference = case.magpylib().getB(pts)
    assert np.max(rel_norm(case.source.field_si(pts), reference)) < MAGPYLIB_RTOL
    # field_and_gradient_si gives the same field as field_si
    both, _ = case.source.field_and_gradient_si(pts)
    np.testing.assert_array_equal(both, case.source.field_si(pts))


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_to_magpylib_is_the_same_source(case: Case) -> None:
    pts = sample(case, 100, CLEARANCE, seed=2)
    ours = case.source.to_magpylib().getB(pts)
    assert np.max(rel_norm(ours, case.magpylib().getB(pts))) < LINEARITY_RTOL


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_axis_closed_form_matches_magpylib(case: Case) -> None:
    z = axis_heights(case)
    points = np.stack([np.zeros_like(z), np.zeros_like(z), z], axis=-1)
    keep = case.clearance(points) > CLEARANCE * case.source.size_m
    z, points = z[keep], points[keep]
    reference = case.magpylib().getB(points)
    ours = case.source.axial_derivatives_si(z, 0)[0]
    rtol = AXIS_RTOL * np.maximum(1.0, (np.abs(z - case.center_z) / case.source.size_m) ** 3)
    assert np.all(np.abs(ours - reference[:, 2]) <= rtol * np.abs(reference[:, 2]))
    # the off-axis kernel on the axis: B_rho = 0 and B_z the closed form
    field = case.source.field_si(points)
    assert np.all(np.abs(field[:, 2] - ours) <= rtol * np.abs(ours))
    if not isinstance(case.source, DipoleRing | CuboidMagnet):  # axisymmetric: exactly 0
        np.testing.assert_array_equal(field[:, :2], 0.0)


# ----------------------------------------------------------------------------- on-axis derivatives


def cauchy_derivatives(
    f: Callable[[np.ndarray], np.ndarray], z0: float, radius: float
) -> tuple[np.ndarray, np.ndarray]:
    """Derivatives 0..CAUCHY_MAX_ORDER of f at z0, and their natural scales n! max|f| / r^n."""
    theta = 2 * np.pi * np.arange(CAUCHY_NODES) / CAUCHY_NODES
    values = f(z0 + radius * np.exp(1j * theta))
    orders = np.arange(CAUCHY_MAX_ORDER + 1)
    factorials = np.array([math.factorial(k) for k in orders], dtype=float)
    means = np.array([np.mean(values * np.exp(-1j * k * theta)) for k in orders])
    scale = factorials * np.max(np.abs(values)) / radius**orders
    return (factorials * means / radius**orders).real, scale


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_axial_derivatives_match_cauchy_integral(case: Case) -> None:
    size = case.source.size_m
    for z0 in case.center_z + size * np.array([-1.1, 0.6, 1.4, 3.0]):
        radius = 0.5 * case.singularity_distance(z0)
        reference, scale = cauchy_derivatives(case.axis_profile, z0, radius)
        ours = case.source.axial_derivatives_si([z0], CAUCHY_MAX_ORDER)[:, 0]
        assert np.max(np.abs(ours - reference) / scale) < CAUCHY_RTOL


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_axial_derivatives_match_gradient_on_axis(case: Case) -> None:
    z = axis_heights(case)
    points = np.stack([np.zeros_like(z), np.zeros_like(z), z], axis=-1)
    keep = case.clearance(points) > FD_CLEARANCE * case.source.size_m
    z, points = z[keep], points[keep]
    derivs = case.source.axial_derivatives_si(z, 2)
    G = case.source.gradient_si(points)
    scale = np.abs(derivs[1]) + np.abs(derivs[0]) / case.source.size_m
    np.testing.assert_allclose(G[:, 2, 2], derivs[1], rtol=0, atol=AXIS_RTOL * scale.max())
    # second derivative: differences along the axis of the off-axis kernel's dB_z/dz
    step = _numdiff.DEFAULT_RELATIVE_STEP * case.source.size_m

    def dBz_dz(zz: np.ndarray) -> np.ndarray:
        on_axis = np.stack([np.zeros_like(zz), np.zeros_like(zz), zz], axis=-1)
        return np.asarray(case.source.gradient_si(on_axis)[:, 2, 2])

    second = _numdiff.derivative(dBz_dz, z, 1, step)
    atol = FD_RTOL * np.max(np.abs(derivs[2]))
    np.testing.assert_allclose(second, derivs[2], rtol=FD_RTOL, atol=atol)


# ----------------------------------------------------------------------------- gradients, Maxwell


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_gradient_matches_finite_differences(case: Case) -> None:
    pts = sample(case, 150, FD_CLEARANCE, seed=3)
    step = _numdiff.DEFAULT_RELATIVE_STEP * case.source.size_m
    reference = _numdiff.gradient(case.source.field_si, pts, step)
    G = case.source.gradient_si(pts)
    assert np.max(rel_norm(G, reference)) < FD_RTOL
    _, G_both = case.source.field_and_gradient_si(pts)
    np.testing.assert_array_equal(G_both, G)


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_divergence_and_curl_vanish(case: Case) -> None:
    pts = sample(case, 150, FD_CLEARANCE, seed=4)
    step = _numdiff.DEFAULT_RELATIVE_STEP * case.source.size_m
    G = _numdiff.gradient(case.source.field_si, pts, step)  # from the field alone
    norm = np.linalg.norm(G, axis=(1, 2))
    divergence = np.trace(G, axis1=1, axis2=2)
    curl = G - np.transpose(G, (0, 2, 1))
    assert np.max(np.abs(divergence) / norm) < FD_RTOL
    assert np.max(np.linalg.norm(curl, axis=(1, 2)) / norm) < FD_RTOL


@pytest.mark.parametrize("h", [0.05, 0.3, 2.0])
def test_cylinder_series_and_elliptic_forms_agree_at_the_switch(h: float) -> None:
    """Both branches of the kernel at its switch, rho = c d (d: distance to the lateral face)."""
    tiers = (
        (_SERIES_RADIUS_NEAR, (0.0, 0.2, 0.5, 1.0, 3.0, -2.0, -3.9)),
        (_SERIES_RADIUS, (4.5, 6.0, 10.0, -8.0)),
    )
    for c, beyond in tiers:
        for b in beyond:
            z = b + math.copysign(h, b) if b != 0.0 else 0.0
            rho = np.array([c * math.sqrt(1.0 + b * b)])
            zz = np.array([z])
            series = near_axis_field(rho, cylinder_axial_derivatives(zz, h, 31))
            elliptic = _cylinder_elliptic(rho, zz, h, True)
            field_scale = abs(series.H_z[0]) + abs(series.H_rho[0])
            grad_scale = sum(
                abs(getattr(series, n)[0]) for n in ("dH_z_dz", "dH_rho_dz", "dH_rho_drho")
            )
            for name in ("H_rho", "H_z"):
                err = abs(getattr(series, name)[0] - elliptic[name][0])
                assert err < SWITCH_RTOL * field_scale
            for name in ("dH_rho_drho", "dH_rho_dz", "dH_z_drho", "dH_z_dz"):
                err = abs(getattr(series, name)[0] - elliptic[name][0])
                assert err < SWITCH_RTOL * grad_scale


def test_coil_kernel_matches_the_papers_loop_kernel() -> None:
    rng = np.random.default_rng(14)
    for extent in (1.5, 4.0, 10.0):
        rho = rng.uniform(0.0, extent, 20_000)
        z = rng.uniform(-extent, extent, 20_000)
        keep = np.hypot(rho - 1.0, z) > 0.05
        rho, z = rho[keep], z[keep]
        ours = coil_cylindrical_field(rho, z)
        paper = loop_cylindrical_field(rho, z)
        field_scale = np.hypot(paper.H_rho, paper.H_z)
        grad_scale = np.abs(paper.dH_z_dz) + np.abs(paper.dH_rho_drho) + np.abs(paper.dH_rho_dz)
        grad_scale += np.abs(paper.H_rho_over_rho)
        for name in ("H_rho", "H_z"):
            err = np.abs(getattr(ours, name) - getattr(paper, name))
            assert np.all(err < COIL_KERNEL_RTOL * field_scale)
        for name in ("dH_rho_drho", "dH_rho_dz", "dH_z_drho", "dH_z_dz", "H_rho_over_rho"):
            err = np.abs(getattr(ours, name) - getattr(paper, name))
            assert np.all(err < COIL_KERNEL_RTOL * grad_scale)


# ----------------------------------------------------------------------------- limits


def test_thin_disk_is_a_current_loop_at_its_rim() -> None:
    a, J = 0.02, 1.3
    rng = np.random.default_rng(5)
    pts = rng.uniform(-2 * a, 2 * a, (1500, 3))
    d = np.hypot(np.hypot(pts[:, 0], pts[:, 1]) - a, pts[:, 2])
    pts, d = pts[d > 0.1 * a], d[d > 0.1 * a]
    for t in (1e-4 * a, 1e-3 * a):
        disk = CylinderMagnet(radius_m=a, thickness_m=t, polarization_T=J)
        loop = CircularCoil(radius_m=a, current_A=J / MU_0 * t)  # I = M t
        B1, G1 = disk.field_and_gradient_si(pts)
        B2, G2 = loop.field_and_gradient_si(pts)
        assert np.max(rel_norm(B1, B2) * (d / t) ** 2) < THIN_DISK_C
        assert np.max(rel_norm(G1, G2) * (d / t) ** 2) < THIN_DISK_C


@pytest.mark.parametrize("case", CASES, ids=IDS)
def test_far_field_is_a_dipole(case: Case) -> None:
    src = case.source
    if isinstance(src, CylinderMagnet):
        moment = (
            src.polarization_T
            * math.pi
            * (src.radius_m**2 - src.inner_radius_m**2)
            * src.thickness_m
            / MU_0
        )
    elif isinstance(src, CuboidMagnet):
        area = (
            src.length_m * src.width_m
            - math.pi * src.hole_radius_m**2
            - src.hole_length_m * src.hole_width_m
        )
        moment = src.polarization_T * area * src.thickness_m / MU_0
    elif isinstance(src, DipoleRing):
        moment = src.count * src.moment_Am2
    else:
        moment = src.turns * src.current_A * math.pi * src.radius_m**2
    assert src.dipole_moment_Am2 == pytest.approx(moment, rel=1e-14)
    dipole = PointDipole(moment=MU_0 * moment)  # scale-free kernel: mu0 m in T m^3 gives B in T
    rng = np.random.default_rng(6)
    center = np.array([0.0, 0.0, case.center_z])
    for distance in (30.0, 300.0):
        directions = rng.normal(size=(100, 3))
        directions /= np.linalg.norm(directions, axis=1)[:, None]
        pts = center + distance * src.size_m * directions
        B, G = src.field_and_gradient_si(pts)
        assert np.max(rel_norm(B, dipole.field(pts - center))) * distance**2 < FAR_FIELD_C
        assert np.max(rel_norm(G, dipole.gradient(pts - center))) * distance**2 < FAR_GRADIENT_C


# ----------------------------------------------------------------------------- axisymmetric part


@pytest.mark.parametrize("plate", [PLATE, SQUARE_HOLE_PLATE], ids=["rectangle", "square"])
def test_plate_axisymmetric_part_is_its_on_axis_series(plate: CuboidMagnet) -> None:
    """The azimuthal average of the plate's field is the field of its on-axis derivatives."""
    phi = 2 * np.pi * np.arange(AVERAGE_NODES) / AVERAGE_NODES
    for rho_frac, z_frac in ((0.05, 0.6), (0.1, 1.0), (0.03, -0.9)):
        rho = rho_frac * plate.size_m
        z = plate.z_center_m + z_frac * plate.size_m
        pts = np.stack([rho * np.cos(phi), rho * np.sin(phi), np.full_like(phi, z)], axis=-1)
        B = plate.field_si(pts)
        mean_rho = np.mean(B[:, 0] * np.cos(phi) + B[:, 1] * np.sin(phi))
        mean_z = np.mean(B[:, 2])
        series = near_axis_field(np.array([rho]), plate.axial_derivatives_si([z], 21))
        scale = abs(series.H_z[0])
        assert abs(mean_z - series.H_z[0]) < AVERAGE_RTOL * scale
        assert abs(mean_rho - series.H_rho[0]) < AVERAGE_RTOL * scale


def test_plate_gradient_on_axis_shows_the_missing_m2_harmonic() -> None:
    z = 0.03
    point = np.array([[0.0, 0.0, z]])
    for plate, square in ((PLATE, False), (SQUARE_HOLE_PLATE, True)):
        G = plate.gradient_si(point)[0]
        dB = plate.axial_derivatives_si([z], 1)[1, 0]
        # the azimuthal average has dB_x/dx = dB_y/dy = -B'/2 on the axis
        assert 0.5 * (G[0, 0] + G[1, 1]) == pytest.approx(-0.5 * dB, rel=1e-12)
        anisotropy = abs(G[0, 0] - G[1, 1]) / abs(dB)
        if square:
            assert anisotropy < 1e-12  # C4 symmetry: no m = 2 term
        else:
            assert anisotropy > 1e-2  # a rectangle: the on-axis analysis misses this


def test_dipole_ring_is_axisymmetric_to_order_rho_to_the_N_minus_1() -> None:
    z = 0.02
    ratios = []
    for rho_frac in (0.04, 0.08):
        ring = DipoleRing(count=6, radius_m=0.025, moment_Am2=1.0)
        rho = rho_frac * ring.radius_m
        pts = np.array([[rho, 0.0, z]])
        series = near_axis_field(np.array([rho]), ring.axial_derivatives_si([z], 21))
        exact = ring.field_si(pts)[0]
        ratios.append(abs(exact[2] - series.H_z[0]) / abs(series.H_z[0]))
    # the first non-axisymmetric harmonic is cos(6 phi) rho^6 in the potential: B_z ~ rho^6
    slope = math.log(ratios[1] / ratios[0]) / math.log(2.0)
    assert slope == pytest.approx(6.0, abs=SLOPE_TOL)


# ----------------------------------------------------------------------------- composites


def test_superposition_adds_fields_gradients_and_axial_derivatives() -> None:
    total = Superposition((CYL, PLATE, DIPOLES))
    pts = sample(CASES[0], 100, 0.1, seed=7, scale=2.0)
    pts = pts[(cuboid_clearance(pts, PLATE) > 0.002) & (ring_clearance(pts, DIPOLES) > 0.002)]
    B, G = total.field_and_gradient_si(pts)
    parts = [s.field_and_gradient_si(pts) for s in (CYL, PLATE, DIPOLES)]
    np.testing.assert_allclose(B, sum(p[0] for p in parts), rtol=LINEARITY_RTOL, atol=1e-18)
    np.testing.assert_allclose(G, sum(p[1] for p in parts), rtol=LINEARITY_RTOL, atol=1e-16)
    np.testing.assert_array_equal(total.field_si(pts), B)
    z = np.array([0.03, 0.05])
    np.testing.assert_allclose(
        total.axial_derivatives_si(z, 4),
        sum(s.axial_derivatives_si(z, 4) for s in (CYL, PLATE, DIPOLES)),
        rtol=LINEARITY_RTOL,
    )


def test_ring_is_a_cylinder_minus_a_cylinder() -> None:
    outer = CylinderMagnet(radius_m=0.04, thickness_m=0.015, polarization_T=0.38, z_center_m=0.01)
    inner = CylinderMagnet(radius_m=0.015, thickness_m=0.015, polarization_T=-0.38, z_center_m=0.01)
    pts = sample(CASES[1], 200, CLEARANCE, seed=8)
    B, G = Superposition((outer, inner)).field_and_gradient_si(pts)
    B_ring, G_ring = RING.field_and_gradient_si(pts)
    assert np.max(rel_norm(B_ring, B)) < LINEARITY_RTOL
    assert np.max(rel_norm(G_ring, G)) < LINEARITY_RTOL


def test_superposition_of_dimensionless_sources() -> None:
    loops = (CurrentLoop(), CurrentLoop(radius=2.0, center_field=0.5))
    total = Superposition(loops)
    pts = np.array([[0.1, 0.2, 0.5], [1.5, -0.3, 0.2]])
    np.testing.assert_allclose(
        total.field(pts), loops[0].field(pts) + loops[1].field(pts), rtol=1e-15
    )
    np.testing.assert_allclose(
        total.gradient(pts), loops[0].gradient(pts) + loops[1].gradient(pts), rtol=1e-15
    )
    field = total.axial_field(0.55)
    H = loops[0].axial_field(0.55).H + loops[1].axial_field(0.55).H
    assert pytest.approx(H, rel=1e-15) == field.H
    with pytest.raises(InvalidParameterError, match="field_si needs SI sources"):
        total.field_si(pts)


def test_superposition_refuses_mixed_families_and_empty() -> None:
    with pytest.raises(InvalidParameterError, match="all SI sources or all dimensionless"):
        Superposition((CYL, CurrentLoop()))
    with pytest.raises(InvalidParameterError, match="at least one source"):
        Superposition(())
    tilted = Tilted.by_angle(CYL, 0.1)
    with pytest.raises(InvalidParameterError, match=r"sources\[1\] must be axisymmetric"):
        Superposition((CYL, tilted)).axial_derivatives_si([0.03])


ROTATION = Rotation.from_rotvec([0.3, -0.2, 0.5]).as_matrix()


@pytest.mark.parametrize(
    "case", [CASES[0], CASES[2], CASES[5]], ids=["cylinder", "plate", "dipole_ring"]
)
def test_tilted_source_rotates_covariantly(case: Case) -> None:
    pivot = np.array([0.01, -0.02, 0.005])
    tilted = Tilted(case.source, ROTATION, pivot)
    local = sample(case, 100, FD_CLEARANCE, seed=9)
    world = pivot + (local - pivot) @ ROTATION.T  # x = p + R (x' - p)
    B, G = tilted.field_and_gradient_si(world)
    B0, G0 = case.source.field_and_gradient_si(local)
    assert np.max(rel_norm(B, B0 @ ROTATION.T)) < ROTATION_RTOL
    assert np.max(rel_norm(G, np.einsum("ia,nab,jb->nij", ROTATION, G0, ROTATION))) < ROTATION_RTOL
    # the rotated gradient is the derivative of the rotated field (independent of the formula)
    step = _numdiff.DEFAULT_RELATIVE_STEP * case.source.size_m
    assert np.max(rel_norm(G, _numdiff.gradient(tilted.field_si, world, step))) < FD_RTOL


def test_tilted_composition_and_axis_rotation() -> None:
    pts = sample(CASES[0], 50, CLEARANCE, seed=10)
    # a rotation about the symmetry axis changes nothing
    spun = Tilted(CYL, Rotation.from_euler("z", 0.7))
    assert np.max(rel_norm(spun.field_si(pts), CYL.field_si(pts))) < ROTATION_RTOL
    # two tilts compose: R2 R1
    first, second = Tilted.by_angle(CYL, 0.2, axis=(1, 0, 0)), Rotation.from_euler("y", -0.35)
    twice = Tilted(first, second)
    once = Tilted(CYL, second.as_matrix() @ first._matrix)
    assert np.max(rel_norm(twice.field_si(pts), once.field_si(pts))) < ROTATION_RTOL
    # a dimensionless loop tilts as well
    loop = Tilted.by_angle(CurrentLoop(), 0.1, axis=(0, 1, 0))
    assert loop.field(np.array([[0.1, 0.0, 0.5]])).shape == (1, 3)
    with pytest.raises(InvalidParameterError, match="proper rotation"):
        Tilted(CYL, np.diag([1.0, 1.0, -1.0]))


# ----------------------------------------------------------------------------- units


def test_paper_units_round_trip() -> None:
    scales = Scales(length_m=0.03, field_T=0.25, moment_Am2=0.6)
    view = CYL.in_paper_units(scales)
    # the spec converts into the one paper-units family; InPaperUnits is the same source
    assert isinstance(view, MagnetizedCylinder)
    pts_m = sample(CASES[0], 50, CLEARANCE, seed=11)
    x = pts_m / 0.03
    np.testing.assert_array_equal(InPaperUnits(CYL, scales).field(x), view.field(x))
    # relative to |B| and |G| per point: a near-zero component carries the rounding of the rest
    assert np.max(rel_norm(view.field(x) * 0.25, CYL.field_si(pts_m))) < UNITS_RTOL
    assert np.max(rel_norm(view.gradient(x) * 0.25 / 0.03, CYL.gradient_si(pts_m))) < UNITS_RTOL
    B, G = view.field_and_gradient(x)
    np.testing.assert_array_equal(B, view.field(x))
    np.testing.assert_array_equal(G, view.gradient(x))
    h = 0.035
    derivs = CYL.axial_derivatives_si([h], 4)[:, 0]
    ours = view.axial_derivatives([h / 0.03], 4)[:, 0]
    np.testing.assert_allclose(ours, derivs * 0.03 ** np.arange(5) / 0.25, rtol=UNITS_RTOL)
    local = view.axial_field(h / 0.03)
    assert (local.H, local.dH, local.d2H) == pytest.approx(tuple(ours[:3]), rel=1e-15)


@pytest.mark.parametrize("current", [80.0, -80.0])
def test_coil_in_paper_units_is_the_papers_current_loop(current: float) -> None:
    coil = CircularCoil(radius_m=0.05, current_A=current, turns=3, z_m=0.0)
    scales = Scales(length_m=0.05, field_T=abs(coil.center_field_T), moment_Am2=1.0)
    view = coil.in_paper_units(scales)
    loop = CurrentLoop(radius=1.0, center_field=math.copysign(1.0, current))
    x = np.array([[0.1, 0.2, 0.55], [0.9, -0.4, 0.3], [0.0, 0.0, 0.6]])
    np.testing.assert_allclose(view.field(x), loop.field(x), rtol=UNITS_RTOL, atol=1e-16)
    np.testing.assert_allclose(view.gradient(x), loop.gradient(x), rtol=UNITS_RTOL, atol=1e-16)
    assert view.axial_field(0.55).d2H == pytest.approx(loop.axial_field(0.55).d2H, rel=1e-13)
    assert coil.center_field_T == pytest.approx(MU_0 * 3 * current / 0.1, rel=1e-15)


def test_in_paper_units_of_a_tilted_source_has_no_axial_derivatives() -> None:
    scales = Scales(length_m=0.03, field_T=0.25, moment_Am2=0.6)
    view = InPaperUnits(Tilted.by_angle(CYL, 0.05), scales)
    assert view.field(np.array([[0.0, 0.0, 1.0]])).shape == (1, 3)
    with pytest.raises(InvalidParameterError, match="source must be axisymmetric"):
        view.axial_field(1.0)
    with pytest.raises(InvalidParameterError, match="source must be an SI field source"):
        InPaperUnits(CurrentLoop(), scales)  # type: ignore[arg-type]


def test_protocols() -> None:
    for case in CASES:
        assert isinstance(case.source, SIAxisymmetricSource)
    assert isinstance(Tilted.by_angle(CYL, 0.1), SIFieldSource)
    assert isinstance(MagpylibSource(CASES[0].magpylib(), CYL.size_m), SIFieldSource)


# ----------------------------------------------------------------------------- magpylib adapter


def test_magpylib_source_gradient_by_finite_differences() -> None:
    wrapped = MagpylibSource(CASES[0].magpylib(), CYL.size_m)
    pts = sample(CASES[0], 60, FD_CLEARANCE, seed=12)
    B, G = wrapped.field_and_gradient_si(pts)
    np.testing.assert_allclose(B, CYL.field_si(pts), rtol=MAGPYLIB_RTOL, atol=1e-16)
    assert np.max(rel_norm(G, CYL.gradient_si(pts))) < MAGPYLIB_SOURCE_FD_RTOL


# ----------------------------------------------------------------------------- profiles


def test_profile_from_function_reproduces_the_derivatives_and_near_axis_field() -> None:
    profile = AxialProfile.from_function(lambda z: CYL.axial_derivatives_si(z, 0)[0], 0.005, 0.1)
    z = np.linspace(0.01, 0.09, 9)
    ours = profile.axial_derivatives_si(z, 2)
    exact = CYL.axial_derivatives_si(z, 2)
    for k in range(3):
        assert np.max(np.abs(ours[k] - exact[k])) < PROFILE_RTOL[k] * np.max(np.abs(exact[k]))
    rho = 0.1 * CYL.radius_m
    pts = np.stack(
        [np.full_like(z, rho / math.sqrt(2)), np.full_like(z, rho / math.sqrt(2)), z], axis=-1
    )
    B, G = profile.field_and_gradient_si(pts)
    assert np.max(rel_norm(B, CYL.field_si(pts))) < PROFILE_SERIES_RTOL
    assert np.max(rel_norm(G, CYL.gradient_si(pts))) < PROFILE_SERIES_GRAD_RTOL
    with pytest.raises(
        InvalidParameterError, match=r"heights_m must lie in the profile's interval"
    ):
        profile.axial_derivatives_si([0.2])
    with pytest.raises(InvalidParameterError, match=r"points_m\[:, 2\] must lie in"):
        profile.field_si([0.0, 0.0, 0.001])


@pytest.mark.parametrize(("noise_T", "sigma_given"), [(1e-4, True), (1e-3, False)])
def test_profile_fit_recovers_field_and_derivatives_within_uncertainty(
    noise_T: float, sigma_given: bool
) -> None:
    hover = 0.035
    truth = CYL.axial_derivatives_si([hover], 2)[:, 0]
    z = np.linspace(0.015, 0.07, 56)
    clean = CYL.axial_derivatives_si(z, 0)[0]
    rng = np.random.default_rng(13)
    pulls = []
    for _ in range(PROFILE_TRIALS):
        measured = clean + rng.normal(0.0, noise_T, z.size)
        fit = fit_axial_profile(z, measured, sigma_T=noise_T if sigma_given else None)
        estimate = fit.estimate(hover)
        pulls.append((estimate.values - truth) / estimate.sigmas)
    pulls_arr = np.array(pulls)
    assert np.all(np.abs(pulls_arr.mean(axis=0)) < PULL_MEAN_MAX)
    spread = pulls_arr.std(axis=0)
    assert np.all((spread > PULL_SPREAD[0]) & (spread < PULL_SPREAD[1]))
    assert np.all(np.mean(np.abs(pulls_arr) < 2.0, axis=0) > PULL_COVERAGE_MIN)
    # the last fit reports itself
    assert fit.n_points == z.size
    assert sum(w for _, w in fit.degree_weights) == pytest.approx(1.0)
    assert fit.noise_T == pytest.approx(noise_T, rel=0.3)
    values, sigmas = fit.derivatives([hover], 2)
    np.testing.assert_allclose(values[:, 0], estimate.values, rtol=1e-14)
    np.testing.assert_allclose(sigmas[:, 0], estimate.sigmas, rtol=1e-10)


def test_profile_fit_of_a_single_degree_and_warning() -> None:
    z = np.linspace(0.015, 0.07, 30)
    B = CYL.axial_derivatives_si(z, 0)[0]
    fit = fit_axial_profile(z, B, degree=3, sigma_T=1e-3)
    assert fit.degree == 3
    assert fit.degree_weights == ((3, 1.0),)
    assert fit.message.startswith("degree 3 given")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(HovertopWarning, match="reduced chi"):
            fit_axial_profile(z, B, degree=2, sigma_T=1e-6)


# ----------------------------------------------------------------------------- bad input


BAD_INPUTS: list[tuple[Callable[[], object], str]] = [
    (
        lambda: CylinderMagnet(radius_m=-0.01, thickness_m=0.01, polarization_T=1.0),
        r"radius_m must be > 0",
    ),
    (
        lambda: CylinderMagnet(radius_m=0.01, thickness_m=0.0, polarization_T=1.0),
        r"thickness_m must be > 0",
    ),
    (
        lambda: CylinderMagnet(radius_m=0.01, thickness_m=0.01, polarization_T=math.nan),
        r"polarization_T must be a finite",
    ),
    (
        lambda: CylinderMagnet(
            radius_m=0.01, thickness_m=0.01, polarization_T=1.0, inner_radius_m=0.02
        ),
        r"inner_radius_m must be < radius_m = 0.01 \(units of m\): the hole must lie inside",
    ),
    (
        lambda: CylinderMagnet(radius_m=True, thickness_m=0.01, polarization_T=1.0),
        r"radius_m must be a finite",
    ),
    (
        lambda: CuboidMagnet(
            length_m=0.05, width_m=0.03, thickness_m=0.01, polarization_T=1.0, hole_radius_m=0.02
        ),
        r"hole_radius_m must be < min\(length_m, width_m\)/2",
    ),
    (
        lambda: CuboidMagnet(
            length_m=0.05, width_m=0.03, thickness_m=0.01, polarization_T=1.0, hole_length_m=0.01
        ),
        r"hole_length_m and hole_width_m must both be > 0",
    ),
    (
        lambda: CuboidMagnet(
            length_m=0.05,
            width_m=0.03,
            thickness_m=0.01,
            polarization_T=1.0,
            hole_length_m=0.06,
            hole_width_m=0.01,
        ),
        r"hole_length_m must be < length_m",
    ),
    (
        lambda: CuboidMagnet(
            length_m=0.05,
            width_m=0.03,
            thickness_m=0.01,
            polarization_T=1.0,
            hole_radius_m=0.005,
            hole_length_m=0.01,
            hole_width_m=0.01,
        ),
        r"hole_radius_m must be 0 when a rectangular hole",
    ),
    (
        lambda: CuboidMagnet(length_m=math.inf, width_m=0.03, thickness_m=0.01, polarization_T=1.0),
        r"length_m must be a finite",
    ),
    (lambda: DipoleRing(count=0, radius_m=0.02, moment_Am2=1.0), r"count must be an integer >= 1"),
    (lambda: DipoleRing(count=4, radius_m=-0.02, moment_Am2=1.0), r"radius_m must be > 0"),
    (
        lambda: CircularCoil(radius_m=0.02, current_A=1.0, turns=2.5),  # type: ignore[arg-type]
        r"turns must be an integer >= 1",
    ),
    (lambda: CircularCoil(radius_m=0.02, current_A=math.nan), r"current_A must be a finite"),
    (lambda: CYL.field_si([[0.0, math.nan, 0.1]]), r"points_m must be finite everywhere"),
    (lambda: CYL.field_si([[0.0, 0.1]]), r"points_m must have shape \(n, 3\)"),
    (lambda: CYL.axial_derivatives_si([0.1], order=-1), r"order must be an integer >= 0"),
    (lambda: CYL.axial_derivatives_si([math.nan]), r"heights_m must be finite everywhere"),
    (lambda: MagpylibSource(object(), 0.01), r"source must be a magpylib source with getB"),
    (
        lambda: AxialProfile(coefficients=(1.0,), z_min_m=0.1, z_max_m=0.05),
        r"z_max_m must be > z_min_m",
    ),
    (
        lambda: fit_axial_profile([0.1, 0.2, 0.3], [1.0, 2.0, 3.0]),
        r"z_m must hold at least 5 distinct",
    ),
    (lambda: fit_axial_profile(np.arange(8.0), np.ones(7)), r"B_T must have the same shape"),
    (lambda: fit_axial_profile(np.arange(8.0), np.ones(8), sigma_T=-1.0), r"sigma_T must be > 0"),
    (lambda: Tilted(CYL, np.eye(2)), r"rotation must be a 3x3 rotation matrix"),
    (lambda: Tilted.by_angle(CYL, 0.1, axis=(0, 0, 0)), r"axis must be a non-zero 3-vector"),
    (
        lambda: _numdiff.gradient(CYL.field_si, np.zeros((1, 3)), step=0.0),
        r"step must be a finite number > 0",
    ),
    (lambda: _numdiff.derivative(np.sin, np.zeros(1), order=3, step=1e-3), r"order must be 1 or 2"),
]


@pytest.mark.parametrize(("make", "message"), BAD_INPUTS, ids=[m for _, m in BAD_INPUTS])
def test_bad_input_names_the_parameter(make: Callable[[], object], message: str) -> None:
    with pytest.raises(InvalidParameterError, match=message):
        make()


def test_numdiff_derivatives_of_a_known_function() -> None:
    x = np.linspace(0.1, 2.0, 7)
    np.testing.assert_allclose(_numdiff.derivative(np.sin, x, 1, 1e-2), np.cos(x), rtol=1e-12)
    np.testing.assert_allclose(_numdiff.derivative(np.sin, x, 2, 1e-2), -np.sin(x), rtol=1e-9)


def test_to_magpylib_without_magpylib_names_the_install(monkeypatch: pytest.MonkeyPatch) -> None:
    """magpylib is a test extra, not a dependency: with it missing, to_magpylib says how to
    install it in one line (a HovertopError, which the CLI prints), not a bare
    ModuleNotFoundError."""
    import sys

    from hovertop.errors import HovertopError
    from hovertop.fields.magnets import CylinderMagnet

    monkeypatch.setitem(sys.modules, "magpylib", None)  # import magpylib now raises
    magnet = CylinderMagnet(radius_m=0.01, thickness_m=0.005, polarization_T=-1.0)
    with pytest.raises(HovertopError, match="pip install magpylib"):
        magnet.to_magpylib()
