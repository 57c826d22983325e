"""The live Foxglove bridge, with Foxglove's own WebSocket client: `up rig --foxglove PORT`
serves every rig topic raw with its ros2msg schema, a client decodes them at the rate they
are published, and a client that stalls and drops away costs the rig and its bag nothing.
The client is tools/foxglove/ws_client.mjs (@foxglove/ws-protocol, @foxglove/rosmsg2-
serialization); these tests never skip."""

import socket

import pytest

from planetary_ros.bag import BagReader
from planetary_ros.msgs import topics
from tests.helpers.cli import REPO
from tests.helpers.foxglove import assert_foxglove_reads, run_client

pytestmark = [pytest.mark.ros, pytest.mark.timeout(240)]

CLIENT = REPO / "tools" / "foxglove" / "ws_client.mjs"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _client(port: int, *args: str) -> dict:
    return run_client(CLIENT, f"ws://127.0.0.1:{port}", *args)[1]


def test_a_foxglove_client_decodes_every_rig_topic_at_its_rate(processes, tmp_path):
    port = _free_port()
    bag = tmp_path / "run"
    up = processes.cli(
        "up", "rig", "--duration", "12", "--foxglove", str(port), "--record", str(bag)
    )
    got = _client(port, "5")
    assert not got["errors"], got
    served = got["topics"]
    for t in (
        topics.SIGNALS,
        topics.ENCODERS,
        topics.RIG_INFO,
        topics.TUNING_REPORT,
        *topics.SPECTRA,
    ):
        assert t.name in served, sorted(served)
        assert served[t.name]["schema_name"] == t.msgtype
        assert (served[t.name]["schema_encoding"], served[t.name]["encoding"]) == ("ros2msg", "cdr")
    # 50 ms blocks: 20 a second, decoded by Foxglove's deserializer (a busy machine can make
    # the real-time rig lag and catch up inside the 5 s: a quarter either way).
    rates = {t: v.get("rate_hz") for t, v in served.items()}
    assert served[topics.SIGNALS.name]["rate_hz"] == pytest.approx(20.0, rel=0.25), rates
    assert served[topics.ENCODERS.name]["rate_hz"] == pytest.approx(20.0, rel=0.25), rates
    first = served[topics.SIGNALS.name]["first"]
    assert first["sample_rate_hz"] == 25600 and "sun1_acc_x" in first["channel_names"]
    assert served[topics.RIG_INFO.name]["first"]["config_name"] == "rig"
    assert served[topics.TUNING_REPORT.name]["count"] >= 5
    # Each spectrum once a second (spectrum_interval_s), with its judged lines marked.
    for t in topics.SPECTRA:
        assert served[t.name]["count"] >= 2, rates
        spectrum = served[t.name]["first"]
        assert (spectrum["member"], spectrum["direction"]) == tuple(
            t.name.rsplit("/")[-1].split("_")
        )
        # Every judged line under the band's edge: 15 of stage 1, 16 of stage 2.
        assert len(spectrum["lines"]) == 31 and spectrum["order_tracked"] is True
    assert up.wait(120) == 0, up.stderr.read()
    assert_foxglove_reads(bag)


def test_a_stalled_client_costs_the_rig_and_its_bag_nothing(processes, tmp_path):
    port = _free_port()
    bag = tmp_path / "run"
    up = processes.cli(
        "up", "rig", "--duration", "8", "--foxglove", str(port), "--record", str(bag)
    )
    got = _client(port, "1", "--stall", "4")  # stops reading for 4 s, then drops away
    assert got["stalled_s"] == 4
    assert up.wait(120) == 0, up.stderr.read()
    reader = BagReader(bag)
    seqs = [reader.decode(m).sequence for m in reader.messages([topics.SIGNALS.name])]
    assert seqs == list(range(160))  # 8 s of 50 ms blocks, none lost


def test_play_to_foxglove_with_sim_time_and_the_latched_rig_info(processes):
    """`play BAG --foxglove PORT --clock`: the bag's topics reach the client decoded, the
    latched rig info too (sent again to a client that subscribes late), and the bag's sim
    time arrives through Foxglove's time capability."""
    port = _free_port()
    # Looped: the 2 s bag must still be playing when the client has connected and subscribed.
    play = processes.cli("play", "bags/rig_clean", "--foxglove", str(port), "--clock", "--loop")
    got = _client(port, "1.5")
    assert not got["errors"], got
    served = got["topics"]
    assert served[topics.RIG_INFO.name]["count"] >= 1
    assert served[topics.RIG_INFO.name]["first"]["config_name"] == "rig"
    assert served[topics.SIGNALS.name]["count"] >= 12  # 20 a second in the bag
    assert got["time_messages"] >= 10
    processes.stop(play)  # Ctrl-C: the player ends cleanly, the bridge with it
    assert play.returncode == 0, play.stderr.read()
