"""``planetary-rig analyse``: the tuning analysis of a recorded run.

Reads a bag's rig info (or, without one, the config record the bag layer stores), its
signal blocks and encoder blocks, takes one analysis window from the start of the run, and
runs :func:`planetary_ros.dsp.analysis.analyse_window` on it; the predicted law comes from
the rig info and is only compared against.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from planetary_ros.bag.blocks import ENCODER_BLOCK, SIGNAL_BLOCK, EncoderBlockData, SignalBlockData
from planetary_ros.bag.errors import BagError
from planetary_ros.bag.reader import BagReader
from planetary_ros.bag.riginfo import RIG_INFO
from planetary_ros.dsp.analysis import (
    Encoder,
    RigLines,
    StageLines,
    WindowResult,
    analyse_window,
    compare,
)
from planetary_ros.dsp.streaming import EdgeBuffer, add_edges, last_sample_ns, window_edges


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
            "warnings": self.warnings,
        }


def rig_from_info(info: Any) -> tuple[str, RigLines, dict]:
    lines = RigLines(
        tuple(StageLines(s.mesh_frequency_hz, s.carrier_frequency_hz) for s in info.stages),
        info.input_speed_rpm / 60.0,
    )
    law = {(int(e.stage), int(e.harmonic)): (e.translational, e.rotational) for e in info.law}
    return info.config_name, lines, law


def rig_from_config(name: str, text: str, source: str) -> tuple[str, RigLines, dict]:
    from planetary_ros.gears.config import from_dict
    from planetary_ros.gears.kinematics import kinematics
    from planetary_ros.gears.phasing import law

    cfg = from_dict(yaml.safe_load(text), source)
    kin = kinematics(cfg)
    lines = RigLines(tuple(StageLines(s.mesh_hz, s.carrier_hz) for s in kin.stages), kin.input_hz)
    return (
        name or cfg.name,
        lines,
        {(e.stage, e.harmonic): (e.translational, e.rotational) for e in law(cfg)},
    )


def topics_by_type(reader: BagReader) -> dict[str, list[str]]:
    """The bag's topic names per message type."""
    by_type: dict[str, list[str]] = {}
    for topic in reader.topics.values():
        by_type.setdefault(topic.msgtype, []).append(topic.name)
    return by_type


def bag_rig(
    reader: BagReader, by_type: dict[str, list[str]], config: str | None
) -> tuple[str, RigLines, dict]:
    """The gear set a bag was recorded on: ``config`` when given, else its rig info, else
    its config record.

    Raises:
        BagError: none of the three.
    """
    if config is not None:
        from planetary_ros.gears.config import load_config

        cfg = load_config(config)
        return rig_from_config(cfg.name, cfg.to_yaml(), config)
    info = next(iter(reader.messages(by_type.get(RIG_INFO, [])[:1])), None)
    if info is not None:  # (a rig info topic whose message sits in a corrupt chunk: none)
        return rig_from_info(reader.decode(info))
    if reader.config is not None:
        return rig_from_config(*reader.config, str(reader.path))
    raise BagError(f"{reader.path}: no rig info topic and no config record: give --config CONFIG")


def analyse_bag(
    path: str | Path, window_s: float = 2.0, harmonics: int = 5, config: str | None = None
) -> BagAnalysis:
    """Analyse the first ``window_s`` seconds of a bag's signals. ``config`` (a bundled name
    or a YAML path) gives the gear set where the bag carries neither rig info nor a config
    record, and overrides them where it does.

    Raises:
        BagError: no signal blocks, no rig description, or too short a run.
    """
    if not window_s > 0:
        raise BagError(f"--window {window_s}: must be > 0 s")
    reader = BagReader(path)
    by_type = topics_by_type(reader)
    name, rig, predicted = bag_rig(reader, by_type, config)
    if SIGNAL_BLOCK not in by_type:
        raise BagError(f"{reader.path}: no SignalBlock topic")

    # The first window of consecutive blocks: a gap or a publisher restart starts it anew
    # (samples on either side of a gap do not share one time base).
    signal_blocks: list[SignalBlockData] = []
    collected = 0
    restarts = 0
    for raw in reader.messages(by_type[SIGNAL_BLOCK][:1]):
        block = SignalBlockData.from_message(reader.decode(raw))
        if signal_blocks and (
            block.sequence != signal_blocks[-1].sequence + 1
            or block.channel_names != signal_blocks[0].channel_names
            or block.sample_rate_hz != signal_blocks[0].sample_rate_hz
        ):
            restarts += 1
            signal_blocks, collected = [], 0
        signal_blocks.append(block)
        collected += block.samples_per_channel
        if collected >= window_s * block.sample_rate_hz:
            break
    if not signal_blocks:
        why = f" ({reader.warnings[-1]})" if reader.warnings else ""
        raise BagError(f"{reader.path}: no signal blocks{why}")
    fs = signal_blocks[0].sample_rate_hz
    n_window = round(window_s * fs)
    data = np.concatenate([b.data for b in signal_blocks], axis=1)[:, :n_window]
    if data.shape[1] < n_window:
        raise BagError(
            f"{reader.path}: {data.shape[1] / fs:.2f} s of consecutive signals, the window "
            f"needs {window_s:g} s"
        )
    names = signal_blocks[0].channel_names
    signals = {n: data[i].astype(np.float64) for i, n in enumerate(names)}

    # Edges by the one rule the streaming analyser uses too: those latched inside the window.
    start_ns = signal_blocks[0].stamp_ns
    end_ns = start_ns + round(n_window * 1e9 / fs)
    buffers: dict[str, EdgeBuffer] = {}
    for raw in reader.messages(by_type.get(ENCODER_BLOCK, [])[:1]):
        block = EncoderBlockData.from_message(reader.decode(raw))
        for shaft, per_rev, first, ticks in block.shaft_edges():
            add_edges(
                buffers,
                shaft,
                block.counter_clock_hz,
                block.counter_epoch_ns,
                per_rev,
                first,
                ticks,
                block.window_end_ticks,
            )
        if all(b.covers(last_sample_ns(end_ns, fs)) for b in buffers.values()) and buffers:
            break
    warnings = list(reader.warnings)
    if buffers and "input" not in buffers:
        raise BagError(f"{reader.path}: encoder blocks without an 'input' shaft")
    encoders = {shaft: window_edges(buf, start_ns, end_ns, fs) for shaft, buf in buffers.items()}
    # The signals' first sample in the input encoder's counter time base: order tracking.
    signal_start_s = (start_ns - buffers["input"].epoch_ns) / 1e9 if buffers else None
    if not buffers:
        warnings.append(
            f"{reader.path}: no encoder blocks: lines read at the nominal speed "
            f"({rig.input_hz * 60:g} rpm), rotation not judged"
        )
    result = analyse_window(
        signals, fs, encoders, rig, harmonics=harmonics, signal_start_s=signal_start_s
    )
    compare(result, predicted)
    if restarts:
        warnings.append(
            f"{restarts} gap(s) or restart(s) in the signal blocks before a full window: "
            "the window starts after the last one"
        )
    return BagAnalysis(
        result, name, window_s, fs, len(signal_blocks), restarts, warnings, signals, encoders
    )
