"""Which network a graph's DDS traffic uses: the ROS environment every node process of a
run gets (and the process that hosts the live view), chosen explicitly by the user.

``localhost`` (the default) keeps discovery and data on this machine, as every entry point
always has. ``subnet`` lets the graph span the hosts of the local network, for a rig PC and
a monitoring PC (docs/network.md): discovery by multicast on the subnet, plus unicast to
each ``--peer`` (``ROS_STATIC_PEERS``, for a network that drops multicast). The domain id
comes from ``--domain`` or ``ROS_DOMAIN_ID``.

The transport is Fast DDS's (the only RMW the PyPI wheels have), chosen on purpose because a
signal block of 26 channels is ~130 kB: Fast DDS's UDP transport sends it as two 64 kB
datagrams, each cut by IP into ~45 packets, and one packet lost costs the whole datagram,
sent again whole. ``udp-mtu`` sends datagrams that fit the link's MTU (an XML profile of
Fast DDS, one UDPv4 transport with ``maxMessageSize`` below the MTU), so a lost packet costs
one fragment. ``default`` is Fast DDS's own (UDPv4 and shared memory), ``udp`` UDPv4 alone
(no shared memory), ``large_data`` Fast DDS's ``LARGE_DATA`` builtin transports (data over
TCP). The figures behind ``subnet``'s default are in docs/network.md. On ``subnet`` every
writer also sends its heartbeat every 0.1 s, not 3 s: a sample lost on the link is repaired
that much sooner (:data:`HEARTBEAT_S`).
"""

from __future__ import annotations

import ipaddress
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from planetary_ros.errors import InputError

RANGES = ("localhost", "subnet")
TRANSPORTS = ("default", "udp", "udp-mtu", "large_data")
#: The transport of ``subnet`` when none is given (docs/network.md has the figures).
SUBNET_TRANSPORT = "udp-mtu"
#: Largest datagram of ``udp-mtu`` [bytes]: an Ethernet MTU of 1500 less the IPv4 and UDP
#: headers (20 + 8), less room for IP options and VLAN or tunnel headers.
MTU_DATAGRAM_BYTES = 1400
#: ROS 2's largest domain id (the UDP ports of a higher one overflow on Linux).
MAX_DOMAIN = 232
#: The Fast DDS XML profile every run writes beside its logs.
PROFILE_FILE = "fastdds_profile.xml"
#: A participant's announcements of itself as it starts: this many, this far apart [s]
#: (Fast DDS's default: 5 at 0.1 s, then one every 3 s). A node's participant started
#: before another's is found by it at its next announcement: with the default the
#: simulator's gate waited 0-1.6 s for the analyser's subscription (bench/startup.py).
INITIAL_ANNOUNCEMENTS = (40, 0.1)
#: How often a writer on ``subnet`` asks its readers what they miss [s] (Fast DDS's default:
#: 3 s). A sample lost on the link is sent again only after the next heartbeat, and a
#: reliable reader holds every later sample of that writer until it has it: at 3 s a
#: source's last status, lost on a lossy link, could still be unrepaired when the source
#: ended (docs/network.md has the figures).
HEARTBEAT_S = 0.1

_HOST = re.compile(r"^[A-Za-z0-9]([A-Za-z0-9.-]{0,251}[A-Za-z0-9])?$")

_BUILTIN = {"default": "DEFAULT", "udp": "UDPv4", "large_data": "LARGE_DATA"}

_PROFILE = """<?xml version="1.0" encoding="UTF-8" ?>
<!-- planetary_ros: fast discovery at start-up{mtu_note}{repair_note} (docs/network.md). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>{descriptors}
    <participant profile_name="planetary_ros" is_default_profile="true">
      <rtps>
        <builtin>
          <discovery_config>
            <initialAnnouncements>
              <count>{count}</count>
              <period><sec>0</sec><nanosec>{period_ns}</nanosec></period>
            </initialAnnouncements>
          </discovery_config>
        </builtin>{transports}
      </rtps>
    </participant>{writer}
  </profiles>
</dds>
"""
_MTU_DESCRIPTORS = """
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>udp_mtu</transport_id>
        <type>UDPv4</type>
        <maxMessageSize>{size}</maxMessageSize>
        <sendBufferSize>{buffer}</sendBufferSize>
        <receiveBufferSize>{buffer}</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>"""
_WRITER = """
    <data_writer profile_name="planetary_ros_writer" is_default_profile="true">
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>{period_ns}</nanosec></heartbeatPeriod>
      </times>
    </data_writer>"""
_MTU_TRANSPORTS = """
        <userTransports>
          <transport_id>udp_mtu</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>"""
#: Socket buffers of ``udp-mtu`` [bytes]: a second of a 26-channel stream at 25.6 kHz.
SOCKET_BUFFER_BYTES = 4 * 1024 * 1024


@dataclass(frozen=True)
class Network:
    """The network of a run's graph.

    Attributes:
        range: ``localhost`` or ``subnet`` (ROS_AUTOMATIC_DISCOVERY_RANGE).
        peers: hosts reached by unicast discovery (ROS_STATIC_PEERS).
        domain: the ROS domain id (None: ``ROS_DOMAIN_ID`` of the environment, else 0).
        transport: Fast DDS's transport (None: ``default`` on localhost, else
            :data:`SUBNET_TRANSPORT`).
    """

    range: str = "localhost"
    peers: tuple[str, ...] = ()
    domain: int | None = None
    transport: str | None = None

    def __post_init__(self) -> None:
        if self.range not in RANGES:
            raise InputError.at("--network", self.range, f"expected one of {', '.join(RANGES)}")
        if self.transport is not None and self.transport not in TRANSPORTS:
            raise InputError.at(
                "--transport", self.transport, f"expected one of {', '.join(TRANSPORTS)}"
            )
        for peer in self.peers:
            if not _is_host(peer):
                raise InputError.at("--peer", peer, "not a host name or IP address")
        if self.peers and self.range == "localhost":
            raise InputError.at(
                "--peer", self.peers[0], "a peer is another host: add --network subnet"
            )
        if self.domain is not None and not 0 <= self.domain <= MAX_DOMAIN:
            raise InputError.at("--domain", self.domain, f"must be in 0..{MAX_DOMAIN}")

    @property
    def chosen_transport(self) -> str:
        if self.transport is not None:
            return self.transport
        return "default" if self.range == "localhost" else SUBNET_TRANSPORT

    def environment(self, base: Mapping[str, str], profile_dir: Path) -> dict[str, str]:
        """``base`` (the caller's environment) with this network's ROS variables and a Fast
        DDS profile written into ``profile_dir`` (fast announcements at start-up, and
        ``udp-mtu``'s transport). Every variable this module owns is set or removed, so an
        inherited one does not slip through."""
        env = dict(base)
        env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = self.range.upper()
        if self.peers:
            env["ROS_STATIC_PEERS"] = ";".join(self.peers)
        else:
            env.pop("ROS_STATIC_PEERS", None)
        if self.domain is not None:
            env["ROS_DOMAIN_ID"] = str(self.domain)
        env.pop("FASTDDS_BUILTIN_TRANSPORTS", None)
        env.pop("FASTRTPS_DEFAULT_PROFILES_FILE", None)
        transport = self.chosen_transport
        mtu = transport == "udp-mtu"
        subnet = self.range == "subnet"
        count, period_s = INITIAL_ANNOUNCEMENTS
        profile_dir.mkdir(parents=True, exist_ok=True)
        path = profile_dir / PROFILE_FILE
        path.write_text(
            _PROFILE.format(
                mtu_note=", datagrams that fit the link's MTU" if mtu else "",
                repair_note=", fast repair of lost samples" if subnet else "",
                descriptors=_MTU_DESCRIPTORS.format(
                    size=MTU_DATAGRAM_BYTES, buffer=SOCKET_BUFFER_BYTES
                )
                if mtu
                else "",
                count=count,
                period_ns=round(period_s * 1e9),
                transports=_MTU_TRANSPORTS if mtu else "",
                writer=_WRITER.format(period_ns=round(HEARTBEAT_S * 1e9)) if subnet else "",
            )
        )
        env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(path.resolve())
        if transport not in ("default", "udp-mtu"):
            env["FASTDDS_BUILTIN_TRANSPORTS"] = _BUILTIN[transport]
        return env

    def describe(self, env: Mapping[str, str]) -> str:
        """The network in a few words, for the run's first line (``env``: the caller's,
        whose ``ROS_DOMAIN_ID`` applies where no domain is given)."""
        peers = f", peers {', '.join(self.peers)}" if self.peers else ""
        domain = self.domain if self.domain is not None else env.get("ROS_DOMAIN_ID", "0")
        return f"{self.range}, domain {domain}, transport {self.chosen_transport}{peers}"


def _is_host(text: str) -> bool:
    try:
        ipaddress.ip_address(text)
        return True
    except ValueError:
        return bool(_HOST.match(text)) and not text.replace(".", "").isdigit()


def readers_may_be_remote(env: Mapping[str, str] | None = None) -> bool:
    """Whether a process's readers may be on another host, by ``env`` (this process's
    environment if None), as a run's :meth:`Network.environment` or the user's own sets
    it: discovery beyond localhost (``ROS_AUTOMATIC_DISCOVERY_RANGE`` other than
    ``LOCALHOST`` or ``OFF``; unset is ROS 2's default, the subnet) or static peers."""
    env = os.environ if env is None else env
    reach = env.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "").strip().upper()
    return reach not in ("LOCALHOST", "OFF") or bool(env.get("ROS_STATIC_PEERS", "").strip())
