"""Which nodes a host runs (``--nodes``) and what one side of a split graph waits for from
the other: the watch, fed the graph's state with a given time."""

import pytest

from planetary_ros.errors import InputError
from planetary_ros.nodes.side import PeerWatch, Side, parse_side


def test_the_default_is_the_whole_graph_and_a_split_names_its_waits():
    whole = parse_side("all", record=False, foxglove=False)
    assert not whole.split and whole.wait_for_nodes() == ()
    rig = parse_side("simulator", record=False, foxglove=False)
    assert rig.split and rig.wait_for_nodes() == ("spectrum_analyser", "bag_recorder")
    assert parse_side("simulator", record=False, foxglove=False, wait_for="none").wait_for == ()
    room = parse_side("analyser,recorder,view", record=True, foxglove=True)
    assert room.split and not room.source_here and "foxglove" in room.roles
    assert parse_side("source", record=False, foxglove=False).source_here


@pytest.mark.parametrize(
    ("nodes", "record", "wait_for", "says"),
    [
        ("simulatr", False, "analyser", "'simulatr': expected all or one of"),
        ("analyser,recorder", False, "analyser", "the recorder needs --record BAG"),
        ("simulator", True, "analyser", "--record: 'given': --nodes simulator runs no recorder"),
        ("view", False, "analyser", "runs no node"),
        ("simulator", False, "simulator", "--wait-for: 'simulator': expected analyser"),
        (",", False, "analyser", "--nodes: ','"),
    ],
)
def test_a_side_refused_says_which_option_and_why(nodes, record, wait_for, says):
    with pytest.raises(InputError, match=says):
        parse_side(nodes, record=record, foxglove=False, wait_for=wait_for)


def _watch(timeout_s: float = 60.0) -> PeerWatch:
    side = parse_side("analyser,recorder", record=True, foxglove=False, peer_timeout_s=timeout_s)
    return PeerWatch(side, "the rig's side", started_s=100.0)


def test_a_peer_that_never_comes_ends_the_wait_after_the_timeout_with_one_line():
    w = _watch(30.0)
    assert w.update(100.0, False, {}) == ["waiting for the rig's side (at most 30 s)"]
    assert w.update(120.0, False, {}) == []  # said once
    assert not w.failure
    w.update(130.5, False, {})
    assert w.failure == "the rig's side: not there within 30 s"


def test_a_peer_gone_mid_run_is_waited_for_and_its_return_and_new_stream_said():
    w = _watch(30.0)
    assert w.update(101.0, True, {"stream_start_ns": "5"}) == ["the rig's side: there after 1.0 s"]
    assert w.update(110.0, False, {"stream_start_ns": "5"}) == [
        "the rig's side: gone; waiting up to 30 s for it to come back"
    ]
    assert w.update(125.0, False, {}) == [] and not w.failure
    back = w.update(128.0, True, {"stream_start_ns": "9"})
    assert back[0] == "the rig's side: back after 18.0 s"
    assert "a new stream" in back[1] and w.restarts == 1
    assert not w.done
    w.update(129.0, True, {"stream_start_ns": "9", "done": "true"})
    assert w.done
    # Done, the source's publisher leaving is the end of the run, not a loss.
    assert w.update(130.0, False, {"stream_start_ns": "9", "done": "true"}) == []
    w.update(200.0, False, {})
    assert not w.failure


def test_a_peer_gone_for_longer_than_the_timeout_fails_the_run():
    w = _watch(10.0)
    w.update(101.0, True, {})
    w.update(102.0, False, {})
    w.update(111.0, False, {})
    assert not w.failure
    w.update(112.5, False, {})
    assert w.failure == "the rig's side: gone for 10 s, not back"


def test_the_side_of_a_whole_graph_is_every_role_but_the_bridge():
    assert Side().roles == {"simulator", "analyser", "recorder", "view"}
