"""Benchmark: a sweep on Dask, with 1 and with 2 worker processes on this machine.

Points: the rig at 16 speeds (1400-2900 rpm), measured-like (seeded errors and noise), each
2.2 s simulated at 12.8 kHz and its first 2 s window analysed, the default sweep point.
Each worker count runs the same points into a fresh folder on a local cluster of that many
worker processes: the throughput is timed on the running cluster (its start, a few
seconds of worker processes importing the package, is reported apart). Also: the
scheduling overhead per task (a no-op's round trip on the running cluster) and each
worker's peak resident memory (the tasks report their process's max RSS).

    .venv/bin/python bench/sweep.py

The last line is a JSON object: points per minute with 1 and 2 workers, their ratio, the
CPU seconds a point costs, the per-task overhead [ms] and the peak RSS per worker [MB].
"""

from __future__ import annotations

from planetary_ros.process_setup import one_blas_thread

one_blas_thread()

import csv
import json
import tempfile
import time
from pathlib import Path

from planetary_ros.runs.sweep import SweepSettings, local_cluster, run_sweep, sweep_points

SPEEDS = [1400.0 + 100.0 * i for i in range(16)]


def _noop() -> int:
    return 0


def overhead_ms(address: str, tasks: int = 200) -> float:
    """A no-op task's round trip through the scheduler, per task, submitted one by one."""
    from distributed import Client

    with Client(address) as c:
        c.submit(_noop, pure=False).result()
        t0 = time.perf_counter()
        for _ in range(tasks):
            c.submit(_noop, pure=False).result()
        return (time.perf_counter() - t0) / tasks * 1e3


def main() -> None:
    points = sweep_points(["rig"], SPEEDS, None, [0], SweepSettings(), measured_like=True)
    out: dict[str, object] = {"points": len(points)}
    # Warm numba's on-disk cache once, so neither run pays the compile.
    with tempfile.TemporaryDirectory() as tmp:
        run_sweep(points[:1], tmp, serial=True)
    from distributed import Client

    for workers in (1, 2):
        t0 = time.perf_counter()
        cluster = local_cluster(workers)
        with Client(cluster) as c:
            c.run(lambda: __import__("planetary_ros.runs.sweep"))
        out[f"cluster_start_s_{workers}"] = round(time.perf_counter() - t0, 2)
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            run_sweep(points, tmp, scheduler=cluster.scheduler_address)
            wall = time.perf_counter() - t0
            rows = list(csv.DictReader((Path(tmp) / "timing.csv").open()))
        if workers == 2:
            out["overhead_ms_per_task"] = round(overhead_ms(cluster.scheduler_address), 2)
        cluster.close()
        out[f"points_per_minute_{workers}"] = round(60 * len(points) / wall, 2)
        out[f"wall_s_{workers}"] = round(wall, 2)
        cpu = [float(r["cpu_s"]) for r in rows]
        out[f"cpu_s_per_point_{workers}"] = round(sum(cpu) / len(cpu), 3)
        peak: dict[str, float] = {}
        for r in rows:
            peak[r["pid"]] = max(peak.get(r["pid"], 0.0), float(r["peak_rss_mb"]))
        out[f"peak_rss_mb_per_worker_{workers}"] = sorted(round(v) for v in peak.values())
        print(
            f"{workers} worker(s): {len(points)} points in {wall:.1f} s "
            f"({out[f'points_per_minute_{workers}']} a minute)",
            flush=True,
        )
    out["speedup_2_over_1"] = round(
        out["points_per_minute_2"] / out["points_per_minute_1"],
        2,  # type: ignore[operator]
    )
    print(json.dumps(out))


if __name__ == "__main__":
    main()
