"""The paper's published numbers (Gov, Shtrikman & Thomas, Sec. 3 and 4).

Two checks per number. (1) Against the paper: each quoted value to half a unit in its last
quoted digit (7.1 -> +-0.05, 0.658 -> +-0.0005), because that is all the precision the paper
gives; values the paper gives in closed form (h_min = R/2, h_c1 = sqrt(2/5) R) to 1e-12.
(2) Against an oracle written in this file from the paper's equations alone (Eq. 18 for the
loop, I1 = m a^2/4 and I3 = m a^2/2, Eq. 16/17 solved with numpy and scipy, Eq. 8 for the
masses), to the oracle's own precision (~1e-9), so that a 1 % error in any row fails even
where the paper prints only two digits. (The same oracle is in test_stability.py; it is
repeated so that each file stands alone.)
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from hovertop.paper import PaperRow, paper_rows

ORACLE_TOL = 1e-9  # minimize_scalar / brentq at xtol 1e-12..1e-15: ~1e-12 in the values


def eq18(h: float) -> tuple[float, float, float]:
    """H, H', H'' on the axis of the loop (Eq. 18, H0 = R = 1, field pointing down)."""
    s = 1.0 + h * h
    return -(s**-1.5), 3.0 * h * s**-2.5, 3.0 * (1.0 - 4.0 * h * h) * s**-3.5


def eq17_parts(h: float, a: float) -> tuple[np.polynomial.Polynomial, np.polynomial.Polynomial]:
    """Numerator and denominator of Eq. (17) (g = mu = 1, m = H' by Eq. 8)."""
    H, dH, d2H = eq18(h)
    m = dH
    I1, I3 = m * a * a / 4.0, m * a * a / 2.0
    P = np.polynomial.Polynomial
    num = P([-m * (0.5 * dH - H * d2H / dH), 0.0, -(I1 * d2H + 2 * m * H), 0.0, 2 * I1 * dH])
    return num, P([0.0, -I3 * d2H, 0.0, 2 * I3 * dH])


def extrema(h: float, a: float = 0.25) -> list[tuple[str, float]]:
    """("min"|"max", Omega_s) at the local extrema of Eq. (17) over omega > 0, by omega."""
    num, den = eq17_parts(h, a)
    w = np.geomspace(1e-2, 200.0, 20001)
    d = np.diff(num(w) / den(w))
    out = []
    for i in np.nonzero(np.sign(d[1:]) != np.sign(d[:-1]))[0] + 1:
        sign = -1.0 if d[i - 1] > 0 else 1.0
        res = minimize_scalar(
            lambda x, sg=sign: sg * num(x) / den(x), bracket=tuple(w[i - 1 : i + 2]), tol=1e-12
        )
        out.append(("max" if sign < 0 else "min", float(num(res.x) / den(res.x))))
    return out


def window(h: float, a: float = 0.25) -> tuple[float, float]:
    """(lower, upper) spin window: the largest minimum to the maximum of Eq. (17)."""
    ext = extrema(h, a)
    return max(v for k, v in ext if k == "min"), max(v for k, v in ext if k == "max")


def h_c3(a: float = 0.25) -> float:
    """Top of the region: double root of the extremum cubic N'D - N D' (in u = omega^2)."""

    def discriminant(h: float) -> float:
        num, den = eq17_parts(h, a)
        c = (num.deriv() * den - num * den.deriv()).coef
        d, cc, b, a3 = c[0], c[2], c[4], c[6]
        return (
            18 * a3 * b * cc * d
            - 4 * b**3 * d
            + b * b * cc * cc
            - 4 * a3 * cc**3
            - 27 * a3**2 * d**2
        )

    return brentq(discriminant, 0.645, 0.67, xtol=1e-15)


def h_c2(a: float = 0.25) -> float:
    """Omega_min2 = Omega_min1 (Fig. 4): the two minima of Eq. (17) above h_c1 cross."""

    def gap(h: float) -> float:
        mins = [v for k, v in extrema(h, a) if k == "min"]
        return mins[0] - mins[-1]

    return brentq(gap, 0.633, 0.64, xtol=1e-14)


def mass(h: float) -> float:
    """Eq. (8): m = mu H'/g with Eq. (18), units of m0."""
    return eq18(h)[1]


def half_unit(text: str) -> float:
    """Half a unit in the last digit of a number as printed in the paper."""
    decimals = len(text.split(".")[1]) if "." in text else 0
    return 0.5 * 10.0**-decimals


CLOSED_FORM_TOL = 1e-12  # closed forms: only rounding and root-finder tolerance (1e-15) remain

# quantity -> the value as printed in the paper
PRINTED = {
    "spin_min": "7.1",
    "spin_max": "19.3",
    "h_c2": "0.634",
    "h_c3": "0.658",
    "mass_min": "0.803",
    "mass_max": "0.859",
    "mass_at_h_c1": "0.818",
}


@pytest.fixture(scope="module")
def rows() -> dict[str, PaperRow]:
    return {
        r.quantity: r for r in paper_rows(with_tilt=False)
    }  # the tilt row: test_tilt_row_and_the_reason_it_differs_from_the_paper


@pytest.mark.parametrize(("quantity", "printed"), sorted(PRINTED.items()))
def test_printed_values_to_half_a_unit(rows: dict[str, PaperRow], quantity: str, printed: str):
    row = rows[quantity]
    assert row.paper == float(printed)
    assert row.hovertop is not None
    assert abs(row.hovertop - float(printed)) <= half_unit(printed)


@pytest.mark.parametrize(
    ("quantity", "exact"),
    [("h_min", 0.5), ("h_c1", math.sqrt(2 / 5)), ("adiabatic_lateral_limit", math.sqrt(2 / 5))],
)
def test_closed_form_heights(rows: dict[str, PaperRow], quantity: str, exact: float):
    value = rows[quantity].hovertop
    assert value is not None
    assert value == pytest.approx(exact, abs=CLOSED_FORM_TOL)


def levitron_modes_hz() -> np.ndarray:
    """Sec. 1.2: the paper's model scaled to the Levitron, h = 0.55 R = 3 cm, spin 25 Hz.

    Roots of Eq. (16) (mu = g = R = 1, m = H') in Hz: R = 0.03/0.55 m, sqrt(g/R) with
    g = 9.80665 m/s^2. Sorted: fast precession, slow precession, then the two vibrations.
    """
    h, a = 0.55, 0.25
    R = 0.03 / 0.55
    omega0 = math.sqrt(9.80665 / R)
    spin = 2 * math.pi * 25.0 / omega0
    H, dH, d2H = eq18(h)
    m = dH
    I1, I3 = m * a * a / 4, m * a * a / 2
    roots = np.roots(
        [
            2 * m * I1,
            -2 * m * I3 * spin,
            -(I1 * d2H + 2 * m * H),
            I3 * spin * d2H,
            -(0.5 * dH**2 - H * d2H),
        ]
    )
    assert np.all(np.abs(roots.imag) < 1e-12)  # 25 Hz is inside the window
    return np.sort(roots.real)[::-1] * omega0 / (2 * math.pi)


def oracle_value(quantity: str) -> float:
    """Each row recomputed from the paper's equations by the oracle of this file."""
    if quantity in ("spin_min", "spin_max"):
        return window(0.55)[quantity == "spin_max"]
    if quantity == "homogeneous_spin_min":  # sqrt(4 mu |H| I1)/I3 (Sec. 3)
        m = eq18(0.55)[1]
        return math.sqrt(4 * abs(eq18(0.55)[0]) * m * 0.25**2 / 4) / (m * 0.25**2 / 2)
    if quantity == "h_c2":
        return h_c2()
    if quantity == "h_c3":
        return h_c3()
    if quantity == "mass_min":  # the region's top is its lightest mass (Fig. 5)
        return mass(h_c3())
    if quantity == "mass_max":  # the heaviest mass hovers at h_min = R/2
        return mass(0.5)
    if quantity == "mass_at_h_c1":
        return mass(math.sqrt(2 / 5))
    if quantity == "mass_tolerance_percent":
        return 100 * (1 - mass(h_c3()) / mass(0.5))
    if quantity == "spin_ratio_coefficient":  # least squares of ratio = c R/a, a = 0.1..0.3 R
        radii = np.array([0.1, 0.15, 0.2, 0.25, 0.3])
        ratios = np.array([window(0.55, a)[1] / window(0.55, a)[0] for a in radii])
        return float(np.dot(ratios, 1 / radii) / np.dot(1 / radii, 1 / radii))
    modes = levitron_modes_hz()
    if quantity == "levitron_precession_Hz":
        return float(modes[1])
    assert quantity == "levitron_lateral_Hz"
    return float(np.mean(np.abs(modes[2:])))


ORACLE_ROWS = [
    "spin_min",
    "spin_max",
    "homogeneous_spin_min",
    "h_c2",
    "h_c3",
    "mass_min",
    "mass_max",
    "mass_at_h_c1",
    "mass_tolerance_percent",
    "spin_ratio_coefficient",
    "levitron_lateral_Hz",
    "levitron_precession_Hz",
]


@pytest.mark.parametrize("quantity", ORACLE_ROWS)
def test_rows_against_the_oracle(rows: dict[str, PaperRow], quantity: str):
    """Every computed row equals the oracle's value to ~1e-9 (a 1 % error fails)."""
    assert rows[quantity].hovertop == pytest.approx(oracle_value(quantity), rel=ORACLE_TOL)


def test_mass_tolerance_eq19(rows: dict[str, PaperRow]):
    """Eq. (19): '~7 %'. The paper's 7 follows from its rounded masses, 0.859 and 0.803."""
    row = rows["mass_tolerance_percent"]
    lo, hi = rows["mass_min"].hovertop, rows["mass_max"].hovertop
    assert row.hovertop == pytest.approx(100 * (hi - lo) / hi, rel=1e-12)
    rounded = 100 * (round(hi, 3) - round(lo, 3)) / round(hi, 3)
    assert abs(rounded - 7.0) <= 0.5  # the paper's own arithmetic, to half a unit
    # "≃ 7 %": the exact 6.49 % rounds to 6, not 7; the paper's 7 comes from its rounded
    # masses (6.5 %, rounded up). So the unrounded value is held to the oracle (1e-9, in
    # test_rows_against_the_oracle) and here to half a unit of the paper's 6.5
    assert abs(row.hovertop - 6.5) <= 0.05


def test_spin_ratio_scales_like_inverse_radius(rows: dict[str, PaperRow]):
    """Sec. 4: Omega_max/Omega_min ~ 0.66 R/a. The paper names neither the height nor the
    radii; at h = 0.55 R the product (ratio x a/R) runs from 0.667 (a = 0.1 R) to 0.689
    (a = 0.3 R), so the paper's 0.66 can be held only to +-0.03 (the least-squares value is
    held to 1e-9 by the oracle, in test_rows_against_the_oracle)."""
    row = rows["spin_ratio_coefficient"]
    assert row.hovertop == pytest.approx(0.66, abs=0.03)
    for a in (0.1, 0.2, 0.3):
        lo, hi = window(0.55, a)
        assert hi / lo * a == pytest.approx(0.66, abs=0.03)


def test_introduction_frequencies(rows: dict[str, PaperRow]):
    """Sec. 1.2: lateral '≃ 1 Hz', precession '~ 5 Hz' at 25 Hz spin. The paper quotes one
    digit, so each is held to half a unit of it (0.93 and 4.77 Hz); the exact values of the
    model are held to 1e-9 by the oracle (test_rows_against_the_oracle)."""
    for name in ("levitron_lateral_Hz", "levitron_precession_Hz"):
        row = rows[name]
        assert row.paper is not None
        assert row.hovertop is not None
        assert abs(row.hovertop - row.paper) <= half_unit(f"{row.paper:g}")


def test_homogeneous_minimum_almost_equal(rows: dict[str, PaperRow]):
    """Sec. 3: the homogeneous-field minimum spin is 'almost the same' as the true one. Both
    from the oracle (closed form sqrt(4 mu |H| I1)/I3 = 7.1078 and the minimum of Eq. 17 =
    7.0853): they differ by 0.32 %, and the rows carry that difference to 1e-6."""
    hom, true = oracle_value("homogeneous_spin_min"), oracle_value("spin_min")
    assert 0 < hom / true - 1 < 0.01  # 'almost the same', and the homogeneous one is higher
    row_diff = rows["homogeneous_spin_min"].hovertop / rows["spin_min"].hovertop - 1
    assert row_diff == pytest.approx(hom / true - 1, rel=1e-6)


def test_every_row_has_a_unit_and_description(rows: dict[str, PaperRow]):
    for row in rows.values():
        assert row.unit
        assert row.description


#: The level loop's largest lift, max of 3 z (1 + z^2)^(-5/2) (Eq. 18) at z = R/2, units of m0.
LEVEL_LIFT = 1.5 * 1.25**-2.5


def test_tilt_row_and_the_reason_it_differs_from_the_paper() -> None:
    """The paper's "goes to zero for a tilt of about 0.45 degrees" (Sec. 3), no spin given.

    The row's value is checked against an independent computation of the cusp of the statics
    in test_tilt.py; here: that it is far from 0.45 (outside the paper's last digit), and that
    the reason it states is computed and consistent (both edges folds, meeting above the level
    base's lift, for a spin range that holds the row's spin).
    """
    import re

    from hovertop.paper import TILT_SPIN

    (row,) = [r for r in paper_rows() if r.quantity == "tilt_closing_deg"]
    assert row.paper == 0.45
    assert row.hovertop is not None
    assert abs(row.hovertop - 0.45) > 100 * half_unit("0.45")  # not the paper's number
    assert "both edges that meet are folds" in row.description
    numbers = re.search(
        r"at ([\d.]+) m0, ([\d.]+) % above the level base's largest lift ([\d.]+) m0",
        row.description,
    )
    assert numbers is not None
    mass, percent, lift = (float(g) for g in numbers.groups())
    assert lift == pytest.approx(LEVEL_LIFT, abs=5e-5)  # printed to 4 decimals
    assert mass > lift
    assert percent == pytest.approx(100 * (mass / lift - 1), abs=0.02)  # 4-decimal inputs
    spins = re.search(r"stable for spins ([\d.]+)-([\d.]+) sqrt", row.description)
    assert spins is not None
    assert float(spins.group(1)) < TILT_SPIN < float(spins.group(2))


# --- hovertop paper's figure workers ----------------------------------------------------------

#: The files of ``hovertop paper``, in the order it names them.
FIGURE_FILES = [
    "fig2.png",
    "fig2.csv",
    "fig3.png",
    "fig3.csv",
    "fig4.png",
    "fig5.png",
    "fig4_fig5.csv",
]


#: A fresh Python that runs reproduce() with the table skipped (the figures are what the
#: workers do), in its own process: pytest's may run threads (dask, numba), and then
#: reproduce() rightly refuses to fork. argv: folder, workers, "die" to make every worker
#: exit at once. Prints the progress messages, then the file names.
_REPRODUCE = """
import os, sys
from hovertop import paper

PARENT = os.getpid()

def _exit_at_once(job, out, loop):
    if os.getpid() != PARENT:
        os._exit(3)  # a worker dies; in the main process the figure is drawn
    return paper._FIGURE_JOBS[job][1](out, loop)

def _first_worker_dies(job, out, loop):
    # the worker that draws the longest job ends without a word, after forking its helper,
    # which outlives it and draws the other jobs
    if os.getpid() != PARENT and job == paper._LONGEST_FIRST[0]:
        os._exit(3)
    return paper._FIGURE_JOBS[job][1](out, loop)

paper.paper_rows = lambda loop: []
if sys.argv[3] == "die":
    paper._draw = _exit_at_once  # what the workers run (inherited with the fork)
if sys.argv[3] == "first dies":
    paper._draw = _first_worker_dies
report = paper.reproduce(sys.argv[1], progress=print, workers=int(sys.argv[2]))
print("FILES", *[p.name for p in report.files])
"""


def _reproduce_in_a_fresh_process(out, workers: int, die: bool | str = False) -> tuple[list, list]:
    import subprocess
    import sys

    how = die if isinstance(die, str) else ("die" if die else "-")
    done = subprocess.run(
        [sys.executable, "-c", _REPRODUCE, str(out), str(workers), how],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    return lines[:-1], lines[-1].split()[1:]


def _content(folder, names: list[str]) -> dict:
    import matplotlib.image as mpimg

    return {
        n: ((folder / n).read_bytes() if n.endswith(".csv") else mpimg.imread(folder / n))
        for n in names
    }


def test_figures_drawn_by_workers_are_those_drawn_here(tmp_path) -> None:
    """Drawing Figs. 2-5 in worker processes changes neither which files are written, nor
    their order in the report, nor a byte of the data nor a pixel of the figures (exact:
    the same computation in another process)."""
    from hovertop import paper

    if "fork" not in __import__("multiprocessing").get_all_start_methods():
        pytest.skip("no fork on this platform: the figures are always drawn in the process")
    from hovertop.forked import usable_cpus

    said, names = _reproduce_in_a_fresh_process(tmp_path / "workers", 3)
    started = min(3, usable_cpus())  # the message counts the workers started, not those asked
    if started > 1:
        assert any(f"in {started} worker processes" in m for m in said), said
    else:
        assert any("one CPU usable" in m for m in said), said
    here = paper.reproduce(tmp_path / "here", workers=1, progress=None)
    assert [p.name for p in here.files] == names == FIGURE_FILES
    ours, theirs = _content(tmp_path / "here", names), _content(tmp_path / "workers", names)
    for name in names:
        if name.endswith(".csv"):
            assert theirs[name] == ours[name], name
        else:
            assert np.array_equal(theirs[name], ours[name]), name


def test_a_worker_that_dies_loses_no_figure(tmp_path) -> None:
    """Workers that exit without a word (here every one, at once): the figures are drawn in
    the main process instead, and all seven files are written."""
    if "fork" not in __import__("multiprocessing").get_all_start_methods():
        pytest.skip("no fork on this platform")
    said, names = _reproduce_in_a_fresh_process(tmp_path / "figs", 2, die=True)
    assert names == FIGURE_FILES
    assert all((tmp_path / "figs" / n).stat().st_size > 0 for n in names)
    assert any("its worker process stopped; drawn here" in m for m in said), said


def test_a_first_worker_that_dies_before_its_helper_loses_no_figure(tmp_path) -> None:
    """The first worker (which forks the helpers once matplotlib is imported) ends without a
    word while its helper still draws: the command neither waits for ever (the helper holds
    the dead worker's end of the pipe until its own jobs are done, then ends) nor loses a
    file (the main process draws them all)."""
    if "fork" not in __import__("multiprocessing").get_all_start_methods():
        pytest.skip("no fork on this platform")
    from hovertop.forked import usable_cpus

    if usable_cpus() < 2:
        pytest.skip("one CPU: nothing is forked")
    said, names = _reproduce_in_a_fresh_process(tmp_path / "figs", 2, die="first dies")
    assert names == FIGURE_FILES
    assert all((tmp_path / "figs" / n).stat().st_size > 0 for n in names)
    assert any("its worker process stopped; drawn here" in m for m in said), said


def test_no_fork_while_other_threads_run(tmp_path, monkeypatch, another_thread) -> None:
    """With another thread alive the figures are drawn in this process, and it says why."""

    from hovertop import paper

    monkeypatch.setattr(paper, "paper_rows", lambda loop: [])
    said: list[str] = []
    report = paper.reproduce(tmp_path, progress=said.append, workers=3)
    assert [p.name for p in report.files] == FIGURE_FILES
    assert any("other threads run in this process" in m for m in said), said
    assert not any("worker processes" in m for m in said), said


@pytest.mark.parametrize("workers", [0, -1, 1.5, True, "2"])
def test_workers_must_be_a_positive_integer(workers) -> None:
    from hovertop import paper
    from hovertop.errors import InvalidParameterError

    with pytest.raises(InvalidParameterError, match=r"workers must be an integer >= 1.*got"):
        paper.reproduce(None, workers=workers)
