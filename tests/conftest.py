"""Shared test configuration: a fixed hypothesis profile so CI time stays bounded, and a
second thread for the tests of hovertop.forked's refusal to fork."""

import os
import threading
from collections.abc import Iterator

import matplotlib
import pytest
from hypothesis import HealthCheck, settings

matplotlib.use("Agg")

settings.register_profile(
    "ci", max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("dev", max_examples=200, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture
def another_thread() -> Iterator[None]:
    """A second thread alive for the test (idle), so hovertop.forked.fork_safe() is False:
    the code under test then computes in this process what it would hand to workers."""
    stop = threading.Event()
    other = threading.Thread(target=stop.wait)
    other.start()
    try:
        yield
    finally:
        stop.set()
        other.join()
