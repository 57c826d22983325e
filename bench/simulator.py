"""Benchmark: real-time factor and memory of the streaming simulator.

The ``rig`` config at default fidelity (25.6 kHz output, 2 RK4 steps per sample, the
default integrator or SIM_BENCH_INTEGRATOR's: rk4-switch, rk4), all
sensors on (housing accelerometers, torques, reference channels, both encoders), in 100 ms
blocks as the rig node asks for them, on one core, after a warm-up that includes numba's
compilation. Memory is sampled after the first 5 s and at the end: a streaming simulator
must not grow with run length.

Three runs: the perfect rig (the headline), then the rig as sweeps and measured-looking
bags run it, ``--measured-like`` (48 transmission-error terms, drive ripple, noise) and
``--accuracy-grade 5`` (160 terms, about 3300 contact losses a second), whose error terms
cost time the perfect rig does not spend.

    make bench                              # every benchmark
    .venv/bin/python bench/simulator.py     # this one; SIM_BENCH_S=60 for a longer run

The last line is a JSON object with "real_time_factor" (simulated s per wall s, the median
over 1 s chunks: this machine's speed wanders by tens of percent between runs, and the
median of many chunks is steadier than one total), "real_time_factor_total" and the
slowest chunk's, for the perfect rig, and "runs" with each run's figures
(SIM_BENCH_ERRORS_S simulated seconds each, default 10).
"""

from __future__ import annotations

import os

from planetary_ros.process_setup import one_blas_thread

# One core, as the figure claims: BLAS would otherwise add (and spin) a second thread.
one_blas_thread()

import dataclasses
import json
import time

from planetary_ros.gears.config import load_config
from planetary_ros.gears.presets import accuracy_grade, measured_like
from planetary_ros.gears.sensors import SensorConfig
from planetary_ros.gears.simulator import Simulator


def rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 1e6


def run(sim: Simulator, seconds: float) -> dict[str, float]:
    """Stream ``seconds`` in 100 ms blocks after a 1 s warm-up; the figures."""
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
    return {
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
        "contact_losses": int(sim.contact_losses.sum()),
    }


def main() -> None:
    seconds = float(os.environ.get("SIM_BENCH_S", "30"))
    errors_s = float(os.environ.get("SIM_BENCH_ERRORS_S", "10"))
    cfg = load_config("rig")
    integrator = os.environ.get("SIM_BENCH_INTEGRATOR")
    runs = {}
    for name, settings, span in (
        ("perfect", None, seconds),
        ("measured-like", measured_like(0), errors_s),
        ("accuracy-grade-5", accuracy_grade(5, 0), errors_s),
    ):
        sensors = settings.sensors if settings else SensorConfig()
        if integrator:
            sensors = dataclasses.replace(sensors, integrator=integrator)
        sim = Simulator(cfg, sensors, imperfections=settings.imperfections if settings else None)
        runs[name] = r = run(sim, span)
        print(
            f"{span:g} s of the rig, {name}, in {r['wall_s']:.2f} s: "
            f"{r['real_time_factor_total']:.2f}x real time (median 1 s chunk "
            f"{r['real_time_factor']:.2f}x, slowest {r['real_time_factor_slowest_s']:.2f}x)"
        )
    result = {
        "config": "rig",
        "integrator": getattr(sensors, "integrator", "rk4"),
        **runs["perfect"],
        "runs": runs,
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
