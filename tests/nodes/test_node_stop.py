"""How the graph stops once a run is done: the consumers together once they hold everything,
each node serving what DDS already delivered until its inputs are quiet (not a fixed wait),
and a consumer's state reported as soon as its stream goes silent. No timing is asserted."""

import time

import pytest

from planetary_ros.nodes.supervisor import Graph

ORDERED = ["rig_simulator", "spectrum_analyser", "bag_recorder", "foxglove_bridge"]


def _stop_calls(tmp_path, drained: bool) -> list[list[str]]:
    graph = Graph(tmp_path)
    graph.children = dict.fromkeys(ORDERED)  # stop_all only needs the names
    calls: list[list[str]] = []
    graph.stop = lambda names: calls.append(list(names))
    graph.stop_all(drained=drained)
    return calls


def test_the_recorder_stops_last_unless_the_consumers_hold_everything(tmp_path):
    # Ctrl-C mid-run: the recorder records what the analyser still sends as it stops.
    assert _stop_calls(tmp_path, drained=False) == [
        ["rig_simulator"],
        ["spectrum_analyser"],
        ["bag_recorder"],
        ["foxglove_bridge"],
    ]
    # Drained: nothing is in flight, so every consumer stops at once, after the source.
    assert _stop_calls(tmp_path, drained=True) == [
        ["rig_simulator"],
        ["spectrum_analyser", "bag_recorder", "foxglove_bridge"],
    ]


@pytest.fixture
def two_nodes():
    import rclpy
    from rclpy.executors import SingleThreadedExecutor

    context = rclpy.Context()
    rclpy.init(context=context)
    nodes = [rclpy.create_node(n, context=context) for n in ("stop_pub", "stop_sub")]
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(nodes[1])
    try:
        yield context, executor, *nodes
    finally:
        executor.shutdown()
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown(context=context)


def _until(executor, done, limit_s: float = 30.0) -> None:
    end = time.monotonic() + limit_s
    while not done() and time.monotonic() < end:
        executor.spin_once(timeout_sec=0.05)


@pytest.mark.ros
def test_a_stopping_node_takes_what_was_delivered_and_starts_nothing_new(two_nodes):
    from rclpy.qos import QoSProfile
    from std_msgs.msg import Int32

    from planetary_ros.nodes.process import _drain

    context, executor, pub_node, sub_node = two_nodes
    got: list[int] = []
    ticks: list[int] = []
    qos = QoSProfile(depth=100)  # reliable, every message kept
    pub = pub_node.create_publisher(Int32, "stop_test", qos)
    sub_node.create_subscription(Int32, "stop_test", lambda m: got.append(m.data), qos)
    timer = sub_node.create_timer(0.01, lambda: ticks.append(1))
    _until(executor, lambda: pub.get_subscription_count() > 0)
    for i in range(20):
        pub.publish(Int32(data=i))
    pub.wait_for_all_acked()  # all 20 are in the subscriber's queue, none taken yet
    _drain(executor, sub_node, context)
    assert got == list(range(20))
    assert timer.is_canceled()
    before = len(ticks)
    _drain(executor, sub_node, context)  # nothing queued: it returns on the quiet
    assert len(ticks) == before


@pytest.mark.ros
def test_a_consumer_reports_once_when_its_stream_goes_silent(two_nodes):
    from planetary_ros.nodes.diagnostics import QuietStatus

    _, executor, _, node = two_nodes
    published: list[int] = []
    quiet = QuietStatus(node, lambda: published.append(1), after_s=0.05)
    executor.spin_once(timeout_sec=0.2)
    assert published == []  # no stream yet: nothing to report
    quiet.heard()
    _until(executor, lambda: published)
    assert published == [1]
    for _ in range(10):  # silent on: not again
        executor.spin_once(timeout_sec=0.02)
    assert published == [1]
    quiet.heard()  # the stream came back and went silent again
    _until(executor, lambda: len(published) == 2)
    assert published == [1, 1]


class _Publisher:
    def __init__(self, waited: list[str], name: str) -> None:
        self.waited, self.name = waited, name

    def wait_for_all_acked(self, timeout) -> bool:
        self.waited.append(self.name)
        return True


@pytest.mark.parametrize(
    "net, status_waited",
    [
        ({"range": "localhost"}, False),
        ({"range": "subnet"}, True),
        ({"range": "subnet", "peers": ("10.0.0.2",)}, True),
    ],
)
def test_a_source_waits_for_its_last_status_only_where_readers_may_be_remote(
    tmp_path, monkeypatch, net, status_waited
):
    # The environment a run's nodes get from its network decides it, as it does in a node.
    from planetary_ros.nodes import gate
    from planetary_ros.nodes.network import Network, readers_may_be_remote

    env = Network(**net).environment({}, tmp_path)
    for key in ("ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_STATIC_PEERS"):
        if key in env:
            monkeypatch.setenv(key, env[key])
        else:
            monkeypatch.delenv(key, raising=False)
    waited: list[str] = []
    stopped: list[bool] = []
    gate.stop_when_acked(
        [_Publisher(waited, "signals"), _Publisher(waited, "encoders")],
        lambda: stopped.append(True),
        status=_Publisher(waited, "diagnostics"),
    )
    assert waited == ["signals", "encoders"] + (["diagnostics"] if status_waited else [])
    assert stopped == [True]
    # What a user's own environment says, outside a run's: unset is ROS 2's subnet.
    assert readers_may_be_remote({}) is True
    assert readers_may_be_remote({"ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF"}) is False
    assert (
        readers_may_be_remote(
            {"ROS_AUTOMATIC_DISCOVERY_RANGE": "OFF", "ROS_STATIC_PEERS": "rig-pc"}
        )
        is True
    )
