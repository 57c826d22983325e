"""Benchmark: the graph split across two hosts over a link, per Fast DDS transport and loss.

Two network namespaces joined by a veth pair stand for the rig's PC (``up --nodes
simulator``) and the monitoring PC (``up --nodes analyser,recorder,view --record``), both
``--network subnet`` (the traffic stays inside the namespaces); nftables on the rig's end
drops a share of the packets each way at random. Run as root, with nftables installed
(``make setup-test``).

    .venv/bin/python bench/network.py                      # 60 s a run, every choice
    .venv/bin/python bench/network.py --seconds 20 --transports udp-mtu,udp --loss 0,5
    .venv/bin/python bench/network.py --seconds 30 --loss 0 --cut 10   # a pulled cable
    .venv/bin/python bench/network.py --sample-rate 51200              # the stress rate

Figures per run: both sides' exit status (a side killed after the run's time plus 90 s is
``hung``), blocks in the bag and blocks named lost, windows the analyser dropped catching
up, the report latency p50/p95 (the recorder's receipt of a report less its window's end;
one machine, one clock), payload (the signal and encoder messages' bytes in the bag) and
bytes on the wire (both directions of the veth) per second, and CPU seconds of each side
(its supervisor and nodes). The last line is a JSON object of every run.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# Only the two sides reach the subnet, inside the namespaces, by their own --network.
os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))  # the test helper that makes the two hosts

from planetary_ros.bag import BagReader
from planetary_ros.msgs import topics
from tests.helpers.two_hosts import two_hosts


def _side(hosts, host: str, args: list[str], log: Path) -> subprocess.Popen:
    with log.open("w") as out:
        return subprocess.Popen(
            [*hosts.prefix(host), sys.executable, "-m", "planetary_ros", *args],
            cwd=REPO,
            stdout=out,
            stderr=subprocess.STDOUT,
        )


def _wait(proc: subprocess.Popen, deadline: float) -> tuple[str, float]:
    """The side's exit status (or ``hung``) and its CPU seconds with its children's."""
    while time.monotonic() < deadline:
        pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid:
            proc.returncode = os.waitstatus_to_exitcode(status)
            return str(proc.returncode), usage.ru_utime + usage.ru_stime
        time.sleep(0.2)
    proc.send_signal(signal.SIGKILL)
    _, _, usage = os.wait4(proc.pid, 0)
    return "hung", usage.ru_utime + usage.ru_stime


def run(
    transport: str,
    loss: int,
    seconds: float,
    domain: int,
    out: Path,
    cut_s: float = 0.0,
    rate_hz: float | None = None,
) -> dict:
    bag = out / f"{transport}-{loss}-{cut_s:g}-{rate_hz or 0:g}" / "bag"
    rate = ["--sample-rate", f"{rate_hz:g}"] if rate_hz else []
    bag.parent.mkdir(parents=True)
    common = ["--network", "subnet", "--domain", str(domain), "--transport", transport]
    with two_hosts() as hosts:
        if loss:
            hosts.loss(loss)
        before = hosts.packets()
        room = _side(
            hosts, "b",
            ["up", "rig", "--nodes", "analyser,recorder,view", "--record", str(bag),
             "--peer", hosts.addr_a, *common],
            bag.parent / "room.out",
        )  # fmt: skip
        rig = _side(
            hosts, "a",
            ["up", "rig", "--nodes", "simulator", "--duration", f"{seconds:g}",
             "--peer", hosts.addr_b, *common, *rate],
            bag.parent / "rig.out",
        )  # fmt: skip
        t0 = time.monotonic()
        if cut_s:
            time.sleep(seconds / 3)  # the scenario: a cable pulled a third into the run
            hosts.cut()
            time.sleep(cut_s)
            hosts.heal()
        deadline = t0 + seconds + cut_s + 90.0
        rig_status, rig_cpu = _wait(rig, deadline)
        room_status, room_cpu = _wait(room, deadline)
        after = hosts.packets()
    wire = sum(after[k] - before[k] for k in ("tx_bytes", "rx_bytes"))
    row = {
        "transport": transport,
        "loss_percent": loss,
        "cut_s": cut_s,
        "sample_rate_hz": rate_hz or "default",
        "rig_exit": rig_status,
        "room_exit": room_status,
        "rig_cpu_s": round(rig_cpu, 1),
        "room_cpu_s": round(room_cpu, 1),
    }
    try:
        reader = BagReader(bag)
    except Exception as exc:  # a side that hung may leave no readable bag
        return row | {"bag": f"unreadable: {exc}"}
    payload, latency, dropped = 0, [], None
    for m in reader.messages([topics.SIGNALS.name, topics.ENCODERS.name]):
        payload += len(m.data)
    for m in reader.messages([topics.TUNING_REPORT.name]):
        r = reader.decode(m)
        latency.append((m.log_time_ns - (r.window_end.sec * 10**9 + r.window_end.nanosec)) / 1e6)
    for m in reader.messages([topics.DIAGNOSTICS.name]):
        for s in reader.decode(m).status:
            if s.name.endswith("/spectrum_analyser"):
                dropped = {kv.key: kv.value for kv in s.values}.get("dropped_windows")
    latency.sort()
    lost = sum(x.lost for x in reader.losses if x.topic == topics.SIGNALS.name)
    return row | {
        "blocks": reader.topics[topics.SIGNALS.name].message_count
        if topics.SIGNALS.name in reader.topics
        else 0,
        "blocks_lost": lost,
        "reports": len(latency),
        "dropped_windows": dropped,
        "latency_p50_ms": round(latency[len(latency) // 2], 1) if latency else None,
        "latency_p95_ms": round(latency[int(0.95 * len(latency))], 1) if latency else None,
        "payload_kB_s": round(payload / seconds / 1e3, 1),
        "wire_kB_s": round(wire / seconds / 1e3, 1),
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seconds", type=float, default=60.0)
    p.add_argument("--transports", default="udp-mtu,udp,default,large_data")
    p.add_argument("--loss", default="0,1,5", help="percent of packets dropped each way")
    p.add_argument("--cut", type=float, default=0.0, help="cut the link this long [s]")
    p.add_argument("--sample-rate", type=float, help="the rig's sample rate [Hz] (up's default)")
    args = p.parse_args()
    domain = 150 + os.getpid() % 50
    out = Path(tempfile.mkdtemp(prefix="network-bench-"))
    rows = []
    for transport in args.transports.split(","):
        for loss in (int(x) for x in args.loss.split(",")):
            row = run(transport, loss, args.seconds, domain, out, args.cut, args.sample_rate)
            print(json.dumps(row), flush=True)
            rows.append(row)
    print(json.dumps({"seconds": args.seconds, "runs": rows, "logs": str(out)}))


if __name__ == "__main__":
    main()
