"""The rig graph's topics: names and message types, written once for the nodes, the bags
they record, the bags ``simulate`` and ``import`` write, and the readers of all of them.

Names are those of the default namespace ``/rig``; a node in that namespace creates the
topic by its :attr:`Topic.relative` name, so a remapped namespace moves them together.
QoS belongs to the publisher, not to the topic (:mod:`.qos`).
"""

from __future__ import annotations

from dataclasses import dataclass

from planetary_ros.tuning_class import MEMBERS, Direction

NAMESPACE = "/rig"


@dataclass(frozen=True)
class Topic:
    """A topic of the rig graph."""

    name: str
    msgtype: str

    @property
    def relative(self) -> str:
        """The name inside the rig's namespace (the absolute name for global topics)."""
        return self.name.removeprefix(NAMESPACE + "/")


SIGNALS = Topic(f"{NAMESPACE}/signals", "planetary_rig_msgs/msg/SignalBlock")
ENCODERS = Topic(f"{NAMESPACE}/encoders", "planetary_rig_msgs/msg/EncoderBlock")
RIG_INFO = Topic(f"{NAMESPACE}/rig_info", "planetary_rig_msgs/msg/RigInfo")
TUNING_REPORT = Topic(f"{NAMESPACE}/tuning_report", "planetary_rig_msgs/msg/TuningReport")
SPECTRUM_TYPE = "planetary_rig_msgs/msg/Spectrum"


def spectrum_topic(member: str, direction: Direction | str) -> Topic:
    """One member's judged spectrum in one direction. Each has its own topic: a viewer that
    plots the latest message of a topic against an array of it (Foxglove's Plot) would
    otherwise show whichever spectrum came last."""
    return Topic(f"{NAMESPACE}/spectrum/{member}_{direction}", SPECTRUM_TYPE)


#: The spectra the analyser publishes: each judged member's translation and rotation.
SPECTRA = tuple(spectrum_topic(m, d) for m in MEMBERS for d in Direction)
DIAGNOSTICS = Topic("/diagnostics", "diagnostic_msgs/msg/DiagnosticArray")
CLOCK = Topic("/clock", "rosgraph_msgs/msg/Clock")

#: What the recorder records unless told otherwise: everything the rig graph publishes
#: but /clock.
RECORDED = (RIG_INFO, SIGNALS, ENCODERS, TUNING_REPORT, *SPECTRA, DIAGNOSTICS)
