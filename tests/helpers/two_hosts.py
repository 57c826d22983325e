"""Two hosts on this machine for a test: network namespaces joined by a veth pair, each
with an address of its own, removed when the test ends, also when it fails.

DDS traffic between them stays inside the two namespaces (their only interfaces are the
veth ends and their own loopback), so a test may use ``--network subnet`` there and
nowhere else. This kernel has no ``netem``: loss and cuts are nftables rules at the ingress
of each end of the link (``numgen random`` drops a share of the packets; a cut drops them
all), as Debian's ``nftables`` package provides them (installed by ``make setup-test``).
"""

from __future__ import annotations

import os
import shutil
import subprocess
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass

_TABLE = "planetary_link"


def _ip(*args: str) -> None:
    subprocess.run(["ip", *args], check=True, capture_output=True, text=True)


@dataclass
class TwoHosts:
    """Hosts ``a`` and ``b`` (namespace names), their addresses and ends of the link."""

    a: str
    b: str
    addr_a: str
    addr_b: str
    dev_a: str
    dev_b: str

    def prefix(self, host: str) -> list[str]:
        """The command prefix that runs a process on ``host`` (``a`` or ``b``)."""
        return ["ip", "netns", "exec", self.a if host == "a" else self.b]

    def _nft(self, host: str, *rule: str) -> None:
        subprocess.run(
            [*self.prefix(host), "nft", *rule], check=True, capture_output=True, text=True
        )

    def _rules(self, verdict: list[str]) -> None:
        """``verdict`` on every packet each end receives, at its device's ingress: before IP
        reassembly, so a datagram cut into fragments loses one fragment as on a real
        link (a rule on the output or input hook sees whole datagrams, and drops a 64 kB
        datagram as rarely as a small one)."""
        self.heal()
        for host, dev in (("a", self.dev_a), ("b", self.dev_b)):
            self._nft(host, "add", "table", "netdev", _TABLE)
            self._nft(
                host, "add", "chain", "netdev", _TABLE, "in",
                f"{{ type filter hook ingress device {dev} priority 0; }}",
            )  # fmt: skip
            self._nft(host, "add", "rule", "netdev", _TABLE, "in", *verdict)

    def loss(self, percent: int) -> None:
        """Drop ``percent`` % of the packets on the link, each way, at random."""
        self._rules(["numgen", "random", "mod", "100", "<", str(percent), "drop"])

    def cut(self) -> None:
        """Drop every packet on the link, each way (a pulled cable)."""
        self._rules(["drop"])

    def heal(self) -> None:
        """The link whole again."""
        for host in ("a", "b"):
            subprocess.run(
                [*self.prefix(host), "nft", "delete", "table", "netdev", _TABLE],
                capture_output=True,
            )

    def packets(self) -> dict[str, int]:
        """A's end of the link: packets and bytes sent and received so far."""
        base = f"/sys/class/net/{self.dev_a}/statistics"
        out = subprocess.run(
            [*self.prefix("a"), "cat", f"{base}/tx_bytes", f"{base}/rx_bytes",
             f"{base}/tx_packets", f"{base}/rx_packets"],
            check=True, capture_output=True, text=True,
        ).stdout.split()  # fmt: skip
        keys = ("tx_bytes", "rx_bytes", "tx_packets", "rx_packets")
        return dict(zip(keys, map(int, out), strict=True))


def require_namespaces() -> None:
    """Skip (fail where ROS is required: CI) without root, ``ip`` or ``nft``."""
    missing = [t for t in ("ip", "nft") if shutil.which(t) is None]
    why = (
        f"{', '.join(missing)} not found (make setup-test installs nftables)"
        if missing
        else "network namespaces need root"
        if os.geteuid() != 0
        else ""
    )
    if why:
        import pytest  # here: the benchmark uses these hosts without pytest

        # As conftest does for ROS: in CI (.ci/run sets PLANETARY_REQUIRE_ROS) a missing
        # tool or root is a failure; elsewhere a user without root skips, since network
        # namespaces cannot be made there at all.
        if os.environ.get("PLANETARY_REQUIRE_ROS") == "1":
            pytest.fail(why)
        pytest.skip(why)


@contextmanager
def two_hosts() -> Iterator[TwoHosts]:
    """Make the two hosts; remove them (the veth pair goes with them) on the way out."""
    require_namespaces()
    tag = f"{os.getpid() % 100_000}"
    net = 10 + os.getpid() % 240
    hosts = TwoHosts(
        f"prA{tag}", f"prB{tag}", f"10.201.{net}.1", f"10.201.{net}.2", f"vA{tag}", f"vB{tag}"
    )
    try:
        _ip("netns", "add", hosts.a)
        _ip("netns", "add", hosts.b)
        _ip("link", "add", hosts.dev_a, "type", "veth", "peer", "name", hosts.dev_b)
        _ip("link", "set", hosts.dev_a, "netns", hosts.a)
        _ip("link", "set", hosts.dev_b, "netns", hosts.b)
        _ip("-n", hosts.a, "addr", "add", f"{hosts.addr_a}/24", "dev", hosts.dev_a)
        _ip("-n", hosts.b, "addr", "add", f"{hosts.addr_b}/24", "dev", hosts.dev_b)
        for ns, dev in ((hosts.a, hosts.dev_a), (hosts.b, hosts.dev_b)):
            _ip("-n", ns, "link", "set", dev, "up")
            _ip("-n", ns, "link", "set", "lo", "up")
        yield hosts
    finally:
        for ns in (hosts.a, hosts.b):
            subprocess.run(["ip", "netns", "del", ns], capture_output=True)
        subprocess.run(["ip", "link", "del", hosts.dev_a], capture_output=True)
