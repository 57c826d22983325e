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
TCP). The figures behind ``subnet``'s default are in docs/network.md.
"""

from __future__ import annotations

import ipaddress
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
#: The XML profile ``udp-mtu`` writes beside the run's logs.
PROFILE_FILE = "fastdds_udp_mtu.xml"

_HOST = re.compile(r"^[A-Za-z0-9]([A-Za-z0-9.-]{0,251}[A-Za-z0-9])?$")

_BUILTIN = {"default": "DEFAULT", "udp": "UDPv4", "large_data": "LARGE_DATA"}

_PROFILE = """<?xml version="1.0" encoding="UTF-8" ?>
<!-- planetary_ros: DDS datagrams that fit the link's MTU (docs/network.md). -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>udp_mtu</transport_id>
        <type>UDPv4</type>
        <maxMessageSize>{size}</maxMessageSize>
        <sendBufferSize>{buffer}</sendBufferSize>
        <receiveBufferSize>{buffer}</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="planetary_udp_mtu" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>udp_mtu</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
"""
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
        """``base`` (the caller's environment) with this network's ROS variables; a
        ``udp-mtu`` profile is written into ``profile_dir``. Every variable this module
        owns is set or removed, so an inherited one does not slip through."""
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
        if transport == "udp-mtu":
            profile_dir.mkdir(parents=True, exist_ok=True)
            path = profile_dir / PROFILE_FILE
            path.write_text(_PROFILE.format(size=MTU_DATAGRAM_BYTES, buffer=SOCKET_BUFFER_BYTES))
            env["FASTRTPS_DEFAULT_PROFILES_FILE"] = str(path.resolve())
        elif transport != "default":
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
