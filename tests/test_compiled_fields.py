"""Compiled field tables against independent implementations of the same sources.

References: the numpy kernels of :mod:`hovertop.fields` (closed forms written separately,
vectorised), magpylib (an independent library) for the magnets and dipoles, the identities
div H = 0 and curl H = 0 that every source-free field obeys, and the reference flight of
:mod:`hovertop.simulate` (scipy DOP853 on the numpy field) for the fast path above a ring.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from hovertop.compiled_fields import (
    CompiledSource,
    NotCompilableError,
    compiled_field,
    compiled_source,
    field_table,
    profile_row,
)
from hovertop.design import design_scales, load_design
from hovertop.dynamics import System, initial_state
from hovertop.equilibrium import equilibrium_mass
from hovertop.errors import InvalidParameterError
from hovertop.fastpath import fly
from hovertop.fields import (
    AxialProfile,
    CircularCoil,
    CuboidMagnet,
    CurrentLoop,
    CylinderMagnet,
    DipoleRing,
    PointDipole,
    Superposition,
    Tilted,
)
from hovertop.linearize import full_equilibrium
from hovertop.top import Top
from hovertop.units import Scales

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SCALES = Scales(length_m=0.05, field_T=0.02, moment_Am2=0.65)
RING = CylinderMagnet(
    radius_m=0.05, thickness_m=0.02, polarization_T=-0.38, inner_radius_m=0.02, z_center_m=-0.01
)

#: Compiled vs numpy kernels of the same closed forms: only rounding and the AGM (vs cephes)
#: elliptic integrals differ. Measured <= 2e-11 relative, the worst far away (20-30 radii),
#: where the elliptic forms of both lose digits to cancellation (m -> 0); 1e-10 is the
#: accuracy the issue asks for and leaves room for other platforms' libm.
KERNEL_RTOL = 1e-10
#: Against magpylib's field (its own cylinder and dipole formulas): measured <= 2e-11.
MAGPYLIB_RTOL = 1e-10


def _points(seed: int = 3, n: int = 300) -> np.ndarray:
    """Points in units of R: the hover region, near the axis (1e-3 R), on it, and far away."""
    rng = np.random.default_rng(seed)
    p = rng.uniform([-1.5, -1.5, 0.3], [1.5, 1.5, 3.0], (n, 3))
    p[:40, :2] *= 1e-3
    p[40:50, :2] = 0.0
    p[50:70] *= 8.0
    return p


def _relative_errors(
    H: np.ndarray, G: np.ndarray, H_ref: np.ndarray, G_ref: np.ndarray
) -> tuple[float, float]:
    """Max errors relative to |H| (field) and max(|G|, |H|) (gradient, which may vanish)."""
    h = np.linalg.norm(H_ref, axis=1)
    g = np.maximum(np.linalg.norm(G_ref, axis=(1, 2)), h)
    return (
        float(np.max(np.linalg.norm(H - H_ref, axis=1) / h)),
        float(np.max(np.linalg.norm(G - G_ref, axis=(1, 2)) / g)),
    )


#: The SI specs of the sources below (their magpylib twins are the independent reference).
SPECS: dict[str, Any] = {
    "coil": CircularCoil(radius_m=0.05, current_A=-1400.0, z_m=0.0),
    "disk": CylinderMagnet(radius_m=0.05, thickness_m=0.02, polarization_T=-0.38, z_center_m=-0.01),
    "ring": RING,
    "dipole-ring": DipoleRing(count=6, radius_m=0.03, moment_Am2=-2.0, z_m=-0.01),
}

SOURCES = {
    **{name: spec.in_paper_units(SCALES) for name, spec in SPECS.items()},
    "dipole": PointDipole(moment=-3.0),
    "loop": CurrentLoop(radius=0.8, center_field=-1.3),
    "mixed": Superposition(
        (
            RING.in_paper_units(SCALES),
            CurrentLoop(radius=0.5, center_field=0.2),
            PointDipole(moment=0.1),
        )
    ),
}


@pytest.mark.parametrize("name", list(SOURCES))
def test_table_matches_numpy_kernels(name: str) -> None:
    source = SOURCES[name]
    pts = _points()
    H, G = compiled_field(source, pts)
    err_h, err_g = _relative_errors(H, G, source.field(pts), source.gradient(pts))
    assert err_h < KERNEL_RTOL
    assert err_g < KERNEL_RTOL
    # source-free field: div H = 0 and curl H = 0 (G symmetric), to rounding of G
    scale = np.linalg.norm(G, axis=(1, 2))
    assert np.max(np.abs(np.trace(G, axis1=1, axis2=2)) / scale) < 1e-11
    assert np.max(np.linalg.norm(G - G.transpose(0, 2, 1), axis=(1, 2)) / scale) < 1e-11


@pytest.mark.parametrize("name", ["disk", "ring", "dipole-ring", "coil"])
def test_table_matches_magpylib(name: str) -> None:
    source = SOURCES[name]
    pts = _points(seed=5)
    H, _G = compiled_field(source, pts)
    B = SPECS[name].to_magpylib().getB(pts * SCALES.length_m) / SCALES.field_T
    err = np.max(np.linalg.norm(H - B, axis=1) / np.linalg.norm(B, axis=1))
    assert err < MAGPYLIB_RTOL


def test_ring_is_outer_minus_inner_cylinder() -> None:
    table = field_table(SOURCES["ring"])
    assert table.shape[0] == 2
    np.testing.assert_allclose(table[:, 1], [-0.38 / 0.02, 0.38 / 0.02])  # J/B0, signs
    np.testing.assert_allclose(table[:, 5], [1.0, 0.4])  # radii in R = 5 cm


def test_profile_row_matches_axial_profile_and_closed_form() -> None:
    """A Chebyshev profile of the ring: same series as AxialProfile; near the axis the ring.

    Against AxialProfile (same expansion, same truncated series): rounding only, 1e-11.
    Against the ring's closed form at rho <= 0.03 R: the series truncation after order 5,
    ~(rho/ell)^6 for the field and ~(rho/ell)^5 for the gradient, with ell ~ 0.45 R (the
    hole's edge seen from 0.3 R above the face): ~1e-7 and ~1e-6 at worst (measured 4e-9 and
    2.5e-7); the Chebyshev interpolation (tol 1e-14) adds far less.
    """
    profile = AxialProfile.from_function(
        lambda z: RING.axial_derivatives_si(z, 0)[0], 0.01, 0.15
    ).in_paper_units(SCALES)
    rng = np.random.default_rng(11)
    pts = np.column_stack(
        [rng.uniform(-0.02, 0.02, 100), rng.uniform(-0.02, 0.02, 100), rng.uniform(0.3, 2.9, 100)]
    )
    H, G = compiled_field(profile, pts)
    err_h, err_g = _relative_errors(H, G, profile.field(pts), profile.gradient(pts))
    assert err_h < 1e-11
    assert err_g < 1e-11
    ring = SOURCES["ring"]
    err_h, err_g = _relative_errors(H, G, ring.field(pts), ring.gradient(pts))
    assert err_h < 1e-7
    assert err_g < 1e-6
    # profile_row of any axisymmetric paper-units source gives the same row's field
    row = profile_row(ring, 0.2, 3.0)
    assert row.size > 8
    on_axis = CompiledSource(ring, row[np.newaxis, :])
    np.testing.assert_allclose(on_axis.field(pts)[:, 2], ring.field(pts)[:, 2], rtol=1e-8)


def test_profile_outside_its_interval() -> None:
    profile = AxialProfile.from_function(
        lambda z: RING.axial_derivatives_si(z, 0)[0], 0.01, 0.15
    ).in_paper_units(SCALES)
    H, _G = compiled_field(profile, [[0.0, 0.0, 5.0]])
    assert np.all(np.isnan(H))  # the kernel marks heights it does not know
    with pytest.raises(InvalidParameterError, match="profile's interval"):
        compiled_source(profile).field([[0.0, 0.0, 5.0]])  # the wrapper says why


@pytest.mark.parametrize(
    "source",
    [
        Tilted.by_angle(CurrentLoop(), 0.1),
        CuboidMagnet(
            length_m=0.1, width_m=0.09, thickness_m=0.02, polarization_T=-0.38
        ).in_paper_units(SCALES),
        Superposition((CurrentLoop(), Tilted.by_angle(CurrentLoop(), 0.1))),
    ],
    ids=["tilted", "cuboid", "superposition-with-tilted"],
)
def test_non_axisymmetric_sources_are_not_compiled(source: object) -> None:
    with pytest.raises(NotCompilableError, match=r'no compiled form.*method="reference"'):
        field_table(source)
    assert compiled_source(source) is source  # the reference path, unchanged


@pytest.mark.parametrize(
    "path",
    sorted(p for p in EXAMPLES.glob("*.toml") if not p.stem.startswith("optimise_")),
    ids=lambda p: p.stem,
)  # optimise_*.toml are studies (designs with ranges), not designs
def test_every_axisymmetric_example_compiles(path: Path) -> None:
    design = load_design(path)
    source = design.base.in_paper_units(design_scales(design))
    if not design.axisymmetric:
        with pytest.raises(NotCompilableError):
            field_table(source)
        return
    table = field_table(source)
    height = 0.5 if getattr(source, "height_range", None) is None else np.mean(source.height_range)
    pts = np.array([[0.0, 0.0, height], [0.01, 0.02, height]])
    H, G = compiled_field(source, pts)
    err_h, err_g = _relative_errors(H, G, source.field(pts), source.gradient(pts))
    assert table.shape[0] >= 1
    assert err_h < KERNEL_RTOL
    assert err_g < KERNEL_RTOL


def test_fast_path_flies_over_a_ring_like_the_reference() -> None:
    """Fast flight above the ferrite ring vs scipy DOP853 on the numpy ring field.

    The reference integrates to rtol 1e-11 (its own error ~1e-10); the splitting at its
    default step has position error ~1e-8 R over a few time units: 1e-6 R bounds both.
    """
    from hovertop.simulate import simulate

    source = SOURCES["ring"]
    top = Top(mass=equilibrium_mass(source, 1.2), I1=0.004, I3=0.008, moment=1.0)
    system = System(source, top)
    eq = full_equilibrium(system)
    assert eq.position[2] == pytest.approx(1.2, abs=1e-9)  # the on-axis hover, from the table
    y0 = initial_state(top, eq.position + np.array([0.01, 0.0, 0.005]), spin=40.0)
    fast = fly(system, y0, 2.0, sample_dt=0.5)
    ref = simulate(system, y0, 2.0, method="reference", sample_dt=0.5, rtol=1e-11, atol=1e-13)
    assert fast.status == 0
    np.testing.assert_allclose(fast.y[-1, :3], ref.y[-1, :3], atol=1e-6)


@pytest.mark.parametrize("name", list(SOURCES))
def test_compiled_axial_derivatives_match_the_sources(name: str) -> None:
    """Same on-axis formulas (recursions) as the numpy sources: rounding only, 1e-12."""
    source = SOURCES[name]
    heights = np.linspace(0.3, 4.0, 25)
    compiled = compiled_source(source)
    assert isinstance(compiled, CompiledSource)
    for order in (0, 2, 6):
        ref = source.axial_derivatives(heights, order)
        got = compiled.axial_derivatives(heights, order)
        scale = np.max(np.abs(ref), axis=1, keepdims=True)
        assert np.max(np.abs(got - ref) / scale) < 1e-12
    field = compiled.axial_field(0.7)
    assert field.dH == pytest.approx(source.axial_field(0.7).dH, rel=1e-12)


class _Hidden:
    """The same source with its type hidden from compiled_fields: the numpy reference path."""

    def __init__(self, source: object) -> None:
        self._source = source

    def field(self, points: np.ndarray) -> np.ndarray:
        return self._source.field(points)  # type: ignore[attr-defined, no-any-return]

    def gradient(self, points: np.ndarray) -> np.ndarray:
        return self._source.gradient(points)  # type: ignore[attr-defined, no-any-return]

    def axial_derivatives(self, heights: np.ndarray, order: int = 2) -> np.ndarray:
        return self._source.axial_derivatives(heights, order)  # type: ignore[attr-defined, no-any-return]

    def axial_field(self, height: float) -> object:
        return self._source.axial_field(height)  # type: ignore[attr-defined]


def test_compiled_statics_equal_the_reference_statics() -> None:
    """Tilted equilibrium and mass window on the compiled table and on the numpy loop.

    The kernels agree to ~1e-14; the root finder (force tol 1e-14) and the window's edge
    search (rtol 1e-9) then agree to well within 1e-9 (the issue's bound for the change).
    """
    from hovertop.linearize import mass_window_at_spin

    loop = CurrentLoop()
    disk = Top(mass=0.84, I1=0.84 * 0.25**2 / 4, I3=0.84 * 0.25**2 / 2)
    fast = full_equilibrium(System(loop, disk, 0.3))
    slow = full_equilibrium(System(_Hidden(loop), disk, 0.3))  # type: ignore[arg-type]
    np.testing.assert_allclose(fast.position, slow.position, rtol=0, atol=1e-11)
    row_fast = mass_window_at_spin(loop, disk, 10.0, 0.2)
    row_slow = mass_window_at_spin(_Hidden(loop), disk, 10.0, 0.2)
    assert row_fast.mass_min == pytest.approx(row_slow.mass_min, rel=1e-9)
    assert row_fast.mass_max == pytest.approx(row_slow.mass_max, rel=1e-9)
