"""The pool a whole bag's windows are judged on: order, failures, a killed worker, Ctrl-C."""

import os
import signal

import pytest

from planetary_ros.dsp.errors import WindowError
from planetary_ros.errors import AbortedError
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


def _killed(job: int) -> int:
    if job == 3:
        os.kill(os.getpid(), signal.SIGKILL)  # as the out-of-memory killer ends a worker
    return job


def test_a_worker_killed_under_the_pool_is_said_in_words_not_a_traceback():
    with WindowPool(_killed, lambda r: r, workers=1) as pool:
        got = []
        with pytest.raises(AbortedError) as caught:
            for j in pool.judged([[1, 2], [3, 4, 5]]):
                got.append(j.value)
    assert got == [1, 2]  # what was judged before it came back in order
    assert str(caught.value) == (
        "a worker process judging the windows ended abruptly (killed: by hand, or by the "
        "kernel when memory ran out): run again, or with --workers 0 to judge them here"
    )


_KILLED_READER = """
import os, sys, time
from planetary_ros.runs.window_pool import WindowPool

def judge(job):
    if job == 2:
        time.sleep(600)  # a window that outlasts the reader
    return os.getpid()

with WindowPool(judge, lambda r: r, workers=1) as pool:
    for j in pool.judged([[1, 2]]):
        print(j.value, flush=True)
"""


def _ended(pid: int) -> bool:
    """Gone, or a zombie nobody has reaped yet (its parent died: it is no longer running)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] == "Z"
    except FileNotFoundError:
        return True


def test_workers_end_with_a_reader_that_is_killed():
    """SIGKILL runs no clean-up in the reading process: its workers must not live on,
    waiting on their queue for good (the kernel ends them with it)."""
    import subprocess
    import sys
    import time

    from tests.helpers.cli import REPO

    reader = subprocess.Popen(
        [sys.executable, "-c", _KILLED_READER], cwd=REPO, stdout=subprocess.PIPE, text=True
    )
    worker = 0
    try:
        worker = int(reader.stdout.readline())
        assert worker != reader.pid and not _ended(worker)
        reader.kill()
        reader.wait(30)
        deadline = time.monotonic() + 30
        while not _ended(worker) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert _ended(worker), f"worker {worker} outlived its reader"
    finally:
        if reader.poll() is None:
            reader.kill()
        if worker and not _ended(worker):
            os.kill(worker, signal.SIGKILL)
