"""Reading a bag on a second thread while the caller analyses what was read.

Most of a bag's reading cost is zstd decompression and CRC checks, both of which release
the GIL; so is most of an analysis window (FFTs, BLAS, compiled loops). A reader thread
that runs ahead of the consumer by a bounded number of items overlaps the two on a
machine with a second core, and memory stays bounded by ``depth`` items.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable, Iterator
from typing import TypeVar

T = TypeVar("T")

_DONE = object()


class _Failure:
    def __init__(self, exc: BaseException) -> None:
        self.exc = exc


def read_ahead(produce: Callable[[], Iterator[T]], depth: int = 16) -> Iterator[T]:
    """The items of ``produce()``, made on a daemon thread at most ``depth`` ahead.

    An exception in the producer is raised here, at the item where it happened. Closing
    the returned generator early (``break``, an exception in the consumer) stops the
    producer at its next item.
    """
    items: queue.Queue[object] = queue.Queue(maxsize=depth)
    stop = threading.Event()

    def put(item: object) -> bool:
        while not stop.is_set():
            try:
                items.put(item, timeout=0.1)
                return True
            except queue.Full:
                continue
        return False

    def run() -> None:
        try:
            for item in produce():
                if not put(item):
                    return
        except BaseException as exc:  # handed to the consumer, raised there
            put(_Failure(exc))
            return
        put(_DONE)

    thread = threading.Thread(target=run, name="read-ahead", daemon=True)
    thread.start()
    try:
        while True:
            item = items.get()
            if item is _DONE:
                return
            if isinstance(item, _Failure):
                raise item.exc
            yield item  # type: ignore[misc]
    finally:
        stop.set()
        thread.join(timeout=5.0)
