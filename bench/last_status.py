"""Benchmark: whether a source's last status crosses a lossy link before the source ends.

The consumers' host stops on the source's status saying its stream is whole (``done`` in its
``/diagnostics``): lost on the link and not repaired before the source ends, that host
waits for a source that has gone. Two network namespaces joined by a veth pair stand for
the rig's PC (``up rig --nodes simulator --network subnet``) and the monitoring PC (a
stand-in consumer, ``tests/helpers/source_status.py``: the analyser's name, the blocks best
effort, ``/diagnostics`` reliable); nftables drops a share of the packets each way at
random. Run as root, with nftables installed (``make setup-test``).

    .venv/bin/python bench/last_status.py                     # 12 runs of 3 s at 25 % loss
    .venv/bin/python bench/last_status.py --code /tmp/before  # the rig side from another tree

``--code DIR`` runs the rig's side (``up`` and its simulator, with their network profile)
from another checkout, with ``PYTHONPATH`` set to it; the stand-in is always this one's.
Per run: the rig side's exit status, and whether the stand-in got ``done`` within
``--wait`` seconds. The last line is a JSON object.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

# Only the two sides reach the subnet, inside the namespaces, by their own --network.
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))  # the test helper that makes the two hosts

from planetary_ros.nodes.network import Network
from tests.helpers.source_status import rig_side, wait_ready
from tests.helpers.two_hosts import two_hosts


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=12)
    ap.add_argument("--seconds", type=float, default=3.0, help="the simulator's duration [s]")
    ap.add_argument("--loss", type=int, default=25, help="packets dropped each way [%%]")
    ap.add_argument("--wait", type=float, default=30.0, help="the stand-in's wait [s]")
    ap.add_argument("--code", type=Path, default=REPO, help="the rig side's checkout")
    args = ap.parse_args()
    code = args.code.resolve()
    domain = os.environ.get("ROS_DOMAIN_ID", "0")
    rig_env = dict(os.environ, PYTHONPATH=str(code))
    runs = []
    with two_hosts() as hosts, tempfile.TemporaryDirectory(prefix="last-status-") as tmp:
        hosts.loss(args.loss)
        room_env = Network("subnet", (hosts.addr_a,), int(domain)).environment(
            dict(os.environ), Path(tmp)
        )
        for i in range(args.runs):
            room = subprocess.Popen(
                [*hosts.prefix("b"), sys.executable, "-m", "tests.helpers.source_status",
                 f"{args.wait:g}"],
                cwd=REPO, env=room_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                text=True,
            )  # fmt: skip
            try:
                wait_ready(room)
                rig = subprocess.run(
                    [*hosts.prefix("a"), sys.executable, "-m", "planetary_ros",
                     *rig_side(args.seconds, domain, hosts.addr_b)],
                    cwd=code, env=rig_env, capture_output=True, text=True, timeout=120,
                )  # fmt: skip
                room.communicate(timeout=args.wait + 60)
            finally:
                if room.poll() is None:
                    room.kill()
                    room.wait()
            done = room.returncode == 0
            runs.append({"rig_exit": rig.returncode, "done_arrived": done})
            print(f"run {i + 1}: rig exit {rig.returncode}, done arrived: {done}", flush=True)
    result = {
        "code": str(code),
        "loss_percent": args.loss,
        "seconds": args.seconds,
        "runs": len(runs),
        "done_arrived": sum(r["done_arrived"] for r in runs),
        "rig_failed": sum(r["rig_exit"] != 0 for r in runs),
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
