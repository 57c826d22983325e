"""Which of the graph's nodes this host runs (``--nodes``), and what one side of a graph
split across two hosts waits for from the other (docs/network.md).

On a two-host bench the source (the simulator, or a real rig's source) runs on the rig's
PC and the consumers (analyser, recorder, live view, Foxglove bridge) on another. Neither
side sees the other's processes, only its topics: the source's side waits until the
consumers it is told of subscribe (by node name: their number on the other host is not
known here), the consumers' side until a publisher of the signals appears, and from then
on it follows the source's diagnostics: the stream whole (``done``), a new stream (the rig's
side started again), or its publisher gone. Every wait is bounded by ``peer_timeout_s`` and
ends in one line. :class:`PeerWatch` holds that logic apart from ROS, with the time given,
so it is tested without a network or a clock.
"""

from __future__ import annotations

from dataclasses import dataclass

from planetary_ros.errors import InputError
from planetary_ros.nodes.diagnostics import DONE

#: ``--nodes``' roles, and each one's node (the view is ``up``'s own process).
ROLES = {
    "simulator": "rig_simulator",
    "analyser": "spectrum_analyser",
    "recorder": "bag_recorder",
    "view": "",
    "foxglove": "foxglove_bridge",
}
#: ``--nodes all``: every role but the bridge, which ``--foxglove`` adds.
ALL = ("simulator", "analyser", "recorder", "view")
#: The consumers a source-only side waits for by default: the other side's analyser and
#: recorder.
DEFAULT_WAIT_FOR = ("analyser", "recorder")
#: How long a side waits for the other (to appear, to come back) before it ends [s].
PEER_TIMEOUT_S = 60.0
#: The source's diagnostics (once a second) missing this long: the link is silent [s].
SILENT_S = 3.0


@dataclass(frozen=True)
class Side:
    """The roles this host runs of a run's graph.

    Attributes:
        roles: a subset of :data:`ROLES` (``simulator`` stands for the run's source).
        wait_for: on a side with the source and no consumer of its signals, the other
            side's consumers its stream waits for (roles).
        peer_timeout_s: longest wait for the other side [s].
    """

    roles: frozenset[str] = frozenset(ALL)
    wait_for: tuple[str, ...] = DEFAULT_WAIT_FOR
    peer_timeout_s: float = PEER_TIMEOUT_S

    @property
    def source_here(self) -> bool:
        return "simulator" in self.roles

    @property
    def consumers_here(self) -> bool:
        """Whether a node here takes the signals (the view takes only reports)."""
        return bool(self.roles & {"analyser", "recorder", "foxglove"})

    @property
    def split(self) -> bool:
        """Whether the other half of the graph runs elsewhere."""
        return not (self.source_here and "analyser" in self.roles)

    def wait_for_nodes(self) -> tuple[str, ...]:
        """The node names the source waits for on the other host (none on a whole graph)."""
        if not self.source_here or self.consumers_here:
            return ()
        return tuple(ROLES[r] for r in self.wait_for)


def parse_side(
    nodes: str,
    *,
    record: bool,
    foxglove: bool,
    wait_for: str = ",".join(DEFAULT_WAIT_FOR),
    peer_timeout_s: float = PEER_TIMEOUT_S,
) -> Side:
    """``--nodes ROLE,...`` (``all``: :data:`ALL`) checked against the other options.

    Raises:
        InputError: an unknown or missing role, a recorder without ``--record`` or a bag
            without a recorder, a wait for a role that is not a consumer.
    """
    words = [w.strip() for w in nodes.split(",") if w.strip()]
    if not words:
        raise InputError.at("--nodes", nodes, f"name roles of {', '.join(ROLES)} (or all)")
    roles: set[str] = set()
    for w in words:
        w = "simulator" if w == "source" else w  # monitor's source has the simulator's role
        if w == "all":
            roles |= set(ALL)
        elif w in ROLES:
            roles.add(w)
        else:
            raise InputError.at("--nodes", w, f"expected all or one of {', '.join(ROLES)}")
    if foxglove:
        roles.add("foxglove")
    if "recorder" in roles and not record and words != ["all"]:
        raise InputError.at("--nodes", nodes, "the recorder needs --record BAG")
    if record and "recorder" not in roles:
        raise InputError.at("--record", "given", f"--nodes {nodes} runs no recorder here")
    waits = tuple(w.strip() for w in wait_for.split(",") if w.strip() and w.strip() != "none")
    for w in waits:
        if w not in ("analyser", "recorder", "foxglove"):
            raise InputError.at("--wait-for", w, "expected analyser, recorder, foxglove or none")
    if not roles - {"view"}:
        raise InputError.at("--nodes", nodes, "runs no node: add simulator or a consumer")
    if peer_timeout_s <= 0:
        raise InputError.at("--peer-timeout", peer_timeout_s, "must be > 0 s")
    return Side(frozenset(roles), waits, peer_timeout_s)


@dataclass
class PeerWatch:
    """What one side of a split graph has seen of the other, and when to give up.

    :meth:`update` takes what the graph shows now and returns the lines to print (each
    said once); :attr:`failure` is set when the wait ran out, :attr:`done` when the
    source's stream is whole.
    """

    side: Side
    #: What the other side is, in words (for the lines).
    other: str
    started_s: float
    present: bool = False
    gone_since_s: float | None = None
    done: bool = False
    failure: str = ""
    stream_start_ns: str = ""
    restarts: int = 0
    silent_since_s: float | None = None
    _said_waiting: bool = False

    def update(
        self,
        now_s: float,
        present: bool,
        source: dict[str, str],
        heard_s: float | None = None,
    ) -> list[str]:
        """``present``: whether the other side shows (the consumers subscribe, or a
        publisher of the signals is up); ``source``: the source's latest diagnostics,
        ``heard_s`` when they came (None: never)."""
        lines: list[str] = []
        if heard_s is not None and self.present and not self.done:
            if now_s - heard_s > SILENT_S and self.silent_since_s is None:
                self.silent_since_s = heard_s
                lines.append(
                    f"{self.other}: silent for {now_s - heard_s:.1f} s (the link, or the "
                    "source stalled)"
                )
            elif now_s - heard_s <= SILENT_S and self.silent_since_s is not None:
                lines.append(
                    f"{self.other}: heard again after {heard_s - self.silent_since_s:.1f} s "
                    "of silence"
                )
                self.silent_since_s = None
        timeout = self.side.peer_timeout_s
        if not self.present and not present:
            if self.gone_since_s is None and not self._said_waiting:
                self._said_waiting = True
                lines.append(f"waiting for {self.other} (at most {timeout:g} s)")
            since = self.started_s if self.gone_since_s is None else self.gone_since_s
            if now_s - since > timeout:
                self.failure = (
                    f"{self.other}: not there within {timeout:g} s"
                    if self.gone_since_s is None
                    else f"{self.other}: gone for {timeout:g} s, not back"
                )
            return lines
        if present and not self.present:
            if self.gone_since_s is not None:
                lines.append(f"{self.other}: back after {now_s - self.gone_since_s:.1f} s")
            else:
                lines.append(f"{self.other}: there after {now_s - self.started_s:.1f} s")
            self.present, self.gone_since_s = True, None
        elif not present and self.present and not self.done:
            self.present, self.gone_since_s = False, now_s
            lines.append(f"{self.other}: gone; waiting up to {timeout:g} s for it to come back")
        # A stream's start is its own once its first block is out (the simulator sets it
        # again when its gate opens).
        start = source.get("stream_start_ns", "") if source.get("blocks_published") != "0" else ""
        if start and start != "0":
            if self.stream_start_ns and start != self.stream_start_ns:
                self.restarts += 1
                self.done = False
                lines.append(
                    f"{self.other}: a new stream (the source started again); the recorder and "
                    "the analyser follow it from its block 0"
                )
            self.stream_start_ns = start
        if source.get(DONE) == "true":
            self.done = True
        return lines
