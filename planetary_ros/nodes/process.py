"""What every node process shares: start-up, a clean stop on SIGINT/SIGTERM, and bad
input reported as one line with exit status 2.

rclpy's own signal handlers are not installed: a node's ``main`` owns SIGINT and SIGTERM,
sets a flag, and leaves its spin loop, so it can finish its work (the recorder closes its
bag) before the context goes down. ``ros2 run planetary_ros <node>`` and the project's
supervisor (:mod:`planetary_ros.nodes.supervisor`) both end up here.
"""

from __future__ import annotations

import signal
import sys
import time
from collections.abc import Callable
from typing import Any

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from planetary_ros.errors import EXIT_USAGE, InputError
from planetary_ros.nodes import EARLY_SIGNALS
from planetary_ros.process_setup import keep_window_arrays_in_heap

#: How long a stopping node still serves callbacks that are already queued [s].
DRAIN_S = 0.3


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
            # Take what DDS still holds (the last reports for a recorder), briefly.
            drain_until = time.monotonic() + DRAIN_S
            while context.ok() and time.monotonic() < drain_until:
                executor.spin_once(timeout_sec=0.01)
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
