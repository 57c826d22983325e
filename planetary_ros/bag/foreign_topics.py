"""Channels from other people's topics: a bag of a real rig carries sensor_msgs/Imu per
sample, std_msgs/Float64MultiArray blocks, or any message with numeric fields. The import
map's ``topics`` section (docs/import.md) says which topic and field is which channel;
this module reads them into :class:`planetary_ros.bag.daq_import.Samples`, so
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

from planetary_ros.bag.errors import BagError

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


def _value(msg: Any, path: str) -> Any:
    for part in path.split("."):
        msg = getattr(msg, part)
    return msg


def _stamp_ns(msg: Any, log_time_ns: int) -> int:
    header = getattr(msg, "header", None)
    stamp = getattr(header, "stamp", None)
    if stamp is None:
        return log_time_ns
    return int(stamp.sec) * _NS + int(stamp.nanosec)


def _rows(msg: Any, t: TopicMap, map_path: str) -> np.ndarray:
    data = np.asarray(_value(msg, t.array_field), dtype=np.float64).reshape(-1)
    dims = getattr(getattr(msg, "layout", None), "dim", None)
    if dims is not None and len(dims) >= 2 and int(dims[0].size) * int(dims[1].size) == data.size:
        return data.reshape(int(dims[0].size), int(dims[1].size))
    if t.rows_total is None:
        raise BagError(
            f"{map_path}: topics {t.topic}: no layout.dim in its messages: give rows_total "
            "(the channels a block holds)"
        )
    n_rows = t.rows_total
    if data.size % n_rows:
        raise BagError(
            f"{map_path}: topics {t.topic}: {data.size} values do not split into {n_rows} rows"
        )
    return data.reshape(n_rows, -1)


def read_topics(bag_path: Path, topics: tuple[TopicMap, ...], map_path: str):
    """Channels (SI, scaled), rate [Hz] and time of sample 0 [ns] from a bag's foreign topics.

    Raises:
        BagError: a topic missing from the bag, a field it lacks, or rates that differ.
    """
    from planetary_ros.bag.reader import BagReader

    reader = BagReader(bag_path)
    per_topic: list[tuple[float, int, list[np.ndarray]]] = []
    for i, t in enumerate(topics):
        if t.topic not in reader.topics:
            raise BagError(f"{map_path}: topics[{i}].topic = {t.topic!r}: not in {bag_path}")
        stamps: list[int] = []
        columns: list[list[float]] = [[] for _ in t.channels]
        blocks: list[np.ndarray] = []
        for raw in reader.messages([t.topic]):
            msg = reader.decode(raw)
            stamps.append(_stamp_ns(msg, raw.log_time_ns))
            if t.blocks:
                blocks.append(_rows(msg, t, map_path))
                continue
            for k, c in enumerate(t.channels):
                try:
                    columns[k].append(float(_value(msg, c.field)))
                except AttributeError as exc:
                    msgtype = reader.topics[t.topic].msgtype
                    raise BagError(
                        f"{map_path}: topics[{i}] field {c.field!r}: not in {msgtype}"
                    ) from exc
        if len(stamps) < 2:
            raise BagError(f"{map_path}: topics[{i}].topic = {t.topic!r}: fewer than 2 messages")
        if t.blocks:
            if t.sample_rate_hz is None:
                raise BagError(f"{map_path}: topics[{i}].sample_rate_hz: blocks need it")
            rate = t.sample_rate_hz
            data = np.concatenate(blocks, axis=1)
            rows = []
            for c in t.channels:
                if c.row >= data.shape[0]:
                    raise BagError(
                        f"{map_path}: topics[{i}] row {c.row}: blocks have {data.shape[0]}"
                    )
                rows.append(data[c.row] * c.scale)
        else:
            span_s = (stamps[-1] - stamps[0]) / _NS
            rate = (len(stamps) - 1) / span_s if span_s > 0 else math.nan
            if t.sample_rate_hz is not None:
                rate = t.sample_rate_hz
            if not math.isfinite(rate):
                raise BagError(f"{map_path}: topics[{i}]: stamps do not advance")
            # One message a sample: every stamp within half a step of the uniform grid (a
            # lost message is a gap, not a sample to splice over).
            k = (np.asarray(stamps) - stamps[0]) / _NS * rate
            worst = int(np.argmax(np.abs(k - np.arange(k.size))))
            if abs(k[worst] - worst) > 0.5:
                raise BagError(
                    f"{map_path}: topics[{i}] {t.topic}: message {worst} is "
                    f"{k[worst] - worst:+.1f} samples off a uniform {rate:.6g} Hz (lost messages?)"
                )
            rows = [np.asarray(col) * c.scale for col, c in zip(columns, t.channels, strict=True)]
        per_topic.append((rate, stamps[0], rows))
    rates = [r for r, _, _ in per_topic]
    if max(rates) - min(rates) > 1e-3 * max(rates):
        listed = ", ".join(f"{r:.6g}" for r in rates)
        raise BagError(f"{map_path}: topics sample at different rates ({listed} Hz)")
    # A common start: the latest first sample; earlier topics drop what precedes it.
    rate = float(np.mean(rates))
    start = max(s for _, s, _ in per_topic)
    cut = []
    for _, first, rows in per_topic:
        skip = round((start - first) / _NS * rate)
        cut += [row[skip:] for row in rows]
    n = min(row.size for row in cut)
    return rate, start, np.stack([row[:n] for row in cut])
