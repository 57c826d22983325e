"""A simulated run read back whole, as tests turn it into another writer's data: its
channels and the input encoder's edges, from sample 0."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planetary_ros.bag import BagReader
from planetary_ros.msgs.blocks import EncoderBlockData, SignalBlockData


@dataclass
class RunSignals:
    """Attributes: the sample rate [Hz]; each channel whole; the input encoder's edge times
    [s from the first sample], none without encoders, and its edges a revolution."""

    rate_hz: float
    channels: dict[str, np.ndarray]
    input_edges_s: np.ndarray
    edges_per_revolution: int

    def input_turns(self) -> np.ndarray:
        """The input shaft's angle at each sample [rev], from its edges."""
        n = next(iter(self.channels.values())).size
        t = np.arange(n) / self.rate_hz
        edges = self.input_edges_s
        return np.interp(t, edges, np.arange(edges.size)) / self.edges_per_revolution


def read_run(bag: str | Path) -> RunSignals:
    reader = BagReader(bag)
    blocks = [
        SignalBlockData.from_message(reader.decode(m)) for m in reader.messages(["/rig/signals"])
    ]
    names = list(blocks[0].channel_names)
    data = np.concatenate(
        [np.asarray(b.data, np.float64).reshape(len(names), -1) for b in blocks], axis=1
    )
    ticks, per_rev, clock, epoch = [], 1, 1.0, 0
    for raw in reader.messages(["/rig/encoders"]):
        e = EncoderBlockData.from_message(reader.decode(raw))
        clock, epoch = e.counter_clock_hz, e.counter_epoch_ns
        for s in e.shafts:
            if s.shaft == "input":
                ticks.append(np.asarray(s.edge_ticks, dtype=np.float64))
                per_rev = s.lines_per_revolution * s.edges_per_line
    # A run without encoders (a DAQ's accelerometers only) has no edges.
    edges = np.concatenate(ticks or [np.empty(0)]) / clock + (epoch - blocks[0].stamp_ns) / 1e9
    channels = {n: data[i] for i, n in enumerate(names)}
    return RunSignals(float(blocks[0].sample_rate_hz), channels, edges, per_rev)
