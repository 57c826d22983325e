"""Benchmark: a soak of the live graph at the stress rate, for lost blocks and memory.

`planetary-rig up rig --sample-rate 51200 --record BAG` (26 channels at 51.2 kHz, both
encoders, the analyser, the recorder), for ``SOAK_MIN`` minutes (5). Every 5 s the resident
memory (VmRSS, /proc) of each node process is sampled. Figures: blocks the rig published
against the signal and encoder blocks in the bag (lost: must be 0), the gaps the recorder
found, `up`'s exit status, and per node its RSS at the first minute and at the end and its
growth over the run after the first minute (least-squares slope, kB/s), with the bag's size.

    .venv/bin/python bench/soak.py          # SOAK_MIN=1 for a short run

The last line is a JSON object.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("ROS_DOMAIN_ID", str(101 + os.getpid() % 100))

import numpy as np

from planetary_ros.bag import BagReader
from planetary_ros.msgs.topics import ENCODERS, SIGNALS

NODES = ("rig_simulator", "spectrum_analyser", "bag_recorder")
RATE_HZ = 51200.0
SAMPLE_S = 5.0


def children(parent: int) -> dict[str, int]:
    """The node processes under ``parent``, by node name."""
    out = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            ppid = int((entry / "stat").read_text().rsplit(")", 1)[1].split()[1])
            cmd = (entry / "cmdline").read_bytes().decode(errors="replace")
        except OSError:
            continue
        if ppid == parent:
            for n in NODES:
                if f"planetary_ros.nodes.{n}" in cmd:
                    out[n] = int(entry.name)
    return out


def rss_kb(pid: int) -> int | None:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except OSError:
        return None
    return None


def main() -> None:
    minutes = float(os.environ.get("SOAK_MIN", "5"))
    seconds = minutes * 60
    bag = Path(tempfile.mkdtemp(prefix="soak-")) / "bag"
    cmd = [
        sys.executable,
        "-m",
        "planetary_ros",
        "up",
        "rig",
        "--duration",
        f"{seconds:g}",
        "--sample-rate",
        f"{RATE_HZ:g}",
        "--record",
        str(bag),
    ]
    up = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    samples: dict[str, list[tuple[float, int]]] = {n: [] for n in NODES}
    t0 = time.monotonic()
    pids: dict[str, int] = {}
    while up.poll() is None:
        time.sleep(SAMPLE_S)
        pids = {**pids, **children(up.pid)}
        for name, pid in pids.items():
            kb = rss_kb(pid)
            if kb is not None:
                samples[name].append((time.monotonic() - t0, kb))
    err = up.stderr.read() if up.stderr else ""
    reader = BagReader(bag)
    expected = round(seconds / 0.05)
    blocks = {
        t: len({reader.decode(m).sequence for m in reader.messages([t])})
        for t in (SIGNALS.name, ENCODERS.name)
    }
    memory = {}
    for name, pts in samples.items():
        late = [(t, kb) for t, kb in pts if t >= 60.0] or pts
        if len(late) < 2:
            continue
        t, kb = np.array(late, dtype=float).T
        slope = float(np.polyfit(t, kb, 1)[0])
        memory[name] = {
            "rss_mb_first_minute": round(late[0][1] / 1024, 1),
            "rss_mb_end": round(late[-1][1] / 1024, 1),
            "growth_kb_per_s": round(slope, 2),
        }
    size_mb = sum(f.stat().st_size for f in bag.glob("*.mcap")) / 1e6
    result = {
        "minutes": minutes,
        "sample_rate_hz": RATE_HZ,
        "up_exit": up.returncode,
        "blocks_expected": expected,
        "blocks_in_bag": blocks,
        "lost_blocks": {t: expected - n for t, n in blocks.items()},
        "recorder_gaps": [loss.to_dict() for loss in reader.losses if loss.lost],
        "memory": memory,
        "bag_mb": round(size_mb, 1),
        "errors": [ln for ln in err.splitlines() if "error" in ln.lower()][:5],
    }
    for t, n in blocks.items():
        print(f"{t}: {n} of {expected} blocks in the bag")
    for name, m in memory.items():
        print(
            f"{name}: RSS {m['rss_mb_first_minute']} MB after the first minute, "
            f"{m['rss_mb_end']} MB at the end, {m['growth_kb_per_s']:+.2f} kB/s"
        )
    print(json.dumps(result))


if __name__ == "__main__":
    main()
