"""A node's own status on ``/diagnostics``: one ``DiagnosticStatus`` in a stamped array, the
form every node of the graph reports in (the live view, ``up`` and Foxglove read them), once
a second and, for a consumer, once more when its stream goes silent (:class:`QuietStatus`)."""

from __future__ import annotations

from collections.abc import Callable, Mapping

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


#: How long a consumer's stream must have been silent before it reports its state [s]:
#: longer than a block's period (0.1 s), so a running stream never triggers it.
QUIET_STATUS_S = 0.3


class QuietStatus:
    """A consumer's status once more, ``after_s`` after the last message it took: the state
    at a stream's end is on ``/diagnostics`` a fraction of a second after it, not up to a
    second later with the next periodic status, and ``up`` (which stops the graph once the
    consumers say they hold everything) stops that much sooner. Once per silence: a stream
    that has stopped does not repeat it."""

    def __init__(self, node: Node, publish: Callable[[], None], after_s: float = QUIET_STATUS_S):
        self._publish = publish
        self._timer = node.create_timer(after_s, self._fire)
        self._timer.cancel()

    def heard(self) -> None:
        """A message came: the silence starts again from now."""
        self._timer.reset()

    def _fire(self) -> None:
        self._timer.cancel()
        self._publish()
