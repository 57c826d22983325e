"""The graph split across two hosts over a real (virtual) link: the simulator's side in one
network namespace, the analyser and recorder's in another, joined by a veth pair; faults
made on the link with nftables. What reliable QoS recovers must be recovered; what it
cannot must be named (the bag's loss record, ``DATA LOST``, exit status 3); no side hangs.

DDS traffic stays inside the test's namespaces (``--network subnet`` there only).
"""

from __future__ import annotations

import os
import re
import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

from planetary_ros.bag import BagReader
from planetary_ros.msgs import topics
from tests.helpers.two_hosts import TwoHosts, two_hosts

pytestmark = pytest.mark.ros

#: The run: 30 s of the rig, blocks of 50 ms, reports every 0.25 s after the first 2 s.
DURATION_S = 30.0
BLOCKS = 600
REPORTS = 113


@dataclass
class Sides:
    rig: subprocess.Popen
    room: subprocess.Popen
    rig_out: Path
    room_out: Path
    bag: Path


def _start(
    hosts: TwoHosts,
    processes,
    tmp_path: Path,
    *,
    rig_args: tuple[str, ...] = (),
    room_args: tuple[str, ...] = (),
    peer_timeout_s: float = 60.0,
) -> Sides:
    domain = os.environ["ROS_DOMAIN_ID"]
    common = ("--network", "subnet", "--domain", domain, "--peer-timeout", f"{peer_timeout_s:g}")
    bag = tmp_path / "bag"
    room_out, rig_out = tmp_path / "room.out", tmp_path / "rig.out"
    with room_out.open("w") as out:
        room = processes.cli(
            "up", "rig", "--nodes", "analyser,recorder,view", "--record", str(bag),
            "--peer", hosts.addr_a, *common, *room_args,
            prefix=hosts.prefix("b"), stdout=out, stderr=subprocess.STDOUT,
        )  # fmt: skip
    with rig_out.open("w") as out:
        rig = processes.cli(
            "up", "rig", "--nodes", "simulator", "--duration", f"{DURATION_S:g}",
            "--peer", hosts.addr_b, *common, *rig_args,
            prefix=hosts.prefix("a"), stdout=out, stderr=subprocess.STDOUT,
        )  # fmt: skip
    return Sides(rig, room, rig_out, room_out, bag)


def _wait_for(path: Path, text: str, timeout_s: float = 90.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if text in path.read_text(errors="replace"):
            return
        time.sleep(0.2)
    raise AssertionError(f"{text!r} not in {path}:\n{path.read_text(errors='replace')}")


def _streaming(sides: Sides) -> None:
    """Until the consumers' side has seen the rig's side (its stream then starts)."""
    _wait_for(sides.room_out, "the rig's side (rig_simulator, publishing /rig/signals): there")


def _end(sides: Sides, timeout_s: float = 240.0) -> tuple[str, str]:
    for proc in (sides.rig, sides.room):
        proc.wait(timeout_s)
    return sides.rig_out.read_text(), sides.room_out.read_text()


def _logs(sides: Sides) -> str:
    return "\n".join(
        f"--- {f.name}\n{f.read_text(errors='replace')[-3000:]}"
        for f in sorted(sides.bag.parent.glob("bag.logs/*.log"))
    )


def _latency_ms(bag: Path) -> list[float]:
    """Each tuning report's latency in the bag: its arrival less its window's end."""
    reader = BagReader(bag)
    out = []
    for m in reader.messages([topics.TUNING_REPORT.name]):
        r = reader.decode(m)
        end_ns = r.window_end.sec * 1_000_000_000 + r.window_end.nanosec
        out.append((m.log_time_ns - end_ns) / 1e6)
    return out


def _analyser(reader: BagReader) -> dict[str, str]:
    """The analyser's last diagnostics in the bag."""
    last: dict[str, str] = {}
    for m in reader.messages([topics.DIAGNOSTICS.name]):
        for status in reader.decode(m).status:
            if status.name.endswith("/spectrum_analyser"):
                last = {kv.key: kv.value for kv in status.values}
    return last


def _whole(sides: Sides, rig: str, room: str, behind: bool = False) -> BagReader:
    """Both sides ended 0, and the bag holds every block and the reports of one host
    (``behind``: an analyser that caught up on a backlog skips stale windows, counted)."""
    assert sides.rig.returncode == 0, rig + _logs(sides)
    assert sides.room.returncode == 0, room + _logs(sides)
    reader = BagReader(sides.bag)
    counts = {t: i.message_count for t, i in reader.topics.items()}
    assert counts[topics.SIGNALS.name] == BLOCKS, counts
    assert counts[topics.ENCODERS.name] == BLOCKS, counts
    assert not [x for x in reader.losses if x.lost], [x.describe() for x in reader.losses]
    reports = counts[topics.TUNING_REPORT.name]
    dropped = int(_analyser(reader)["dropped_windows"])
    assert reports + dropped == REPORTS, (counts, dropped)
    assert dropped == 0 or behind, dropped
    assert "DATA LOST" not in room
    assert "verdict on the law: confirmed" in room
    return reader


def test_the_graph_split_across_two_hosts_records_every_block(processes, tmp_path):
    with two_hosts() as hosts:
        sides = _start(hosts, processes, tmp_path)
        rig, room = _end(sides)
        link = hosts.packets()
    _whole(sides, rig, room)
    # Each side said what it waited for and what it runs; the data crossed the link.
    assert "here: simulator" in rig and "subnet, domain" in rig and "udp-mtu" in rig
    assert "waiting for the consumers' side" in rig
    assert "here: analyser, recorder, view" in room
    assert link["tx_bytes"] > 20e6, link  # 30 s of blocks went over the veth, not shm
    # The rig's side sees the reports too (they come back over the link).
    assert re.search(r"tuning reports 11[0-3]", rig), rig


@pytest.mark.parametrize("percent", [1, 5])
def test_random_loss_on_the_link_is_recovered_whole(processes, tmp_path, percent):
    with two_hosts() as hosts:
        hosts.loss(percent)
        sides = _start(hosts, processes, tmp_path)
        rig, room = _end(sides)
    _whole(sides, rig, room)
    latency = sorted(_latency_ms(sides.bag))
    p50, p95 = latency[len(latency) // 2], latency[int(0.95 * len(latency))]
    print(f"{percent} % loss: report latency p50 {p50:.0f} ms, p95 {p95:.0f} ms")


def test_a_10_s_cut_is_recovered_from_the_history(processes, tmp_path):
    with two_hosts() as hosts:
        sides = _start(hosts, processes, tmp_path)
        _streaming(sides)
        time.sleep(8.0)  # the scenario: a cable pulled 8 s into the stream, for 10 s
        hosts.cut()
        time.sleep(10.0)
        hosts.heal()
        rig, room = _end(sides)
    reader = _whole(sides, rig, room, behind=True)
    assert _analyser(reader)["gaps"] == "0"
    # The silence and the recovery are said, with how long it took.
    assert re.search(r"rig_simulator, publishing /rig/signals\): silent for", room), room
    assert re.search(r"heard again after \d+\.\d s of silence", room), room
    recorder = (sides.bag.parent / "bag.logs" / "bag_recorder.log").read_text()
    assert re.search(r"/rig/signals: receiving again after \d+\.\d s of silence", recorder)


def test_a_cut_longer_than_the_history_is_named_as_lost(processes, tmp_path):
    with two_hosts() as hosts:
        sides = _start(hosts, processes, tmp_path, rig_args=("--history", "3"))
        _streaming(sides)
        time.sleep(6.0)
        hosts.cut()
        time.sleep(10.0)  # more than the 3 s the rig keeps
        hosts.heal()
        rig, room = _end(sides)
    assert sides.rig.returncode == 0, rig + _logs(sides)
    assert sides.room.returncode == 3, room + _logs(sides)
    assert "DATA LOST: /rig/signals:" in room, room
    reader = BagReader(sides.bag)
    loss = next(x for x in reader.losses if x.topic == topics.SIGNALS.name)
    assert loss.lost > 0 and loss.gaps, loss.describe()
    # Held plus named lost is every block: nothing is silently missing.
    assert reader.topics[topics.SIGNALS.name].message_count + loss.lost == BLOCKS
    info = subprocess.run(
        ["python", "-m", "planetary_ros", "info", str(sides.bag)],
        capture_output=True,
        text=True,
    )
    assert "lost" in info.stdout and "/rig/signals" in info.stdout, info.stdout


def test_the_rig_side_started_again_is_followed_and_said(processes, tmp_path):
    with two_hosts() as hosts:
        sides = _start(hosts, processes, tmp_path)
        _streaming(sides)
        time.sleep(5.0)
        sides.rig.kill()  # the rig's PC goes down: its supervisor and nodes die with it
        sides.rig.wait(30)
        rig_out = tmp_path / "rig2.out"
        domain = os.environ["ROS_DOMAIN_ID"]
        with rig_out.open("w") as out:
            again = processes.cli(
                "up", "rig", "--nodes", "simulator", "--duration", f"{DURATION_S:g}",
                "--network", "subnet", "--domain", domain, "--peer", hosts.addr_b,
                prefix=hosts.prefix("a"), stdout=out, stderr=subprocess.STDOUT,
            )  # fmt: skip
        again.wait(240)
        sides.room.wait(240)
        room = sides.room_out.read_text()
    assert again.returncode == 0, rig_out.read_text()
    assert "a new stream (the source started again)" in room, room + _logs(sides)
    assert room.count("a new stream") == 1, room
    assert sides.room.returncode == 0, room + _logs(sides)
    recorder = (sides.bag.parent / "bag.logs" / "bag_recorder.log").read_text()
    assert re.search(r"/rig/signals: a new stream \(block 0 after \d+\)", recorder), recorder
    # The first stream up to the kill, then the second whole: nothing named lost.
    reader = BagReader(sides.bag)
    held = reader.topics[topics.SIGNALS.name].message_count
    assert BLOCKS < held < 2 * BLOCKS, held
    loss = next(x for x in reader.losses if x.topic == topics.SIGNALS.name)
    assert loss.restarts == 1 and not loss.gaps, loss.describe()


def test_the_sources_last_status_crosses_a_lossy_link(processes, tmp_path):
    """The status saying the stream is whole is what the consumers' host stops on: lost on
    the way, that host waits for a source that has gone (exit 3 after the peer timeout).
    At a quarter of the packets lost, the source must still get it across before it ends
    (three short runs: a source that did not wait for it failed about two runs in five)."""
    from planetary_ros.nodes.network import Network
    from tests.helpers.source_status import rig_side, wait_ready

    domain = os.environ["ROS_DOMAIN_ID"]
    with two_hosts() as hosts:
        hosts.loss(25)
        env = Network("subnet", (hosts.addr_a,), int(domain)).environment(
            dict(os.environ), tmp_path / "dds"
        )
        for run in range(3):
            room = processes.start(
                "-m", "tests.helpers.source_status", "60",
                prefix=hosts.prefix("b"), env=env, stderr=subprocess.STDOUT,
            )  # fmt: skip
            line = wait_ready(room)
            assert line.strip() == "ready", line
            rig = processes.cli(
                *rig_side(4.0, domain, hosts.addr_b),
                prefix=hosts.prefix("a"), stderr=subprocess.STDOUT,
            )  # fmt: skip
            rig_out, _ = rig.communicate(timeout=120)
            room_out, _ = room.communicate(timeout=90)
            assert rig.returncode == 0, rig_out
            assert room.returncode == 0, f"run {run + 1}: {room_out}"
            assert "blocks_published 80 done true" in room_out, room_out
