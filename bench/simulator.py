"""Benchmark: real-time factor and memory of the streaming simulator.

The ``rig`` config at default fidelity (25.6 kHz output, 2 RK4 steps per sample), all
sensors on (housing accelerometers, torques, reference channels, both encoders), in 100 ms
blocks as the rig node asks for them, on one core, after a warm-up that includes numba's
compilation. Memory is sampled after the first 5 s and at the end: a streaming simulator
must not grow with run length.

    make bench                              # every benchmark
    .venv/bin/python bench/simulator.py     # this one; SIM_BENCH_S=60 for a longer run

The last line is a JSON object with "real_time_factor" (simulated s per wall s, the median
over 1 s chunks: this machine's speed wanders by tens of percent between runs, and the
median of many chunks is steadier than one total), "real_time_factor_total" and the
slowest chunk's.
"""

from __future__ import annotations

import os

from planetary_ros.process_setup import one_blas_thread

# One core, as the figure claims: BLAS would otherwise add (and spin) a second thread.
one_blas_thread()

import json
import time

from planetary_ros.gears.config import load_config
from planetary_ros.gears.simulator import Simulator


def rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6


def main() -> None:
    seconds = float(os.environ.get("SIM_BENCH_S", "30"))
    sim = Simulator(load_config("rig"))
    block = round(0.1 * sim.sensors.sample_rate_hz)
    for _ in range(10):  # warm-up: 1 s, compiled code and caches hot
        sim.next_block(block)
    n_blocks = round(seconds / 0.1)
    rss_early = None
    start = time.perf_counter()
    cpu_start = time.process_time()
    chunks = []
    chunk_start = start
    for i in range(n_blocks):
        sim.next_block(block)
        if i == 49:
            rss_early = rss_mb()
        if i % 10 == 9:
            now = time.perf_counter()
            chunks.append(1.0 / (now - chunk_start))
            chunk_start = now
    wall = time.perf_counter() - start
    cpu = time.process_time() - cpu_start
    chunks.sort()
    result = {
        "config": "rig",
        "simulated_s": seconds,
        "sample_rate_hz": sim.sensors.sample_rate_hz,
        "substeps": sim.sensors.substeps,
        "channels": len(sim.channels),
        "wall_s": round(wall, 3),
        "cpu_s": round(cpu, 3),
        "real_time_factor": round(chunks[len(chunks) // 2], 2),
        "real_time_factor_total": round(seconds / wall, 2),
        "real_time_factor_slowest_s": round(chunks[0], 2),
        "rss_after_5s_mb": round(rss_early or 0.0, 1),
        "rss_end_mb": round(rss_mb(), 1),
    }
    print(
        f"{seconds:g} s of the rig in {wall:.2f} s: {seconds / wall:.2f}x real time "
        f"(median 1 s chunk {chunks[len(chunks) // 2]:.2f}x, slowest {chunks[0]:.2f}x)"
    )
    print(json.dumps(result))


if __name__ == "__main__":
    main()
