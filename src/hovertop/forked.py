"""Independent parts of a command in forked worker processes, on a second core.

``hovertop paper`` draws its figures and ``hovertop design`` studies the tilted base while the
main process computes the rest: parts that share nothing but their inputs. A forked worker
starts with everything the main process has loaded (imported modules, numba kernels loaded
from the cache), so it costs a few milliseconds to start, unlike a spawned one (which would
import numpy, scipy and numba again, about two seconds). The results come back pickled.

Forking is POSIX-only, and only safe while no other thread runs: the child has only the
calling thread, and a lock another thread held at the fork (in the import system, an
allocator, a logging handler) would stay locked in the child for ever. :func:`fork_safe` says
whether both hold; where it does not, the work runs in the calling process, with the same
result. A worker that dies (killed, out of memory) loses nothing either: its part is computed
in the calling process instead. No unit of its own: values pass through unchanged.
"""

from __future__ import annotations

import itertools
import multiprocessing
import threading
from collections.abc import Callable, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from multiprocessing.connection import Connection
from typing import Generic, TypeVar, cast

from hovertop.executors import default_workers as usable_cpus  # the CPUs this process may use

__all__ = ["Background", "fork_safe", "usable_cpus"]

T = TypeVar("T")


def fork_safe() -> bool:
    """Whether this process may fork workers: POSIX ``fork`` exists, no other thread runs, and
    this is not itself a daemonic worker (``multiprocessing`` forbids those children)."""
    return (
        "fork" in multiprocessing.get_all_start_methods()
        and threading.active_count() == 1
        and not multiprocessing.current_process().daemon
    )


class Background(Generic[T]):
    """``function(*args)`` in a forked worker process, started now; :meth:`result` waits.

    The worker is forked only when :func:`fork_safe` and at least two CPUs are usable;
    otherwise (or with ``enabled=False``) nothing starts and :meth:`result` calls the
    function in this process. If the worker dies, :meth:`result` calls it here too. An
    exception raised by the function in the worker is raised by :meth:`result`, as it would
    be here. The value must pickle (it comes back through a pipe); the function and its
    arguments need not (the worker inherits them with the fork).

    One call is one forked :class:`multiprocessing.Process` that sends its value back through
    a pipe and exits: no pool, no helper thread here, so a second ``Background`` may be
    started while the first runs, and a worker may start its own (a worker has one thread).
    A worker that dies before its own workers are done is noticed when they end, since they
    hold copies of its end of the pipe; they do a fixed piece of work and end, so that is
    bounded (a pool's idle worker would wait for more work for ever).

    Several calls at once, fewer workers than calls: :meth:`together` (one pool, forked
    before its manager thread starts; a ``Background`` started while the pool works finds
    that thread and runs here).

    Attributes
    ----------
    forked : bool
        Whether the call was handed to a worker process.
    fell_back : bool
        Whether :meth:`result` had to compute the value here after the worker died.
    """

    def __init__(self, function: Callable[..., T], *args: object, enabled: bool = True) -> None:
        self._function = function
        self._args = args
        self._future: Future[T] | None = None
        self._process: multiprocessing.process.BaseProcess | None = None
        self._reader: Connection | None = None
        self._done = False
        self._value: T | None = None
        self.fell_back = False
        self.forked = False
        if enabled:
            self._start()

    def _start(self) -> None:
        """Fork one process for this call, if forking is safe here."""
        if usable_cpus() < 2 or not fork_safe():
            return
        context = multiprocessing.get_context("fork")
        reader, writer = context.Pipe(duplex=False)
        key = next(_KEYS)
        _CALLS[key] = (self._function, self._args)  # inherited with the fork, never pickled
        try:
            process = context.Process(target=_serve, args=(key, writer), daemon=False)
            process.start()
        except OSError:  # no process could be started (a limit): the call runs here
            reader.close()
            return
        finally:
            del _CALLS[key]
            writer.close()  # the child's end: EOF here once every holder of it has ended
        self._process, self._reader = process, reader
        self.forked = True

    @classmethod
    def together(
        cls,
        calls: Sequence[tuple[Callable[..., T], tuple[object, ...]]],
        *,
        workers: int | None = None,
        enabled: bool = True,
    ) -> list[Background[T]]:
        """Start ``(function, args)`` calls in one pool of ``workers`` forked processes
        (default: one per call, at most the usable CPUs); the calls are taken in order, as
        workers come free. Returns their handles, in the order of ``calls``."""
        jobs = [cls(function, *args, enabled=False) for function, args in calls]
        if enabled and jobs:
            _fork(jobs, workers=min(workers or len(jobs), len(jobs), usable_cpus()))
        return jobs

    def result(self) -> T:
        """The function's value, from the worker (waiting for it) or computed here (once)."""
        if self._done:
            return cast(T, self._value)
        if self._reader is not None and self._process is not None:
            try:
                ok, payload = self._reader.recv()
            except (EOFError, OSError):  # the worker ended without a value: compute it here
                ok, payload = True, None
                self.fell_back = True
            finally:
                self._reader.close()
                self._reader = None
                self._process.join()
                self._process = None
            if not ok:
                raise cast(BaseException, payload)
            value = self._function(*self._args) if self.fell_back else cast(T, payload)
        elif self._future is None:
            value = self._function(*self._args)
        else:
            try:
                value = self._future.result()
            except BrokenProcessPool:
                self.fell_back = True
                value = self._function(*self._args)
            self._future = None
        self._done, self._value = True, value
        return value


def _fork(jobs: Sequence[Background[T]], workers: int) -> None:
    """Hand ``jobs`` to a pool of ``workers`` forked processes, if forking is safe here."""
    if workers < 1 or usable_cpus() < 2 or not fork_safe():
        return
    # each call is left in a module global, which the workers inherit with the fork: only its
    # key is pickled (the arguments need not pickle; the value must)
    keys = [next(_KEYS) for _ in jobs]
    for key, job in zip(keys, jobs, strict=True):
        _CALLS[key] = (job._function, job._args)
    try:
        pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork"))
        # the first submit forks every worker (the fork context starts them all at once,
        # before the pool's manager thread); the workers exit when the queue is done
        futures = [pool.submit(_call, key) for key in keys]
        pool.shutdown(wait=False)
    except OSError:  # no process could be started (a limit): the calls run here
        return
    finally:
        for key in keys:
            del _CALLS[key]
    for job, future in zip(jobs, futures, strict=True):
        job._future = cast("Future[T]", future)
        job.forked = True


#: Calls waiting for their worker, by key (see :class:`Background`).
_CALLS: dict[int, tuple[Callable[..., object], tuple[object, ...]]] = {}
_KEYS = itertools.count()


def _call(key: int) -> object:
    """A pool worker's entry point: the call it inherited under ``key``."""
    function, args = _CALLS[key]
    return function(*args)


def _serve(key: int, writer: Connection) -> None:
    """A single call's worker: send ``(True, value)`` or ``(False, exception)`` and end."""
    function, args = _CALLS[key]
    try:
        message: tuple[bool, object] = (True, function(*args))
    except BaseException as exc:  # raised again by result(), in the caller
        message = (False, exc)
    try:
        writer.send(message)
    except Exception as exc:  # the value or the exception does not pickle: say which
        writer.send((False, RuntimeError(f"the worker's result could not be sent back: {exc!r}")))
    finally:
        writer.close()
