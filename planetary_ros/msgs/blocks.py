"""Signal and encoder blocks as numpy arrays, and their planetary_rig_msgs messages.

The simulator, the analyser and the importers work on arrays; the wire and the bag carry
``SignalBlock`` / ``EncoderBlock`` messages. This module is the one place that converts
between the two, whole arrays at a time (no per-element Python loops): messages are
rosbags message objects, which serialise numpy arrays to CDR directly and deserialise them
back as numpy views.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from planetary_ros.msgs.definitions import installed
from planetary_ros.msgs.errors import MessageError
from planetary_ros.msgs.topics import ENCODERS, SIGNALS

SIGNAL_BLOCK = SIGNALS.msgtype
ENCODER_BLOCK = ENCODERS.msgtype
ENCODER_EDGES = "planetary_rig_msgs/msg/EncoderEdges"

_NS = 1_000_000_000
#: The message types numbered by their publisher, ``sequence`` right after the header.
SEQUENCED = (SIGNAL_BLOCK, ENCODER_BLOCK)


def header_sequence(raw: bytes | memoryview) -> int:
    """The ``sequence`` of a SignalBlock or EncoderBlock read from its CDR bytes without
    decoding the block (a recorder checks every block for gaps).

    CDR (XCDR1): a 4-byte encapsulation header (byte 1 gives the byte order), then the
    body, aligned from its own start: the Header's stamp (int32 sec, uint32 nanosec), its
    frame_id (uint32 length with the NUL, the bytes), then uint64 sequence at the next
    multiple of 8.

    Raises:
        MessageError: the bytes are too short to hold a sequence.
    """
    order = "little" if len(raw) > 1 and raw[1] & 1 else "big"
    if len(raw) < 16:
        raise MessageError(f"block of {len(raw)} bytes: too short for a header and sequence")
    n = int.from_bytes(raw[12:16], order)
    pos = -(-(12 + n) // 8) * 8
    if len(raw) < 4 + pos + 8:
        raise MessageError(f"block of {len(raw)} bytes: too short for its sequence")
    return int.from_bytes(raw[4 + pos : 12 + pos], order)


def stamp_message(types: Any, stamp_ns: int) -> Any:
    """``builtin_interfaces/Time`` of integer nanoseconds."""
    return types["builtin_interfaces/msg/Time"](
        sec=int(stamp_ns // _NS), nanosec=int(stamp_ns % _NS)
    )


def stamp_to_ns(stamp: Any) -> int:
    """``builtin_interfaces/Time`` -> integer nanoseconds."""
    return int(stamp.sec) * _NS + int(stamp.nanosec)


@dataclass
class SignalBlockData:
    """A block of uniformly sampled channels.

    Attributes:
        stamp_ns: time of the first sample [ns since the epoch].
        sequence: per-publisher block counter.
        sample_rate_hz: sample rate of every channel [Hz].
        channel_names, units, quantities: one per channel.
        data: samples, shape (channels, samples), float32.
        frame_id: frame of directional channels ("housing" = fixed frame).
    """

    stamp_ns: int
    sequence: int
    sample_rate_hz: float
    channel_names: list[str]
    units: list[str]
    quantities: list[str]
    data: np.ndarray
    frame_id: str = "housing"

    def __post_init__(self) -> None:
        self.data = np.asarray(self.data, dtype=np.float32)
        n = len(self.channel_names)
        if self.data.ndim != 2 or self.data.shape[0] != n:
            raise MessageError.at(
                f"signal block {self.sequence}: data shape",
                self.data.shape,
                f"does not match {n} channels x samples",
            )
        if len(self.units) != n or len(self.quantities) != n:
            raise MessageError(
                f"signal block {self.sequence}: {n} channel names but {len(self.units)} units "
                f"and {len(self.quantities)} quantities"
            )
        if len(set(self.channel_names)) != n:
            raise MessageError.at(
                f"signal block {self.sequence}: channel names", self.channel_names, "repeat"
            )
        if not self.sample_rate_hz > 0:
            raise MessageError.at(
                f"signal block {self.sequence}: sample_rate_hz", self.sample_rate_hz, "must be > 0"
            )

    @property
    def samples_per_channel(self) -> int:
        return int(self.data.shape[1])

    @property
    def duration_ns(self) -> int:
        """Time covered by the block [ns]."""
        return round(self.samples_per_channel * _NS / self.sample_rate_hz)

    def to_message(self) -> Any:
        """The ``SignalBlock`` message (a rosbags object; data stays a numpy array)."""
        types = installed().typestore(SIGNAL_BLOCK).types
        return types[SIGNAL_BLOCK](
            header=types["std_msgs/msg/Header"](
                stamp=stamp_message(types, self.stamp_ns), frame_id=self.frame_id
            ),
            sequence=int(self.sequence),
            sample_rate_hz=float(self.sample_rate_hz),
            samples_per_channel=self.samples_per_channel,
            channel_names=list(self.channel_names),
            units=list(self.units),
            quantities=list(self.quantities),
            data=np.ascontiguousarray(self.data).reshape(-1),
        )

    def to_cdr(self) -> bytes:
        """Serialized CDR bytes, as rclpy publishes and rosbag2 records them."""
        store = installed().typestore(SIGNAL_BLOCK)
        return bytes(store.serialize_cdr(self.to_message(), SIGNAL_BLOCK))

    @classmethod
    def from_message(cls, msg: Any) -> SignalBlockData:
        """From a decoded ``SignalBlock`` (rosbags object, or rclpy message).

        Raises:
            MessageError: ``len(data)`` is not channels x ``samples_per_channel``.
        """
        n = len(msg.channel_names)
        spc = int(msg.samples_per_channel)
        data = np.asarray(msg.data, dtype=np.float32)
        if data.size != n * spc:
            raise MessageError(
                f"signal block {msg.sequence}: {data.size} samples in data, expected "
                f"{n} channels x {spc} samples = {n * spc}"
            )
        return cls(
            stamp_ns=stamp_to_ns(msg.header.stamp),
            sequence=int(msg.sequence),
            sample_rate_hz=float(msg.sample_rate_hz),
            channel_names=list(msg.channel_names),
            units=list(msg.units),
            quantities=list(msg.quantities),
            data=data.reshape(n, spc),
            frame_id=str(msg.header.frame_id),
        )

    @classmethod
    def from_cdr(cls, raw: bytes | memoryview) -> SignalBlockData:
        store = installed().typestore(SIGNAL_BLOCK)
        return cls.from_message(store.deserialize_cdr(bytes(raw), SIGNAL_BLOCK))


@dataclass
class EncoderEdgesData:
    """Edge timestamps of one shaft encoder.

    Attributes:
        shaft: shaft name ("input", "output").
        lines_per_revolution: encoder lines [-].
        edges_per_line: 1, 2 or 4 (quadrature) [-].
        direction: +1, -1, or 0 unknown.
        first_edge_index: cumulative index of the first edge [-].
        edge_ticks: counter value at each edge, uint64, strictly increasing.
    """

    shaft: str
    lines_per_revolution: int
    edges_per_line: int
    direction: int
    first_edge_index: int
    edge_ticks: np.ndarray = field(default_factory=lambda: np.zeros(0, np.uint64))

    def __post_init__(self) -> None:
        self.edge_ticks = np.ascontiguousarray(self.edge_ticks, dtype=np.uint64).reshape(-1)
        if self.edges_per_line not in (1, 2, 4):
            raise MessageError(
                f"encoder {self.shaft!r}: edges_per_line {self.edges_per_line} not 1, 2 or 4"
            )
        if self.lines_per_revolution <= 0:
            raise MessageError(
                f"encoder {self.shaft!r}: lines_per_revolution "
                f"{self.lines_per_revolution} must be > 0"
            )
        ticks = self.edge_ticks
        if ticks.size > 1 and bool(np.any(ticks[1:] <= ticks[:-1])):  # uint64: no diff
            raise MessageError(f"encoder {self.shaft!r}: edge_ticks are not strictly increasing")

    @property
    def edges_per_revolution(self) -> int:
        return self.lines_per_revolution * self.edges_per_line

    @property
    def ticks(self) -> np.ndarray:
        """The edges' counter values (what the streaming analyser reads)."""
        return self.edge_ticks

    @property
    def pitch_rad(self) -> float:
        """Shaft angle between consecutive edges [rad]."""
        return 2 * np.pi / (self.lines_per_revolution * self.edges_per_line)


@dataclass
class EncoderBlockData:
    """One block of encoder edges for all shafts.

    Attributes:
        stamp_ns: time of tick ``window_start_ticks`` [ns since the epoch].
        sequence: per-publisher block counter.
        counter_clock_hz: counter clock [Hz].
        counter_epoch_ns: time of tick 0 [ns since the epoch].
        window_start_ticks, window_end_ticks: the ticks the block covers, [start, end).
        shafts: one entry per encoder.
    """

    stamp_ns: int
    sequence: int
    counter_clock_hz: float
    counter_epoch_ns: int
    window_start_ticks: int
    window_end_ticks: int
    shafts: list[EncoderEdgesData]

    def __post_init__(self) -> None:
        if not self.counter_clock_hz > 0:
            raise MessageError(
                f"encoder block {self.sequence}: counter_clock_hz "
                f"{self.counter_clock_hz} must be > 0"
            )
        if self.window_end_ticks < self.window_start_ticks:
            raise MessageError(f"encoder block {self.sequence}: window ends before it starts")

    def to_message(self) -> Any:
        types = installed().typestore(ENCODER_BLOCK).types
        return types[ENCODER_BLOCK](
            header=types["std_msgs/msg/Header"](
                stamp=stamp_message(types, self.stamp_ns), frame_id=""
            ),
            sequence=int(self.sequence),
            counter_clock_hz=float(self.counter_clock_hz),
            counter_epoch=stamp_message(types, self.counter_epoch_ns),
            window_start_ticks=int(self.window_start_ticks),
            window_end_ticks=int(self.window_end_ticks),
            shafts=[
                types[ENCODER_EDGES](
                    shaft=s.shaft,
                    lines_per_revolution=int(s.lines_per_revolution),
                    edges_per_line=int(s.edges_per_line),
                    direction=int(s.direction),
                    first_edge_index=int(s.first_edge_index),
                    edge_ticks=s.edge_ticks,
                )
                for s in self.shafts
            ],
        )

    def to_cdr(self) -> bytes:
        store = installed().typestore(ENCODER_BLOCK)
        return bytes(store.serialize_cdr(self.to_message(), ENCODER_BLOCK))

    @classmethod
    def from_message(cls, msg: Any) -> EncoderBlockData:
        return cls(
            stamp_ns=stamp_to_ns(msg.header.stamp),
            sequence=int(msg.sequence),
            counter_clock_hz=float(msg.counter_clock_hz),
            counter_epoch_ns=stamp_to_ns(msg.counter_epoch),
            window_start_ticks=int(msg.window_start_ticks),
            window_end_ticks=int(msg.window_end_ticks),
            shafts=[
                EncoderEdgesData(
                    shaft=str(s.shaft),
                    lines_per_revolution=int(s.lines_per_revolution),
                    edges_per_line=int(s.edges_per_line),
                    direction=int(s.direction),
                    first_edge_index=int(s.first_edge_index),
                    edge_ticks=np.asarray(s.edge_ticks, dtype=np.uint64),
                )
                for s in msg.shafts
            ],
        )

    @classmethod
    def from_cdr(cls, raw: bytes | memoryview) -> EncoderBlockData:
        store = installed().typestore(ENCODER_BLOCK)
        return cls.from_message(store.deserialize_cdr(bytes(raw), ENCODER_BLOCK))


def validate(msgtype: str, msg: Any) -> None:
    """Check a block message's array lengths against its declared shape.

    Raises:
        MessageError: a SignalBlock whose data is not channels x samples long.
    """
    if msgtype == SIGNAL_BLOCK:
        SignalBlockData.from_message(msg)
    elif msgtype == ENCODER_BLOCK:
        EncoderBlockData.from_message(msg)
