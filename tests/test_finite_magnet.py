"""The finite top magnet off the centre of mass (hovertop.finite_magnet).

Independent references:

* **magpylib-force** (a maintained extension of magpylib): force and torque on the same ring,
  cut into thin full annuli (one radial and one axial cell each, so its equal-moment cells
  are exact in azimuth; its midpoint rule in r and z converges like h^2), at two cuttings
  combined by Richardson extrapolation, above a magpylib Cylinder and a magpylib Circle;
* **closed forms**: in a field with a uniform gradient the force mu G n is independent of
  the shape and the torque about the centre of mass is mu n x H(r + d n) + d n x F (the
  lever arm of the offset d);
* **the point-dipole limit**: hovertop.dynamics' Eqs. (3)-(4) as the magnet shrinks at a
  fixed moment, with the error falling like size^2;
* **laws**: F = -grad U and tau = -n x dU/dn (energy by the field alone); k_xx = -k_zz/2
  (Laplace's equation on the axis) and k_xa = k_ax (a conservative coupling);
* **a second formulation**: the on-axis lift F_z = M * integral over the two faces of B_z
  (the divergence theorem; scipy quad), with the root found here, against axial_equilibria;
* **the full equations**: the 10-dim Jacobian's eigenvalues against the generalised quartic.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.optimize import brentq
from scipy.spatial.transform import Rotation

from hovertop import CurrentLoop, Top
from hovertop.dynamics import System, _force_torque
from hovertop.errors import InvalidParameterError
from hovertop.fields import MU_0, CylinderMagnet
from hovertop.finite_magnet import (
    FiniteMagnet,
    axial_coupling,
    axial_equilibria,
    axial_lift,
    energy,
    finite_mass_window,
    force_torque,
    linear_modes,
    secular_coefficients,
    spin_windows,
    upright,
)
from hovertop.region import FixedInertia, mass_window
from hovertop.stability import spin_windows as point_spin_windows
from hovertop.units import Quantity, Scales

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
LOOP = CurrentLoop()

# ------------------------------------------------------------------------------------------
# magpylib-force
# ------------------------------------------------------------------------------------------

# The issue asks for 1e-3. The Richardson-extrapolated reference is good to ~1e-7 (its two
# cuttings differ by 2e-5 force, 2e-4 torque; the extrapolation removes the h^2 term) and
# magpylib-force's gradient by differences (eps = 1e-5 m) to (eps/d)^2 ~ 1e-7, so 1e-5 is
# a stricter test that still leaves two orders of margin.
MAGPYLIB_RTOL = 1e-5


def _rotation_to(n: np.ndarray) -> Rotation:
    n = n / np.linalg.norm(n)
    v = np.cross([0.0, 0.0, 1.0], n)
    s = float(np.linalg.norm(v))
    if s < 1e-15:
        return Rotation.identity()
    return Rotation.from_rotvec(v / s * math.atan2(s, n[2]))


def _magpylib_force_torque(
    base: object, ring: dict[str, float], cm: np.ndarray, axis: np.ndarray, n_r: int, n_z: int
) -> tuple[np.ndarray, np.ndarray]:
    """magpylib-force on the ring cut into n_r x n_z full annuli (SI: N, N m about cm)."""
    import magpylib as magpy
    import magpylib_force

    rot = _rotation_to(axis)
    n = rot.apply([0.0, 0.0, 1.0])
    centre = cm + ring["offset"] * n
    r_edges = np.linspace(ring["a"], ring["b"], n_r + 1)
    z_edges = np.linspace(-ring["t"] / 2, ring["t"] / 2, n_z + 1)
    pieces = []
    for i in range(n_r):
        for j in range(n_z):
            piece = magpy.magnet.CylinderSegment(
                dimension=(r_edges[i], r_edges[i + 1], z_edges[j + 1] - z_edges[j], 0.0, 360.0),
                polarization=(0.0, 0.0, ring["J"]),
                position=centre + rot.apply([0.0, 0.0, 0.5 * (z_edges[j] + z_edges[j + 1])]),
                orientation=rot,
            )
            piece.meshing = 24  # cells along the circumference only (thin annulus)
            pieces.append(piece)
    ft = magpylib_force.getFT(base, pieces, anchor=cm, eps=1e-5, squeeze=False)
    return ft[:, 0].sum(axis=0), ft[:, 1].sum(axis=0)


def _reference(base: object, ring: dict[str, float], cm: np.ndarray, axis: np.ndarray):
    coarse = _magpylib_force_torque(base, ring, cm, axis, 8, 4)
    fine = _magpylib_force_torque(base, ring, cm, axis, 16, 8)
    return tuple(f + (f - c) / 3.0 for c, f in zip(coarse, fine, strict=True))


CYLINDER_BASE = CylinderMagnet(
    radius_m=0.05, thickness_m=0.02, polarization_T=-0.38, z_center_m=-0.01
)
CYL_RING = {"a": 0.004, "b": 0.015, "t": 0.006, "J": 0.38}
LOOP_RING = {"a": 0.0025, "b": 0.0125, "t": 0.004, "J": 0.38}
LOOP_RADIUS_M, LOOP_CURRENT_A = 0.05, -100.0  # B_z(0) = mu0 I/(2a) < 0: the paper's loop

POSES = [  # base, ring offset (m), centre of mass (m), axis
    ("cylinder", 0.003, (0.008, -0.005, 0.045), (0.2, 0.1, 1.0)),
    ("cylinder", -0.004, (-0.012, 0.004, 0.036), (0.287, 0.497, 0.819)),  # 35 deg tilt
    ("loop", 0.003, (0.005, 0.0025, 0.0275), (-0.15, 0.05, 1.0)),
    ("loop", -0.002, (0.0, 0.0, 0.03), (0.0, -0.342, 0.940)),  # on the axis, 20 deg tilt
]


@pytest.mark.parametrize(("base", "offset", "cm", "axis"), POSES)
def test_force_and_torque_agree_with_magpylib_force(base, offset, cm, axis):
    import magpylib as magpy

    cm, axis = np.asarray(cm), np.asarray(axis, dtype=float)
    if base == "cylinder":
        ring = dict(CYL_RING, offset=offset)
        magpy_base = CYLINDER_BASE.to_magpylib()
        field_T = 0.01
        length = 0.05
    else:
        ring = dict(LOOP_RING, offset=offset)
        magpy_base = magpy.current.Circle(diameter=2 * LOOP_RADIUS_M, current=LOOP_CURRENT_A)
        field_T = MU_0 * abs(LOOP_CURRENT_A) / (2 * LOOP_RADIUS_M)
        length = LOOP_RADIUS_M
    mu = ring["J"] * math.pi * (ring["b"] ** 2 - ring["a"] ** 2) * ring["t"] / MU_0
    scales = Scales(length_m=length, field_T=field_T, moment_Am2=mu)
    source = CYLINDER_BASE.in_paper_units(scales) if base == "cylinder" else LOOP
    magnet = FiniteMagnet(
        outer_radius=ring["b"] / length,
        inner_radius=ring["a"] / length,
        thickness=ring["t"] / length,
        offset=offset / length,
    )
    F, T = force_torque(source, magnet, cm / length, axis)
    F_si = F[0] * scales.factor(Quantity.FORCE)
    T_si = T[0] * scales.factor(Quantity.ENERGY)  # torque unit m0 g R = mu B0
    F_ref, T_ref = _reference(magpy_base, ring, cm, axis)
    f_err = np.linalg.norm(F_si - F_ref) / np.linalg.norm(F_ref)
    t_err = np.linalg.norm(T_si - T_ref) / np.linalg.norm(T_ref)
    assert f_err < MAGPYLIB_RTOL, (f_err, F_si, F_ref)
    assert t_err < MAGPYLIB_RTOL, (t_err, T_si, T_ref)


# ------------------------------------------------------------------------------------------
# Quadrature, limits, closed forms, laws
# ------------------------------------------------------------------------------------------

BIG = {"outer_radius": 0.3, "inner_radius": 0.06, "thickness": 0.1, "offset": 0.05}
POSE = (np.array([0.08, -0.05, 0.5]), np.array([0.25, 0.1, 1.0]))  # close to the loop


@pytest.mark.parametrize("vary", ["radial", "axial", "azimuthal", "all"])
def test_quadrature_converges_exponentially_in_the_order(vary):
    """Errors against orders (40, 40, 80) fall by >= 5x per step of k (measured: 10-500x)
    until rounding (1e-13); k nodes in the radius and along the axis, 2k in azimuth."""
    full = {"radial_order": 40, "axial_order": 40, "azimuthal_order": 80}
    F_ref, T_ref = force_torque(LOOP, FiniteMagnet(**BIG, **full), *POSE)
    errors = []
    for k in range(1, 7):
        orders = {"radial_order": k, "axial_order": k, "azimuthal_order": 2 * k}
        if vary != "all":
            orders = full | {f"{vary}_order": orders[f"{vary}_order"]}
        F, T = force_torque(LOOP, FiniteMagnet(**BIG, **orders), *POSE)
        errors.append(
            max(
                np.linalg.norm(F - F_ref) / np.linalg.norm(F_ref),
                np.linalg.norm(T - T_ref) / np.linalg.norm(T_ref),
            )
        )
    for coarse, fine in itertools.pairwise(errors):
        assert fine < max(coarse / 5.0, 1e-13), errors
    F, T = force_torque(LOOP, FiniteMagnet(**BIG), *POSE)  # the default orders (8, 4, 16)
    assert np.linalg.norm(F - F_ref) / np.linalg.norm(F_ref) < 1e-10
    assert np.linalg.norm(T - T_ref) / np.linalg.norm(T_ref) < 1e-10


def test_point_dipole_limit_as_the_magnet_shrinks():
    """At fixed moment the finite magnet tends to Eqs. (3)-(4) at its centre, like size^2."""
    r, n = POSE
    n = n / np.linalg.norm(n)
    d = 0.05
    top = Top.disk(mass=1.0, radius=0.25)
    centre = r + d * n
    F0, tau0 = _force_torque(System(LOOP, top), centre, n)
    F0 = F0 - top.mass * System(LOOP, top).gravity  # dynamics adds gravity; remove it
    tau0 = tau0 + np.cross(d * n, F0)  # about the centre of mass: the lever arm of the offset
    errors = []
    for size in (0.1, 0.05, 0.025):
        m = FiniteMagnet(outer_radius=size, inner_radius=0.3 * size, thickness=size, offset=d)
        F, T = force_torque(LOOP, m, r, n)
        errors.append(
            max(
                np.linalg.norm(F[0] - F0) / np.linalg.norm(F0),
                np.linalg.norm(T[0] - tau0) / np.linalg.norm(tau0),
            )
        )
    # the leading correction is quadratic in the size (the magnet's second moments)
    for coarse, fine in itertools.pairwise(errors):
        assert coarse / fine == pytest.approx(4.0, rel=0.1), errors
    assert errors[-1] < 1e-3, errors  # 4.3e-4 at a tenth of the paper's disk radius
    # one node on the axis is the point dipole itself
    F1, T1 = force_torque(LOOP, m.as_point_dipole(), r, n)
    np.testing.assert_allclose(F1[0], F0, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(T1[0], tau0, rtol=1e-12, atol=1e-15)


@dataclasses.dataclass(frozen=True)
class UniformGradient:
    """H(x) = H0 + G x with G symmetric and traceless (curl- and divergence-free)."""

    H0: np.ndarray
    G: np.ndarray

    def field(self, points):
        return self.H0 + np.asarray(points) @ self.G.T

    def gradient(self, points):
        return np.broadcast_to(self.G, (np.asarray(points).shape[0], 3, 3)).copy()


def test_lever_arm_torque_in_a_uniform_gradient():
    G = np.array([[0.3, 0.1, -0.2], [0.1, -0.5, 0.05], [-0.2, 0.05, 0.2]])
    source = UniformGradient(np.array([0.1, -0.2, -1.0]), G)
    r = np.array([0.2, -0.1, 0.6])
    n = np.array([0.3, -0.4, 0.8])
    n = n / np.linalg.norm(n)
    for d in (0.0, 0.15, -0.2):
        m = FiniteMagnet(outer_radius=0.2, inner_radius=0.05, thickness=0.1, offset=d, moment=1.7)
        F, T = force_torque(source, m, r, n)
        F_exact = 1.7 * G @ n  # (m . grad) B, independent of the shape and the position
        T_exact = np.cross(d * n, F_exact) + 1.7 * np.cross(n, source.field(r + d * n))
        # the quadrature is exact for linear fields: only rounding differs
        np.testing.assert_allclose(F[0], F_exact, rtol=1e-13, atol=1e-14)
        np.testing.assert_allclose(T[0], T_exact, rtol=1e-12, atol=1e-14)


def test_force_and_torque_are_minus_the_gradient_of_the_energy():
    m = FiniteMagnet(**BIG)
    r, n = POSE
    n = n / np.linalg.norm(n)
    F, T = force_torque(LOOP, m, r, n)
    step = 1e-5  # central differences: truncation ~1e-10, rounding ~1e-11
    for i in range(3):
        e = np.zeros(3)
        e[i] = step
        dU = energy(LOOP, m, [r + e, r - e], [n, n])
        assert -(dU[0] - dU[1]) / (2 * step) == pytest.approx(F[0, i], abs=1e-8)
        turn = Rotation.from_rotvec(e)  # rotating the top about axis e_i by +-step
        dU = energy(LOOP, m, [r, r], [turn.apply(n), turn.inv().apply(n)])
        assert -(dU[0] - dU[1]) / (2 * step) == pytest.approx(T[0, i], abs=1e-8)


@pytest.mark.parametrize("source_name", ["loop", "ring"])
def test_stiffness_laws_on_the_axis(source_name):
    """k_xx = -k_zz/2 (Laplace's equation, axial symmetry), k_xa = k_ax (conservative)."""
    if source_name == "loop":
        source = LOOP
    else:
        ring = CylinderMagnet(
            radius_m=0.05, inner_radius_m=0.02, thickness_m=0.02, polarization_T=-0.38
        )
        source = ring.in_paper_units(Scales(length_m=0.05, field_T=0.01, moment_Am2=1.0))
    m = FiniteMagnet(**BIG)
    c = axial_coupling(source, m, [0.55, 0.7, 1.0])
    # Richardson differences of smooth integrals: ~1e-11 relative
    np.testing.assert_allclose(c.k_xx, -0.5 * c.k_zz, rtol=1e-8)
    np.testing.assert_allclose(c.k_xa, c.k_ax, rtol=1e-8)
    # 4 azimuthal nodes are exact for the modes the derivatives carry (see axial_coupling)
    c32 = axial_coupling(source, m, [0.55, 0.7, 1.0], azimuthal_order=32)
    for name in ("k_xx", "k_xa", "k_ax", "k_aa"):
        np.testing.assert_allclose(getattr(c, name), getattr(c32, name), rtol=1e-10)


def test_reversing_the_base_and_the_top_changes_nothing():
    """A base whose field points up holds the top with its magnet flipped: same numbers."""
    m = FiniteMagnet(**BIG)
    up = upright(CurrentLoop(center_field=1.0), 0.55)
    h = [0.55, 0.6]
    c_up, c = axial_coupling(up, m, h), axial_coupling(LOOP, m, h)
    for name in ("lift", "k_zz", "k_xx", "k_xa", "k_ax", "k_aa"):
        np.testing.assert_allclose(getattr(c_up, name), getattr(c, name), rtol=1e-14)
    assert upright(LOOP, 0.55) is LOOP


def test_point_dipole_coupling_is_the_papers():
    """One node at the centre of mass: k_xx = mu H''/2, k_xa = mu H'/2, k_aa = mu H (Eq. 16)."""
    m = FiniteMagnet(outer_radius=0.1, thickness=0.1).as_point_dipole()
    h = np.array([0.52, 0.55, 0.62])
    c = axial_coupling(LOOP, m, h)
    H, dH, d2H = LOOP.axial_derivatives(h, 2)
    np.testing.assert_allclose(c.lift, dH, rtol=1e-13)
    np.testing.assert_allclose(c.k_xx, d2H / 2, rtol=1e-8)
    np.testing.assert_allclose(c.k_xa, dH / 2, rtol=1e-8)
    np.testing.assert_allclose(c.k_aa, H, rtol=1e-8)
    top = Top.disk(mass=float(dH[1]), radius=0.25)
    (w,) = spin_windows(c, top, index=1)
    (w0,) = point_spin_windows(top, LOOP.axial_field(0.55))
    assert (w.lower, w.upper) == pytest.approx((w0.lower, w0.upper), rel=1e-7)


# ------------------------------------------------------------------------------------------
# Equilibrium, stability, mass window
# ------------------------------------------------------------------------------------------

RING_TOP = FiniteMagnet(outer_radius=0.25, inner_radius=0.05, thickness=0.08, offset=0.04)


def _lift_by_faces(source, magnet: FiniteMagnet, z_cm: float) -> float:
    """F_z = M * 2 pi * int rho [B_z(rho, top) - B_z(rho, bottom)] d rho (divergence theorem)."""
    a, b, t = magnet.inner_radius, magnet.outer_radius, magnet.thickness
    volume = math.pi * (b * b - a * a) * t
    top_z, bottom_z = z_cm + magnet.offset + t / 2, z_cm + magnet.offset - t / 2

    def integrand(rho: float) -> float:
        H = source.field([[rho, 0.0, top_z], [rho, 0.0, bottom_z]])
        return 2 * math.pi * rho * (H[0, 2] - H[1, 2])

    value, _ = quad(integrand, a, b, epsabs=1e-14, epsrel=1e-13)
    return magnet.moment / volume * value


def test_equilibrium_against_an_independent_root_find():
    mass = 0.85
    (unstable, stable) = axial_equilibria(LOOP, RING_TOP, mass)
    assert not unstable.vertically_stable
    assert stable.vertically_stable
    for eq in (unstable, stable):
        root = brentq(
            lambda z: _lift_by_faces(LOOP, RING_TOP, z) - mass,
            eq.height - 0.02,
            eq.height + 0.02,
            xtol=1e-14,
        )
        assert eq.height == pytest.approx(root, abs=1e-10)  # both to ~1e-13 R
        assert eq.magnet_height == pytest.approx(root + RING_TOP.offset, abs=1e-10)
    # vertical stiffness: -dF_z/dz of the second formulation (central difference, 1e-8)
    step = 1e-4
    k = -(
        _lift_by_faces(LOOP, RING_TOP, stable.height + step)
        - _lift_by_faces(LOOP, RING_TOP, stable.height - step)
    ) / (2 * step)
    assert stable.vertical_stiffness == pytest.approx(k, rel=1e-6)


def _sorted(z: np.ndarray) -> np.ndarray:
    """Eigenvalues ordered by real part (rounded: zero real parts carry ~1e-16 noise), then
    imaginary part."""
    return z[np.lexsort((z.imag, np.round(z.real, 6)))]


def test_jacobian_of_the_full_model_reproduces_the_generalised_quartic():
    """The 10-dim linearisation against Eq. (16) with the finite stiffnesses and sqrt(k_zz/m)."""
    mass = 0.85
    top = Top.disk(mass=mass, radius=0.25)
    (_, eq) = axial_equilibria(LOOP, RING_TOP, mass)
    c = axial_coupling(LOOP, RING_TOP, [eq.height])
    coeffs = secular_coefficients(c, mass, top.I1, top.I3)
    (window,) = spin_windows(c, top)
    for spin in (0.9 * window.lower, 0.5 * (window.lower + window.upper), 1.1 * window.upper):
        modes = linear_modes(LOOP, RING_TOP, top, eq.height, spin)
        poly = [float(np.ravel(x)[0]) for x in (coeffs.A4, coeffs.B3, coeffs.A2, coeffs.B1)]
        poly = [poly[0], poly[1] * spin, poly[2], poly[3] * spin, float(coeffs.A0[0])]
        omega = np.roots(poly)
        vertical = math.sqrt(c.k_zz[0] / mass)
        expected = np.concatenate([1j * omega, -1j * omega, [1j * vertical, -1j * vertical]])
        got = _sorted(modes.eigenvalues)
        scale = np.max(np.abs(got))
        # FD Jacobian ~1e-10 relative, eigenvalues as accurate away from double roots
        np.testing.assert_allclose(got, _sorted(expected), atol=1e-7 * scale)
        assert modes.stable == (window.lower < spin < window.upper)


def test_windows_edges_where_the_full_model_changes_stability():
    mass = 0.85
    top = Top.disk(mass=mass, radius=0.25)
    (_, eq) = axial_equilibria(LOOP, RING_TOP, mass)
    (window,) = spin_windows(axial_coupling(LOOP, RING_TOP, [eq.height]), top)
    for edge, inside in ((window.lower, 1.0), (window.upper, -1.0)):
        assert linear_modes(LOOP, RING_TOP, top, eq.height, edge * (1 + inside * 1e-4)).stable
        assert not linear_modes(LOOP, RING_TOP, top, eq.height, edge * (1 - inside * 1e-4)).stable


def test_mass_window_of_the_point_dipole_limit_is_the_papers():
    top = Top.disk(mass=0.83, radius=0.25)
    mw = finite_mass_window(
        LOOP, FiniteMagnet(outer_radius=1.0, thickness=1.0).as_point_dipole(), top, 0.55
    )
    ref = mass_window(LOOP, FixedInertia(top))
    assert (mw.lower, mw.upper) == pytest.approx((ref.lower, ref.upper), rel=1e-7)


def test_finite_mass_window_edges_are_hovers_with_a_window():
    """Just inside the reported heights the finite top has a spin window; just outside none."""
    top = Top.disk(mass=0.85, radius=0.25)
    mw = finite_mass_window(LOOP, RING_TOP, top, 0.57)
    for h, sign in ((mw.height_lower, 1.0), (mw.height_upper, -1.0)):
        for delta, has in ((1e-6, True), (-1e-6, False)):
            z = h + sign * delta
            c = axial_coupling(LOOP, RING_TOP, [z])
            assert bool(spin_windows(c, dataclasses.replace(top, mass=float(c.lift[0])))) == has
    masses = axial_lift(LOOP, RING_TOP, [mw.height_lower, mw.height_upper])
    assert (mw.lower, mw.upper) == pytest.approx((masses.min(), masses.max()), rel=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"inner_radius": 0.3}, r"inner_radius must be in \[0, outer_radius = 0.2\)"),
        ({"thickness": 0.0}, r"thickness must be > 0"),
        ({"radial_order": 0}, r"radial_order must be an integer in \[1, 256\]"),
        ({"moment": -1.0}, r"moment must be > 0"),
    ],
)
def test_bad_input_names_the_parameter(kwargs, message):
    base = {"outer_radius": 0.2, "thickness": 0.1}
    with pytest.raises(InvalidParameterError, match=message):
        FiniteMagnet(**(base | kwargs))


# ------------------------------------------------------------------------------------------
# The design report
# ------------------------------------------------------------------------------------------


def test_design_reports_the_finite_magnet_and_its_ballast_works():
    from hovertop import finite_magnet as fm
    from hovertop.design import analyse, hover_analysis, load_design

    design = dataclasses.replace(load_design(EXAMPLES / "ferrite_ring.toml"), tilt=False)
    doc = analyse(design).as_json()
    fin = doc["finite_magnet"]
    for key in ("hover_height_m", "spin_window_rad_s", "mass_window_g", "ballast_g"):
        assert key in fin
    assert fin["point_dipole"]["spin_window_rad_s"] == doc["spin_window_rad_s"]
    assert fin["point_dipole"]["mass_window_g"] == doc["mass_window_g"]
    lo, hi = fin["mass_window_g"]
    assert fin["ballast_g"] == pytest.approx(0.5 * (lo + hi) - doc["top_mass_g"], rel=1e-12)
    assert (fin["spin_window_rad_s"] == []) == ("error" in fin)
    # adding the ballast at the centre of mass (I1, I3, offset kept) gives a spin window
    hover = hover_analysis(design, design.base, design.top)
    s, t = hover["scales"], hover["top"]
    L = s.length_m
    mag = design.top_magnet
    magnet = fm.FiniteMagnet(
        outer_radius=mag["outer_radius_m"] / L,
        inner_radius=mag["inner_radius_m"] / L,
        thickness=mag["thickness_m"] / L,
        offset=mag["center_m"] / L,
    )
    heavier = dataclasses.replace(t, mass=t.mass + fin["ballast_g"] / (s.mass_kg * 1e3))
    stable = [
        e for e in axial_equilibria(hover["source"], magnet, heavier.mass) if e.vertically_stable
    ]
    assert any(
        spin_windows(axial_coupling(hover["source"], magnet, [e.height]), heavier) for e in stable
    )
