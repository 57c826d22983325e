"""``planetary-rig analyse``: the tuning analysis of a recorded run.

Reads a bag's rig info (or, without one, the config record the bag layer stores), its
signal blocks and encoder blocks, takes one analysis window from the start of the run, and
runs :func:`planetary_ros.dsp.analysis.analyse_window` on it; the predicted law comes from
the rig info and is only compared against.
"""

from __future__ import annotations

import itertools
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


def _rig_from_info(info: Any) -> tuple[str, RigLines, dict]:
    lines = RigLines(
        tuple(StageLines(s.mesh_frequency_hz, s.carrier_frequency_hz) for s in info.stages),
        info.input_speed_rpm / 60.0,
    )
    law = {(int(e.stage), int(e.harmonic)): (e.translational, e.rotational) for e in info.law}
    return info.config_name, lines, law


def _rig_from_config(name: str, text: str, source: str) -> tuple[str, RigLines, dict]:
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


def analyse_bag(path: str | Path, window_s: float = 2.0, harmonics: int = 5) -> BagAnalysis:
    """Analyse the first ``window_s`` seconds of a bag's signals.

    Raises:
        BagError: no signal or encoder blocks, no rig description, or too short a run.
    """
    if not window_s > 0:
        raise BagError(f"--window {window_s}: must be > 0 s")
    reader = BagReader(path)
    by_type: dict[str, list[str]] = {}
    for topic in reader.topics.values():
        by_type.setdefault(topic.msgtype, []).append(topic.name)
    if RIG_INFO in by_type:
        info = reader.decode(next(iter(reader.messages(by_type[RIG_INFO][:1]))))
        name, rig, predicted = _rig_from_info(info)
    elif reader.config is not None:
        name, rig, predicted = _rig_from_config(*reader.config, str(reader.path))
    else:
        raise BagError(f"{reader.path}: no rig info topic and no config record")
    if SIGNAL_BLOCK not in by_type or ENCODER_BLOCK not in by_type:
        raise BagError(f"{reader.path}: needs SignalBlock and EncoderBlock topics")

    signal_blocks: list[SignalBlockData] = []
    collected = 0
    for raw in reader.messages(by_type[SIGNAL_BLOCK][:1]):
        block = SignalBlockData.from_message(reader.decode(raw))
        if signal_blocks and block.sequence <= signal_blocks[-1].sequence:
            continue
        signal_blocks.append(block)
        collected += block.samples_per_channel
        if collected >= window_s * block.sample_rate_hz:
            break
    if not signal_blocks:
        raise BagError(f"{reader.path}: no signal blocks")
    fs = signal_blocks[0].sample_rate_hz
    gaps = sum(b.sequence - a.sequence - 1 for a, b in itertools.pairwise(signal_blocks))
    data = np.concatenate([b.data for b in signal_blocks], axis=1)[:, : round(window_s * fs)]
    if data.shape[1] < round(window_s * fs):
        raise BagError(
            f"{reader.path}: {data.shape[1] / fs:.2f} s of signals, the window needs {window_s:g} s"
        )
    names = signal_blocks[0].channel_names
    signals = {n: data[i].astype(np.float64) for i, n in enumerate(names)}

    end_ns = signal_blocks[0].stamp_ns + round(window_s * 1e9)
    edges: dict[str, list] = {}
    encoder_meta: dict[str, tuple[float, int]] = {}
    for raw in reader.messages(by_type[ENCODER_BLOCK][:1]):
        block = EncoderBlockData.from_message(reader.decode(raw))
        if block.stamp_ns > end_ns:
            break
        for s in block.shafts:
            edges.setdefault(s.shaft, []).append(s)
            encoder_meta[s.shaft] = (
                block.counter_clock_hz,
                s.lines_per_revolution * s.edges_per_line,
            )
    encoders = {}
    for shaft, parts in edges.items():
        clock, per_rev = encoder_meta[shaft]
        encoders[shaft] = Encoder(
            parts[0].first_edge_index, np.concatenate([p.edge_ticks for p in parts]), clock, per_rev
        )
    result = analyse_window(signals, fs, encoders, rig, harmonics=harmonics)
    compare(result, predicted)
    warnings = list(reader.warnings)
    if gaps:
        warnings.append(f"{gaps} signal blocks missing inside the analysis window")
    return BagAnalysis(result, name, window_s, fs, len(signal_blocks), gaps, warnings)
