"""planetary_ros: an emulated two-stage planetary gearbox vibration test rig on ROS 2.

Layers (each imports only those above it): ``gears`` (physics), ``dsp`` (signal
processing), ``bag`` (MCAP / rosbag2 I/O), ``nodes`` (thin rclpy nodes), ``cli``.
Only ``nodes`` imports rclpy.
"""

__version__ = "0.1.0"
