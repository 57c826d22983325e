"""The pool a whole bag's windows are judged on: order, failures, Ctrl-C."""

import signal

import pytest

from planetary_ros.dsp.errors import WindowError
from planetary_ros.runs.window_pool import WindowPool


def _square_or_refuse(job: int) -> int:
    if job < 0:
        raise WindowError.at("window", job, "cannot be judged")
    return job * job


@pytest.mark.parametrize("workers", [0, 1, 2])
def test_outcomes_come_back_in_the_order_the_windows_were_read(workers):
    """Batches of any size, more windows than may be in flight, a window that cannot be
    judged among them: the same outcomes in the same order on any number of workers."""
    batches = [[1, 2, 3], [], [-4], [5, 6, 7, 8, 9], [10]]
    with WindowPool(_square_or_refuse, lambda r: r, workers) as pool:
        got = [(j.value, j.error) for j in pool.judged(iter(batches))]
    assert got == [
        (1, ""),
        (4, ""),
        (9, ""),
        (None, "window: -4: cannot be judged"),
        *((k * k, "") for k in range(5, 11)),
    ]


def test_forked_workers_leave_ctrl_c_to_the_process_that_reads():
    """A worker ignores SIGINT (the reading process shuts the pool down on Ctrl-C, and no
    worker prints a KeyboardInterrupt of its own); the reading process keeps its handler."""
    before = signal.getsignal(signal.SIGINT)

    def finish(_: int) -> bool:
        return signal.getsignal(signal.SIGINT) == signal.SIG_IGN

    with WindowPool(lambda job: job, finish, workers=1) as pool:
        assert [j.value for j in pool.judged([[1, 2]])] == [True, True]
    assert signal.getsignal(signal.SIGINT) == before != signal.SIG_IGN
