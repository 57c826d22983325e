"""The network a run's nodes join: the ROS environment of each choice, and refusals."""

import os
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

from planetary_ros.errors import InputError
from planetary_ros.nodes.network import (
    HEARTBEAT_S,
    INITIAL_ANNOUNCEMENTS,
    MTU_DATAGRAM_BYTES,
    Network,
)

NS = {"d": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}
INHERITED = {
    "PATH": "/bin",
    "ROS_DOMAIN_ID": "7",
    "ROS_STATIC_PEERS": "10.9.9.9",
    "FASTDDS_BUILTIN_TRANSPORTS": "SHM",
}


def _announcements(env) -> tuple[int, float]:
    """The participant's initial announcements in the profile Fast DDS reads."""
    root = ET.parse(env["FASTRTPS_DEFAULT_PROFILES_FILE"]).getroot()
    part = root.find(".//d:participant", NS)
    assert part.get("is_default_profile") == "true"
    ann = part.find(".//d:discovery_config/d:initialAnnouncements", NS)
    period = ann.find("d:period", NS)
    seconds = int(period.find("d:sec", NS).text) + int(period.find("d:nanosec", NS).text) / 1e9
    return int(ann.find("d:count", NS).text), seconds


def _heartbeat_s(env) -> float | None:
    """The default writer's heartbeat period in the profile (None: Fast DDS's own)."""
    root = ET.parse(env["FASTRTPS_DEFAULT_PROFILES_FILE"]).getroot()
    writer = root.find(".//d:data_writer", NS)
    if writer is None:
        return None
    assert writer.get("is_default_profile") == "true"
    period = writer.find("d:times/d:heartbeatPeriod", NS)
    return int(period.find("d:sec", NS).text) + int(period.find("d:nanosec", NS).text) / 1e9


def test_localhost_is_the_default_and_drops_inherited_network_settings(tmp_path):
    env = Network().environment(INHERITED, tmp_path)
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "LOCALHOST"
    assert env["ROS_DOMAIN_ID"] == "7" and env["PATH"] == "/bin"
    assert "ROS_STATIC_PEERS" not in env and "FASTDDS_BUILTIN_TRANSPORTS" not in env
    assert Network().describe(env) == "localhost, domain 7, transport default"
    # Fast announcements as a participant starts, Fast DDS's own transports.
    assert _announcements(env) == INITIAL_ANNOUNCEMENTS == (40, 0.1)
    root = ET.parse(env["FASTRTPS_DEFAULT_PROFILES_FILE"]).getroot()
    assert root.find(".//d:userTransports", NS) is None
    assert _heartbeat_s(env) is None  # one host keeps Fast DDS's own repair timing


def test_a_subnet_with_peers_gets_datagrams_under_the_mtu(tmp_path):
    net = Network("subnet", ("10.201.0.2", "rig-pc.lab"), domain=42)
    env = net.environment(INHERITED, tmp_path)
    assert env["ROS_AUTOMATIC_DISCOVERY_RANGE"] == "SUBNET"
    assert env["ROS_STATIC_PEERS"] == "10.201.0.2;rig-pc.lab"
    assert env["ROS_DOMAIN_ID"] == "42"
    assert "FASTDDS_BUILTIN_TRANSPORTS" not in env
    # The profile Fast DDS reads: one UDPv4 transport, no builtin ones, datagrams < MTU.
    root = ET.parse(env["FASTRTPS_DEFAULT_PROFILES_FILE"]).getroot()
    desc = root.find(".//d:transport_descriptor", NS)
    assert desc.find("d:type", NS).text == "UDPv4"
    assert int(desc.find("d:maxMessageSize", NS).text) == MTU_DATAGRAM_BYTES < 1500 - 28
    part = root.find(".//d:participant", NS)
    assert part.find(".//d:useBuiltinTransports", NS).text == "false"
    assert _announcements(env) == INITIAL_ANNOUNCEMENTS
    # A sample lost on the link is asked for again within a tenth of a second, not 3 s.
    assert _heartbeat_s(env) == HEARTBEAT_S == 0.1
    assert net.describe(env) == (
        "subnet, domain 42, transport udp-mtu, peers 10.201.0.2, rig-pc.lab"
    )


@pytest.mark.parametrize(("transport", "builtin"), [("udp", "UDPv4"), ("large_data", "LARGE_DATA")])
def test_a_builtin_transport_is_named_to_fast_dds(tmp_path, transport, builtin):
    env = Network("subnet", transport=transport).environment({}, tmp_path)
    assert env["FASTDDS_BUILTIN_TRANSPORTS"] == builtin
    assert _announcements(env) == INITIAL_ANNOUNCEMENTS  # the profile names no transport
    root = ET.parse(env["FASTRTPS_DEFAULT_PROFILES_FILE"]).getroot()
    assert root.find(".//d:userTransports", NS) is None


@pytest.mark.parametrize(
    ("kwargs", "says"),
    [
        ({"range": "wan"}, "--network: 'wan': expected one of localhost, subnet"),
        ({"range": "subnet", "transport": "tcp"}, "--transport: 'tcp': expected one of"),
        ({"range": "subnet", "peers": ("bad host",)}, "--peer: 'bad host': not a host"),
        ({"range": "subnet", "peers": ("300.1.1.1",)}, "--peer: '300.1.1.1': not a host"),
        ({"peers": ("10.0.0.2",)}, "a peer is another host: add --network subnet"),
        ({"domain": 233}, "--domain: 233: must be in 0..232"),
    ],
)
def test_a_network_refused_names_the_option(kwargs, says):
    with pytest.raises(InputError, match=says):
        Network(**kwargs)


@pytest.mark.parametrize("net", [Network(), Network("subnet", ("10.201.0.2",))])
def test_fast_dds_reads_the_profile_without_an_error(tmp_path, net):
    """Fast DDS itself parses the profile (a misspelt element makes it print an error and
    drop the whole profile, silently for the run): a participant with a publisher and a
    subscription starts under it, and nothing is said about the XML."""
    env = net.environment(os.environ, tmp_path)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"  # the test's own traffic stays here
    env.pop("ROS_STATIC_PEERS", None)
    code = (
        "import rclpy\n"
        "from std_msgs.msg import String\n"
        "rclpy.init()\n"
        "n = rclpy.create_node('profile_check')\n"
        "n.create_publisher(String, 'profile_check', 10)\n"
        "n.create_subscription(String, 'profile_check', lambda m: None, 10)\n"
        "n.destroy_node()\n"
        "rclpy.shutdown()\n"
        "print('ok')\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60
    )
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr
    said = out.stdout + out.stderr
    assert "XMLPARSER" not in said and "Error" not in said, said
