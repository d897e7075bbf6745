"""Helpers shared by the benchmark scripts: one-core pinning, machine record, strict JSON,
argument types. Import it after the script has set the BLAS thread variables."""

from __future__ import annotations

import argparse
import os
import platform
from typing import Any

import numpy as np
import scipy

import hovertop


def pin_one_cpu() -> set[int] | None:
    """Restrict this process to one CPU; return the previous affinity (None if unsupported)."""
    if not hasattr(os, "sched_getaffinity"):
        return None
    try:
        previous = os.sched_getaffinity(0)
        os.sched_setaffinity(0, {min(previous)})
    except OSError:
        return None
    return previous


def machine_info(**versions: str) -> dict[str, Any]:
    """Platform and library versions for the record (plus the script's own ``versions``)."""
    return {
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "cpu_count": os.cpu_count(),
        "python": platform.python_version(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        **versions,
        "hovertop": hovertop.__version__,
    }


def strict_json(value: Any) -> Any:
    """Strict JSON: numpy scalars to Python, tuples to lists, inf/NaN to null."""
    if isinstance(value, dict):
        return {k: strict_json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [strict_json(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def positive_int(text: str) -> int:
    """argparse type: an integer >= 1."""
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1; got {text}")
    return value


def nonnegative_int(text: str) -> int:
    """argparse type: an integer >= 0."""
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0; got {text}")
    return value


def positive_float(text: str) -> float:
    """argparse type: a finite number > 0."""
    value = float(text)
    if not np.isfinite(value) or value <= 0.0:
        raise argparse.ArgumentTypeError(f"must be a finite number > 0; got {text}")
    return value
