"""A real rig's ROS drivers, as a test makes them: the channels of a simulated run published
in real time as another vendor's driver would, ``std_msgs/Float32MultiArray`` blocks
(channels x samples, ``layout.dim``, no header) on ``/daq/block`` and one channel as
``sensor_msgs/Imu`` per sample (stamped) on ``/imu/sun1``.

    python -m tests.helpers.foreign_publisher BAG --block-s 0.05 [--drop-block K] [--drop-sample J]

It waits until both topics have a subscriber, then streams the bag from its first sample,
each block sent when its last sample is due (the samples' stamps are that wall clock), and
exits after the last one is acknowledged. ``--drop-block K`` leaves block K unsent (its Imu
messages are sent), ``--drop-sample J`` the Imu message of sample J: a message lost on
the way.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import rclpy
from rclpy.duration import Duration
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import Imu
from std_msgs.msg import Float32MultiArray, MultiArrayDimension

from tests.helpers.run_signals import read_run

#: The block topic's rows, in order, and the Imu's channel.
ROWS = ("sun2_acc_x", "input_torque", "input_tacho")
IMU = "sun1_acc_x"


def driver_channels(bag: str) -> tuple[float, dict[str, np.ndarray]]:
    """The bag's sample rate and its signal channels, whole, with ``input_tacho``: a
    pickup's 0-5 V pulse once a revolution of the input shaft, made from the input
    encoder's edges (rising as the shaft passes each whole turn)."""
    run = read_run(bag)
    channels = dict(run.channels)
    turns = run.input_turns()
    channels["input_tacho"] = 2.5 * (1 + np.tanh(8 * np.sin(2 * np.pi * turns)))
    return run.rate_hz, channels


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("bag")
    ap.add_argument("--block-s", type=float, default=0.05)
    ap.add_argument("--drop-block", type=int, default=-1)
    ap.add_argument("--drop-sample", type=int, default=-1)
    args = ap.parse_args()
    rate, channels = driver_channels(args.bag)
    rows = np.stack([channels[n] for n in ROWS]).astype(np.float32)
    imu = channels[IMU]
    n = round(args.block_s * rate)
    rclpy.init()
    node = rclpy.create_node("foreign_daq_driver")
    qos = QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=100_000, reliability=ReliabilityPolicy.RELIABLE
    )
    block_pub = node.create_publisher(Float32MultiArray, "/daq/block", qos)
    imu_pub = node.create_publisher(Imu, "/imu/sun1", qos)
    while block_pub.get_subscription_count() < 1 or imu_pub.get_subscription_count() < 1:
        rclpy.spin_once(node, timeout_sec=0.05)
    # The subscriptions' other side settles: a sample sent before the reader has matched
    # the writer waits for Fast DDS's next heartbeat (3 s) to be repaired.
    time.sleep(2.0)
    t0 = time.time_ns()
    msg = Imu()
    for k in range(rows.shape[1] // n):
        due = t0 + round((k + 1) * n * 1e9 / rate)
        while time.time_ns() < due:
            time.sleep(0.001)
        # The block first, the moment its last sample is in (a header-less block is timed
        # by its sending), then the samples' stamped messages.
        if k != args.drop_block:
            block = Float32MultiArray()
            block.layout.dim = [
                MultiArrayDimension(label="channels", size=len(ROWS), stride=len(ROWS) * n),
                MultiArrayDimension(label="samples", size=n, stride=n),
            ]
            block.data = rows[:, k * n : (k + 1) * n].reshape(-1).tolist()
            block_pub.publish(block)
        for j in range(k * n, (k + 1) * n):
            if j == args.drop_sample:
                continue
            stamp = t0 + round(j * 1e9 / rate)
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp, 1_000_000_000)
            msg.linear_acceleration.x = float(imu[j])
            imu_pub.publish(msg)
    # Long enough for a reliable repair after a stall of the transport (a repair waits for
    # the writer's next heartbeat, every 3 s): the tail is then delivered, not dropped.
    for pub in (block_pub, imu_pub):
        pub.wait_for_all_acked(Duration(seconds=60))
    node.destroy_node()
    rclpy.shutdown()


if __name__ == "__main__":
    main()
