"""What the live benchmarks (pipeline.py, monitor.py) measure of a running graph: each
process's CPU seconds from /proc, in all and while the source streams."""

from __future__ import annotations

import os
import subprocess
import time
from collections.abc import Callable


def cpu_s(pid: int) -> float:
    """User plus system CPU seconds of process ``pid`` so far."""
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def sample(graph, cpu: dict[str, float], others: dict[str, subprocess.Popen] | None = None) -> None:
    """Each live process's CPU seconds into ``cpu``: the graph's nodes and ``others``."""
    procs = {name: child.proc for name, child in graph.children.items()} | (others or {})
    for name, proc in procs.items():
        if proc.poll() is None:
            cpu[name] = cpu_s(proc.pid)


def watch(
    executor,
    graph,
    source,
    streaming: Callable[[], bool],
    cpu: dict[str, float],
    others: dict[str, subprocess.Popen] | None = None,
) -> dict[str, float]:
    """Spin ``executor`` until the ``source`` node exits, sampling CPU into ``cpu``; the
    percent of one core each process used from the moment ``streaming()`` first held
    (start-up, imports and compiles, left out)."""
    steady: dict[str, float] = {}
    steady_t0 = 0.0
    while source.proc.poll() is None:
        executor.spin_once(timeout_sec=0.1)
        sample(graph, cpu, others)
        if streaming() and not steady:
            steady = dict(cpu)
            steady_t0 = time.monotonic()
    steady_s = time.monotonic() - steady_t0
    return {k: round(100 * (cpu[k] - steady[k]) / steady_s, 1) for k in steady}
