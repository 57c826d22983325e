"""``planetary-rig import``: measured data from a DAQ file into our bag format.

Reads CSV (a header row of column names; a time column or a sample rate), multi-channel
WAV (PCM 16/24/32-bit or float, as DAQ and audio interfaces write it), NumPy ``.npz``
(one array per channel, optional time and edge arrays) and bags of other writers whose
topics the map's ``topics`` section maps (:mod:`.foreign_topics`). A mapping file (YAML, see
``config/maps/example_daq.yaml`` and docs/import.md) says which column, WAV channel or
array is which rig channel, with its unit, quantity and a scale to SI; and, optionally,
which arrays hold encoder edge times. The bag gets signal blocks (100 ms), encoder blocks
where edges are given, the rig info of ``--config`` at its operating point, and the config
record, so ``analyse`` and ``compare`` take it like a simulated run. Timestamps are kept:
sample 0 is at ``start_time`` (map) plus the file's own first time value.
"""

from __future__ import annotations

import csv
import datetime as dt
import math
import shutil
import zipfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from planetary_ros.bag.blocks import (
    ENCODER_BLOCK,
    SIGNAL_BLOCK,
    EncoderBlockData,
    EncoderEdgesData,
    SignalBlockData,
)
from planetary_ros.bag.errors import BagError
from planetary_ros.bag.foreign_topics import FieldChannel, TopicMap, read_topics
from planetary_ros.bag.qos import LATCHED, SENSOR_DATA
from planetary_ros.bag.riginfo import RIG_INFO, rig_info_message
from planetary_ros.bag.sim_bag import ENCODERS, RIGINFO, SIGNALS
from planetary_ros.bag.writer import BagWriter
from planetary_ros.gears.config import GearConfig

_NS = 1_000_000_000
BLOCK_S = 0.1
QUANTITIES = ("acceleration", "torque", "displacement", "angle", "velocity", "other")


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
class ImportMap:
    """A mapping file."""

    channels: tuple[ChannelMap, ...]
    encoders: tuple[EncoderMap, ...] = ()
    sample_rate_hz: float | None = None
    time_column: str | None = None
    start_time_ns: int = 0
    path: str = "<map>"
    topics: tuple[TopicMap, ...] = ()


def _err(path: str, key: str, value: Any, why: str) -> BagError:
    return BagError(f"{path}: {key} = {value!r}: {why}")


def load_map(path: str | Path) -> ImportMap:
    """Read and check a mapping file.

    Raises:
        BagError: naming the file, the key and the value.
    """
    p = str(path)
    try:
        raw = yaml.safe_load(Path(path).read_text())
    except OSError as exc:
        raise BagError(f"{p}: cannot read the map ({exc.strerror})") from exc
    except yaml.YAMLError as exc:
        raise BagError(f"{p}: not YAML ({exc})") from exc
    if not isinstance(raw, dict):
        raise _err(p, "(top level)", raw, "expected a mapping")
    known = {"channels", "encoders", "sample_rate_hz", "time_column", "start_time", "topics"}
    for key in raw:
        if key not in known:
            raise _err(p, key, raw[key], f"unknown key (expected {', '.join(sorted(known))})")
    rate = raw.get("sample_rate_hz")
    if rate is not None and not (
        isinstance(rate, (int, float)) and math.isfinite(rate) and rate > 0
    ):
        raise _err(p, "sample_rate_hz", rate, "must be a positive number [Hz]")
    start = raw.get("start_time", 0)
    if isinstance(start, str):
        try:
            start = dt.datetime.fromisoformat(start)
        except ValueError as exc:
            raise _err(p, "start_time", start, "expected an ISO 8601 time") from exc
    if isinstance(start, (dt.datetime, dt.date)) and not isinstance(start, dt.datetime):
        start = dt.datetime(start.year, start.month, start.day, tzinfo=dt.UTC)
    if isinstance(start, dt.datetime):
        start = start if start.tzinfo else start.replace(tzinfo=dt.UTC)
        start_ns = round(start.timestamp() * _NS)
    elif isinstance(start, (int, float)) and start >= 0:
        start_ns = round(start * _NS)
    else:
        raise _err(p, "start_time", start, "expected an ISO 8601 time or seconds since 1970")
    channels = []
    topics = _load_topics(p, raw.get("topics"))
    for t in topics:
        for c in t.channels:
            source = f"{t.topic}:{c.field}" if c.field else f"{t.topic}:row{c.row}"
            channels.append(ChannelMap(source, c.name, c.unit, c.quantity, c.scale))
    entries = raw.get("channels", [] if topics else None)
    if not isinstance(entries, list) or (not topics and not entries):
        raise _err(p, "channels", entries, "expected a non-empty list")
    if topics and entries:
        raise _err(p, "channels", "...", "a map has channels (a file) or topics (a bag), not both")
    if not isinstance(raw.get("encoders") or [], list):
        raise _err(p, "encoders", raw.get("encoders"), "expected a list")
    for i, c in enumerate(entries):
        key = f"channels[{i}]"
        if not isinstance(c, dict):
            raise _err(p, key, c, "expected a mapping with source, name, unit, quantity")
        for field_name in ("source", "name", "unit"):
            if field_name not in c:
                raise _err(p, f"{key}.{field_name}", None, "missing")
        quantity = c.get("quantity", "other")
        if quantity not in QUANTITIES:
            raise _err(p, f"{key}.quantity", quantity, f"expected one of {', '.join(QUANTITIES)}")
        scale = c.get("scale", 1.0)
        if not (isinstance(scale, (int, float)) and math.isfinite(scale) and scale != 0):
            raise _err(p, f"{key}.scale", scale, "must be a finite non-zero number")
        channels.append(
            ChannelMap(c["source"], str(c["name"]), str(c["unit"]), quantity, float(scale))
        )
    names = [c.name for c in channels]
    if len(set(names)) != len(names):
        raise _err(p, "channels[].name", names, "names repeat")
    encoders = []
    for i, e in enumerate(raw.get("encoders") or []):
        key = f"encoders[{i}]"
        if not isinstance(e, dict) or "source" not in e or "shaft" not in e:
            raise _err(p, key, e, "expected a mapping with source and shaft")
        try:
            enc = EncoderMap(
                str(e["source"]),
                str(e["shaft"]),
                int(e.get("lines_per_revolution", 1024)),
                int(e.get("edges_per_line", 4)),
                float(e.get("counter_clock_hz", 80e6)),
            )
        except (TypeError, ValueError) as exc:
            raise _err(p, key, e, f"bad value ({exc})") from exc
        if enc.lines_per_revolution < 1 or enc.edges_per_line not in (1, 2, 4):
            raise _err(p, key, e, "lines_per_revolution >= 1, edges_per_line 1, 2 or 4")
        if not enc.counter_clock_hz > 0:
            raise _err(p, f"{key}.counter_clock_hz", enc.counter_clock_hz, "must be > 0")
        encoders.append(enc)
    time_column = raw.get("time_column")
    return ImportMap(
        tuple(channels),
        tuple(encoders),
        float(rate) if rate is not None else None,
        str(time_column) if time_column is not None else None,
        start_ns,
        p,
        topics,
    )


def _load_topics(p: str, entries: Any) -> tuple[TopicMap, ...]:
    """The map's ``topics`` section (foreign topics of a bag; see foreign_topics)."""
    if entries is None:
        return ()
    if not isinstance(entries, list) or not entries:
        raise _err(p, "topics", entries, "expected a non-empty list")
    out = []
    for i, t in enumerate(entries):
        key = f"topics[{i}]"
        if not isinstance(t, dict) or "topic" not in t:
            raise _err(p, key, t, "expected a mapping with topic and fields or rows")
        per_sample, rows = t.get("fields"), t.get("rows")
        if (per_sample is None) == (rows is None):
            raise _err(p, key, t.get("topic"), "give fields (one message a sample) or rows")
        chans = []
        for j, c in enumerate(per_sample or rows):
            ck = f"{key}.{'fields' if per_sample else 'rows'}[{j}]"
            where = "field" if per_sample else "row"
            for name in (where, "name", "unit"):
                if not isinstance(c, dict) or name not in c:
                    raise _err(p, f"{ck}.{name}", None, "missing")
            quantity = c.get("quantity", "other")
            if quantity not in QUANTITIES:
                raise _err(
                    p, f"{ck}.quantity", quantity, f"expected one of {', '.join(QUANTITIES)}"
                )
            try:
                scale = float(c.get("scale", 1.0))
                row = -1 if per_sample else int(c["row"])
            except (TypeError, ValueError) as exc:
                raise _err(p, ck, c, f"scale must be a number, row an integer ({exc})") from exc
            if not per_sample and row < 0:
                raise _err(p, f"{ck}.row", row, "must be >= 0")
            if not (math.isfinite(scale) and scale != 0):
                raise _err(p, f"{ck}.scale", scale, "must be a finite non-zero number")
            chans.append(
                FieldChannel(
                    str(c["name"]),
                    str(c["unit"]),
                    quantity,
                    scale,
                    field=str(c["field"]) if per_sample else "",
                    row=row,
                )
            )
        rows_total = t.get("rows_total")
        if rows_total is not None and not (isinstance(rows_total, int) and rows_total >= 1):
            raise _err(p, f"{key}.rows_total", rows_total, "must be a positive integer")
        rate = t.get("sample_rate_hz")
        if rate is not None and not (
            isinstance(rate, (int, float)) and math.isfinite(rate) and rate > 0
        ):
            raise _err(p, f"{key}.sample_rate_hz", rate, "must be a positive number [Hz]")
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


class MappedChannels:
    """The map's channels of a file, (channels, samples) in their units, converted a block
    at a time: ``x[:, start:stop]`` gives float64 rows. The sources stay as the file
    holds them (a memory-mapped WAV, a parsed table's columns), so an hour-long recording
    is not copied to float64 whole (a 10-minute, 8-channel 16-bit WAV was 2 GB of copies).

    Args:
        sources: one 1-D array (or memory map) per channel, equal lengths.
        scales: per channel, what a source value is in the channel's unit.
        convert: source values to float64 before scaling (integer PCM to full scale).
    """

    def __init__(
        self,
        sources: list[np.ndarray],
        scales: list[float],
        convert: Callable[[np.ndarray], np.ndarray] | None = None,
    ) -> None:
        self.sources = sources
        self.scales = scales
        self.convert = convert or (lambda v: np.asarray(v, dtype=np.float64))

    @property
    def shape(self) -> tuple[int, int]:
        return len(self.sources), (self.sources[0].shape[0] if self.sources else 0)

    def __getitem__(self, key: tuple[slice, slice]) -> np.ndarray:
        rows, cols = key
        if rows != slice(None):
            raise IndexError("MappedChannels: every row or none")
        pairs = zip(self.sources, self.scales, strict=True)
        return np.stack([self.convert(src[cols]) * scale for src, scale in pairs])

    def first_bad(self, chunk: int = 1 << 20) -> tuple[int, int, int] | None:
        """(channel, how many, first sample) of the first channel with values that are not
        finite, read a chunk at a time; None when all are."""
        for c, src in enumerate(self.sources):
            count, first = 0, -1
            for start in range(0, src.shape[0], chunk):
                bad = np.flatnonzero(~np.isfinite(self.convert(src[start : start + chunk])))
                if bad.size:
                    first = start + int(bad[0]) if first < 0 else first
                    count += bad.size
            if count:
                return c, count, first
        return None


@dataclass
class Samples:
    """What a file held, mapped: channels x samples in SI, and edge times per shaft."""

    rate_hz: float
    first_time_s: float
    data: np.ndarray | MappedChannels
    edges_s: dict[str, np.ndarray] = field(default_factory=dict)
    start_ns: int | None = None  # absolute time of sample 0, where the file says it


def _rate_from_times(path: str, key: str, t: np.ndarray) -> float:
    d = np.diff(t)
    if t.size < 2 or np.any(d <= 0):
        raise _err(path, key, "...", "time values must increase")
    # The span over the count: printed times carry rounding (a CSV's 9 digits are 1e-8 s
    # at 5 s, 3e-4 of a 25.6 kHz step), which one interval would pass on to the rate.
    rate = (t.size - 1) / float(t[-1] - t[0])
    # Each sample within half a step of its place on the uniform grid (printed times carry
    # rounding, e.g. microseconds at 25.6 kHz: 3 % of a step; a gap or a jump is a step).
    if np.max(np.abs((t - t[0]) * rate - np.arange(t.size))) > 0.5:
        raise _err(path, key, f"{d.min():g}..{d.max():g} s", "samples are not uniformly spaced")
    return rate


def _timing(
    path: Path, m: ImportMap, columns: dict[Any, np.ndarray], own_rate_hz: float | None
) -> tuple[float, float]:
    """(sample rate [Hz], time of the first sample [s]): from the map's time column, else
    its sample rate, else the file's own rate."""
    if m.time_column is not None:
        if m.time_column not in columns:
            raise _err(m.path, "time_column", m.time_column, f"not in {path}")
        t = np.asarray(columns[m.time_column], dtype=np.float64).reshape(-1)
        return _rate_from_times(m.path, "time_column", t), float(t[0])
    rate = m.sample_rate_hz if m.sample_rate_hz is not None else own_rate_hz
    if rate is None:
        raise _err(m.path, "sample_rate_hz", None, f"neither the map nor {path} gives it")
    if not (math.isfinite(rate) and rate > 0):
        raise BagError(f"{path}: sample_rate_hz {rate}: must be a positive number [Hz]")
    return rate, 0.0


def _pick(
    path: str,
    m: ImportMap,
    columns: dict[Any, np.ndarray],
    convert: Callable[[np.ndarray], np.ndarray] | None = None,
) -> MappedChannels:
    """The map's channels of a file's columns, checked whole (lengths, every value finite)
    before anything is written, converted block by block as the bag is written."""
    sources = []
    for i, c in enumerate(m.channels):
        if c.source not in columns:
            raise _err(m.path, f"channels[{i}].source", c.source, f"not in {path}")
        src = columns[c.source]
        if src.ndim != 1:
            src = np.asarray(src).reshape(-1)
        if sources and src.shape[0] != sources[0].shape[0]:
            raise BagError(
                f"{path}: {c.source!r} has {src.shape[0]} samples, the first {sources[0].shape[0]}"
            )
        sources.append(src)
    mapped = MappedChannels(sources, [c.scale for c in m.channels], convert)
    bad = mapped.first_bad()
    if bad is not None:
        c, count, first = bad
        ch = m.channels[c]
        raise BagError(
            f"{path}: {ch.source!r} (channel {ch.name}): {count} empty or non-numeric "
            f"values, the first at sample {first}"
        )
    return mapped


def read_csv(path: Path, m: ImportMap) -> Samples:
    """A header row of column names (taken as written, surrounding spaces dropped), then one
    row of numbers per sample. ``np.loadtxt`` reads the numbers (its C parser: 6x
    ``genfromtxt``, 0.7 s against 4.4 s for 20 s of 9 columns); a file it refuses (an empty
    or non-numeric cell) is read again by ``genfromtxt``, which keeps the bad cells as NaN
    so that the error can name the column and the sample."""
    try:
        # utf-8-sig: Excel's "CSV UTF-8" starts with a byte-order mark.
        with path.open(newline="", encoding="utf-8-sig") as f:
            header = next(csv.reader(f, skipinitialspace=True), None)
            try:
                table = np.loadtxt(f, delimiter=",", dtype=np.float64, ndmin=2)
            except ValueError:
                table = None
        if table is None:
            table = np.genfromtxt(
                path, delimiter=",", skip_header=1, dtype=np.float64, encoding="utf-8-sig", ndmin=2
            )
    except (OSError, ValueError, UnicodeDecodeError) as exc:
        raise BagError(f"{path}: not a CSV file with a header row ({exc})") from exc
    names = [h.strip() for h in header or []]
    if not names or table.shape[0] < 2:
        raise BagError(f"{path}: no header row of column names, or fewer than 2 rows")
    if table.shape[1] != len(names):
        raise BagError(
            f"{path}: {len(names)} column names in the header, {table.shape[1]} columns of data"
        )
    columns = {n: table[:, i] for i, n in enumerate(names)}
    rate, first = _timing(path, m, columns, None)
    if m.encoders:
        raise _err(m.path, "encoders", [e.source for e in m.encoders], "CSV carries no edges")
    return Samples(rate, first, _pick(str(path), m, columns))


def read_wav(path: Path, m: ImportMap) -> Samples:
    """Multi-channel WAV, memory-mapped where scipy can (PCM 8, 16 and 32 bit and float;
    24-bit PCM is read whole), converted a block at a time. (A file that shrinks while it
    is imported, or a drive that fails, then ends the process with SIGBUS: import a copy
    of a file that is still being written; docs/import.md.)"""
    from scipy.io import wavfile

    try:
        try:
            rate, data = wavfile.read(path, mmap=True)
        except ValueError:  # 24-bit PCM cannot be memory-mapped
            rate, data = wavfile.read(path)
    except (OSError, ValueError) as exc:
        raise BagError(f"{path}: not a readable WAV file ({exc})") from exc
    # Integer PCM as a fraction of full scale (+-1), whatever its width: the map's scale is
    # then the sensor's full scale in its unit. (scipy returns 24-bit PCM left-justified in
    # int32 and 8-bit unsigned.)
    convert = None
    if data.dtype == np.uint8:

        def convert(v: np.ndarray) -> np.ndarray:
            return (np.asarray(v, dtype=np.float64) - 128.0) / 128.0

    elif np.issubdtype(data.dtype, np.integer):
        full_scale = float(-np.iinfo(data.dtype).min)

        def convert(v: np.ndarray) -> np.ndarray:
            return np.asarray(v, dtype=np.float64) / full_scale

    if data.shape[0] < 2:
        raise BagError(f"{path}: {data.shape[0]} samples: nothing to import")
    frames = data if data.ndim == 2 else data[:, None]  # samples x channels (a view)
    columns = {i: frames[:, i] for i in range(frames.shape[1])}
    if m.sample_rate_hz is not None and abs(m.sample_rate_hz - rate) > 1e-9 * rate:
        raise _err(m.path, "sample_rate_hz", m.sample_rate_hz, f"{path} says {rate} Hz")
    if m.encoders:
        raise _err(m.path, "encoders", [e.source for e in m.encoders], "WAV carries no edges")
    return Samples(float(rate), 0.0, _pick(str(path), m, columns, convert))


def read_npz(path: Path, m: ImportMap) -> Samples:
    try:
        arrays = dict(np.load(path, allow_pickle=False))
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise BagError(f"{path}: not a readable .npz file ({exc})") from exc
    own = float(arrays["sample_rate_hz"]) if "sample_rate_hz" in arrays else None
    rate, first = _timing(path, m, arrays, own)
    edges = {}
    for i, e in enumerate(m.encoders):
        if e.source not in arrays:
            raise _err(m.path, f"encoders[{i}].source", e.source, f"no such array in {path}")
        edges[e.shaft] = np.asarray(arrays[e.source], dtype=np.float64)
    return Samples(rate, first, _pick(str(path), m, arrays), edges)


def read_bag(path: Path, m: ImportMap) -> Samples:
    """Foreign topics of a bag (directory or .mcap), by the map's ``topics`` section."""
    if not m.topics:
        raise _err(m.path, "topics", None, f"{path} is a bag: the map needs a topics section")
    rate, start_ns, data = read_topics(path, m.topics, m.path)
    return Samples(rate, 0.0, data, start_ns=start_ns)


READERS = {".csv": read_csv, ".wav": read_wav, ".npz": read_npz, ".mcap": read_bag}


@dataclass
class ImportResult:
    out: Path
    blocks: int
    samples: int
    sample_rate_hz: float
    channels: list[str]
    encoders: list[str]


def import_file(path: str | Path, cfg: GearConfig, m: ImportMap, out: str | Path) -> ImportResult:
    """Read ``path`` with map ``m`` and write it as a bag ``out`` with ``cfg``'s rig info.

    Raises:
        BagError: an unknown file type, a file or map that does not fit (naming the key).
    """
    path = Path(path)
    reader = read_bag if path.is_dir() else READERS.get(path.suffix.lower())
    if reader is None:
        raise BagError(f"{path}: unknown file type (expected {', '.join(READERS)} or a bag)")
    if not path.exists():
        raise BagError(f"{path}: no such file")
    s = reader(path, m)
    n = s.data.shape[1]
    t0_ns = s.start_ns if s.start_ns is not None else m.start_time_ns + round(s.first_time_s * _NS)
    block = max(1, round(BLOCK_S * s.rate_hz))
    enc = {e.shaft: e for e in m.encoders}
    # Counter ticks from sample 0 (the counter's epoch); edges before it are dropped.
    ticks = {}
    for shaft, t in s.edges_s.items():
        later = t[t >= s.first_time_s] - s.first_time_s
        ticks[shaft] = np.round(later * enc[shaft].counter_clock_hz).astype(np.int64)
    for shaft, tk in ticks.items():
        if tk.size < 2 or np.any(np.diff(tk) <= 0):
            raise BagError(f"{path}: edges of the {shaft} encoder do not increase")
    clocks = {e.counter_clock_hz for e in m.encoders}
    if len(clocks) > 1:
        raise _err(m.path, "encoders[].counter_clock_hz", sorted(clocks), "must be one clock")
    # The writer refuses an existing path: what it creates is this call's own.
    bag = BagWriter(out, config_yaml=cfg.to_yaml(), config_name=cfg.name)
    try:
        blocks = _write(bag, cfg, m, path, s, ticks, enc, clocks, t0_ns, block)
    except BaseException:
        # An import stopped half-way (a full disk, Ctrl-C) leaves no bag that looks whole.
        shutil.rmtree(bag.path, ignore_errors=True)
        raise
    return ImportResult(Path(out), blocks, n, s.rate_hz, [c.name for c in m.channels], list(ticks))


def _write(
    bag: BagWriter,
    cfg: GearConfig,
    m: ImportMap,
    path: Path,
    s: Samples,
    ticks: dict[str, np.ndarray],
    enc: dict[str, Any],
    clocks: set[float],
    t0_ns: int,
    block: int,
) -> int:
    """Write the imported samples and edges as blocks into ``bag`` (closed after); the
    number of blocks."""
    n = s.data.shape[1]
    blocks = 0
    with bag:
        bag.add_metadata("planetary_rig_import", {"source": str(path), "map": m.path})
        bag.add_topic(RIGINFO, RIG_INFO, LATCHED)
        bag.add_topic(SIGNALS, SIGNAL_BLOCK, SENSOR_DATA)
        if ticks:
            bag.add_topic(ENCODERS, ENCODER_BLOCK, SENSOR_DATA)
        bag.write(RIGINFO, rig_info_message(cfg, t0_ns), t0_ns)
        seen = dict.fromkeys(ticks, 0)
        prev_end = 0
        for seq, start in enumerate(range(0, n, block)):
            stop = min(n, start + block)
            stamp = t0_ns + round(start * _NS / s.rate_hz)
            end_ns = t0_ns + round(stop * _NS / s.rate_hz)
            signal = SignalBlockData(
                stamp_ns=stamp,
                sequence=seq,
                sample_rate_hz=s.rate_hz,
                channel_names=[c.name for c in m.channels],
                units=[c.unit for c in m.channels],
                quantities=[c.quantity for c in m.channels],
                data=s.data[:, start:stop],
            )
            bag.write(SIGNALS, signal.to_cdr(), end_ns)
            if ticks:
                clock = next(iter(clocks))
                # Counter window [previous end, the block's last sample): the DAQ's rule.
                last = (stop - 1) / s.rate_hz
                window_end = math.floor(last * clock)
                shafts = []
                for shaft, tk in ticks.items():
                    hi = int(np.searchsorted(tk, window_end, side="left"))
                    e = enc[shaft]
                    shafts.append(
                        EncoderEdgesData(
                            shaft=shaft,
                            lines_per_revolution=e.lines_per_revolution,
                            edges_per_line=e.edges_per_line,
                            direction=1,
                            first_edge_index=seen[shaft],
                            edge_ticks=tk[seen[shaft] : hi].astype(np.uint64),
                        )
                    )
                    seen[shaft] = hi
                encoders = EncoderBlockData(
                    stamp_ns=stamp,
                    sequence=seq,
                    counter_clock_hz=clock,
                    counter_epoch_ns=t0_ns,
                    window_start_ticks=prev_end,
                    window_end_ticks=window_end,
                    shafts=shafts,
                )
                prev_end = window_end
                bag.write(ENCODERS, encoders.to_cdr(), end_ns)
            blocks += 1
    return blocks
