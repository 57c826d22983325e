"""The consumers' host as the rig's source sees it, reduced to what it stops on: a node named
as the analyser (so the source's gate, waiting for it by name, opens) that subscribes the
signals and encoders best effort (nothing to acknowledge, nothing to repair) and
``/diagnostics`` reliably, as the real consumers do.

    python -m tests.helpers.source_status TIMEOUT_S

It prints ``ready`` once its subscriptions exist, then serves them until the simulator's
status says its stream is whole (``done``), and prints that status's block count and
``done`` value; exit status 0 when ``done`` came, 1 when ``TIMEOUT_S`` ran out first.
"""

from __future__ import annotations

import subprocess
import sys
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from planetary_rig_msgs.msg import EncoderBlock, SignalBlock
from rclpy.qos import QoSProfile, ReliabilityPolicy

from planetary_ros.msgs import topics
from planetary_ros.nodes.diagnostics import DONE
from planetary_ros.nodes.qos import RELIABLE

#: The node name the source's side waits for (``--wait-for analyser``).
STAND_IN = "spectrum_analyser"


def rig_side(seconds: float, domain: str, peer: str) -> list[str]:
    """``planetary-rig`` arguments of the rig's side the stand-in serves: the simulator
    alone for ``seconds``, held until the analyser (the stand-in) subscribes, on
    ``subnet`` in ``domain`` with the stand-in's host as its ``peer``."""
    return [
        "up", "rig", "--nodes", "simulator", "--duration", f"{seconds:g}", "--wait-for",
        "analyser", "--network", "subnet", "--domain", domain, "--peer", peer,
    ]  # fmt: skip


def wait_ready(stand_in: subprocess.Popen) -> str:
    """Read the stand-in's output up to its ``ready`` (Fast DDS may say something first,
    on the same pipe); the last line read."""
    line = ""
    for _ in range(50):
        line = stand_in.stdout.readline()
        if line.strip() == "ready" or not line:
            break
    return line


def main(timeout_s: float) -> int:
    rclpy.init()
    node = rclpy.create_node(STAND_IN, namespace=topics.NAMESPACE)
    status: dict[str, str] = {}

    def on_diag(msg: DiagnosticArray) -> None:
        for s in msg.status:
            if s.name.endswith("/rig_simulator"):
                status.update({kv.key: kv.value for kv in s.values})

    loose = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
    node.create_subscription(DiagnosticArray, topics.DIAGNOSTICS.name, on_diag, RELIABLE)
    node.create_subscription(SignalBlock, topics.SIGNALS.name, lambda _: None, loose)
    node.create_subscription(EncoderBlock, topics.ENCODERS.name, lambda _: None, loose)
    print("ready", flush=True)
    end = time.monotonic() + timeout_s
    while time.monotonic() < end and status.get(DONE) != "true":
        rclpy.spin_once(node, timeout_sec=0.1)
    print(f"blocks_published {status.get('blocks_published')} done {status.get(DONE)}")
    return 0 if status.get(DONE) == "true" else 1


if __name__ == "__main__":
    sys.exit(main(float(sys.argv[1])))
