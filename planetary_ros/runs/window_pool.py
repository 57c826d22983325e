"""Windows of a whole bag judged on worker processes, their results handed back in order.

A whole-run analysis has two halves that can run side by side: reading the bag (chunk
decompression on a reader thread, CDR decoding and the streaming analyser's buffers in the
calling process) and judging each window (the tone fit, spectra, floors and decisions: most
of the cost, and much of it Python that holds the GIL, so threads would not share it out).
The windows are independent: each is judged from its own samples and edges by the same
:class:`planetary_ros.dsp.streaming.WindowJudge`, so a window's outcome does not depend on
which process made it, and results are taken back in the order the windows were read. The
output is then the same, byte for byte, for any number of workers.

The reading keeps two threads busy (the decompression on its own, the decoding and
windowing on the main one), so workers pay only on the cores beyond two: on this
project's 2-core machine one or two workers beside the reader took as long as none, and
more CPU (the windows shipped to them, the reader starved; docs/performance.md), so the
default leaves the reader two cores (:func:`default_workers`).

Workers are forked before the bag's reader thread starts (a fork copies only the forking
thread; none is running yet), so they start with the modules already imported instead of
importing them again (a second or more per worker). Memory stays bounded: at most
``2 x workers`` windows are in flight. Workers end with the process that forked them, even
when it is killed; a worker killed under the pool ends the analysis with one line
(:func:`worker_lost`), not a traceback.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import signal
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from typing import Generic, TypeVar

from planetary_ros.dsp.errors import WindowError
from planetary_ros.dsp.streaming import StreamReport, WindowJob, WindowJudge
from planetary_ros.errors import AbortedError

T = TypeVar("T")


def available_cores() -> int:
    """The cores this process may run on (its affinity, not the machine's count)."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def default_workers() -> int:
    """Worker processes for a whole-bag analysis: every core but the reader's two (none on
    two cores or fewer: the reading process then judges the windows itself)."""
    return max(0, available_cores() - 2)


@dataclass(frozen=True)
class Judged(Generic[T]):
    """One window's outcome: ``value`` (what the caller's ``finish`` made of its report)
    or, for a window the analysis could not judge, ``error``."""

    value: T | None
    error: str = ""


# The worker's judge and finish, set once per worker by the pool's initializer.
_worker: tuple[WindowJudge, Callable[[StreamReport], object]] | None = None


#: prctl's option that has the kernel signal the calling process when its parent ends.
_PR_SET_PDEATHSIG = 1


def forked_pool(
    workers: int, setup: Callable[..., None] | None = None, *args: object
) -> ProcessPoolExecutor:
    """A pool of ``workers`` processes forked from this one, each of which first runs
    :func:`_start_worker`, then ``setup(*args)``. Fork before any reader thread starts: a
    fork copies only the forking thread, and the workers start with the modules already
    imported instead of importing them again."""
    return ProcessPoolExecutor(
        workers,
        mp_context=multiprocessing.get_context("fork"),
        initializer=_start_worker,
        initargs=(os.getpid(), setup, args),
    )


def _start_worker(parent_pid: int, setup: Callable[..., None] | None, args: tuple) -> None:
    """A forked worker's first acts: leave Ctrl-C to the process that forked it
    (``parent_pid``), which shuts the pool down (each worker ends after its current window)
    instead of every worker printing its own KeyboardInterrupt; and end with that process
    even when it is killed: SIGKILL runs no clean-up, and a worker would wait on its queue
    for good. (The kernel's signal follows the thread that forked, the main thread here.)"""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        watched = ctypes.CDLL(None).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL) == 0
    except (OSError, AttributeError):  # not Linux: no such call
        watched = False
    if watched and os.getppid() != parent_pid:  # gone before the call: no signal will come
        os._exit(1)
    if setup is not None:
        setup(*args)


def worker_lost(doing: str, instead: str) -> AbortedError:
    """The error for a worker process that died ``doing`` its work: the pool cannot say
    which or why (the kernel's log says whether the out-of-memory killer took it), so the
    line says what to do ``instead``."""
    return AbortedError(
        f"a worker process {doing} ended abruptly (killed: by hand, or by the kernel when "
        f"memory ran out): {instead}"
    )


def _set_worker(judge: WindowJudge, finish: Callable[[StreamReport], object]) -> None:
    global _worker
    _worker = (judge, finish)


def _judge_one(job: WindowJob) -> Judged[object]:
    assert _worker is not None
    judge, finish = _worker
    return _outcome(judge, finish, job)


def _outcome(judge: WindowJudge, finish: Callable[[StreamReport], T], job: WindowJob) -> Judged[T]:
    try:
        return Judged(finish(judge(job)))
    except WindowError as exc:  # the message travels; the exception need not pickle
        return Judged(None, str(exc))


def _ready() -> bool:
    return True


class WindowPool(Generic[T]):
    """Judge windows here (``workers`` 0) or on ``workers`` forked processes.

    ``finish`` turns a window's report into what is kept of it (run in the worker, so a
    report's bulk, its spectra, need not travel back). Make the pool before anything
    starts a thread, and use it as a context manager.
    """

    def __init__(
        self, judge: WindowJudge, finish: Callable[[StreamReport], T], workers: int = 0
    ) -> None:
        self.judge = judge
        self.finish = finish
        self.workers = max(0, workers)
        self._pool: ProcessPoolExecutor | None = None
        if self.workers > 0:
            self._pool = forked_pool(self.workers, _set_worker, judge, finish)
            # With fork every worker is started at the first submission: now, before the
            # caller's reader thread exists.
            try:
                self._pool.submit(_ready).result()
            except BrokenProcessPool as exc:
                raise worker_lost("starting", "run again, or with --workers 0") from exc

    def __enter__(self) -> WindowPool[T]:
        return self

    def __exit__(self, *exc: object) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)

    def judged(self, jobs: Iterable[list[WindowJob]]) -> Iterator[Judged[T]]:
        """Every window of ``jobs`` (lists of windows as the streaming analyser hands them
        out, read lazily), judged, in order."""
        if self._pool is None:
            for batch in jobs:
                for job in batch:
                    yield _outcome(self.judge, self.finish, job)
            return
        in_flight: deque[Future[Judged[T]]] = deque()
        limit = 2 * self.workers
        try:
            for batch in jobs:
                for job in batch:
                    in_flight.append(self._pool.submit(_judge_one, job))  # type: ignore[arg-type]
                while len(in_flight) >= limit:
                    yield in_flight.popleft().result()
            while in_flight:
                yield in_flight.popleft().result()
        except BrokenProcessPool as exc:
            raise worker_lost(
                "judging the windows", "run again, or with --workers 0 to judge them here"
            ) from exc
