"""Thin rclpy nodes over the physics, DSP and bag layers. The only layer that imports rclpy.

Each node is a process of its own (:mod:`.supervisor`), with one BLAS thread
(:func:`planetary_ros.process_setup.one_blas_thread`, which must run before numpy is first
imported, hence here).
"""

from planetary_ros.process_setup import one_blas_thread

one_blas_thread()
