"""Benchmark: analysing a 10-minute recorded run, every window, in bounded memory.

The bag: the simulated rig, 600 s, the DAQ's 8 channels (6 housing accelerometers, 2
torques) at 25.6 kHz and both encoders, written once to build/bench/bag10min (about a
minute and a half to make; reused after). The analysis: ``planetary-rig analyse BAG --all
--json --workers N`` in a process of its own (back-to-back 2 s windows, order-tracked, the
bag read message by message through the streaming analyser, the windows judged on N
worker processes beside the reader, 0: by the reader), timed from outside with its CPU
time and the peak resident memory of its largest process, for N = 0, 1 and 2 in turn
(BAG_BENCH_REPEAT rounds, default 1), and the JSON outputs compared byte for byte.

    .venv/bin/python bench/bag_analysis.py        # BAG_BENCH_S=120 for a shorter bag

The last line is a JSON object with, per worker count, "wall_s" (the aim: at most 3 with
both cores), "cpu_s" and "peak_rss_mb_so_far", and "same_json".
"""

from __future__ import annotations

import os

from planetary_ros.process_setup import one_blas_thread

# One core, as the figure claims: BLAS would otherwise add (and spin) a second thread.
one_blas_thread()

import json
import resource
import subprocess
import sys
import time
from pathlib import Path

from planetary_ros.gears.config import load_config
from planetary_ros.runs.request import RunRequest
from planetary_ros.runs.simulate import simulate_to_bag

DAQ = [
    "sun1_acc_x",
    "sun1_acc_y",
    "sun2_acc_x",
    "sun2_acc_y",
    "carrier2_acc_x",
    "carrier2_acc_y",
    "input_torque",
    "output_torque",
]


def main() -> None:
    seconds = float(os.environ.get("BAG_BENCH_S", "600"))
    bag = Path("build/bench") / f"bag{round(seconds)}s"
    if not (bag / "metadata.yaml").is_file():
        bag.parent.mkdir(parents=True, exist_ok=True)
        t = time.perf_counter()
        simulate_to_bag(RunRequest(load_config("rig"), duration_s=seconds), bag, channels=DAQ)
        print(f"made {bag} in {time.perf_counter() - t:.0f} s", file=sys.stderr)
    size_mb = sum(p.stat().st_size for p in bag.iterdir()) / 1e6
    rounds = int(os.environ.get("BAG_BENCH_REPEAT", "1"))
    runs: dict[int, list[tuple[float, float, float]]] = {0: [], 1: [], 2: []}
    outputs: dict[int, str] = {}
    for _ in range(rounds):
        for workers in runs:  # interleaved: this machine's speed wanders
            wall, cpu, peak, outputs[workers] = _analyse(bag, workers)
            runs[workers].append((wall, cpu, peak))
    report = json.loads(outputs[0])
    result: dict[str, object] = {
        "bag_s": seconds,
        "bag_mb": round(size_mb, 1),
        "channels": len(DAQ),
        "windows": report["windows"],
        "windows_all_agree": report["windows_all_agree"],
        "same_json": outputs[0] == outputs[1] == outputs[2],
    }
    for workers, got in runs.items():
        walls = sorted(g[0] for g in got)
        result[f"workers_{workers}"] = {
            "wall_s": round(walls[len(walls) // 2], 2),
            "wall_range_s": [round(walls[0], 2), round(walls[-1], 2)],
            "cpu_s": round(sorted(g[1] for g in got)[len(got) // 2], 2),
            "peak_rss_mb_so_far": round(max(g[2] for g in got), 1),
        }
        median = walls[len(walls) // 2]
        print(
            f"{seconds:g} s bag ({size_mb:.0f} MB), --workers {workers}: {median:.2f} s "
            f"({walls[0]:.2f}-{walls[-1]:.2f}), {report['windows']} windows"
        )
    print(json.dumps(result))


def _analyse(bag: Path, workers: int) -> tuple[float, float, float, str]:
    """One analysis in a fresh process: wall and CPU seconds (the process and its workers,
    which it waits for), the largest resident set of any process so far [MB] (the kernel
    keeps one maximum over every child waited for), and its JSON."""
    cmd = [sys.executable, "-m", "planetary_ros", "analyse", str(bag), "--all", "--json"]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    out = subprocess.run(
        [*cmd, "--workers", str(workers)], capture_output=True, text=True, check=True
    )
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    return wall, cpu, after.ru_maxrss / 1024, out.stdout


if __name__ == "__main__":
    main()
