"""Thin rclpy nodes over the physics, DSP and bag layers. The only layer that imports rclpy.

Each node is a process of its own (:mod:`.supervisor`), so BLAS gets one thread per node:
OpenBLAS's idle worker threads spin for a while after every call, and with the small
matrices of the tone fit they kept a second core 50 % busy for nothing, the core the
simulator needs (measured: the analyser node at 76 % of a core, 30 % of it analysis).
This must happen before numpy is first imported, hence here.
"""

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")
