"""Benchmark: analysing a 10-minute recorded run, every window, in bounded memory.

The bag: the simulated rig, 600 s, the DAQ's 8 channels (6 housing accelerometers, 2
torques) at 25.6 kHz and both encoders, written once to build/bench/bag10min (about a
minute and a half to make; reused after). The analysis: ``planetary-rig analyse BAG --all``
in a process of its own (back-to-back 2 s windows, order-tracked, the bag read message by
message through the streaming analyser), timed from outside, with its peak resident memory.

    .venv/bin/python bench/bag_analysis.py        # BAG_BENCH_S=120 for a shorter bag

The last line is a JSON object with "wall_s" (target at most 10) and "peak_rss_mb".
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
    t = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-m", "planetary_ros", "analyse", str(bag), "--all", "--json"],
        capture_output=True,
        text=True,
        check=True,
    )
    wall = time.perf_counter() - t
    peak_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    report = json.loads(out.stdout)
    result = {
        "bag_s": seconds,
        "bag_mb": round(size_mb, 1),
        "channels": len(DAQ),
        "windows": report["windows"],
        "windows_all_agree": report["windows_all_agree"],
        "wall_s": round(wall, 2),
        "speedup": round(seconds / wall, 1),
        "peak_rss_mb": round(peak_mb, 1),
    }
    print(
        f"{seconds:g} s bag ({size_mb:.0f} MB) analysed in {wall:.1f} s, "
        f"{report['windows']} windows, peak RSS {peak_mb:.0f} MB"
    )
    print(json.dumps(result))


if __name__ == "__main__":
    main()
