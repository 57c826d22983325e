"""Thin rclpy nodes over the physics, DSP and bag layers. The only layer that imports rclpy.

Each node is a process of its own (:mod:`.supervisor`), with one BLAS thread
(:func:`planetary_ros.process_setup.one_blas_thread`, which must run before numpy is first
imported, hence here).
"""

import os
import signal

from planetary_ros.process_setup import one_blas_thread

one_blas_thread()

#: Set by the supervisor in each node process's environment.
NODE_PROCESS_ENV = "PLANETARY_ROS_NODE"
#: Signals a node process got before its own handler was set, during its imports (a stop
#: asked for while it started: :func:`planetary_ros.nodes.process.run_node` honours it by
#: exiting 0 at once; unhandled, SIGINT would end it as killed, -2, with nothing open yet).
EARLY_SIGNALS: list[int] = []

if os.environ.get(NODE_PROCESS_ENV) == "1":

    def _early(signum: int, frame: object) -> None:
        EARLY_SIGNALS.append(signum)

    signal.signal(signal.SIGINT, _early)
    signal.signal(signal.SIGTERM, _early)
