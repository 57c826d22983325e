"""Benchmark: the tuning analyser, offline and per streaming hop.

Signals: 60 s of the simulated rig (8 accelerometer channels: 2 seats x x/y for sun 1,
sun 2 and the output carrier, plus both torques: the 8 of the rig's DAQ) at 25.6 kHz
(``BENCH_RATE_HZ``), and the input encoder. Offline: 2 s windows back to back over the
60 s, every channel's harmonic lines judged (tone fit, spectrum, floors, decisions) plus
the encoder torsion. Streaming: one hop's update (one window analysed) with the same 8
channels. One core, one BLAS thread, and the allocator kept from page-faulting every
window's arrays, as the analyser node and the CLI run (planetary_ros/process_setup.py).

    .venv/bin/python bench/analyser.py                 # every harmonic in band (default)
    BENCH_HARMONICS=5 .venv/bin/python bench/analyser.py   # harmonics 1..5
    BENCH_RATE_HZ=51200 .venv/bin/python bench/analyser.py # the live stress rate

At 51.2 kHz a window holds twice the samples and every harmonic under 0.4 of the rate
twice the lines: its hop latency is what the live analyser needs per report there, on a
core of its own, before any wait for the core.

The last line is a JSON object with "offline_speedup" (signal s per wall s, the median of
five passes over the 60 s, best and worst beside it) and "hop_latency_ms" (the median of
15 windows).
"""

from __future__ import annotations

from planetary_ros.process_setup import one_blas_thread

# One core, as the figure claims: BLAS would otherwise add (and spin) a second thread.
one_blas_thread()

import json
import os
import time

import numpy as np

from planetary_ros.dsp.analysis import (
    Encoder,
    RigLines,
    StageLines,
    _Channels,
    _judge,
    analyse_window,
    judged_harmonics,
)
from planetary_ros.dsp.classify import Thresholds
from planetary_ros.dsp.settings import DEFAULT, AnalysisSettings
from planetary_ros.gears.config import load_config
from planetary_ros.gears.sensors import SensorConfig
from planetary_ros.gears.simulator import Simulator
from planetary_ros.process_setup import keep_window_arrays_in_heap

SECONDS = 60
WINDOW_S = DEFAULT.window_s
PASSES = 5


def main() -> None:
    keep_window_arrays_in_heap()  # as the analyser node and the CLI run it
    rate_hz = float(os.environ.get("BENCH_RATE_HZ", SensorConfig.sample_rate_hz))
    sim = Simulator(load_config("rig"), SensorConfig(sample_rate_hz=rate_hz))
    blocks = [sim.next_block(round(rate_hz / 10)) for _ in range(SECONDS * 10)]
    data = np.concatenate([b.data for b in blocks], axis=1)
    names = [c.name for c in sim.channels]
    channels = [n for n in names if n.endswith(("_acc_x", "_acc_y"))] + [
        "input_torque",
        "output_torque",
    ]
    kin = sim.model.kin
    rig = RigLines(tuple(StageLines(s.mesh_hz, s.carrier_hz) for s in kin.stages), kin.input_hz)
    fs = sim.sensors.sample_rate_hz
    settings = AnalysisSettings(harmonics=int(os.environ.get("BENCH_HARMONICS", "0")))
    counts = judged_harmonics(rig, fs, settings)
    lines = []
    for st, top in zip(rig.stages, counts, strict=True):
        for h in range(1, top + 1):
            f = h * st.mesh_hz
            lines += [f + st.carrier_hz, abs(f - st.carrier_hz)]
    edges = [e for b in blocks for e in b.encoders if e.shaft == "input"]
    ticks = np.concatenate([e.ticks for e in edges])
    # Each window's edges, found before the clock starts (the analyser gets them per window).
    bounds = np.searchsorted(
        ticks.astype(np.int64),
        np.round((np.arange(SECONDS // WINDOW_S + 1) * WINDOW_S - sim.counter_epoch_s) * 80e6),
    )
    n_win = round(WINDOW_S * fs)
    th = Thresholds()

    def one_window(w: int) -> None:
        sl = slice(w * n_win, (w + 1) * n_win)
        signals = {n: data[names.index(n), sl] for n in names}
        lo, hi = bounds[w], bounds[w + 1]
        enc = {"input": Encoder(edges[0].first_edge_index + lo, ticks[lo:hi], 80e6, 4096)}
        # Sun 1, sun 2: accelerometer x and torsion, order-tracked (the product's path);
        # the other accelerometers read at the same lines, the torques at theirs.
        analyse_window(
            signals,
            fs,
            enc,
            rig,
            settings,
            signal_start_s=w * WINDOW_S - sim.counter_epoch_s,
            level_channels=tuple(n for n in channels if "_acc_" in n),
        )
        torques = np.stack([signals["input_torque"], signals["output_torque"]])
        _judge(_Channels(torques, fs, lines, 1.0, 1e-9), "acceleration", th, 0.4 * fs)

    one_window(0)  # warm-up
    windows = int(SECONDS / WINDOW_S)
    # Five passes over the 60 s: this machine's speed wanders by up to 1.7x from one
    # second to the next, so one pass is a lottery; the median pass is the figure, the
    # best and worst are printed beside it.
    passes = []
    for _ in range(PASSES):
        start = time.perf_counter()
        for w in range(windows):
            one_window(w)
        passes.append(time.perf_counter() - start)
    offline = float(np.median(passes))
    hop = []
    for w in range(15):  # the median of 15 single windows
        t = time.perf_counter()
        one_window(w)
        hop.append(time.perf_counter() - t)
    result = {
        "sample_rate_hz": fs,
        "signal_s": SECONDS,
        "channels": len(channels),
        "window_s": WINDOW_S,
        "harmonics_per_stage": list(counts),
        "passes": PASSES,
        "offline_wall_s": round(offline, 3),
        "offline_speedup": round(SECONDS / offline, 1),
        "offline_speedup_best": round(SECONDS / min(passes), 1),
        "offline_speedup_worst": round(SECONDS / max(passes), 1),
        "hop_latency_ms": round(1e3 * float(np.median(hop)), 1),
    }
    print(f"60 s of {len(channels)} channels analysed in {offline:.2f} s (median of {PASSES})")
    print(json.dumps(result))


if __name__ == "__main__":
    main()
