"""One family of field sources in the paper's units; SI specs convert at the edge.

What each test checks against (never the code against itself):

* **magpylib** (an independent library): an SI spec converted to the paper's units of some
  :class:`~hovertop.units.Scales` and evaluated there, times B0, is magpylib's B of the same
  magnet at the same points in metres (cylinder, ring, cuboid plate, coil, dipole ring); the
  same for a mixed sum (paper loop + converted ring) and for a tilted spec (magpylib rotates
  its own object).
* **Scaling laws**: B of a magnet depends on lengths only through x/size, so the paper-units
  source at x = p/R is the SI spec at p for any R, and its on-axis k-th derivative scales
  as R^k/B0.
* **Source text**: no field-source module converts units except through
  :mod:`hovertop.units` (an AST scan of the source files).
"""

from __future__ import annotations

import ast
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from hovertop.compiled_fields import NotCompilableError, compiled_field, field_table
from hovertop.errors import InvalidParameterError
from hovertop.fields import (
    AxialProfile,
    CircularCoil,
    CuboidMagnet,
    CurrentLoop,
    CylinderMagnet,
    DipoleCircle,
    DipoleRing,
    InPaperUnits,
    MagnetizedCuboid,
    MagnetizedCylinder,
    OnAxisProfile,
    Superposition,
    Tilted,
)
from hovertop.units import Scales

magpy: Any = pytest.importorskip("magpylib", minversion="6")

# ----------------------------------------------------------------------------- tolerances

# magpylib's closed forms and ours agree to <= 4e-13 of |B| within 1.5 sizes (test_magnets);
# the conversion adds a few roundings of lengths: 1e-11 leaves a wide margin.
MAGPYLIB_RTOL = 1e-11
# The same kernel at x = p/R (paper) and at p (SI): the points and sizes differ by one
# rounding each, amplified by the kernel's conditioning near edges (measured <= 3e-12 for a
# tilted ring, <= 6e-13 otherwise): 1e-11 per point, relative to |B| or |G|.
SCALING_RTOL = 1e-11
# The compiled table against the numpy kernels: rounding in a different order (<= 2e-11).
KERNEL_RTOL = 1e-10

SCALES = Scales(length_m=0.04, field_T=0.03, moment_Am2=0.7)

SPECS: dict[str, Any] = {
    "cylinder": CylinderMagnet(
        radius_m=0.03, thickness_m=0.012, polarization_T=-1.21, z_center_m=-0.006
    ),
    "ring": CylinderMagnet(
        radius_m=0.05,
        thickness_m=0.02,
        polarization_T=-0.38,
        inner_radius_m=0.02,
        z_center_m=-0.01,
    ),
    "cuboid": CuboidMagnet(
        length_m=0.08,
        width_m=0.06,
        thickness_m=0.01,
        polarization_T=-1.1,
        z_center_m=-0.005,
        hole_radius_m=0.008,
    ),
    "coil": CircularCoil(radius_m=0.05, current_A=-800.0, turns=3, z_m=0.003),
    "dipole-ring": DipoleRing(count=5, radius_m=0.025, moment_Am2=-1.5, z_m=-0.004, phase_rad=0.3),
}
#: the class of the paper-units family each spec converts into
FAMILY: dict[str, Any] = {
    "cylinder": MagnetizedCylinder,
    "ring": MagnetizedCylinder,
    "cuboid": MagnetizedCuboid,
    "coil": CurrentLoop,
    "dipole-ring": DipoleCircle,
}


def _points(seed: int, n: int = 200) -> np.ndarray:
    """Points (m) above the bases, 0.01-0.12 m up, off the axis and on it."""
    rng = np.random.default_rng(seed)
    pts = np.column_stack(
        [rng.uniform(-0.06, 0.06, n), rng.uniform(-0.06, 0.06, n), rng.uniform(0.01, 0.12, n)]
    )
    pts[:10, :2] = 0.0
    return pts


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    axes = tuple(range(1, a.ndim))
    return float(np.max(np.sqrt(np.sum((a - b) ** 2, axis=axes) / np.sum(b**2, axis=axes))))


@pytest.mark.parametrize("name", list(SPECS))
def test_spec_in_paper_units_is_magpylibs_field(name: str) -> None:
    spec = SPECS[name]
    paper = spec.in_paper_units(SCALES)
    assert isinstance(paper, FAMILY[name])
    pts = _points(1)
    R, B0 = SCALES.length_m, SCALES.field_T
    reference = spec.to_magpylib().getB(pts)
    assert _rel(paper.field(pts / R) * B0, reference) < MAGPYLIB_RTOL
    # ... and back: the spec's own SI methods give the same (its edge), also with gradients
    B, G = spec.field_and_gradient_si(pts)
    assert _rel(B, reference) < MAGPYLIB_RTOL
    assert _rel(paper.gradient(pts / R) * B0 / R, G) < SCALING_RTOL
    assert _rel(spec.gradient_si(pts), G) == 0.0
    # on the axis, d^k/dz^k scales as R^k / B0
    h = np.linspace(0.015, 0.1, 12)
    si = spec.axial_derivatives_si(h, 4)
    ours = paper.axial_derivatives(h / R, 4) * (B0 / R ** np.arange(5))[:, None]
    scale = np.max(np.abs(si), axis=1)[:, None]
    assert np.max(np.abs(ours - si) / scale) < SCALING_RTOL
    # InPaperUnits of the spec is the same source
    view = InPaperUnits(spec, SCALES)
    np.testing.assert_array_equal(view.field(pts / R), paper.field(pts / R))


def test_profile_spec_converts_with_its_interval() -> None:
    """An AxialProfile of the ring (interpolated) in paper units: the ring's on-axis field and
    its height range in R; a height outside is refused in the user's metres."""
    ring = SPECS["ring"]
    profile = AxialProfile.from_function(lambda z: ring.axial_derivatives_si(z, 0)[0], 0.01, 0.12)
    paper = profile.in_paper_units(SCALES)
    assert isinstance(paper, OnAxisProfile)
    R, B0 = SCALES.length_m, SCALES.field_T
    assert paper.height_range == pytest.approx((0.01 / R, 0.12 / R), rel=1e-15)
    h = np.linspace(0.02, 0.1, 9)
    # Chebyshev interpolation to 1e-14 of the ring's closed form (magpylib on the axis)
    axis = np.column_stack([np.zeros_like(h), np.zeros_like(h), h])
    ref = ring.to_magpylib().getB(axis)[:, 2]
    H = paper.axial_derivatives(h / R, 0)[0] * B0
    assert np.max(np.abs(H - ref)) < 1e-12 * np.max(np.abs(ref))
    with pytest.raises(InvalidParameterError, match=r"points_m\[:, 2\] must lie in .*units of m"):
        paper.field([[0.0, 0.0, 0.005 / R]])
    bare = OnAxisProfile(coefficients=(1.0, 0.5), z_min=0.5, z_max=2.0)
    with pytest.raises(InvalidParameterError, match=r"heights must lie in .*units of R"):
        bare.axial_derivatives([3.0])


def test_mixed_superposition_of_a_loop_and_a_converted_magnet() -> None:
    """The paper's loop plus a converted ring, in one sum: magpylib's loop + ring in SI."""
    R, B0 = SCALES.length_m, SCALES.field_T
    ring = SPECS["ring"]
    loop = CurrentLoop(radius=1.5, center_field=-0.8, z0=0.1)
    total = Superposition((loop, ring.in_paper_units(SCALES)))
    # the loop's SI twin: radius 1.5 R, centre field 0.8 B0 down, at 0.1 R; B(0) = mu0 I/(2a)
    a = 1.5 * R
    current = -0.8 * B0 * 2.0 * a / magpy.mu_0
    twin = magpy.Collection(
        magpy.current.Circle(diameter=2 * a, current=current, position=(0, 0, 0.1 * R)),
        ring.to_magpylib(),
    )
    pts = _points(2)
    assert _rel(total.field(pts / R) * B0, twin.getB(pts)) < MAGPYLIB_RTOL
    H, G = total.field_and_gradient(pts / R)
    np.testing.assert_array_equal(H, total.field(pts / R))
    # the compiled table reads the sum (one loop row, two cylinder rows) and agrees with it
    table = field_table(total)
    assert table.shape[0] == 3
    Hc, Gc = compiled_field(total, pts / R)
    assert _rel(Hc, H) < KERNEL_RTOL
    assert _rel(Gc, G) < KERNEL_RTOL
    f = total.axial_field(1.0)
    parts = loop.axial_field(1.0).H + ring.in_paper_units(SCALES).axial_field(1.0).H
    assert math.isclose(f.H, parts, rel_tol=1e-15)  # two sums of the same three numbers


def test_families_do_not_mix_unconverted() -> None:
    with pytest.raises(InvalidParameterError, match=r"in_paper_units\(scales\)"):
        Superposition((CurrentLoop(), SPECS["ring"]))
    with pytest.raises(NotCompilableError):  # an SI spec has no table until it is converted
        field_table(Superposition((SPECS["ring"], SPECS["coil"])))
    with pytest.raises(NotCompilableError):
        field_table(SPECS["ring"])


def test_sum_and_tilt_of_specs_are_specs() -> None:
    """A sum/tilt of SI specs converts into the sum/tilt of the converted members (magpylib
    rotates its own twin about the same pivot)."""
    R, B0 = SCALES.length_m, SCALES.field_T
    ring, coil = SPECS["ring"], SPECS["coil"]
    total = Superposition((ring, coil))
    paper = total.in_paper_units(SCALES)
    assert isinstance(paper, Superposition)
    assert [type(s) for s in paper.sources] == [MagnetizedCylinder, CurrentLoop]
    twin = magpy.Collection(ring.to_magpylib(), coil.to_magpylib())
    pts = _points(3)
    assert _rel(paper.field(pts / R) * B0, twin.getB(pts)) < MAGPYLIB_RTOL
    assert _rel(total.field_si(pts), twin.getB(pts)) < MAGPYLIB_RTOL
    assert total.size_m == ring.size_m
    angle, axis, pivot = 0.08, np.array([1.0, 0.3, 0.0]), np.array([0.0, 0.01, -0.01])
    tilted = Tilted.by_angle(ring, angle, axis=axis, pivot=pivot)
    tilted_paper = tilted.in_paper_units(SCALES)
    assert isinstance(tilted_paper, Tilted)
    assert isinstance(tilted_paper.source, MagnetizedCylinder)
    np.testing.assert_allclose(tilted_paper.pivot, pivot / R, rtol=1e-15)
    magnet = ring.to_magpylib()
    magnet.rotate_from_angax(math.degrees(angle), axis, anchor=pivot)
    assert _rel(tilted_paper.field(pts / R) * B0, magnet.getB(pts)) < MAGPYLIB_RTOL
    assert _rel(tilted.field_si(pts), magnet.getB(pts)) < MAGPYLIB_RTOL
    with pytest.raises(NotCompilableError):
        field_table(tilted_paper)


# ----------------------------------------------------------------------------- source text

_SRC = Path(__file__).resolve().parent.parent / "src" / "hovertop"
#: modules that build or read field sources; none of them may convert units by hand
_FIELD_MODULES = [*sorted((_SRC / "fields").glob("*.py")), _SRC / "compiled_fields.py"]
#: attributes of a Scales that carry a unit's size: reading them means converting by hand
_UNIT_ATTRIBUTES = {"length_m", "field_T", "moment_Am2", "factor", "omega0", "mass_kg"}


@pytest.mark.parametrize("path", _FIELD_MODULES, ids=lambda p: p.name)
def test_field_modules_convert_units_only_through_hovertop_units(path: Path) -> None:
    """Every conversion goes through Scales.from_si / to_si / axial_derivatives_*: no module
    of the field sources reads R, B0 or a factor off a Scales (``self.length_m`` of a plate
    is its side, not a unit)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    offending = [
        f"{path.name}:{node.lineno}: .{node.attr}"
        for node in ast.walk(tree)
        if isinstance(node, ast.Attribute)
        and node.attr in _UNIT_ATTRIBUTES
        and not (isinstance(node.value, ast.Name) and node.value.id == "self")
    ]
    assert offending == []


#: what a Scales carries: R, B0, mu, g and the units built from them (omega0, m0)
_SCALES_ATTRIBUTES = {"length_m", "field_T", "omega0", "mass_kg", "moment_Am2", "gravity_m_s2"}


def _is_scales(node: ast.expr) -> bool:
    """The names hovertop gives a Scales: ``s``, ``scales``, ``x.scales``, ``x_scales``."""
    name = node.id if isinstance(node, ast.Name) else getattr(node, "attr", "")
    return name == "s" or name.endswith("scales")


@pytest.mark.parametrize(
    "path",
    [p for p in sorted(_SRC.rglob("*.py")) if p.name != "units.py"],
    ids=lambda p: str(p.relative_to(_SRC)),
)
def test_only_units_converts_with_the_scales_of_a_problem(path: Path) -> None:
    """Outside :mod:`hovertop.units` nothing reads R, B0, mu, g, omega0 or m0 off a Scales to
    multiply or divide by it (``s.length_m * x``, ``w0 = s.omega0``): every conversion is
    ``to_si`` / ``from_si`` / ``factor`` of a :class:`~hovertop.units.Quantity`. The SI sizes of
    a top or a magnet (``top.mass_kg``, ``plate.length_m``) are not units and stay allowed."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    offending = [
        f"{path.name}:{node.lineno}: {ast.unparse(node)}"
        for node in ast.walk(tree)
        if isinstance(node, ast.Attribute)
        and node.attr in _SCALES_ATTRIBUTES
        and _is_scales(node.value)
    ]
    assert offending == []
