"""``planetary-rig analyse``: the tuning analysis of a recorded run.

Reads a bag's rig info (or, without one, the config record the bag layer stores), its
signal blocks and encoder blocks, takes one analysis window from the start of the run, and
runs :func:`planetary_ros.dsp.analysis.analyse_window` on it; the predicted law comes from
the rig info and is only compared against.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from planetary_ros.bag.errors import BagError
from planetary_ros.bag.reader import BagReader
from planetary_ros.dsp.analysis import (
    Encoder,
    RigLines,
    StageLines,
    WindowResult,
    analyse_window,
    compare,
)
from planetary_ros.dsp.settings import DEFAULT, AnalysisSettings
from planetary_ros.dsp.streaming import EdgeBuffer, add_edges, last_sample_ns, window_edges
from planetary_ros.dsp.unjudged import NaturalFrequency
from planetary_ros.dsp.verdict import VerdictSettings
from planetary_ros.gears.config import GearConfig
from planetary_ros.gears.modes import natural_modes
from planetary_ros.gears.validation import check_input_speed
from planetary_ros.msgs.blocks import ENCODER_BLOCK, SIGNAL_BLOCK, EncoderBlockData, SignalBlockData
from planetary_ros.runs.bag_rig import bag_rig, topics_by_type
from planetary_ros.runs.errors import RunError


@dataclass
class BagAnalysis:
    """The analysis of a bag's window and what was read to make it."""

    result: WindowResult
    config_name: str
    window_s: float
    sample_rate_hz: float
    blocks: int
    gaps: int
    warnings: list[str] = field(default_factory=list)
    #: The analysed window: samples per channel, and the encoders' edges (for plots).
    signals: dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    encoders: dict[str, Encoder] = field(default_factory=dict, repr=False)
    #: The window's start after the bag's first signal block [s].
    window_start_s: float = 0.0
    #: The lines the window was read at, and the gear set's natural modes (empty where the
    #: bag does not carry the gear set): to name what the judged lines leave out.
    lines: RigLines | None = None
    modes: list[NaturalFrequency] = field(default_factory=list, repr=False)

    def to_json(self) -> dict[str, Any]:
        return {
            "config": self.config_name,
            "window_s": self.window_s,
            "sample_rate_hz": self.sample_rate_hz,
            "measured_input_speed_rpm": self.result.measured_input_hz * 60,
            "blocks": self.blocks,
            "gaps": self.gaps,
            "harmonics": [e.to_dict() for e in self.result.entries],
            "all_agree": self.result.all_agree,
            "disagreements": self.result.disagreements,
            "indeterminate": self.result.indeterminate,
            **self.result.verdict_json(),
            "warnings": self.warnings,
        }


@dataclass
class _SignalWindow:
    """The first window of consecutive signal blocks of a bag."""

    blocks: list[SignalBlockData]
    restarts: int
    sample_rate_hz: float
    samples: int
    signals: dict[str, np.ndarray]
    #: The stamp of the bag's first signal block (before any restart) [ns].
    first_ns: int

    @property
    def start_ns(self) -> int:
        return self.blocks[0].stamp_ns

    @property
    def end_ns(self) -> int:
        """The window's end (exclusive): its first sample plus its samples' span."""
        return self.start_ns + round(self.samples * 1e9 / self.sample_rate_hz)


def analyse_bag(
    path: str | Path,
    settings: AnalysisSettings = DEFAULT,
    config: str | None = None,
    speed_rpm: float | None = None,
) -> BagAnalysis:
    """Analyse the first ``settings.window_s`` seconds of a bag's signals. ``config`` (a
    bundled name or a YAML path) gives the gear set where the bag carries neither rig info
    nor a config record, and overrides them where it does. ``speed_rpm`` is the input speed
    of data without an input encoder (else the gear set's nominal speed is assumed).

    Raises:
        BagError: no signal blocks, no rig description, or too short a run.
    """
    check_window(settings.window_s, speed_rpm)
    reader = BagReader(path)
    by_type = topics_by_type(reader)
    rig = bag_rig(reader, by_type, config, settings.harmonics)
    if SIGNAL_BLOCK not in by_type:
        raise BagError(f"{reader.path}: no SignalBlock topic")
    window = _first_window(reader, by_type[SIGNAL_BLOCK][0], settings.window_s)
    fs, end_ns = window.sample_rate_hz, window.end_ns
    buffers = _edges_until(reader, by_type.get(ENCODER_BLOCK, [])[:1], last_sample_ns(end_ns, fs))
    warnings = list(reader.warnings)
    if buffers and "input" not in buffers:
        raise BagError(f"{reader.path}: encoder blocks without an 'input' shaft")
    # Edges by the one rule the streaming analyser uses too: those latched inside the window.
    encoders = {
        shaft: window_edges(buf, window.start_ns, end_ns, fs) for shaft, buf in buffers.items()
    }
    # The signals' first sample in the input encoder's counter time base: order tracking.
    signal_start_s = (window.start_ns - buffers["input"].epoch_ns) / 1e9 if buffers else None
    if buffers:
        if speed_rpm is not None:
            warnings.append(speed_ignored(speed_rpm))
    elif speed_rpm is not None:
        rig = replace(rig, lines=_at_speed(rig.lines, speed_rpm))
        warnings.append(
            f"{reader.path}: no encoder blocks: lines read at the given input speed, "
            f"{speed_rpm:g} rpm, rotation not judged"
        )
    else:
        warnings.append(
            f"{reader.path}: no encoder blocks: lines read at the config's nominal speed "
            f"({rig.lines.input_hz * 60:g} rpm; give the test's input speed), rotation "
            "not judged"
        )
    result = analyse_window(
        window.signals,
        fs,
        encoders,
        rig.lines,
        settings,
        signal_start_s=signal_start_s,
        keep_spectra=True,
        angle_channels=tuple(f"{m}_theta" for m in settings.members),
    )
    result = compare(result, rig.law, VerdictSettings.from_thresholds(settings.thresholds))
    if window.restarts:
        warnings.append(
            f"{window.restarts} gap(s) or restart(s) in the signal blocks before a full window: "
            "the window starts after the last one"
        )
    return BagAnalysis(
        result,
        rig.config_name,
        settings.window_s,
        fs,
        len(window.blocks),
        window.restarts,
        warnings,
        window.signals,
        encoders,
        (window.start_ns - window.first_ns) / 1e9,
        rig.lines,
        natural_frequencies(rig.config),
    )


def natural_frequencies(cfg: GearConfig | None) -> list[NaturalFrequency]:
    """The gear set's natural modes, described as ``planetary-rig modes`` prints them."""
    if cfg is None:
        return []
    out = []
    for m in natural_modes(cfg):
        where = f", stage {m.stage}" if m.stage else ""
        out.append(NaturalFrequency(m.frequency_hz, f"{m.type}{where}", m.type))
    return out


def check_window(window_s: float, speed_rpm: float | None = None) -> None:
    """An analysis window and an input speed given for data without an encoder, checked.

    Raises:
        RunError: a window <= 0 s, a speed a rig cannot run at.
    """
    if not window_s > 0:
        raise RunError.at("window_s", window_s, "must be > 0 s")
    if speed_rpm is not None:
        check_input_speed(speed_rpm, "speed_rpm")


def speed_ignored(speed_rpm: float) -> str:
    """The warning of an input speed given for a bag whose input encoder measures it."""
    return (
        f"the given input speed, {speed_rpm:g} rpm, is ignored: the bag's input encoder "
        "measures the speed"
    )


def _at_speed(lines: RigLines, speed_rpm: float) -> RigLines:
    """The rig's lines at another input speed: every line scales with it (fixed ratios)."""
    f = speed_rpm / 60.0 / lines.input_hz
    stages = tuple(StageLines(s.mesh_hz * f, s.carrier_hz * f) for s in lines.stages)
    return RigLines(stages, speed_rpm / 60.0)


def _first_window(reader: BagReader, topic: str, window_s: float) -> _SignalWindow:
    """The first ``window_s`` of consecutive signal blocks: a gap or a publisher restart
    starts the window anew (samples on either side of a gap share no time base).

    Raises:
        BagError: no blocks, or fewer consecutive samples than the window needs.
    """
    blocks: list[SignalBlockData] = []
    collected = 0
    restarts = 0
    first_ns: int | None = None
    for raw in reader.messages([topic]):
        block = SignalBlockData.from_message(reader.decode(raw))
        first_ns = block.stamp_ns if first_ns is None else first_ns
        if blocks and (
            block.sequence != blocks[-1].sequence + 1
            or block.channel_names != blocks[0].channel_names
            or block.sample_rate_hz != blocks[0].sample_rate_hz
        ):
            restarts += 1
            blocks, collected = [], 0
        blocks.append(block)
        collected += block.samples_per_channel
        if collected >= window_s * block.sample_rate_hz:
            break
    if not blocks:
        why = f" ({reader.warnings[-1]})" if reader.warnings else ""
        raise BagError(f"{reader.path}: no signal blocks{why}")
    fs = blocks[0].sample_rate_hz
    n_window = round(window_s * fs)
    data = np.concatenate([b.data for b in blocks], axis=1)[:, :n_window]
    if data.shape[1] < n_window:
        why = f" ({reader.warnings[-1]})" if reader.warnings else ""
        have = data.shape[1] / fs
        hint = (
            "; a shorter window fits (at least 1 s)"
            if have >= 1.0
            else "; a window is at least 1 s (1 Hz lines): record or simulate a longer run"
        )
        raise BagError(
            f"{reader.path}: {have:.2f} s of consecutive signals, the window needs "
            f"{window_s:g} s{hint}{why}"
        )
    signals = {n: data[i].astype(np.float64) for i, n in enumerate(blocks[0].channel_names)}
    return _SignalWindow(blocks, restarts, fs, n_window, signals, first_ns or blocks[0].stamp_ns)


def _edges_until(reader: BagReader, topics: list[str], last_ns: int) -> dict[str, EdgeBuffer]:
    """Every shaft's edges from the bag's start until those latched before ``last_ns`` have
    all arrived."""
    buffers: dict[str, EdgeBuffer] = {}
    for raw in reader.messages(topics):
        block = EncoderBlockData.from_message(reader.decode(raw))
        for edges in block.shafts:
            add_edges(
                buffers,
                block.counter_clock_hz,
                block.counter_epoch_ns,
                edges,
                block.window_end_ticks,
            )
        if all(b.covers(last_ns) for b in buffers.values()) and buffers:
            break
    return buffers
