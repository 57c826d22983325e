"""Thin rclpy nodes over the physics, DSP and bag layers. The only layer that imports rclpy."""
