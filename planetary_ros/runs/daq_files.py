"""Measured files read into channels: CSV (a header row of column names; a time column or
a sample rate), multi-channel WAV (PCM 8/16/24/32-bit or float, as DAQ and audio
interfaces write it), NumPy ``.npz`` (one array per channel, optional time and edge arrays)
and bags of other writers (:mod:`.foreign_topics`), each picked and scaled by the import
map (:mod:`.import_map`). The channels are checked whole before anything is written and
converted a block at a time as the bag is written, so a long recording is never copied
to float64 whole.
"""

from __future__ import annotations

import csv
import math
import re
import struct
import warnings
import zipfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from planetary_ros.dsp.errors import SignalError
from planetary_ros.dsp.tacho import pulse_times
from planetary_ros.errors import not_text
from planetary_ros.runs.errors import RunError
from planetary_ros.runs.foreign_topics import read_topics
from planetary_ros.runs.import_map import ImportMap, map_error


class MappedChannels:
    """The map's channels of a file, (channels, samples) in their units, converted a block
    at a time: ``x[:, start:stop]`` gives float64 rows. The sources stay as the file
    holds them (a memory-mapped WAV, a parsed table's columns), so an hour-long recording
    is never copied to float64 whole (docs/import.md has the memory it saves).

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

    def first_bad(self, chunk: int = 1 << 20) -> tuple[int, int, int, bool] | None:
        """(channel, how many, first sample, whether the first is a number) of the first
        channel with values that are not finite, or that scaled leave float32's range (the
        blocks carry float32: 1e308 would be stored as inf), read a chunk at a time; None
        when all are good."""
        for c, (src, scale) in enumerate(zip(self.sources, self.scales, strict=True)):
            count, first, numeric = 0, -1, False
            for start in range(0, src.shape[0], chunk):
                raw = self.convert(src[start : start + chunk])
                with np.errstate(over="ignore", invalid="ignore"):
                    ok = np.isfinite(raw) & (np.abs(raw * scale) <= FLOAT32_MAX)
                bad = np.flatnonzero(~ok)
                if bad.size:
                    if first < 0:
                        first = start + int(bad[0])
                        numeric = bool(np.isfinite(raw[bad[0]]))
                    count += bad.size
            if count:
                return c, count, first, numeric
        return None


#: The largest value a float32 sample holds.
FLOAT32_MAX = float(np.finfo(np.float32).max)


@dataclass
class Samples:
    """What a file held, mapped: channels x samples in SI, and edge times per shaft."""

    rate_hz: float
    first_time_s: float
    data: np.ndarray | MappedChannels
    edges_s: dict[str, np.ndarray] = field(default_factory=dict)
    start_ns: int | None = None  # absolute time of sample 0, where the file says it


def _rate_from_times(path: str, key: str, t: np.ndarray, data: Path, column: str) -> float:
    """The sample rate of a time column: map ``path``'s ``key`` names it, file ``data``
    holds it (a time that does not increase is named by the file and its sample)."""
    d = np.diff(t)
    if t.size < 2:
        raise map_error(path, key, column, f"{data} has fewer than 2 times")
    back = np.flatnonzero(~(d > 0))
    if back.size:
        i = int(back[0]) + 1
        raise RunError(
            f"{data}: time column {column!r} does not increase at sample {i}: {t[i]:g} s "
            f"after {t[i - 1]:g} s"
        )
    # The span over the count: printed times carry rounding (a CSV's 9 digits are 1e-8 s
    # at 5 s, 3e-4 of a 25.6 kHz step), which one interval would pass on to the rate.
    rate = (t.size - 1) / float(t[-1] - t[0])
    # Each sample within half a step of its place on the uniform grid (printed times carry
    # rounding, e.g. microseconds at 25.6 kHz: 3 % of a step; a gap or a jump is a step).
    if np.max(np.abs((t - t[0]) * rate - np.arange(t.size))) > 0.5:
        raise map_error(
            path, key, f"{d.min():g}..{d.max():g} s", "samples are not uniformly spaced"
        )
    return rate


def _timing(
    path: Path, m: ImportMap, columns: dict[Any, np.ndarray], own_rate_hz: float | None
) -> tuple[float, float]:
    """(sample rate [Hz], time of the first sample [s]): from the map's time column, else
    its sample rate, else the file's own rate."""
    if m.time_column is not None:
        if m.time_column not in columns:
            raise map_error(m.path, "time_column", m.time_column, f"not in {path}")
        t = np.asarray(columns[m.time_column], dtype=np.float64).reshape(-1)
        return _rate_from_times(m.path, "time_column", t, path, m.time_column), float(t[0])
    rate = m.sample_rate_hz if m.sample_rate_hz is not None else own_rate_hz
    if rate is None:
        raise map_error(m.path, "sample_rate_hz", None, f"neither the map nor {path} gives it")
    if not (math.isfinite(rate) and rate > 0):
        raise RunError.at(f"{path}: sample_rate_hz", rate, "must be a positive number [Hz]")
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
            raise map_error(m.path, f"channels[{i}].source", c.source, f"not in {path}")
        src = columns[c.source]
        if src.ndim != 1:
            src = np.asarray(src).reshape(-1)
        if sources and src.shape[0] != sources[0].shape[0]:
            raise RunError(
                f"{path}: {c.source!r} has {src.shape[0]} samples, the first {sources[0].shape[0]}"
            )
        sources.append(src)
    mapped = MappedChannels(sources, [c.scale for c in m.channels], convert)
    bad = mapped.first_bad()
    if bad is not None:
        c, count, first, numeric = bad
        ch = m.channels[c]
        what = (
            f"values beyond float32 (|x| > {FLOAT32_MAX:.3g} {ch.unit} after the scale "
            f"{ch.scale:g})"
            if numeric
            else "empty or non-numeric values"
        )
        raise RunError(
            f"{path}: {ch.source!r} (channel {ch.name}): {count} {what}, the first at "
            f"sample {first}"
        )
    return mapped


def _tacho_edges(
    path: str,
    m: ImportMap,
    columns: dict[Any, np.ndarray],
    rate_hz: float,
    first_time_s: float,
    convert: Callable[[np.ndarray], np.ndarray] | None = None,
) -> dict[str, np.ndarray]:
    """Each tacho's pulse edges [s, the file's time] from its column (:mod:`.dsp.tacho`)."""
    out = {}
    for i, t in enumerate(m.tachos):
        if t.source not in columns:
            raise map_error(m.path, f"tachos[{i}].source", t.source, f"not in {path}")
        raw = np.asarray(columns[t.source]).reshape(-1)
        x = convert(raw) if convert is not None else np.asarray(raw, dtype=np.float64)
        if not np.all(np.isfinite(x)):
            raise map_error(m.path, f"tachos[{i}].source", t.source, "holds values not finite")
        try:
            edges = pulse_times(x, rate_hz, t.settings, first_time_s)
        except SignalError as exc:
            raise map_error(m.path, f"tachos[{i}]", t.source, str(exc)) from exc
        if edges.size < 2:
            raise map_error(
                m.path, f"tachos[{i}]", t.source, f"{edges.size} pulse(s) in {path}: need 2"
            )
        out[t.shaft] = edges
    return out


def _check_rows(path: Path, header: list[str]) -> None:
    """A CSV that numpy refused: name its first row with another number of fields than the
    header (a ragged row, or decimal commas that quoting kept: ``"1,5"``).

    Raises:
        RunError: naming the file, the line and what it holds.
    """
    if len(header) == 1 and ";" in header[0]:
        raise RunError(
            f"{path}: the header {header[0]!r} is separated by ';': columns are separated by ','"
        )
    with path.open(newline="", encoding="utf-8-sig") as f:
        rows = csv.reader(f, skipinitialspace=True)
        next(rows, None)
        for line, row in enumerate(rows, start=2):
            if row and len(row) != len(header):
                raise RunError(
                    f"{path}: line {line} has {len(row)} fields, the header {len(header)}"
                )
            decimal = next((v for v in row if re.fullmatch(r"\s*-?\d+,\d+\s*", v)), None)
            if decimal is not None:
                raise RunError(
                    f"{path}: line {line}: {decimal!r} has a decimal comma; numbers are read "
                    "with a decimal point (save the file with '.' as the decimal separator)"
                )


def read_csv(path: Path, m: ImportMap) -> Samples:
    """A header row of column names (taken as written, surrounding spaces dropped), then one
    row of numbers per sample. ``np.loadtxt`` reads the numbers (its C parser is several
    times faster than ``genfromtxt``); a file it refuses (an empty or non-numeric cell) is
    read again by ``genfromtxt``, which keeps the bad cells as NaN so that the error can
    name the column and the sample."""
    try:
        # utf-8-sig: Excel's "CSV UTF-8" starts with a byte-order mark.
        with path.open(newline="", encoding="utf-8-sig") as f:
            header = next(csv.reader(f, skipinitialspace=True), None)
            try:
                with warnings.catch_warnings():  # a header alone: said below, not warned
                    warnings.simplefilter("ignore", UserWarning)
                    table = np.loadtxt(f, delimiter=",", dtype=np.float64, ndmin=2)
            except ValueError:
                table = None
        if table is None:
            _check_rows(path, header or [])
            table = np.genfromtxt(
                path, delimiter=",", skip_header=1, dtype=np.float64, encoding="utf-8-sig", ndmin=2
            )
    except UnicodeDecodeError as exc:
        raise RunError(not_text(path, exc)) from exc
    except RunError:
        raise
    except (OSError, ValueError) as exc:
        raise RunError(f"{path}: not a CSV file with a header row ({exc})") from exc
    names = [h.strip() for h in header or []]
    if not names or table.size == 0:
        raise RunError(f"{path}: no header row of column names, or no rows of data under it")
    if table.shape[0] < 2:
        raise RunError(f"{path}: {table.shape[0]} row of data: nothing to import")
    if table.shape[1] != len(names):
        raise RunError(
            f"{path}: {len(names)} column names in the header, {table.shape[1]} columns of data"
        )
    columns = {n: table[:, i] for i, n in enumerate(names)}
    rate, first = _timing(path, m, columns, None)
    if m.encoders:
        raise map_error(m.path, "encoders", [e.source for e in m.encoders], "CSV carries no edges")
    picked = _pick(str(path), m, columns)
    return Samples(rate, first, picked, _tacho_edges(str(path), m, columns, rate, first))


def _check_wav_length(path: Path) -> None:
    """Refuse a WAV whose ``data`` chunk claims more bytes than the file holds (a recording
    cut short): scipy would read what is there and say nothing.

    Raises:
        RunError: naming the file, what the header claims and what it holds.
    """
    try:
        size = path.stat().st_size
        with path.open("rb") as f:
            if f.read(12)[8:12] != b"WAVE":
                return  # scipy names what it is not
            while True:
                head = f.read(8)
                if len(head) < 8:
                    return
                cid, n = head[:4], int.from_bytes(head[4:], "little")
                if cid == b"data":
                    held = size - f.tell()
                    if n > held and n != 0xFFFFFFFF:  # 0xFFFFFFFF: a streamed, unsized file
                        raise RunError(
                            f"{path}: its header claims {n} bytes of samples, the file holds "
                            f"{held}: a recording cut short (import a complete file)"
                        )
                    return
                f.seek(n + (n & 1), 1)
    except OSError as exc:
        raise RunError(f"{path}: cannot read ({exc.strerror})") from exc


def read_wav(path: Path, m: ImportMap) -> Samples:
    """Multi-channel WAV, memory-mapped where scipy can (PCM 8, 16 and 32 bit and float;
    24-bit PCM is read whole), converted a block at a time. (A file that shrinks while it
    is imported, or a drive that fails, then ends the process with SIGBUS: import a copy
    of a file that is still being written; docs/import.md.)"""
    from scipy.io import wavfile

    _check_wav_length(path)
    try:
        # scipy warns of chunks it skips (LIST, odd padding): the samples are what count.
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", wavfile.WavFileWarning)
            try:
                rate, data = wavfile.read(path, mmap=True)
            except ValueError:  # 24-bit PCM cannot be memory-mapped
                rate, data = wavfile.read(path)
    # 0 channels: a division by 0; a chunk cut short: struct's error.
    except (OSError, ValueError, ZeroDivisionError, struct.error) as exc:
        raise RunError(f"{path}: not a readable WAV file ({exc or type(exc).__name__})") from exc
    if not rate > 0:
        raise RunError(f"{path}: sample rate {rate} Hz in its header: must be > 0")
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
        raise RunError(f"{path}: {data.shape[0]} samples: nothing to import")
    frames = data if data.ndim == 2 else data[:, None]  # samples x channels (a view)
    columns = {i: frames[:, i] for i in range(frames.shape[1])}
    if m.sample_rate_hz is not None and abs(m.sample_rate_hz - rate) > 1e-9 * rate:
        raise map_error(m.path, "sample_rate_hz", m.sample_rate_hz, f"{path} says {rate} Hz")
    if m.encoders:
        raise map_error(m.path, "encoders", [e.source for e in m.encoders], "WAV carries no edges")
    picked = _pick(str(path), m, columns, convert)
    edges = _tacho_edges(str(path), m, columns, float(rate), 0.0, convert)
    return Samples(float(rate), 0.0, picked, edges)


def read_npz(path: Path, m: ImportMap) -> Samples:
    try:
        arrays = dict(np.load(path, allow_pickle=False))
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise RunError(f"{path}: not a readable .npz file ({exc})") from exc
    used = [c.source for c in m.channels] + [e.source for e in m.counters]
    used += [k for k in ("sample_rate_hz", m.time_column) if k is not None]
    for name in used:
        a = arrays.get(name)
        if a is not None and not (np.issubdtype(a.dtype, np.number) and a.dtype.kind != "c"):
            raise RunError(f"{path}: array {name!r} holds {a.dtype} values, not real numbers")
    if "sample_rate_hz" in arrays and arrays["sample_rate_hz"].size != 1:
        raise RunError(
            f"{path}: array 'sample_rate_hz' holds {arrays['sample_rate_hz'].size} values, "
            "not one rate"
        )
    own = float(arrays["sample_rate_hz"].reshape(-1)[0]) if "sample_rate_hz" in arrays else None
    rate, first = _timing(path, m, arrays, own)
    edges = {}
    for i, e in enumerate(m.encoders):
        if e.source not in arrays:
            raise map_error(m.path, f"encoders[{i}].source", e.source, f"no such array in {path}")
        edges[e.shaft] = np.asarray(arrays[e.source], dtype=np.float64)
    edges |= _tacho_edges(str(path), m, arrays, rate, first)
    return Samples(rate, first, _pick(str(path), m, arrays), edges)


def read_bag(path: Path, m: ImportMap) -> Samples:
    """Foreign topics of a bag (directory or .mcap), by the map's ``topics`` section."""
    if not m.topics:
        raise map_error(m.path, "topics", None, f"{path} is a bag: the map needs a topics section")
    read = read_topics(path, m.topics, m.path)
    columns = {c.name: read.data[i] for i, c in enumerate(m.channels)}
    edges = _tacho_edges(str(path), m, columns, read.rate_hz, 0.0)
    return Samples(read.rate_hz, 0.0, read.data, edges, start_ns=read.start_ns)


READERS = {".csv": read_csv, ".wav": read_wav, ".npz": read_npz, ".mcap": read_bag}
