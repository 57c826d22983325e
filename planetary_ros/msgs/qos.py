"""QoS profiles as rosbag2 (Jazzy, bag version 9) records them.

A bag remembers the QoS its publishers offered, so a player can offer the same again:
transient_local rig info must stay latched on replay, sensor blocks best effort. rosbag2
version 9 writes each profile with names (``keep_last``, ``reliable``) and durations as
``{sec, nsec}``, with RMW's "infinite" as ``sec 9223372036, nsec 854775807``; the MCAP
channel metadata holds the same list as a YAML string, ``metadata.yaml`` holds it inline.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, replace
from typing import Any

import yaml

from planetary_ros.msgs.errors import MessageError

INFINITE_SEC = 9223372036
INFINITE_NSEC = 854775807

_HISTORY = ("system_default", "keep_last", "keep_all", "unknown")
_RELIABILITY = ("system_default", "reliable", "best_effort", "unknown", "best_available")
_DURABILITY = ("system_default", "transient_local", "volatile", "unknown", "best_available")
_LIVELINESS = ("system_default", "automatic", "manual_by_topic", "unknown", "best_available")


@dataclass(frozen=True)
class Duration:
    """A QoS duration [s, ns]; the default is RMW's infinite."""

    sec: int = INFINITE_SEC
    nsec: int = INFINITE_NSEC


@dataclass(frozen=True)
class QosProfile:
    """One offered QoS profile, with the names rosbag2 writes."""

    history: str = "keep_last"
    depth: int = 10
    reliability: str = "reliable"
    durability: str = "volatile"
    deadline: Duration = Duration()
    lifespan: Duration = Duration()
    liveliness: str = "automatic"
    liveliness_lease_duration: Duration = Duration()
    avoid_ros_namespace_conventions: bool = False

    def __post_init__(self) -> None:
        for key, allowed in (
            ("history", _HISTORY),
            ("reliability", _RELIABILITY),
            ("durability", _DURABILITY),
            ("liveliness", _LIVELINESS),
        ):
            if getattr(self, key) not in allowed:
                raise MessageError.at(
                    f"QoS {key}", getattr(self, key), f"expected one of {allowed}"
                )
        if self.depth < 0:
            raise MessageError.at("QoS depth", self.depth, "must be >= 0")

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> QosProfile:
        """Parse one profile as written by rosbag2 (v9 names, or v8 integer enums)."""
        kwargs: dict[str, Any] = {}
        for key, names in (
            ("history", _HISTORY),
            ("reliability", _RELIABILITY),
            ("durability", _DURABILITY),
            ("liveliness", _LIVELINESS),
        ):
            if key in data:
                value = data[key]
                kwargs[key] = names[value] if isinstance(value, int) else str(value)
        for key in ("deadline", "lifespan", "liveliness_lease_duration"):
            if isinstance(data.get(key), dict):
                d = data[key]
                kwargs[key] = Duration(int(d.get("sec", 0)), int(d.get("nsec", 0)))
        if "depth" in data:
            kwargs["depth"] = int(data["depth"])
        if "avoid_ros_namespace_conventions" in data:
            kwargs["avoid_ros_namespace_conventions"] = bool(
                data["avoid_ros_namespace_conventions"]
            )
        return cls(**kwargs)


#: Signal and encoder blocks: a late block is worthless, a stalled publisher worse.
SENSOR_DATA = QosProfile(depth=5, reliability="best_effort")
#: Reports, spectra, diagnostics: the rclpy default.
RELIABLE = QosProfile()
#: Rig info: latched for late joiners.
LATCHED = QosProfile(depth=1, durability="transient_local")
#: A reader that must not lose a block (the analyser, the recorder): reliable, with a queue
#: deeper than any publisher's history, since after a stall (a cut link, a stopped
#: process) that whole history arrives at once, faster than the callbacks take it. At 100
#: the analyser lost 98 of the 200 blocks a 10 s cut had held back, which the recorder,
#: at 2000, kept.
RECORDER = replace(RELIABLE, depth=2000)
#: The live stream's block length [s] (it divides the analyser's hop, so every window ends
#: with a block) and how long the simulator keeps its blocks for a reader that has not
#: acknowledged them [s]: the ``rig_simulator`` node's defaults.
BLOCK_S = 0.05
HISTORY_S = 20.0


def block_stream(history_s: float = HISTORY_S, block_s: float = BLOCK_S) -> QosProfile:
    """What the simulator offers its signal and encoder blocks with: reliable, keeping every
    block of the last ``history_s`` (400 at the defaults), so a stalled reader loses
    nothing that young; what a bag of the stream records as offered."""
    return replace(RELIABLE, depth=math.ceil(history_s / block_s))


#: The live stream's blocks as the simulator offers them by default.
BLOCKS = block_stream()


def dump_profiles(profiles: list[QosProfile]) -> str:
    """The YAML string of ``offered_qos_profiles`` in MCAP channel metadata."""
    return yaml.safe_dump([p.to_dict() for p in profiles], sort_keys=False).rstrip("\n")


def load_profiles(text: str | list | None) -> list[QosProfile]:
    """Parse ``offered_qos_profiles`` (a YAML string or an already parsed list).

    Raises:
        MessageError: the text is not a list of profiles.
    """
    if text in (None, ""):
        return []
    try:
        data = yaml.safe_load(text) if isinstance(text, str) else text
    except yaml.YAMLError as exc:
        raise MessageError(
            f"offered_qos_profiles: not valid YAML ({exc.__class__.__name__})"
        ) from exc
    if not isinstance(data, list):
        raise MessageError.at("offered_qos_profiles", text, "expected a list of profiles")
    return [QosProfile.from_dict(d) for d in data if isinstance(d, dict)]
