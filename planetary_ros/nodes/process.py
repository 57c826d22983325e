"""What every node process shares: start-up, a clean stop on SIGINT/SIGTERM, and bad
input reported as one line with exit status 2.

rclpy's own signal handlers are not installed: a node's ``main`` owns SIGINT and SIGTERM,
sets a flag, and leaves its spin loop, so it can finish its work (the recorder closes its
bag) before the context goes down. ``ros2 run planetary_ros <node>`` and the project's
supervisor (:mod:`planetary_ros.nodes.supervisor`) both end up here.
"""

from __future__ import annotations

import logging
import os
import signal
import sys
import time
from collections.abc import Callable
from typing import Any, NoReturn

import rclpy
from rclpy.context import Context
from rclpy.executors import ShutdownException, SingleThreadedExecutor, TimeoutException
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from planetary_ros.errors import EXIT_USAGE, InputError
from planetary_ros.nodes import EARLY_SIGNALS
from planetary_ros.process_setup import keep_window_arrays_in_heap

#: Longest a stopping node still serves what DDS delivered before the stop [s].
DRAIN_S = 0.3
#: A stopping node stops serving once nothing has been ready for this long [s]: on
#: localhost a message sent before the stop is there within a millisecond or two.
QUIET_S = 0.05


class Stop:
    """Set by SIGINT or SIGTERM, or by the node itself when its work is done."""

    def __init__(self) -> None:
        self.requested = False
        self.exit_code = 0

    def __call__(self, signum: int = 0, frame: Any = None) -> None:
        self.requested = True


def run_node(
    name: str,
    make: Callable[[rclpy.Context, Stop], Node],
    argv: list[str] | None = None,
    finish: Callable[[Node], None] | None = None,
) -> int:
    """Run one node until it stops itself or a signal stops it.

    Args:
        name: the node's name, for error lines.
        make: builds the node in the given context (it may raise InputError for bad
            parameters).
        argv: command line, ``--ros-args`` included (default: sys.argv).
        finish: called once after the spin loop ends, also on an error (close files).

    Returns:
        The exit status: the node's ``stop.exit_code``, 2 for bad input.
    """
    keep_window_arrays_in_heap()  # window-sized arrays: no page faults every window
    stop = Stop()
    signal.signal(signal.SIGINT, stop)
    signal.signal(signal.SIGTERM, stop)
    if EARLY_SIGNALS:  # stopped while it was starting: nothing to close
        return 0
    context = rclpy.Context()
    try:
        rclpy.init(
            args=argv if argv is not None else sys.argv,
            context=context,
            signal_handler_options=SignalHandlerOptions.NO,
        )
    except Exception as exc:  # rcl's parse errors of --ros-args (bad -p values, files)
        print(f"{name}: error: {str(exc).splitlines()[0]}", file=sys.stderr, flush=True)
        return EXIT_USAGE
    node = None
    try:
        try:
            node = make(context, stop)
        except InputError as exc:
            print(f"{name}: error: {exc}", file=sys.stderr, flush=True)
            return EXIT_USAGE
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        try:
            while not stop.requested and context.ok():
                executor.spin_once(timeout_sec=0.05)
            _drain(executor, node, context)
        except InputError as exc:
            print(f"{name}: error: {exc}", file=sys.stderr, flush=True)
            return EXIT_USAGE
        finally:
            executor.shutdown(timeout_sec=1.0)
    finally:
        if node is not None and finish is not None:
            finish(node)  # may set the status (a bag that could not be finished)
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown(context=context)
    return stop.exit_code


def _drain(executor: SingleThreadedExecutor, node: Node, context: Context) -> None:
    """Serve what DDS still holds for a stopping node (the last reports for a recorder)
    until nothing has been ready for ``QUIET_S``, at most ``DRAIN_S``. Its timers are
    cancelled first: a stopping node makes nothing new, and the simulator's 5 ms tick
    would never let it go quiet."""
    for timer in node.timers:
        timer.cancel()
    end = time.monotonic() + DRAIN_S
    while context.ok() and time.monotonic() < end:
        try:
            handler, _, _ = executor.wait_for_ready_callbacks(timeout_sec=QUIET_S)
        except (ShutdownException, TimeoutException):
            return
        handler()
        handler.result()  # raises what the callback raised (an InputError: status 2)


def exit_process(code: int) -> NoReturn:
    """End a node's process (``python -m``, as the supervisor starts it) with ``code``,
    once :func:`run_node` has returned, without the interpreter's teardown.

    By then the node is destroyed (with it the DDS participant, which tells its peers it
    left), rclpy is shut down (its log flushed) and ``finish`` has closed the node's files
    (the recorder's bag). What the teardown would still do is free numba's, LLVM's and
    scipy's modules one by one, while the supervisor waits on it (docs/performance.md,
    "Shut-down")."""
    logging.shutdown()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)
