"""When the ROS source gives a foreign topic up: after ``STALL_S`` of silence while another
topic delivers, counted from when they deliver again after a pause of every topic (a
stalled link or driver), not through it. The node's check, on a fake node and clock."""

from types import SimpleNamespace

import pytest

pytestmark = pytest.mark.ros


def test_a_topic_is_given_up_only_for_silence_while_another_delivers(monkeypatch):
    import planetary_ros.nodes.ros_source as rs

    clock = [0.0]
    monkeypatch.setattr(rs, "time", SimpleNamespace(monotonic=lambda: clock[0]))
    given_up: list[int] = []
    node = SimpleNamespace(
        _heard={},
        _start=0.0,
        _delivering_since=None,
        _stalled_logged=set(),
        topic_wait_s=10.0,
        map=SimpleNamespace(
            topics=[SimpleNamespace(topic="/imu/sun1"), SimpleNamespace(topic="/daq/block")]
        ),
        stream=SimpleNamespace(
            origin_ns=1,
            period_s=lambda i: 0.1,
            release=lambda i: [],
            stall=lambda i: given_up.append(i) or [],
        ),
        get_logger=lambda: SimpleNamespace(warning=lambda line: None),
        _publish=lambda blocks: None,
        _log_losses=lambda: None,
    )

    def at(t: float, *delivering: int) -> None:
        clock[0] = t
        for i in delivering:
            node._heard[i] = t
        rs.RosSource._check_stalls(node)

    for k in range(100):  # both deliver for 10 s
        at(0.1 * (k + 1), 0, 1)
    for t in (11.0, 13.0, 15.0, 17.0):  # then both are silent: a pause, nothing given up
        at(t)
    at(17.5, 0)  # the Imu comes back first...
    at(17.6, 0)
    at(18.5, 0, 1)  # ...the blocks a second later: they were not given up meanwhile
    assert given_up == []
    for k in range(30):  # now the blocks fall silent while the Imu delivers, for 3 s
        at(18.6 + 0.1 * k, 0)
    assert given_up == [1]  # after STALL_S of that silence, once
