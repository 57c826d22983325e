"""A node's own status on ``/diagnostics``: one ``DiagnosticStatus`` in a stamped array, the
form every node of the graph reports in (the live view, ``up`` and Foxglove read them)."""

from __future__ import annotations

from collections.abc import Mapping

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node
from rclpy.publisher import Publisher

OK, WARN, ERROR = DiagnosticStatus.OK, DiagnosticStatus.WARN, DiagnosticStatus.ERROR
#: A source's value saying its stream is whole ("true"), beside ``last_sequence``: what a
#: consumer on another host stops on (it cannot see the source's process end).
DONE = "done"


def publish_status(
    node: Node,
    publisher: Publisher,
    *,
    level: bytes,
    name: str,
    message: str,
    hardware_id: str,
    values: Mapping[str, str],
) -> None:
    """Publish one status, stamped now, its values as key-value pairs in their order."""
    status = DiagnosticStatus(
        level=level,
        name=name,
        message=message,
        hardware_id=hardware_id,
        values=[KeyValue(key=k, value=v) for k, v in values.items()],
    )
    msg = DiagnosticArray(status=[status])
    msg.header.stamp = node.get_clock().now().to_msg()
    publisher.publish(msg)
