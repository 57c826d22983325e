"""When the ROS source ends a run whose drivers left the graph: no mapped topic with a
publisher for ``topic_wait_s``; not a topic that is merely silent, nor drivers whose last
messages are still being taken, nor drivers that come back within it. The node's check, on
a fake node and clock."""

from types import SimpleNamespace

import pytest

pytestmark = pytest.mark.ros


def _node(publishers: dict[str, int], log: list[str]) -> SimpleNamespace:
    from planetary_ros.nodes.rig_outputs import Absence

    finished: list[bool] = []
    node = SimpleNamespace(
        _drivers=Absence(20.0),
        _subs=[object()],  # subscribed: the drivers are watched
        _done=False,
        _heard={},
        topic_wait_s=20.0,
        map=SimpleNamespace(topics=[SimpleNamespace(topic=t) for t in publishers]),
        count_publishers=lambda topic: publishers[topic],
        out=SimpleNamespace(published=29, block_s=0.1),
        stop=SimpleNamespace(exit_code=0),
        get_logger=lambda: SimpleNamespace(
            warning=lambda line: log.append("W " + line),
            info=lambda line: log.append("I " + line),
            error=lambda line: log.append("E " + line),
        ),
        finished=finished,
    )

    def finish() -> None:
        node.out.published = 30  # the blocks still open, handed on
        finished.append(True)

    node._finish = finish
    node._data_s = lambda: node.out.published * node.out.block_s
    return node


def test_drivers_gone_for_the_topic_wait_end_the_run_short(monkeypatch):
    import planetary_ros.nodes.ros_source as rs

    clock = [0.0]
    monkeypatch.setattr(rs, "time", SimpleNamespace(monotonic=lambda: clock[0]))
    publishers = {"/daq/block": 1, "/imu/sun1": 1}
    log: list[str] = []
    node = _node(publishers, log)

    def at(t: float) -> None:
        clock[0] = t
        rs.RosSource._watch_publishers(node)

    node._heard = {0: 0.5, 1: 0.5}  # both topics delivered until 0.5 s
    at(1.0)
    publishers["/daq/block"] = 0  # one topic's publisher gone: the stall check's business
    at(2.0)
    assert log == [] and node._drivers.since_s is None
    publishers["/imu/sun1"] = 0  # now none: the drivers left...
    node._heard[1] = 1.5  # ...with their last messages still being taken until 1.5 s
    at(3.0)
    assert log == []  # heard 1.5 s ago: not gone yet
    at(3.6)  # silent over STALL_S (2 s), and no publisher: gone
    assert log == [
        "W no publisher of the map's topics after 2.900 s of data: waiting up to 20 s for "
        "the rig's drivers to come back"
    ]
    publishers["/imu/sun1"] = 1  # a driver restarted within the wait: the run goes on
    at(10.0)
    assert log[-1] == "I the map's topics have publishers again after 6.4 s"
    assert node._drivers.since_s is None and not node.finished
    publishers["/imu/sun1"] = 0
    at(11.0)
    at(30.0)  # 19 s away: still waited for
    assert not node.finished and node.stop.exit_code == 0
    at(31.5)
    assert node.finished == [True]
    assert node.stop.exit_code == rs.EXIT_DRIVERS_GONE == 3
    assert log[-1] == (
        "E no publisher of the map's topics for more than 20 s: the run ends after 3.000 s of data"
    )

    at(40.0)  # given up once: nothing more is said or done
    assert node.finished == [True] and len(log) == 4


def test_an_absence_is_given_up_once_after_its_wait():
    from planetary_ros.nodes.rig_outputs import Absence, Away

    a = Absence(wait_s=5.0)
    assert a.update(0.0, True) == (Away.NOTHING, 0.0)
    assert a.update(1.0, False) == (Away.GONE, 0.0)
    assert a.update(3.0, False) == (Away.NOTHING, 2.0)
    assert a.update(4.5, True) == (Away.BACK, 3.5)  # back within the wait: counted afresh
    assert a.update(5.0, False) == (Away.GONE, 0.0)
    assert a.update(10.0, False) == (Away.NOTHING, 5.0)  # the wait itself is still waited
    assert a.update(10.5, False) == (Away.GIVEN_UP, 5.5)
    assert a.update(11.0, False) == (Away.NOTHING, 0.0)
    assert a.update(12.0, True) == (Away.NOTHING, 0.0)  # too late to come back
