"""Launch from a rising plate, the escape barrier and capture (hovertop.launch, issue 9).

Independent references:

* the escape saddle against a brute-force minimax on a grid (the lowest energy level at which
  the well, with the plate closing the axis below the release, connects to the outside; a
  flood fill with scipy.ndimage), with the field from the elliptic-integral kernel of
  hovertop.fields.loop (the module uses the compiled fast-path kernel);
* the saddle is a critical point of E_eff by central differences of the energy itself;
* the release height and the axis energies from the loop's closed forms (Eq. 18):
  |H| = (1 + z^2)^(-3/2), lift 3 z (1 + z^2)^(-5/2);
* energy conservation of the free flight on the axis: the kinetic energy at the hover point is
  the criterion's carried energy;
* the contact law: N = m g - lift >= 0 on the plate (closed form on the axis, finite
  differences of the potential energy off it);
* the Wilson interval's coverage by simulation with a fixed seed.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from scipy import ndimage, optimize

from hovertop import launch as hl
from hovertop.cli import main
from hovertop.dynamics import System, initial_state
from hovertop.errors import InvalidParameterError
from hovertop.fastpath import fly
from hovertop.fields.loop import CurrentLoop
from hovertop.top import Top

LOOP = CurrentLoop()
SHAPE = Top.disk(mass=1.0, radius=0.25)


def axis_energy(m: float, z: float) -> float:
    """E_eff on the axis of the paper's loop (closed form of Eq. 18), units of m0 g R."""
    return m * z + (1.0 + z * z) ** -1.5


def loop_lift(z: float) -> float:
    """mu H'(z) of Eq. 18 for the loop (H0 = mu = 1), units of m0 g."""
    return 3.0 * z * (1.0 + z * z) ** -2.5


def mass_at(h: float) -> float:
    return loop_lift(h)


def release_closed_form(m: float) -> float:
    """Lower root of 3 z (1 + z^2)^(-5/2) = m (below the lift's maximum at z = 1/2)."""
    return float(optimize.brentq(lambda z: loop_lift(z) - m, 1e-6, 0.5, xtol=1e-15))


def minimax_barrier(m: float, h: float, z_floor: float, n: int = 260) -> float:
    """Lowest level above E(h) at which {E < level, z > z_floor} links the hover point to the
    outer edge rho = 0.8 R: the mountain pass, by flood fill on an n x n grid."""
    rho = np.linspace(0.0, 0.8, n)
    z = np.linspace(z_floor, 1.0, n)
    R, Z = np.meshgrid(rho, z, indexing="ij")
    pts = np.stack([R.ravel(), np.zeros(R.size), Z.ravel()], axis=1)
    E = (m * Z.ravel() + np.linalg.norm(LOOP.field(pts), axis=1)).reshape(R.shape)
    j0 = int(np.argmin(np.abs(z - h)))
    e0 = axis_energy(m, h)

    def linked(level: float) -> bool:
        labels, _ = ndimage.label(level > E)
        return labels[0, j0] != 0 and bool(np.any(labels[-1, :] == labels[0, j0]))

    lo, hi = e0, e0 + 0.05
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if linked(mid) else (mid, hi)
    return hi - e0


# The grid minimax overestimates a saddle's level by ~ |curvature| (grid step)^2 / 2: with steps
# of 2e-3 R and curvatures ~1 m0 g/R that is ~2e-6 m0 g R, 0.2-0.5 % of the barriers here.
GRID_RTOL = 0.02


@pytest.mark.parametrize("h", [0.53, 0.58])
def test_escape_barrier_against_a_brute_force_mountain_pass(h: float) -> None:
    top = SHAPE.with_mass(mass_at(h))
    barrier = hl.escape_barrier(LOOP, top)
    z_r = release_closed_form(top.mass)
    assert barrier.hover_height == pytest.approx(h, abs=1e-10)
    assert barrier.barrier == pytest.approx(minimax_barrier(top.mass, h, z_r), rel=GRID_RTOL)


def test_saddle_is_a_critical_point_of_the_energy() -> None:
    """Central differences of E_eff (elliptic kernel) vanish at the saddle; the Hessian by
    differences has one negative and one positive eigenvalue."""
    top = SHAPE.with_mass(mass_at(0.55))
    b = hl.escape_barrier(LOOP, top)

    def energy(rho: float, z: float) -> float:
        return float(top.mass * z + np.linalg.norm(LOOP.field(np.array([[rho, 0.0, z]]))[0]))

    d = 1e-4  # FD step, R: truncation ~d^2 E''' ~ 1e-8, rounding ~1e-16/d ~ 1e-12
    g = [
        (energy(b.saddle_rho + d, b.saddle_z) - energy(b.saddle_rho - d, b.saddle_z)) / (2 * d),
        (energy(b.saddle_rho, b.saddle_z + d) - energy(b.saddle_rho, b.saddle_z - d)) / (2 * d),
    ]
    assert np.max(np.abs(g)) < 1e-7
    e = energy(b.saddle_rho, b.saddle_z)
    h_rr = energy(b.saddle_rho + d, b.saddle_z) - 2 * e + energy(b.saddle_rho - d, b.saddle_z)
    h_zz = energy(b.saddle_rho, b.saddle_z + d) - 2 * e + energy(b.saddle_rho, b.saddle_z - d)
    h_rz = (
        energy(b.saddle_rho + d, b.saddle_z + d)
        - energy(b.saddle_rho + d, b.saddle_z - d)
        - energy(b.saddle_rho - d, b.saddle_z + d)
        + energy(b.saddle_rho - d, b.saddle_z - d)
    ) / 4
    eig = np.linalg.eigvalsh(np.array([[h_rr, h_rz], [h_rz, h_zz]]) / d**2)
    assert eig[0] < 0 < eig[1]
    assert b.saddle_energy == pytest.approx(e, abs=1e-14)


def test_criterion_bookkeeping_against_closed_forms() -> None:
    h = 0.55
    top = SHAPE.with_mass(mass_at(h))
    v = 0.02
    c = hl.capture_criterion(LOOP, top, v)
    z_r = release_closed_form(top.mass)
    # the same closed forms through a root finder: 1e-10 leaves room for brentq's tolerance
    assert c.release_height == pytest.approx(z_r, abs=1e-10)
    assert c.release_energy == pytest.approx(
        axis_energy(top.mass, z_r) - axis_energy(top.mass, h), abs=1e-12
    )
    assert c.plate_energy == pytest.approx(0.5 * top.mass * v * v, rel=1e-14)
    assert c.carried_energy == pytest.approx(c.release_energy + c.plate_energy, rel=1e-14)
    assert c.plate_stop == pytest.approx(z_r + v * hl.DEFAULT_REACTION_TIME, rel=1e-14)


def test_free_flight_from_release_carries_the_criterions_energy() -> None:
    """On the axis (no offset, no tilt) the flight is vertical and conservative: its kinetic
    energy at the hover point is the criterion's carried energy, and the energy is conserved."""
    top = SHAPE.with_mass(mass_at(0.55))
    v = 0.02
    c = hl.capture_criterion(LOOP, top, v)
    y0 = initial_state(top, [0.0, 0.0, c.release_height], velocity=[0, 0, v], spin=12.0)
    f = fly(System(LOOP, top), y0, 8.0, sample_dt=0.002)
    assert f.energy_drift < 1e-9  # order-4 splitting at the default step: ~1e-12 measured
    kinetic = 0.5 * top.mass * f.y[:, 5] ** 2
    # the maximum is sampled within 0.002 of the hover point, where KE is flat: ~(w dt)^2 ~ 1e-6
    assert float(np.max(kinetic)) == pytest.approx(c.carried_energy, rel=1e-4)
    assert f.y[int(np.argmax(kinetic)), 2] == pytest.approx(0.55, abs=2e-3)


def test_plate_phase_contact_law_on_the_axis() -> None:
    top = SHAPE.with_mass(mass_at(0.55))
    ride = hl.plate_phase(System(LOOP, top), hl.LaunchConditions(spin=12.0))
    assert ride.lifted
    assert np.all(ride.normal_force >= 0.0)  # unilateral contact
    # N = m g - lift, lift from Eq. 18 in closed form: the same formula up to rounding
    expected = np.array([top.mass - loop_lift(z) for z in ride.heights])
    np.testing.assert_allclose(ride.normal_force, expected, atol=1e-12)
    assert ride.release_height == pytest.approx(release_closed_form(top.mass), abs=1e-10)


def test_plate_phase_contact_law_off_axis_and_tilted() -> None:
    """Off the axis with a tilted axis, N = -F_z >= 0 until release, and at release the
    vertical force vanishes: F_z = -dU/dz by central differences of U = -mu n.H + m g z."""
    top = SHAPE.with_mass(mass_at(0.55))
    cond = hl.LaunchConditions(spin=12.0, offset=0.03, tilt_deg=2.0)
    ride = hl.plate_phase(System(LOOP, top), cond)
    assert np.all(ride.normal_force >= 0.0)
    n = cond.axis

    def potential(z: float) -> float:
        H = LOOP.field(np.array([[cond.offset, 0.0, z]]))[0]
        return float(-top.moment * n @ H + top.mass * z)

    d = 1e-5  # FD truncation ~d^2 ~ 1e-10, rounding 1e-16/d ~ 1e-11
    z = ride.release_height
    force = -(potential(z + d) - potential(z - d)) / (2 * d)
    assert abs(force) < 1e-8


def test_too_heavy_top_is_never_lifted() -> None:
    top = SHAPE.with_mass(0.87)  # above the loop's largest lift 0.8587 m0
    res = hl.launch(System(LOOP, top), hl.LaunchConditions(spin=12.0))
    assert res.outcome == "fell"
    assert "too heavy" in res.reason


def test_without_the_plate_the_released_top_falls_back_through_the_loop() -> None:
    """The release point is the axis saddle of E_eff: a top released there with the plate's
    speed and no plate below it comes back and falls (why the plate schedule matters)."""
    top = SHAPE.with_mass(mass_at(0.55))
    c = hl.capture_criterion(LOOP, top, 0.01)
    y0 = initial_state(top, [0.0, 0.0, c.release_height], velocity=[0, 0, 0.01], spin=12.0)
    f = fly(System(LOOP, top), y0, 60.0)
    assert f.status_name == "fell"


# Flights on both sides of the window's two edges (launch_mass_window: h 0.510 to 0.561 R for
# the gentle plate): 0.006 R or more from an edge, where the flights and the criterion agree.
# The last case: 0.03 R off the axis, the swing's energy survives the landings and takes the
# top over the axis saddle once the plate is gone (the criterion counts it).
@pytest.mark.parametrize(
    ("h", "offset", "expected"),
    [
        (0.504, 0.002, "fell"),
        (0.52, 0.002, "captured"),
        (0.55, 0.002, "captured"),
        (0.58, 0.002, "escaped"),
        (0.53, 0.03, "fell"),
    ],
)
def test_flights_agree_with_the_criterion_near_its_edges(
    h: float, offset: float, expected: str
) -> None:
    top = SHAPE.with_mass(mass_at(h))
    crit = hl.capture_criterion(LOOP, top, hl.GENTLE_LAUNCH, offset=offset)
    res = hl.launch(System(LOOP, top), hl.LaunchConditions(spin=10.0, offset=offset))
    assert crit.captured == (expected == "captured")
    assert res.outcome == expected
    assert res.energy_drift < 1e-8  # the fast path's splitting: energy error bounded


def test_launch_window_edges_satisfy_their_definitions() -> None:
    """At h_min the stopped plate reaches the hover point, and just below h_min the well
    under the hover point is shallower than the plate's kinetic energy (closed forms); at
    h_max the carried energy equals the brute-force barrier."""
    w = hl.launch_mass_window(LOOP, SHAPE, hl.GENTLE_LAUNCH)
    v = hl.GENTLE_LAUNCH
    m = mass_at(w.h_min)
    z_r = release_closed_form(m)
    assert z_r + v * hl.DEFAULT_REACTION_TIME == pytest.approx(w.h_min, abs=1e-8)  # brentq xtol
    h = w.h_min - 1e-4  # just below: the plate stops above the hover point
    m = mass_at(h)
    z_r = release_closed_form(m)
    assert z_r + v * hl.DEFAULT_REACTION_TIME > h
    assert axis_energy(m, z_r) - axis_energy(m, h) < 0.5 * m * v * v
    m = mass_at(w.h_max)
    z_r = release_closed_form(m)
    carried = axis_energy(m, z_r) - axis_energy(m, w.h_max) + 0.5 * m * v * v
    assert carried == pytest.approx(minimax_barrier(m, w.h_max, z_r), rel=GRID_RTOL)
    assert w.mass_min == pytest.approx(mass_at(w.h_max), rel=1e-12)
    assert w.mass_max == pytest.approx(mass_at(w.h_min), rel=1e-12)
    # the practical window lies inside the theoretical one (0.803..0.859 m0, Fig. 5)
    assert 0.803 < w.mass_min < w.mass_max < 0.8588
    assert w.tolerance_percent == pytest.approx(100 * (1 - w.mass_min / w.mass_max), rel=1e-12)


def test_jump_edge_solved_directly_matches_bisection_of_the_margin() -> None:
    """The lower launch edge is a jump of the vertical margin (m v^2/2, where the plate's stop
    passes the hover point). Solved directly (the root of plate_stop - h, then two margins
    round it) it must agree with brentq bisecting the margin itself, the second formulation,
    to the edges' tolerance 1e-10 R (both), in a few margins instead of ~40."""
    v, t = hl.GENTLE_LAUNCH, hl.DEFAULT_REACTION_TIME
    calls: list[float] = []

    def margin(h: float) -> float:
        calls.append(h)
        return hl._margin_at(LOOP, SHAPE, h, v, t)

    def jump(h: float) -> float:
        return hl._stop_above_hover(LOOP, SHAPE, h, v, t)

    outside, inside = 0.505, 0.515  # margin <= 0 below h_min ~ 0.5100 R, > 0 above it
    bisected = hl._edge(margin, outside, inside)
    n_bisected = len(calls)
    calls.clear()
    direct = hl._edge(margin, outside, inside, jump)
    assert direct == pytest.approx(bisected, abs=2e-10)
    assert jump(direct - 1e-10) * jump(direct + 1e-10) < 0.0  # the jump itself, to 1e-10 R
    assert len(calls) <= 4 < n_bisected


def test_wilson_interval_coverage_on_a_fixed_seed() -> None:
    """The 95 % Wilson interval covers the true share in ~95 % of repeated experiments.

    4000 experiments of n = 40 draws at p = 0.3: the coverage's standard error is
    sqrt(0.95 * 0.05 / 4000) = 0.0034; Wilson's actual coverage at this n, p lies within
    0.93-0.97 (Brown, Cai & DasGupta 2001, Fig. 5), so the tolerance is 0.93..0.97.
    """
    rng = np.random.default_rng(12345)
    p, n = 0.3, 40
    ks = rng.binomial(n, p, 4000)
    cover = {k: hl.wilson_interval(int(k), n) for k in range(n + 1)}
    hits = np.mean([cover[int(k)][0] <= p <= cover[int(k)][1] for k in ks])
    assert 0.93 <= hits <= 0.97
    assert hl.wilson_interval(0, 10)[0] == 0.0
    assert hl.wilson_interval(10, 10)[1] == 1.0


def test_capture_study_is_reproducible_and_counts_every_launch() -> None:
    ranges = hl.SampleRanges(mass=(0.845, 0.858), spin=(10.0, 14.0))
    a = hl.capture_study(LOOP, SHAPE, ranges, samples=4, seed=3, t_end=80.0, hold_time=20.0)
    b = hl.capture_study(LOOP, SHAPE, ranges, samples=4, seed=3, t_end=80.0, hold_time=20.0)
    assert a.outcomes == b.outcomes
    assert sum(a.counts().values()) == 4
    for share in a.shares().values():
        assert share["low"] <= share["share"] <= share["high"]
    assert sum(a.agreement().values()) == 4
    binned = a.binned("mass", bins=2)
    assert int(np.sum(binned["count"])) == 4


def test_capture_flights_feel_the_air() -> None:
    # the same seeded launches with a spin-down torque that takes the spin from 12 to below the
    # window's lower edge (7.09 at h = 0.55 R) within the flight: by the closed form
    # Omega(t)^-1/2 = Omega0^-1/2 + k t / (2 I3) that needs k > 2 I3 (7.09^-1/2 - 12^-1/2) / t;
    # every top that the frictionless flights catch must then be lost
    from hovertop.damping import Damping

    ranges = hl.SampleRanges(mass=(0.850, 0.856), spin=(11.5, 12.5), offset=(0.0, 0.002))
    kw = {"samples": 3, "seed": 5, "t_end": 80.0, "hold_time": 20.0}
    free = hl.capture_study(LOOP, SHAPE, ranges, **kw)
    top = SHAPE.with_mass(0.853)
    k = 4.0 * top.I3 * (7.0**-0.5 - 12.5**-0.5) / 50.0  # out of the window by t = 25
    damped = hl.capture_study(LOOP, SHAPE, ranges, damping=Damping(spin=k), **kw)
    assert free.counts()["captured"] >= 1
    assert damped.counts()["captured"] == 0
    assert sum(damped.counts().values()) == 3


def test_capture_point_for_the_sweep() -> None:
    out = hl.capture_point({"mass": mass_at(0.55), "spin": 12.0, "t_end": 80.0, "hold_time": 20.0})
    assert out["outcome"] in hl.OUTCOMES
    assert out["outcome"] == "captured"
    assert out["t_end"] == pytest.approx(80.0)
    assert out["criterion_captured"] is True
    json.dumps(out)  # plain values only
    with pytest.raises(InvalidParameterError, match="unknown parameter"):
        hl.capture_point({"mass": 0.85, "spin": 12.0, "masss": 1})
    with pytest.raises(InvalidParameterError, match="needs 'spin'"):
        hl.capture_point({"mass": 0.85})


def test_launch_conditions_reject_bad_input() -> None:
    with pytest.raises(InvalidParameterError, match=r"plate_speed must be > 0"):
        hl.LaunchConditions(spin=12.0, plate_speed=0.0)
    with pytest.raises(InvalidParameterError, match=r"tilt_deg must be in \[0, 60\]"):
        hl.LaunchConditions(spin=12.0, tilt_deg=90.0)
    with pytest.raises(InvalidParameterError, match=r"t_end must exceed"):
        hl.LaunchConditions(spin=12.0, t_end=10.0)
    with pytest.raises(InvalidParameterError, match=r"mass range must have low <= high"):
        hl.SampleRanges(mass=(0.9, 0.8), spin=(1.0, 2.0))


@pytest.mark.parametrize(
    ("argv", "fragment"),
    [
        (["capture", "--samples", "0"], "--samples: must be an integer in [1, 1000000]"),
        (["capture", "--samples", "abc"], "got 'abc'"),
        (["capture", "--seed", "-1"], "--seed: must be an integer in"),
        (["capture", "--top-radius", "-1"], "--top-radius"),
        (["capture", "examples/ferrite_ring.toml"], "needs a base made of coils"),
        (["capture", "no/such/design.toml"], "no/such/design.toml"),
    ],
)
def test_capture_cli_bad_input_is_one_line(argv, fragment, capsys) -> None:
    status = main(argv)
    err = capsys.readouterr().err
    assert status in (1, 2)
    assert fragment in err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) <= 2  # the progress line at most, then the error


def test_capture_cli_json_and_plot(tmp_path, capsys) -> None:
    png = tmp_path / "capture.png"
    status = main(["capture", "--samples", "3", "--seed", "1", "--json", "--plot", str(png)])
    out = capsys.readouterr().out
    assert status == 0
    doc = json.loads(out)
    assert sum(doc["counts"].values()) == 3
    assert set(doc["shares"]) == set(hl.OUTCOMES)
    assert "capture_probability_vs_mass_m0" in doc
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
