"""Benchmark: the Foxglove bridge on the live rig, with and without a connected viewer.

The rig at 25.6 kHz with all 26 channels (the model's reference channels on) and both
encoders, the spectrum analyser, the recorder and the ``foxglove_bridge``, each its own
process, for ``FOX_BENCH_S`` seconds (60) twice: with no client, then with Foxglove's own
client (tools/foxglove/ws_client.mjs: @foxglove/ws-protocol, every channel subscribed and
decoded) connected throughout. Figures: the bridge's CPU while streaming (percent of one
core, from /proc), messages the bridge dropped (its diagnostics: target 0 on loopback),
messages the client received per topic, and the rig's lost blocks (sequence numbers missing
from the recorded bag: must be 0 either way).

    .venv/bin/python bench/foxglove.py          # FOX_BENCH_S=20 for a shorter run

The last line is a JSON object.
"""

from __future__ import annotations

import json
import os
import shutil
import socket
import subprocess
import tempfile
import time
from pathlib import Path

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("ROS_DOMAIN_ID", str(101 + os.getpid() % 100))

from planetary_ros.bag import BagReader
from planetary_ros.msgs.topics import SIGNALS
from planetary_ros.nodes.supervisor import Graph, NodeSpec

REPO = Path(__file__).resolve().parents[1]
CLIENT = REPO / "tools" / "foxglove" / "ws_client.mjs"


def cpu_s(pid: int) -> float:
    with open(f"/proc/{pid}/stat") as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def dropped(log: Path) -> int | None:
    """Messages the bridge dropped, from its closing log line."""
    for line in reversed(log.read_text(errors="replace").splitlines()):
        if "Foxglove bridge closed:" in line:
            return sum(int(part.split(")")[0]) for part in line.split("dropped ")[1:])
    return None


def run(seconds: float, with_client: bool) -> dict:
    out = Path(tempfile.mkdtemp(prefix="foxglove-bench-")) / "bag"
    port = free_port()
    client = None
    with Graph(out.parent / "logs") as graph:
        graph.start(NodeSpec("spectrum_analyser"))
        graph.start(NodeSpec("bag_recorder", {"out": str(out)}))
        bridge = graph.start(NodeSpec("foxglove_bridge", {"port": port}))
        if with_client:
            client = subprocess.Popen(
                [
                    shutil.which("node") or "node",
                    str(CLIENT),
                    f"ws://127.0.0.1:{port}",
                    str(seconds - 4),
                ],
                stdout=subprocess.PIPE,
                text=True,
            )
        sim = graph.start(
            NodeSpec(
                "rig_simulator",
                {"duration_s": seconds, "reference_channels": True, "wait_for_subscribers": 3},
            )
        )
        time.sleep(3.0)  # start-up (imports, numba) is over once blocks flow
        t0, c0 = time.monotonic(), cpu_s(bridge.proc.pid)
        while sim.proc.poll() is None:
            time.sleep(0.2)
            c1, t1 = cpu_s(bridge.proc.pid), time.monotonic()
        bridge_pct = 100 * (c1 - c0) / (t1 - t0)
        time.sleep(1.0)
    received = {}
    if client is not None:
        got = json.loads(client.communicate(timeout=120)[0])
        received = {t: v["count"] for t, v in got["topics"].items()}
    reader = BagReader(out)
    seqs = {reader.decode(m).sequence for m in reader.messages([SIGNALS.name])}
    expected = round(seconds / 0.05)
    return {
        "client": with_client,
        "bridge_cpu_percent": round(bridge_pct, 1),
        "bridge_dropped": dropped(out.parent / "logs" / "foxglove_bridge.log"),
        "client_received": received,
        "blocks_expected": expected,
        "lost_blocks": expected - len(seqs),
    }


def main() -> None:
    seconds = float(os.environ.get("FOX_BENCH_S", "60"))
    results = [run(seconds, False), run(seconds, True)]
    for r in results:
        print(
            f"client {r['client']}: bridge {r['bridge_cpu_percent']} % of a core, dropped "
            f"{r['bridge_dropped']}, lost blocks {r['lost_blocks']}"
        )
    print(
        json.dumps({"seconds": seconds, "sample_rate_hz": 25600.0, "channels": 26, "runs": results})
    )


if __name__ == "__main__":
    main()
