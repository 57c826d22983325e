"""What a recording lost: the gaps in each numbered topic's sequence, as the recorder saw them
arrive, and the bag record that keeps them.

Signal and encoder blocks are numbered by their publisher (``sequence``, 0, 1, 2, ...), so a
recorder can tell a block it never received from one never sent: a jump forward is a gap, a
return to 0 a publisher restart. :class:`SequenceTracker` follows one topic;
:func:`lost_record` and :func:`read_lost` write and read the MCAP metadata record
:data:`LOST_RECORD` (one key per topic, a JSON value), so that ``info`` and ``up`` can say
what a bag is missing without reading it through. The same summary goes into
``metadata.yaml``'s ``custom_data`` for ROS 2 tools.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field

#: The MCAP metadata record of the messages a recording lost (written when a bag closes).
LOST_RECORD = "planetary_rig_lost_messages"


@dataclass
class TopicLoss:
    """One topic's losses: sequence numbers missing, in ranges [first, last].

    Attributes:
        topic: the topic.
        received: messages recorded.
        gaps: each missing range of sequence numbers, inclusive.
        restarts: times the publisher started over (sequence back to 0 or below the last).
    """

    topic: str
    received: int = 0
    gaps: list[tuple[int, int]] = field(default_factory=list)
    restarts: int = 0

    @property
    def lost(self) -> int:
        """Messages missing [-]."""
        return sum(last - first + 1 for first, last in self.gaps)

    def describe(self) -> str:
        """One line: how many were lost, and where."""
        shown = ", ".join(f"{a}-{b}" if b > a else f"{a}" for a, b in self.gaps[:5])
        more = f" and {len(self.gaps) - 5} more" if len(self.gaps) > 5 else ""
        plural = "s" if len(self.gaps) != 1 else ""
        return (
            f"{self.topic}: {self.lost} of {self.received + self.lost} lost in "
            f"{len(self.gaps)} gap{plural} (sequence {shown}{more})"
        )

    def to_dict(self) -> dict[str, object]:
        return {
            "topic": self.topic,
            "received": self.received,
            "lost": self.lost,
            "gaps": [list(g) for g in self.gaps],
            "restarts": self.restarts,
        }


class SequenceTracker:
    """Follows one topic's sequence numbers as they arrive."""

    def __init__(self, topic: str) -> None:
        self.loss = TopicLoss(topic)
        self._last: int | None = None

    @property
    def last(self) -> int | None:
        """The newest sequence number received (None: nothing yet)."""
        return self._last

    def tail(self, published_last: int) -> tuple[int, int] | None:
        """What never came after the newest received, where its publisher says it sent up
        to ``published_last``: a gap, counted (a loss at the tail shows no later message to
        reveal it)."""
        last = -1 if self._last is None else self._last
        if published_last <= last:
            return None
        gap = (last + 1, published_last)
        self.loss.gaps.append(gap)
        self._last = published_last
        return gap

    def add(self, sequence: int) -> tuple[int, int] | None:
        """Count a received message; the gap it closes (first, last missing), if any."""
        self.loss.received += 1
        last, self._last = self._last, sequence
        if last is None:
            return None
        if sequence <= last:  # started over (or a duplicate): a new run of numbers
            self.loss.restarts += 1
            return None
        if sequence > last + 1:
            gap = (last + 1, sequence - 1)
            self.loss.gaps.append(gap)
            return gap
        return None


def lost_record(losses: list[TopicLoss]) -> dict[str, str]:
    """The metadata record of ``losses``: topic -> JSON of its losses."""
    return {loss.topic: json.dumps(loss.to_dict()) for loss in losses}


def read_lost(record: dict[str, str]) -> list[TopicLoss]:
    """The losses a :data:`LOST_RECORD` holds (entries that do not parse are left out: the
    record is a note, never a reason to refuse a bag)."""
    out = []
    for topic, text in record.items():
        try:
            d = json.loads(text)
            gaps = [(int(a), int(b)) for a, b in d.get("gaps", [])]
            out.append(TopicLoss(topic, int(d.get("received", 0)), gaps, int(d.get("restarts", 0))))
        except (ValueError, TypeError, AttributeError):
            continue
    return out
