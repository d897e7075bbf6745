"""Tops: moments of inertia of the constructors against textbook closed forms; validation."""

from __future__ import annotations

import pytest

from hovertop import InvalidParameterError, Top


def test_disk_is_the_papers():
    t = Top.disk(mass=2.0, radius=0.5)
    assert (pytest.approx(0.125), pytest.approx(0.25)) == (t.I1, t.I3)
    assert t.anisotropy == pytest.approx(2.0)


def test_ring_and_cylinder():
    ring = Top.ring(mass=1.0, radius=2.0)
    assert (ring.I1, ring.I3) == (2.0, 4.0)
    cyl = Top.cylinder(mass=3.0, radius=1.0, length=2.0)
    assert pytest.approx(1.5) == cyl.I3
    assert pytest.approx(3.0 * (0.25 + 4.0 / 12.0)) == cyl.I1
    cigar = Top.cylinder(mass=1.0, radius=0.1, length=1.0)
    assert cigar.anisotropy < 1.0
    # a very short cylinder is a disk
    assert Top.cylinder(mass=1.0, radius=1.0, length=1e-9).anisotropy == pytest.approx(2.0)


def test_classical_spin_and_with_mass():
    t = Top.classical_spin(mass=1.0, I3=0.1)
    assert t.I1 == 0.0
    assert t.anisotropy == float("inf")
    d = Top.disk(mass=1.0, radius=0.25).with_mass(2.0)
    assert pytest.approx(2.0 * 0.25**2 / 2) == d.I3


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"mass": -0.02, "I1": 0.1, "I3": 0.1}, r"mass must be > 0 \(units of m0\); got -0.02"),
        ({"mass": 1.0, "I1": 0.1, "I3": 0.0}, r"I3 must be > 0"),
        ({"mass": 1.0, "I1": -1e-3, "I3": 0.1}, r"I1 must be >= 0"),
        ({"mass": float("nan"), "I1": 0.1, "I3": 0.1}, r"mass must be a finite real number"),
        ({"mass": True, "I1": 0.1, "I3": 0.1}, r"mass must be a finite real number"),
    ],
)
def test_bad_input(kwargs, message):
    with pytest.raises(InvalidParameterError, match=message):
        Top(**kwargs)
