"""Benchmark: how long a user waits around a live run, and where the time goes.

Runs ``planetary-rig up rig --duration 5 --record BAG`` RUNS times (5) and reads, from the
recorded bag's receive times (the recorder stamps each message with the wall clock as it
arrives) and the command's own start and end:

- ``to_first_block_s``: command start to the first signal block recorded;
- ``to_first_report_s``: command start to the first tuning report recorded (one analysis
  window of signal, 2 s, is its floor);
- ``last_block_to_exit_s``: the last signal block recorded to the command's exit (the
  drain, the nodes' stop, the bag's close and check).

Then the breakdown, each in a fresh interpreter, the median of RUNS: importing the CLI
(``planetary-rig --help``), importing each node's module, numba's first call of the
integrator and of the order tracker (its compiled code loaded from the cache in
``__pycache__`` beside the sources, or compiled where the cache is missing or stale), and
rclpy's init with a first publisher matched to a subscriber over DDS on localhost.

    .venv/bin/python bench/startup.py            # STARTUP_RUNS=3 for fewer
    .venv/bin/python bench/startup.py --breakdown-only
    .venv/bin/python bench/startup.py --runs-only

The last line is a JSON object.
"""

from __future__ import annotations

import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("ROS_DOMAIN_ID", str(101 + os.getpid() % 100))

REPO = Path(__file__).resolve().parents[1]
RUNS = int(os.environ.get("STARTUP_RUNS", "5"))
SIGNALS = "/rig/signals"
REPORTS = "/rig/tuning_report"

#: Each piece of the breakdown: a name and the code a fresh interpreter runs for it.
PIECES = {
    "import cli (planetary-rig --help)": None,
    "import rig_simulator": "import planetary_ros.nodes.rig_simulator",
    "import spectrum_analyser": "import planetary_ros.nodes.spectrum_analyser",
    "import bag_recorder": "import planetary_ros.nodes.bag_recorder",
    "import up (supervisor)": "import planetary_ros.nodes.up",
    "numba: first integrator call": (
        "from planetary_ros.gears.config import load_config\n"
        "from planetary_ros.runs.request import RunRequest\n"
        "from planetary_ros.runs.simulate import simulate_to_bag\n"
        "import tempfile, pathlib, time\n"
        "d = pathlib.Path(tempfile.mkdtemp())\n"
        "t = time.perf_counter()\n"
        "simulate_to_bag(RunRequest(load_config('rig'), duration_s=0.01), d / 'b')\n"
        "print(time.perf_counter() - t)"
    ),
    "numba: first order-tracker call": (
        "import numpy as np, time\n"
        "from planetary_ros.dsp import order_tracking as o\n"
        "t = time.perf_counter()\n"
        "o._bspline_resample(np.sin(np.arange(8192.0)).reshape(2, 4096), "
        "np.linspace(1.0, 4090.0, 1024))\n"
        "print(time.perf_counter() - t)"
    ),
    "rclpy init + first match": (
        "import time\n"
        "t = time.perf_counter()\n"
        "import rclpy\n"
        "from std_msgs.msg import String\n"
        "rclpy.init()\n"
        "a, b = rclpy.create_node('bench_a'), rclpy.create_node('bench_b')\n"
        "pub = a.create_publisher(String, 'bench_startup', 10)\n"
        "sub = b.create_subscription(String, 'bench_startup', lambda m: None, 10)\n"
        "while pub.get_subscription_count() == 0:\n"
        "    rclpy.spin_once(b, timeout_sec=0.01)\n"
        "print(time.perf_counter() - t)"
    ),
}


def _python() -> str:
    return str(REPO / ".venv" / "bin" / "python") if (REPO / ".venv").exists() else sys.executable


def _cli() -> list[str]:
    """The command a user types: the venv's console script (else the same entry point)."""
    script = Path(_python()).parent / "planetary-rig"
    if script.exists():
        return [str(script)]
    return [_python(), "-c", "import sys; from planetary_ros.cli import main; sys.exit(main())"]


def one_run(tmp: Path, k: int) -> dict[str, float]:
    from planetary_ros.bag.reader import BagReader

    bag = tmp / f"run{k}"
    t0 = time.time_ns()
    out = subprocess.run(
        [*_cli(), "up", "rig", "--duration", "5", "--record", str(bag)],
        capture_output=True,
        text=True,
        timeout=180,
        check=False,
    )
    t_exit = time.time_ns()
    if out.returncode != 0:
        raise SystemExit(f"startup.py: up failed ({out.returncode}): {out.stderr[-2000:]}")
    reader = BagReader(bag)
    blocks = [m.log_time_ns for m in reader.messages([SIGNALS])]
    reports = [m.log_time_ns for m in reader.messages([REPORTS])]
    return {
        "wall_s": (t_exit - t0) / 1e9,
        "to_first_block_s": (blocks[0] - t0) / 1e9,
        "to_first_report_s": (reports[0] - t0) / 1e9,
        "last_block_to_exit_s": (t_exit - blocks[-1]) / 1e9,
    }


def piece(name: str, code: str | None) -> float:
    """Seconds the piece takes: printed by its code where it times itself (excluding the
    interpreter's start), else the whole process."""
    t = time.perf_counter()
    cmd = [*_cli(), "--help"] if code is None else [_python(), "-c", code]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=300, check=False)
    wall = time.perf_counter() - t
    if out.returncode != 0:
        raise SystemExit(f"startup.py: {name} failed: {out.stderr[-2000:]}")
    last = out.stdout.strip().splitlines()[-1] if out.stdout.strip() else ""
    try:
        return float(last)
    except ValueError:
        return wall


def main() -> int:
    breakdown_only = "--breakdown-only" in sys.argv[1:]
    result: dict[str, object] = {"runs": RUNS, "command": "up rig --duration 5 --record BAG"}
    if not breakdown_only:
        with tempfile.TemporaryDirectory(prefix="startup-bench-") as tmp:
            runs = [one_run(Path(tmp), k) for k in range(RUNS)]
        for key in runs[0]:
            values = [r[key] for r in runs]
            result[key] = {
                "median": round(statistics.median(values), 3),
                "min": round(min(values), 3),
                "max": round(max(values), 3),
            }
            print(
                f"{key:24s} median {statistics.median(values):6.2f} s  "
                f"({min(values):.2f}-{max(values):.2f})"
            )
    if "--runs-only" in sys.argv[1:]:
        print(json.dumps(result))
        return 0
    parts = {}
    for name, code in PIECES.items():
        values = [piece(name, code) for _ in range(RUNS)]
        parts[name] = round(statistics.median(values), 3)
        print(f"  {name:36s} {parts[name]:6.2f} s")
    result["breakdown_s"] = parts
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
