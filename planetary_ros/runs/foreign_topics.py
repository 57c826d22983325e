"""Channels from other people's topics: a bag of a real rig carries sensor_msgs/Imu per
sample, std_msgs/Float64MultiArray blocks, or any message with numeric fields. The import
map's ``topics`` section (docs/import.md) says which topic and field is which channel;
this module reads them into :class:`planetary_ros.runs.daq_files.Samples`, so
``planetary-rig import BAG`` writes our bag layout from them.

Two shapes of topic:

- per sample (``fields``): one message per sample, its time the message's
  ``header.stamp`` (or its log time without a header), each mapped field (a dotted path,
  e.g. ``linear_acceleration.x``) one channel;
- blocks (``rows``): each message holds a block of samples of several channels, a numeric
  array field (``data`` by default) laid out channels x samples (``layout.dim`` of a
  MultiArray when it says so, else as many rows as the map lists); the block's first
  sample at its header stamp or log time, spaced by the map's ``sample_rate_hz``.

Topics of one file are taken as sampled by one DAQ clock: they start together at the
latest first sample (earlier topics drop what precedes it) and are cut to the shortest.
A per-sample topic with a lost message is refused (its stamps leave the uniform grid).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from planetary_ros.bag.reader import BagReader
from planetary_ros.runs.errors import RunError

_NS = 1_000_000_000


@dataclass(frozen=True)
class FieldChannel:
    """One channel of a topic: a field path (per-sample topics) or a row (blocks)."""

    name: str
    unit: str
    quantity: str
    scale: float = 1.0
    field: str = ""
    row: int = -1


@dataclass(frozen=True)
class TopicMap:
    """One foreign topic and the channels it holds."""

    topic: str
    channels: tuple[FieldChannel, ...]
    array_field: str = "data"
    sample_rate_hz: float | None = None
    rows_total: int | None = None  # channels a block holds, where its layout does not say

    @property
    def blocks(self) -> bool:
        return any(c.row >= 0 for c in self.channels)


def field_value(msg: Any, path: str) -> Any:
    """The field at a dotted path (``linear_acceleration.x``)."""
    for part in path.split("."):
        msg = getattr(msg, part)
    return msg


def has_stamp(msg: Any) -> bool:
    """Whether a message carries its own time (``header.stamp``)."""
    return getattr(getattr(msg, "header", None), "stamp", None) is not None


def stamp_ns_of(msg: Any, log_time_ns: int) -> int:
    """A message's time [ns]: its ``header.stamp``, else ``log_time_ns``."""
    if not has_stamp(msg):
        return log_time_ns
    stamp = msg.header.stamp
    return int(stamp.sec) * _NS + int(stamp.nanosec)


def block_rows(msg: Any, t: TopicMap, map_path: str) -> np.ndarray:
    """A block message's samples, channels x samples (its ``layout.dim``, else
    ``rows_total`` rows)."""
    data = np.asarray(field_value(msg, t.array_field), dtype=np.float64).reshape(-1)
    dims = getattr(getattr(msg, "layout", None), "dim", None)
    if dims is not None and len(dims) >= 2 and int(dims[0].size) * int(dims[1].size) == data.size:
        if t.rows_total is not None and int(dims[0].size) != t.rows_total:
            # A layout of samples x channels read as channels x samples would be noise.
            raise RunError(
                f"{map_path}: topics {t.topic}: rows_total {t.rows_total}, but its layout.dim "
                f"says {int(dims[0].size)} x {int(dims[1].size)} (channels x samples)"
            )
        return data.reshape(int(dims[0].size), int(dims[1].size))
    if t.rows_total is None:
        raise RunError(
            f"{map_path}: topics {t.topic}: no layout.dim in its messages: give rows_total "
            "(the channels a block holds)"
        )
    n_rows = t.rows_total
    if data.size % n_rows:
        raise RunError(
            f"{map_path}: topics {t.topic}: {data.size} values do not split into {n_rows} rows"
        )
    return data.reshape(n_rows, -1)


@dataclass
class TopicChannels:
    """Channels read from foreign topics, on one clock.

    Attributes:
        rate_hz: sample rate [Hz].
        start_ns: time of sample 0 [ns since the epoch].
        data: samples, shape (channels, samples), scaled to SI.
    """

    rate_hz: float
    start_ns: int
    data: np.ndarray


@dataclass
class _TopicRows:
    """One topic's channels: its rate, its first sample's time, one row per channel."""

    rate_hz: float
    first_ns: int
    rows: list[np.ndarray]


def read_topics(bag_path: Path, topics: tuple[TopicMap, ...], map_path: str) -> TopicChannels:
    """The mapped channels of a bag's foreign topics, started together and cut to the
    shortest.

    Raises:
        RunError: a topic missing from the bag, a field it lacks, or rates that differ.
    """
    reader = BagReader(bag_path)
    per_topic = [_read_topic(reader, i, t, map_path) for i, t in enumerate(topics)]
    rates = [t.rate_hz for t in per_topic]
    if max(rates) - min(rates) > 1e-3 * max(rates):
        listed = ", ".join(f"{r:.6g}" for r in rates)
        raise RunError(f"{map_path}: topics sample at different rates ({listed} Hz)")
    # A common start: the latest first sample; earlier topics drop what precedes it.
    rate = float(np.mean(rates))
    start = max(t.first_ns for t in per_topic)
    cut = []
    for t in per_topic:
        skip = round((start - t.first_ns) / _NS * rate)
        cut += [row[skip:] for row in t.rows]
    n = min(row.size for row in cut)
    return TopicChannels(rate, start, np.stack([row[:n] for row in cut]))


def _read_topic(reader: BagReader, i: int, t: TopicMap, map_path: str) -> _TopicRows:
    """The channels of ``topics[i]``: blocks of rows, or one value a message."""
    if t.topic not in reader.topics:
        raise RunError.at(f"{map_path}: topics[{i}].topic", t.topic, f"not in {reader.path}")
    stamps: list[int] = []
    columns: list[list[float]] = [[] for _ in t.channels]
    blocks: list[np.ndarray] = []
    stamped = True
    for raw in reader.messages([t.topic]):
        msg = reader.decode(raw)
        if not stamps:
            stamped = has_stamp(msg)
        stamps.append(stamp_ns_of(msg, raw.log_time_ns))
        if t.blocks:
            blocks.append(block_rows(msg, t, map_path))
            continue
        for k, c in enumerate(t.channels):
            try:
                columns[k].append(float(field_value(msg, c.field)))
            except AttributeError as exc:
                msgtype = reader.topics[t.topic].msgtype
                raise RunError(
                    f"{map_path}: topics[{i}] field {c.field!r}: not in {msgtype}"
                ) from exc
    if len(stamps) < 2:
        raise RunError.at(f"{map_path}: topics[{i}].topic", t.topic, "fewer than 2 messages")
    if t.blocks:
        out = _block_rows(i, t, map_path, stamps[0], blocks)
        n_first = blocks[0].shape[1]
    else:
        rate = _per_sample_rate(i, t, map_path, stamps)
        rows = [np.asarray(col) * c.scale for col, c in zip(columns, t.channels, strict=True)]
        out, n_first = _TopicRows(rate, stamps[0], rows), 1
    if not stamped:
        # A message without a header was logged when it was sent, once its samples were
        # taken: its first sample lies its length earlier (as monitor times it live).
        out.first_ns -= round(n_first / out.rate_hz * _NS)
    return out


def _block_rows(
    i: int, t: TopicMap, map_path: str, first_ns: int, blocks: list[np.ndarray]
) -> _TopicRows:
    if t.sample_rate_hz is None:
        raise RunError(f"{map_path}: topics[{i}].sample_rate_hz: blocks need it")
    data = np.concatenate(blocks, axis=1)
    rows = []
    for c in t.channels:
        if c.row >= data.shape[0]:
            raise RunError.at(
                f"{map_path}: topics[{i}] row", c.row, f"the blocks have {data.shape[0]} rows"
            )
        rows.append(data[c.row] * c.scale)
    return _TopicRows(t.sample_rate_hz, first_ns, rows)


def _per_sample_rate(i: int, t: TopicMap, map_path: str, stamps: list[int]) -> float:
    """The rate of a topic of one message a sample: the map's, else its stamps' mean; every
    stamp must lie within half a step of the uniform grid (a lost message is a gap, not a
    sample to splice over)."""
    span_s = (stamps[-1] - stamps[0]) / _NS
    rate = (len(stamps) - 1) / span_s if span_s > 0 else math.nan
    if t.sample_rate_hz is not None:
        rate = t.sample_rate_hz
    if not math.isfinite(rate):
        raise RunError(f"{map_path}: topics[{i}]: stamps do not advance")
    k = (np.asarray(stamps) - stamps[0]) / _NS * rate
    worst = int(np.argmax(np.abs(k - np.arange(k.size))))
    if abs(k[worst] - worst) > 0.5:
        raise RunError(
            f"{map_path}: topics[{i}] {t.topic}: message {worst} is "
            f"{k[worst] - worst:+.1f} samples off a uniform {rate:.6g} Hz (lost messages?)"
        )
    return rate
