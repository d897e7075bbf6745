"""Where many independent evaluations run: local processes, threads, or a Dask cluster.

Sweeps (:mod:`hovertop.sweep`) and optimisations (:mod:`hovertop.optimise`) hand out work through
one interface, :class:`concurrent.futures.Executor`, so any executor a user already has works
(``ProcessPoolExecutor``, ``ThreadPoolExecutor``, ``distributed.Client.get_executor()``, ...).
:func:`open_executor` makes the usual ones from command-line style options. What travels to a
worker must be picklable: small frozen values and module-level functions, never closures.
"""

from __future__ import annotations

import concurrent.futures
import contextlib
import os
from collections.abc import Iterator

from hovertop.errors import InvalidParameterError

__all__ = ["default_workers", "open_executor"]


def default_workers() -> int:
    """The number of CPU cores this process may use (at least 1)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


@contextlib.contextmanager
def open_executor(
    workers: int | None = None, scheduler: str | None = None
) -> Iterator[concurrent.futures.Executor]:
    """An executor for the duration of a ``with`` block, shut down at its end.

    Parameters
    ----------
    workers : int, optional
        Number of local worker processes (default: the usable cores). ``workers=1`` without a
        scheduler runs in this process, in order (no pickling; easiest to debug).
    scheduler : str, optional
        Address of a running ``dask.distributed`` scheduler (e.g. ``tcp://127.0.0.1:8786``); the
        work then runs on that cluster's workers and ``workers`` is ignored.

    Yields
    ------
    concurrent.futures.Executor
    """
    if scheduler is not None:
        try:
            from distributed import Client
        except ImportError as exc:  # pragma: no cover - distributed is a dependency
            raise InvalidParameterError(
                "scheduler needs the 'distributed' package (pip install 'dask[distributed]')."
            ) from exc
        try:
            client = Client(scheduler, timeout="10s")  # type: ignore[no-untyped-call]
        except (OSError, TimeoutError) as exc:
            raise InvalidParameterError(
                f"scheduler must be the address of a running dask scheduler; could not connect "
                f"to {scheduler!r} ({exc})."
            ) from exc
        try:
            yield client.get_executor()  # type: ignore[no-untyped-call]
        finally:
            client.close()  # type: ignore[no-untyped-call]
        return
    n = default_workers() if workers is None else workers
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise InvalidParameterError(f"workers must be an integer >= 1; got {workers!r}.")
    if n == 1:
        with _InProcessExecutor() as executor:
            yield executor
        return
    with concurrent.futures.ProcessPoolExecutor(max_workers=n) as executor:
        yield executor


class _InProcessExecutor(concurrent.futures.Executor):
    """Runs each call at submission, in this process (the one-worker executor)."""

    def submit(self, fn, /, *args, **kwargs):  # type: ignore[no-untyped-def]
        future: concurrent.futures.Future[object] = concurrent.futures.Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # handed to the caller through the future
            future.set_exception(exc)
        return future
