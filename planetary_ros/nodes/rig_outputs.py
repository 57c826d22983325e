"""What a node that streams a real rig's data publishes, whatever the data come from (a
rig's ROS drivers, a DAQ device): the parameters every such source takes, and its outputs
in its namespace: ``signals``, ``encoders`` where the map names a tacho (its pulses as the
shaft's edges: :class:`planetary_ros.runs.tacho_blocks.TachoEdges`), ``rig_info`` (latched,
from the config) and ``/diagnostics``, held until the source's own subscribers matched;
and when such a source gives up what it reads from once it has gone (:class:`Absence`)."""

from __future__ import annotations

import enum
import time
from dataclasses import dataclass

from diagnostic_msgs.msg import DiagnosticArray
from planetary_rig_msgs.msg import EncoderBlock, RigInfo, SignalBlock
from rclpy.node import Node

from planetary_ros.gears.config import GearConfig
from planetary_ros.msgs.blocks import SignalBlockData
from planetary_ros.msgs.definitions import installed
from planetary_ros.msgs.qos import HISTORY_S, block_stream
from planetary_ros.msgs.riginfo import RIG_INFO_TYPE, rig_info_message
from planetary_ros.msgs.topics import DIAGNOSTICS, ENCODERS, RIG_INFO, SIGNALS
from planetary_ros.nodes.gate import GATE, gate_of, stop_when_acked
from planetary_ros.nodes.parameters import Param
from planetary_ros.nodes.process import Stop
from planetary_ros.nodes.qos import LATCHED, RELIABLE, to_rclpy
from planetary_ros.runs.import_map import TachoMap
from planetary_ros.runs.tacho_blocks import TachoEdges

CONFIG = Param("config", "rig", "the real rig's gear set: bundled name or YAML path")
#: The stream's own parameters, in the order the nodes declare them.
STREAM = (
    Param("duration_s", 0.0, "stop after this many seconds of data [s] (0: until stopped)", 0.0),
    Param("block_duration_s", 0.1, "samples a signal block holds [s]", above=0.0, at_most=1.0),
    Param("harmonics", 0, "analysed harmonics the rig info covers (0: every one in band)", 0),
    *GATE,
)
HISTORY = Param(
    "history_s",
    HISTORY_S,
    "blocks kept for readers that have not acknowledged them [s]",
    above=0.0,
    at_most=600.0,
)


class RigOutputs:
    """The publishers of one source node, the rig info sent, and the blocks it has sent.

    Args:
        node: the source node.
        cfg: the real rig's gear set.
        params: the node's declared parameters (:data:`STREAM`, :data:`HISTORY`).
        rate_hz: the stream's sample rate [Hz].
        block: samples a signal block.
        names: the stream's channel names, in its blocks' row order.
        tachos: the map's tachos (a channel of the stream each).
    """

    def __init__(
        self,
        node: Node,
        cfg: GearConfig,
        params: dict,
        rate_hz: float,
        block: int,
        names: list[str],
        tachos: tuple[TachoMap, ...],
    ) -> None:
        self.block_s = block / rate_hz
        self.duration_s = params["duration_s"]
        history = to_rclpy(block_stream(params["history_s"], self.block_s))
        self.signals = node.create_publisher(SignalBlock, SIGNALS.relative, history)
        self.tachos = TachoEdges(tachos, names, rate_hz, block)
        self.encoders = (
            node.create_publisher(EncoderBlock, ENCODERS.relative, history) if self.tachos else None
        )
        self._info = node.create_publisher(RigInfo, RIG_INFO.relative, LATCHED)
        self.diag = node.create_publisher(DiagnosticArray, DIAGNOSTICS.name, RELIABLE)
        self.gate = gate_of(node, [self.signals], params)
        store = installed().typestore(RIG_INFO_TYPE)
        info = rig_info_message(cfg, time.time_ns(), params["harmonics"], rate_hz)
        self._info.publish(bytes(store.serialize_cdr(info, RIG_INFO_TYPE)))
        #: Blocks sent, and the newest one's sequence number (-1: none).
        self.published = 0
        self.last_sequence = -1

    def send(self, b: SignalBlockData, origin_ns: int) -> bool:
        """Publish a block (and the tachos' edges it completes); whether the run has its
        ``duration_s`` of data with it. ``origin_ns``: the stream's first sample."""
        self.signals.publish(b.to_cdr())
        if self.encoders is not None:
            self.encoders.publish(self.tachos.edges_of(b, origin_ns).to_cdr())
        self.published += 1
        self.last_sequence = b.sequence
        return self.duration_s > 0 and (b.sequence + 1) * self.block_s >= self.duration_s - 1e-9

    def stop_when_acked(self, stop: Stop) -> None:
        """Stop once the audience has acknowledged every block sent and, where it may be
        on another host, the status saying the stream is whole (what it stops on)."""
        stop_when_acked([p for p in (self.signals, self.encoders) if p], stop, status=self.diag)


class Away(enum.Enum):
    """What changed in what a source reads from (:meth:`Absence.update`)."""

    NOTHING = enum.auto()
    GONE = enum.auto()  #: it has just gone
    BACK = enum.auto()  #: it is back
    GIVEN_UP = enum.auto()  #: gone longer than the source waits: the run ends short


@dataclass
class Absence:
    """How long what a real rig's source reads from (a DAQ device, the drivers' topics) has
    been away, and when the source gives it up: after ``wait_s``, once. The time is given,
    so it is tested without a clock; each source says the changes in its own words."""

    wait_s: float
    since_s: float | None = None
    given_up: bool = False

    def update(self, now_s: float, there: bool) -> tuple[Away, float]:
        """What changed, and how long it has been (or was) away [s]."""
        if self.given_up:
            return Away.NOTHING, 0.0
        if there:
            if self.since_s is None:
                return Away.NOTHING, 0.0
            away_s, self.since_s = now_s - self.since_s, None
            return Away.BACK, away_s
        if self.since_s is None:
            self.since_s = now_s
            return Away.GONE, 0.0
        away_s = now_s - self.since_s
        if away_s > self.wait_s:
            self.given_up = True
            return Away.GIVEN_UP, away_s
        return Away.NOTHING, away_s
