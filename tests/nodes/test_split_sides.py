"""One side of a split graph alone on this machine (localhost): a peer that never comes
ends the wait with one line, and Ctrl-C ends a waiting side cleanly, its bag closed."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import time

import pytest

from planetary_ros.bag import BagReader

pytestmark = pytest.mark.ros


def test_the_consumers_side_without_a_rig_ends_after_its_timeout_with_one_line(tmp_path, processes):
    bag = tmp_path / "bag"
    room = processes.cli(
        "up", "rig", "--nodes", "analyser,recorder,view", "--record", str(bag),
        "--peer-timeout", "4",
    )  # fmt: skip
    out, err = room.communicate(timeout=120)
    assert room.returncode == 1, out + err
    other = "the rig's side (rig_simulator, publishing /rig/signals)"
    assert f"waiting for {other} (at most 4 s)" in out
    errors = [x for x in err.splitlines() if x.startswith("planetary-rig: error:")]
    assert errors == [f"planetary-rig: error: {other}: not there within 4 s"], err
    # The recorder was stopped in order: its bag is closed and reads back, empty.
    assert (bag / "metadata.yaml").is_file()
    signals = BagReader(bag).topics.get("/rig/signals")
    assert signals is None or signals.message_count == 0


def test_the_rig_side_without_consumers_ends_after_its_timeout_and_streams_nothing(
    tmp_path, processes
):
    rig = processes.cli("up", "rig", "--nodes", "simulator", "--peer-timeout", "4")
    out, err = rig.communicate(timeout=120)
    assert rig.returncode == 1, out + err
    assert "subscribers spectrum_analyser, bag_recorder of /rig/signals): not there" in err
    assert re.search(r"blocks published (0|\?) ", out), out  # it never streamed


def test_ctrl_c_ends_a_side_that_waits_for_its_peer(tmp_path, processes):
    bag = tmp_path / "bag"
    room = processes.cli(
        "up", "rig", "--nodes", "analyser,recorder,view", "--record", str(bag),
        stdout=subprocess.PIPE, start_new_session=True,
    )  # fmt: skip
    deadline = time.monotonic() + 60
    log = tmp_path / "bag.logs" / "bag_recorder.log"
    while time.monotonic() < deadline and not (log.exists() and "recording" in log.read_text()):
        time.sleep(0.2)
    os.killpg(room.pid, signal.SIGINT)
    out, err = room.communicate(timeout=60)
    assert room.returncode == 130, out + err
    assert (bag / "metadata.yaml").is_file()
