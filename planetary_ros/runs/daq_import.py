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

import math
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planetary_ros.bag.metadata import IMPORT_RECORD
from planetary_ros.bag.writer import BagWriter
from planetary_ros.gears.config import GearConfig
from planetary_ros.gears.sensors import MAX_SAMPLE_RATE_HZ
from planetary_ros.msgs.blocks import EncoderBlockData, EncoderEdgesData, SignalBlockData
from planetary_ros.msgs.qos import LATCHED, SENSOR_DATA
from planetary_ros.msgs.riginfo import rig_info_message
from planetary_ros.msgs.topics import ENCODERS, RIG_INFO, SIGNALS
from planetary_ros.runs.daq_files import READERS, MappedChannels, Samples, read_bag
from planetary_ros.runs.errors import RunError
from planetary_ros.runs.import_map import ImportMap, map_error

_NS = 1_000_000_000
BLOCK_S = 0.1


@dataclass
class ImportResult:
    """What ``import`` wrote."""

    out: Path
    blocks: int
    samples: int
    sample_rate_hz: float
    channels: list[str]
    encoders: list[str]


class _Counter:
    """The DAQ's encoder counter over the imported edges: one clock, ticks from sample 0
    (the counter's epoch), handed out block by block.

    Raises:
        RunError: edges that do not increase, or encoders on different clocks.
    """

    def __init__(self, path: Path, m: ImportMap, s: Samples) -> None:
        self.encoders = {e.shaft: e for e in m.counters}
        clocks = {e.counter_clock_hz for e in m.counters}
        # Edges before sample 0 are dropped.
        self.ticks: dict[str, np.ndarray] = {}
        for shaft, t in s.edges_s.items():
            later = t[t >= s.first_time_s] - s.first_time_s
            clock = self.encoders[shaft].counter_clock_hz
            self.ticks[shaft] = np.round(later * clock).astype(np.int64)
        for shaft, tk in self.ticks.items():
            if tk.size < 2 or np.any(np.diff(tk) <= 0):
                raise RunError(f"{path}: edges of the {shaft} encoder do not increase")
        if len(clocks) > 1:
            raise map_error(
                m.path,
                "encoders[].counter_clock_hz, tachos[].counter_clock_hz",
                sorted(clocks),
                "must be one clock",
            )
        self.clock_hz = next(iter(clocks)) if clocks else 0.0
        self._seen = dict.fromkeys(self.ticks, 0)
        self._window_end = 0

    def block(
        self, sequence: int, stamp_ns: int, epoch_ns: int, last_sample_s: float
    ) -> EncoderBlockData:
        """The edges latched from the previous block's end until this block's last sample
        (the DAQ's rule for a counter window)."""
        window_start = self._window_end
        window_end = math.floor(last_sample_s * self.clock_hz)
        shafts = []
        for shaft, tk in self.ticks.items():
            hi = int(np.searchsorted(tk, window_end, side="left"))
            e = self.encoders[shaft]
            shafts.append(
                EncoderEdgesData(
                    shaft=shaft,
                    lines_per_revolution=e.lines_per_revolution,
                    edges_per_line=e.edges_per_line,
                    direction=1,
                    first_edge_index=self._seen[shaft],
                    edge_ticks=tk[self._seen[shaft] : hi].astype(np.uint64),
                )
            )
            self._seen[shaft] = hi
        self._window_end = window_end
        return EncoderBlockData(
            stamp_ns=stamp_ns,
            sequence=sequence,
            counter_clock_hz=self.clock_hz,
            counter_epoch_ns=epoch_ns,
            window_start_ticks=window_start,
            window_end_ticks=window_end,
            shafts=shafts,
        )


def _check_values(path: Path, m: ImportMap, data: np.ndarray) -> None:
    """Every sample finite and within float32 (the blocks' type), else the channel and the
    first sample named: the check a file's mapped channels get (``first_bad``)."""
    bad = MappedChannels(list(data), [1.0] * data.shape[0]).first_bad()
    if bad is not None:
        c, count, first, _ = bad
        raise RunError(
            f"{path}: channel {m.channels[c].name if c < len(m.channels) else c}: "
            f"{count} samples not finite or beyond float32, the first at sample {first}"
        )


def import_file(path: str | Path, cfg: GearConfig, m: ImportMap, out: str | Path) -> ImportResult:
    """Read ``path`` with map ``m`` and write it as a bag ``out`` with ``cfg``'s rig info.

    Raises:
        RunError: an unknown file type, a file or map that does not fit (naming the key).
    """
    path = Path(path)
    reader = read_bag if path.is_dir() else READERS.get(path.suffix.lower())
    if reader is None:
        raise RunError(f"{path}: unknown file type (expected {', '.join(READERS)} or a bag)")
    if not path.exists():
        raise RunError(f"{path}: no such file")
    s = reader(path, m)
    if not isinstance(s.data, MappedChannels):  # a foreign bag's samples: checked here
        _check_values(path, m, s.data)
    if not 0 < s.rate_hz <= MAX_SAMPLE_RATE_HZ:
        raise RunError(
            f"{path}: sample rate {s.rate_hz:g} Hz: must be in (0, {MAX_SAMPLE_RATE_HZ:g}] Hz"
        )
    counter = _Counter(path, m, s)
    # The writer refuses an existing path: what it creates is this call's own.
    bag = BagWriter(out, config_yaml=cfg.to_yaml(), config_name=cfg.name)
    try:
        with bag:
            blocks = _write(bag, cfg, m, path, s, counter)
    except BaseException:
        # An import stopped half-way (a full disk, Ctrl-C) leaves no bag that looks whole.
        shutil.rmtree(bag.path, ignore_errors=True)
        raise
    channels = [c.name for c in m.channels]
    return ImportResult(
        Path(out), blocks, s.data.shape[1], s.rate_hz, channels, list(counter.ticks)
    )


def _write(
    bag: BagWriter, cfg: GearConfig, m: ImportMap, path: Path, s: Samples, counter: _Counter
) -> int:
    """Write the imported samples (and edges) as 100 ms blocks; the number of blocks."""
    n = s.data.shape[1]
    t0_ns = s.start_ns if s.start_ns is not None else m.start_time_ns + round(s.first_time_s * _NS)
    block = max(1, round(BLOCK_S * s.rate_hz))
    bag.add_metadata(IMPORT_RECORD, {"source": str(path), "map": m.path})
    bag.add_topic(RIG_INFO.name, RIG_INFO.msgtype, LATCHED)
    bag.add_topic(SIGNALS.name, SIGNALS.msgtype, SENSOR_DATA)
    if counter.ticks:
        bag.add_topic(ENCODERS.name, ENCODERS.msgtype, SENSOR_DATA)
    bag.write(RIG_INFO.name, rig_info_message(cfg, t0_ns, sample_rate_hz=s.rate_hz), t0_ns)
    blocks = 0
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
        bag.write(SIGNALS.name, signal.to_cdr(), end_ns)
        if counter.ticks:
            edges = counter.block(seq, stamp, t0_ns, (stop - 1) / s.rate_hz)
            bag.write(ENCODERS.name, edges.to_cdr(), end_ns)
        blocks += 1
    return blocks
