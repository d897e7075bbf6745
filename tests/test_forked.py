"""hovertop.forked: a part of a command in a forked worker, with the same value as in-process.

The fork path is checked in a fresh Python (a subprocess): pytest's own process may run
threads (dask clients, numba's pool), and then no worker is forked, by design.
"""

from __future__ import annotations

import multiprocessing
import subprocess
import sys

import pytest

from hovertop.forked import Background, fork_safe, usable_cpus

needs_fork = pytest.mark.skipif(
    "fork" not in multiprocessing.get_all_start_methods() or usable_cpus() < 2,
    reason="no fork, or a single CPU: nothing is forked",
)


def _python(code: str) -> list[str]:
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False
    )
    assert done.returncode == 0, done.stderr
    return done.stdout.split()


@needs_fork
def test_the_worker_is_another_process_and_inherits_what_does_not_pickle() -> None:
    """In a fresh Python (one thread) the call runs in a child process (another pid), and a
    lambda over a local value, which pickle refuses, reaches it through the fork."""
    out = _python(
        "import os\n"
        "from hovertop.forked import Background\n"
        "offset = 40\n"
        "job = Background(lambda x: (os.getpid(), x + offset), 2)\n"
        "pid, value = job.result()\n"
        "print(job.forked, pid != os.getpid(), value, job.fell_back)\n"
    )
    assert out == ["True", "True", "42", "False"]


@needs_fork
def test_a_worker_that_dies_loses_nothing() -> None:
    """The worker exits without a word: result() computes the value in the caller."""
    out = _python(
        "import os\n"
        "from hovertop.forked import Background\n"
        "parent = os.getpid()\n"
        "job = Background(lambda: 42 if os.getpid() == parent else os._exit(3))\n"
        "print(job.forked, job.result(), job.fell_back, job.result())\n"
    )
    assert out == ["True", "42", "True", "42"]


@needs_fork
def test_an_exception_in_the_worker_is_raised_by_result() -> None:
    out = _python(
        "from hovertop.forked import Background\n"
        "job = Background(int, 'not a number')\n"
        "try:\n"
        "    job.result()\n"
        "except ValueError as exc:\n"
        "    print(job.forked, type(exc).__name__)\n"
    )
    assert out == ["True", "ValueError"]


def test_no_fork_while_another_thread_runs(another_thread) -> None:
    """A second thread makes forking unsafe: the call runs here, with the same value."""
    assert not fork_safe()
    job = Background(sum, [1, 2, 3])
    assert not job.forked
    assert job.result() == 6


def test_disabled_runs_here() -> None:
    job = Background(max, 3, 7, enabled=False)
    assert not job.forked
    assert job.result() == 7
    assert not job.fell_back
