"""The import map: which column, WAV channel, array or topic field of a measured file is
which rig channel, with its unit, quantity and scale to SI, which arrays hold encoder
edge times, and which channels are a tacho's pulses (docs/import.md;
``config/maps/example_daq.yaml``). Every rule refuses a bad entry with the file, the key and
the value.
"""

from __future__ import annotations

import datetime as dt
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from planetary_ros.dsp.tacho import TachoSettings
from planetary_ros.errors import InputError, not_text
from planetary_ros.runs.errors import RunError
from planetary_ros.runs.foreign_topics import FieldChannel, TopicMap
from planetary_ros.yaml_files import load_yaml

_NS = 1_000_000_000
QUANTITIES = ("acceleration", "torque", "displacement", "angle", "velocity", "other")
_KEYS = (
    "channels",
    "device",
    "encoders",
    "sample_rate_hz",
    "start_time",
    "tachos",
    "time_column",
    "topics",
)
_TACHO_KEYS = (
    "source",
    "shaft",
    "pulses_per_revolution",
    "threshold",
    "hysteresis",
    "edge",
    "counter_clock_hz",
)
_ENCODER_NUMBERS = (
    ("lines_per_revolution", int),
    ("edges_per_line", int),
    ("counter_clock_hz", float),
)


@dataclass(frozen=True)
class ChannelMap:
    """One rig channel: where it comes from and what it is."""

    source: str | int
    name: str
    unit: str
    quantity: str
    scale: float = 1.0


@dataclass(frozen=True)
class EncoderMap:
    """One shaft encoder: an array (NPZ) or column (CSV file of its own) of edge times."""

    source: str
    shaft: str
    lines_per_revolution: int = 1024
    edges_per_line: int = 4
    counter_clock_hz: float = 80e6


@dataclass(frozen=True)
class TachoMap:
    """One shaft's tacho: a column, WAV channel or array of the file holding its pulses
    (:mod:`planetary_ros.dsp.tacho`), in the file's own values (a WAV's integer PCM as a
    fraction of full scale); of topics, one of their channels by name, in its unit."""

    source: str | int
    shaft: str
    settings: TachoSettings = field(default_factory=TachoSettings)
    counter_clock_hz: float = 80e6

    def as_encoder(self) -> EncoderMap:
        """The encoder its pulse edges make: one line a pulse, one edge a line."""
        return EncoderMap(
            str(self.source),
            self.shaft,
            self.settings.pulses_per_revolution,
            1,
            self.counter_clock_hz,
        )


@dataclass(frozen=True)
class ImportMap:
    """A mapping file."""

    channels: tuple[ChannelMap, ...]
    encoders: tuple[EncoderMap, ...] = ()
    sample_rate_hz: float | None = None
    time_column: str | None = None
    start_time_ns: int = 0
    path: str = "<map>"
    topics: tuple[TopicMap, ...] = ()
    tachos: tuple[TachoMap, ...] = ()
    #: The ``device`` section's channels (``source``: a DAQ device's channel); they are
    #: ``channels`` too.
    device: tuple[ChannelMap, ...] = ()

    @property
    def counters(self) -> tuple[EncoderMap, ...]:
        """Every shaft's edges as encoders: the encoders' own and the tachos' pulses."""
        return self.encoders + tuple(t.as_encoder() for t in self.tachos)


def map_error(path: str, key: str, value: Any, why: str) -> RunError:
    """The error of one map entry: ``file: key: value: why``."""
    return RunError.at(f"{path}: {key}", value, why)


def _positive(value: Any) -> bool:
    return isinstance(value, (int, float)) and math.isfinite(value) and value > 0


def _quantity(p: str, key: str, entry: dict) -> str:
    quantity = entry.get("quantity", "other")
    if quantity not in QUANTITIES:
        raise map_error(p, f"{key}.quantity", quantity, f"expected one of {', '.join(QUANTITIES)}")
    return quantity


def load_map(path: str | Path) -> ImportMap:
    """Read and check a mapping file.

    Raises:
        RunError: naming the file, the key and the value.
    """
    p = str(path)
    try:
        raw = load_yaml(Path(path).read_text(encoding="utf-8"), p)
    except UnicodeDecodeError as exc:
        raise RunError(not_text(p, exc)) from exc
    except OSError as exc:
        raise RunError(f"{p}: cannot read the map ({exc.strerror})") from exc
    except InputError as exc:
        raise RunError(str(exc)) from exc
    if not isinstance(raw, dict):
        raise map_error(p, "(top level)", raw, "expected a mapping")
    for key in raw:
        if key not in _KEYS:
            raise map_error(p, key, raw[key], f"unknown key (expected {', '.join(_KEYS)})")
    rate = raw.get("sample_rate_hz")
    if rate is not None and not _positive(rate):
        raise map_error(p, "sample_rate_hz", rate, "must be a positive number [Hz]")
    topics = _topics(p, raw.get("topics"))
    channels = [
        ChannelMap(
            f"{t.topic}:{c.field}" if c.field else f"{t.topic}:row{c.row}",
            c.name,
            c.unit,
            c.quantity,
            c.scale,
        )
        for t in topics
        for c in t.channels
    ]
    device = _device(p, raw.get("device"))
    if device and topics:
        raise map_error(p, "device", "...", "a map reads a device or topics, not both")
    for key in ("encoders", "sample_rate_hz", "time_column", "start_time"):
        if device and key in raw:  # the device's clock gives rate and times
            raise map_error(p, key, raw[key], "a device map has none (the device's clock)")
    channels += device
    streamed = bool(topics or device)
    channels += _file_channels(p, raw.get("channels", [] if streamed else None), streamed)
    names = [c.name for c in channels]
    if len(set(names)) != len(names):
        raise map_error(p, "channels[].name", names, "names repeat")
    time_column = raw.get("time_column")
    encoders = _encoders(p, raw.get("encoders"))
    tachos = _tachos(p, raw.get("tachos"))
    shafts = [e.shaft for e in encoders] + [t.shaft for t in tachos]
    if len(set(shafts)) != len(shafts):
        raise map_error(p, "encoders[].shaft, tachos[].shaft", shafts, "a shaft has one")
    if streamed:  # a tacho of topics or of a device is one of their channels, by name
        for i, t in enumerate(tachos):
            if t.source not in names:
                raise map_error(
                    p,
                    f"tachos[{i}].source",
                    t.source,
                    f"not a channel of the {'topics' if topics else 'device'} (its name)",
                )
    return ImportMap(
        tuple(channels),
        encoders,
        float(rate) if rate is not None else None,
        str(time_column) if time_column is not None else None,
        _start_time_ns(p, raw.get("start_time", 0)),
        p,
        topics,
        tachos,
        tuple(device),
    )


#: The latest start a bag's uint64 nanosecond times hold [s since 1970].
MAX_START_S = (2**63 - 1) / 1e9


def _start_time_ns(p: str, start: Any) -> int:
    """``start_time``: an ISO 8601 time (UTC unless it says), a date, or seconds since 1970."""
    if isinstance(start, str):
        try:
            start = dt.datetime.fromisoformat(start)
        except ValueError as exc:
            raise map_error(p, "start_time", start, "expected an ISO 8601 time") from exc
    if isinstance(start, dt.date) and not isinstance(start, dt.datetime):
        start = dt.datetime(start.year, start.month, start.day, tzinfo=dt.UTC)
    if isinstance(start, dt.datetime):
        start = start if start.tzinfo else start.replace(tzinfo=dt.UTC)
        seconds = start.timestamp()
    elif isinstance(start, (int, float)) and not isinstance(start, bool):
        seconds = float(start)
    else:
        raise map_error(p, "start_time", start, "expected an ISO 8601 time or seconds since 1970")
    # A bag's times are uint64 ns from 1970: up to the year 2262.
    if not 0 <= seconds < MAX_START_S:
        raise map_error(p, "start_time", start, "must be between 1970 and 2262 (uint64 ns)")
    return round(seconds * _NS)


def _file_channels(p: str, entries: Any, has_topics: bool) -> list[ChannelMap]:
    """The ``channels`` section: columns, WAV channels or arrays of a file."""
    if not isinstance(entries, list) or (not has_topics and not entries):
        raise map_error(p, "channels", entries, "expected a non-empty list")
    if has_topics and entries:
        raise map_error(
            p,
            "channels",
            "...",
            "a map has channels (a file), topics (a bag) or a device, not two of them",
        )
    channels = []
    for i, c in enumerate(entries):
        key = f"channels[{i}]"
        if not isinstance(c, dict):
            raise map_error(p, key, c, "expected a mapping with source, name, unit, quantity")
        for field_name in ("source", "name", "unit"):
            if field_name not in c:
                raise map_error(p, f"{key}.{field_name}", None, "missing")
        quantity = _quantity(p, key, c)
        scale = c.get("scale", 1.0)
        if not (isinstance(scale, (int, float)) and math.isfinite(scale) and scale != 0):
            raise map_error(p, f"{key}.scale", scale, "must be a finite non-zero number")
        channels.append(
            ChannelMap(c["source"], str(c["name"]), str(c["unit"]), quantity, float(scale))
        )
    return channels


_DEVICE_KEYS = ("channel", "name", "unit", "quantity", "scale")


def _device(p: str, section: Any) -> list[ChannelMap]:
    """The ``device`` section: which channel of a DAQ device (``monitor --source
    opendaq:...``) is which rig channel, with its unit and scale to it."""
    if section is None:
        return []
    if not isinstance(section, dict) or set(section) != {"channels"}:
        raise map_error(p, "device", section, "expected a mapping with channels (a list)")
    entries = section["channels"]
    if not isinstance(entries, list) or not entries:
        raise map_error(p, "device.channels", entries, "expected a non-empty list")
    out = []
    for i, c in enumerate(entries):
        key = f"device.channels[{i}]"
        if not isinstance(c, dict):
            raise map_error(p, key, c, "expected a mapping with channel, name, unit, quantity")
        for name in c:
            if name not in _DEVICE_KEYS:
                raise map_error(
                    p, f"{key}.{name}", c[name], f"unknown key (expected {', '.join(_DEVICE_KEYS)})"
                )
        for name in ("channel", "name", "unit"):
            if name not in c:
                raise map_error(p, f"{key}.{name}", None, "missing")
        scale = c.get("scale", 1.0)
        _number(p, f"{key}.scale", scale, "must be a finite non-zero number", lambda v: v != 0)
        out.append(
            ChannelMap(
                str(c["channel"]),
                str(c["name"]),
                str(c["unit"]),
                _quantity(p, key, c),
                float(scale),
            )
        )
    return out


def _encoders(p: str, entries: Any) -> tuple[EncoderMap, ...]:
    """The ``encoders`` section: arrays of edge times, one per shaft."""
    if not isinstance(entries or [], list):
        raise map_error(p, "encoders", entries, "expected a list")
    encoders = []
    for i, e in enumerate(entries or []):
        key = f"encoders[{i}]"
        if not isinstance(e, dict) or "source" not in e or "shaft" not in e:
            raise map_error(p, key, e, "expected a mapping with source and shaft")
        try:  # the keys given; EncoderMap's defaults for the rest
            given = {name: convert(e[name]) for name, convert in _ENCODER_NUMBERS if name in e}
        except (TypeError, ValueError) as exc:
            raise map_error(p, key, e, f"bad value ({exc})") from exc
        enc = EncoderMap(str(e["source"]), str(e["shaft"]), **given)
        if not 1 <= enc.lines_per_revolution <= 2**24 or enc.edges_per_line not in (1, 2, 4):
            raise map_error(
                p, key, e, "lines_per_revolution in [1, 2^24], edges_per_line 1, 2 or 4"
            )
        if not 0 < enc.counter_clock_hz <= 1e12:
            raise map_error(
                p, f"{key}.counter_clock_hz", enc.counter_clock_hz, "must be in (0, 1e12] Hz"
            )
        encoders.append(enc)
    return tuple(encoders)


def _number(p: str, key: str, value: Any, why: str, ok) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise map_error(p, key, value, why)
    if not ok(value):
        raise map_error(p, key, value, why)
    return float(value)


def _tachos(p: str, entries: Any) -> tuple[TachoMap, ...]:
    """The ``tachos`` section: pulse channels, one per shaft."""
    if not isinstance(entries or [], list):
        raise map_error(p, "tachos", entries, "expected a list")
    out = []
    for i, t in enumerate(entries or []):
        key = f"tachos[{i}]"
        if not isinstance(t, dict) or "source" not in t or "shaft" not in t:
            raise map_error(p, key, t, "expected a mapping with source and shaft")
        for name in t:
            if name not in _TACHO_KEYS:
                raise map_error(
                    p, f"{key}.{name}", t[name], f"unknown key (expected {', '.join(_TACHO_KEYS)})"
                )
        ppr = t.get("pulses_per_revolution", 1)
        if isinstance(ppr, bool) or not isinstance(ppr, int) or not 1 <= ppr <= 2**16:
            raise map_error(
                p, f"{key}.pulses_per_revolution", ppr, "must be an integer in [1, 65536]"
            )
        levels = {}
        if t.get("threshold") is not None:
            levels["threshold"] = _number(
                p, f"{key}.threshold", t["threshold"], "must be a finite number", lambda v: True
            )
        if t.get("hysteresis") is not None:
            levels["hysteresis"] = _number(
                p, f"{key}.hysteresis", t["hysteresis"], "must be a number >= 0", lambda v: v >= 0
            )
        edge = t.get("edge", "rising")
        if edge not in ("rising", "falling"):
            raise map_error(p, f"{key}.edge", edge, "expected rising or falling")
        clock = _number(
            p,
            f"{key}.counter_clock_hz",
            t.get("counter_clock_hz", 80e6),
            "must be in (0, 1e12] Hz",
            lambda v: 0 < v <= 1e12,
        )
        settings = TachoSettings(ppr, rising=edge == "rising", **levels)
        out.append(TachoMap(t["source"], str(t["shaft"]), settings, clock))
    return tuple(out)


def _topics(p: str, entries: Any) -> tuple[TopicMap, ...]:
    """The ``topics`` section: foreign topics of a bag (:mod:`.foreign_topics`)."""
    if entries is None:
        return ()
    if not isinstance(entries, list) or not entries:
        raise map_error(p, "topics", entries, "expected a non-empty list")
    out = []
    for i, t in enumerate(entries):
        key = f"topics[{i}]"
        if not isinstance(t, dict) or "topic" not in t:
            raise map_error(p, key, t, "expected a mapping with topic and fields or rows")
        per_sample, rows = t.get("fields"), t.get("rows")
        if (per_sample is None) == (rows is None):
            raise map_error(p, key, t.get("topic"), "give fields (one message a sample) or rows")
        section = "fields" if per_sample else "rows"
        chans = [
            _topic_channel(p, f"{key}.{section}[{j}]", c, bool(per_sample))
            for j, c in enumerate(per_sample or rows)
        ]
        rows_total = t.get("rows_total")
        if rows_total is not None and not (isinstance(rows_total, int) and rows_total >= 1):
            raise map_error(p, f"{key}.rows_total", rows_total, "must be a positive integer")
        rate = t.get("sample_rate_hz")
        if rate is not None and not _positive(rate):
            raise map_error(p, f"{key}.sample_rate_hz", rate, "must be a positive number [Hz]")
        out.append(
            TopicMap(
                str(t["topic"]),
                tuple(chans),
                str(t.get("array_field", "data")),
                float(rate) if rate is not None else None,
                rows_total,
            )
        )
    return tuple(out)


def _topic_channel(p: str, key: str, c: Any, per_sample: bool) -> FieldChannel:
    """One channel of a foreign topic: a field of per-sample messages, or a row of blocks."""
    for name in ("field" if per_sample else "row", "name", "unit"):
        if not isinstance(c, dict) or name not in c:
            raise map_error(p, f"{key}.{name}", None, "missing")
    quantity = _quantity(p, key, c)
    try:
        scale = float(c.get("scale", 1.0))
        row = -1 if per_sample else int(c["row"])
    except (TypeError, ValueError) as exc:
        raise map_error(p, key, c, f"scale must be a number, row an integer ({exc})") from exc
    if not per_sample and row < 0:
        raise map_error(p, f"{key}.row", row, "must be >= 0")
    if not (math.isfinite(scale) and scale != 0):
        raise map_error(p, f"{key}.scale", scale, "must be a finite non-zero number")
    return FieldChannel(
        str(c["name"]),
        str(c["unit"]),
        quantity,
        scale,
        field=str(c["field"]) if per_sample else "",
        row=row,
    )
