"""``planetary-rig up``: the live graph (simulator, analyser, optional recorder) with a live
terminal view of the tuning judgement (:mod:`.live_view`), then a summary.

The nodes run as processes under :class:`planetary_ros.nodes.supervisor.Graph`; this
process watches them and hosts the view node. A consumer that dies (the analyser, the
Foxglove bridge) is started again after a back-off (1, 2, 4, 8, 16 s, then the run fails),
while the simulator and the recorder go on; a source or recorder that dies ends the run, the
others stopped in order and the bag closed. The simulator holds its stream until the
analyser (and the recorder) have matched its topics, so block 0 is analysed and recorded.
When the simulator has streamed its duration, the others are stopped (SIGINT: the
recorder closes its bag) as soon as their diagnostics say they took its last block and
the recorder every report (:func:`drained`; at most ``DRAIN_TIMEOUT_S``). Ctrl-C stops
everything the same way.
"""

from __future__ import annotations

import os
import signal
import sys
import textwrap
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import rclpy
from planetary_rig_msgs.msg import TuningReport
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rich.console import Console
from rich.live import Live

from planetary_ros.bag import BagReader
from planetary_ros.bag.lost import TopicLoss
from planetary_ros.dsp.settings import DEFAULT
from planetary_ros.errors import EXIT_USAGE, InputError
from planetary_ros.msgs.topics import NAMESPACE, SIGNALS, TUNING_REPORT
from planetary_ros.nodes.bag_recorder import STATUS as RECORDER_STATUS
from planetary_ros.nodes.gate import WAIT_LIMIT_S
from planetary_ros.nodes.live_view import ANALYSER_STATUS, LiveView
from planetary_ros.nodes.network import Network
from planetary_ros.nodes.side import ROLES, PeerWatch, Side
from planetary_ros.nodes.simulator_request import simulator_parameters
from planetary_ros.nodes.supervisor import Graph, NodeSpec

if TYPE_CHECKING:
    from planetary_ros.runs.request import RunRequest

#: The simulator's node: the graph's source unless another is given.
SIMULATOR = ROLES["simulator"]
ANALYSER = ROLES["analyser"]
RECORDER = ROLES["recorder"]
#: Longest wait, once the source is done, for the analyser and the recorder to say (in
#: their diagnostics) that they took its last block and the recorder every report [s].
DRAIN_TIMEOUT_S = 10.0
#: `up`'s exit status when the run went through but the bag misses blocks (or the rig's
#: side of a split graph went away and did not come back).
EXIT_DATA_LOST = 3
#: The whole graph on this host.
WHOLE = Side()
#: The end summary's width: an 80-column terminal.
SUMMARY_COLUMNS = 80
#: Waits before each restart of a consumer that died [s]; one more death fails the run.
RESPAWN_DELAYS_S = (1.0, 2.0, 4.0, 8.0, 16.0)


@dataclass
class UpResult:
    """What a run of the graph did."""

    exit_code: int
    bag: Path | None
    log_dir: Path
    reports: int = 0
    last_report: TuningReport | None = None
    diagnostics: dict[str, dict[str, str]] = field(default_factory=dict)
    failed_node: str = ""
    failure: str = ""
    #: Each node's exit status (None: it did not stop).
    node_exit: dict[str, int | None] = field(default_factory=dict)
    #: Messages per topic in the closed bag, and what the recorder found missing.
    recorded: dict[str, int] = field(default_factory=dict)
    lost: list[TopicLoss] = field(default_factory=list)
    #: Consumers that died and were started again, one line each.
    respawns: list[str] = field(default_factory=list)
    #: The node that streamed the signals.
    source: str = "rig_simulator"
    #: Whether the consumers here said they held everything the source sent (:func:`drained`).
    drained: bool = False


def _interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def node_specs(
    request: RunRequest,
    record: Path | None,
    foxglove: tuple[str, int] | None = None,
    simulator_params: dict[str, Any] | None = None,
    source: NodeSpec | None = None,
    analyser_params: dict[str, Any] | None = None,
    recorder_params: dict[str, Any] | None = None,
    side: Side = WHOLE,
) -> list[NodeSpec]:
    """The graph's nodes this host runs (``side``), in start order: the source last, once
    its audience is up. ``foxglove`` (host, port) adds the Foxglove bridge;
    ``simulator_params`` are the simulator node's own parameters beside the request's
    (``history_s``, ...); ``source`` streams the signals in the simulator's place (a real
    rig's data)."""
    params = simulator_parameters(request)  # refused here, before any node starts
    specs = []
    if "analyser" in side.roles:
        # Started again, the analyser skips its namesake check: its dead predecessor stays
        # on the graph for the DDS lease.
        analyser = {"harmonics": request.harmonics} | (analyser_params or {})
        restart = {"name_check": False}
        specs.append(NodeSpec(ANALYSER, analyser, respawn=True, restart_params=restart))
    if record is not None and "recorder" in side.roles:
        recorder = {"out": str(record), "config": params["config"]} | (recorder_params or {})
        specs.append(NodeSpec(RECORDER, recorder))
    if foxglove is not None and "foxglove" in side.roles:
        bridge = {"host": foxglove[0], "port": foxglove[1]}
        specs.append(NodeSpec("foxglove_bridge", bridge, respawn=True))
    if not side.source_here:
        return specs
    # The consumers here are counted; those on another host are waited for by name, as
    # long as it takes (the supervisor bounds the wait: PeerWatch).
    remote = side.wait_for_nodes()
    wait = {
        "wait_for_subscribers": len(specs),
        "wait_for_nodes": ",".join(remote),
        "subscriber_wait_s": 0.0 if remote else WAIT_LIMIT_S,
    }
    if source is not None:
        specs.append(NodeSpec(source.name, source.params | wait, source.respawn))
        return specs
    specs.append(NodeSpec(SIMULATOR, params | wait | (simulator_params or {})))
    return specs


def run_up(
    request: RunRequest,
    record: Path | None,
    *,
    foxglove: tuple[str, int] | None = None,
    log_dir: Path | None = None,
    live: bool | None = None,
    simulator_params: dict[str, Any] | None = None,
    source: NodeSpec | None = None,
    analyser_params: dict[str, Any] | None = None,
    recorder_params: dict[str, Any] | None = None,
    side: Side = WHOLE,
    network: Network | None = None,
) -> UpResult:
    """Run the graph of ``request`` (its duration None: until Ctrl-C), recording to
    ``record``; ``source`` in the simulator's place (:func:`node_specs`); only the nodes of
    ``side`` here, the rest on another host of ``network`` (None: the environment's as it
    is). The request checked itself and the caller the bag path; a node that refuses its
    parameters comes back as a failed node."""
    if log_dir is None:
        log_dir = (
            record.parent / f"{record.name}.logs"
            if record
            else Path("build/logs") / time.strftime("up-%Y%m%d-%H%M%S")
        )
    result = UpResult(0, record, log_dir)
    result.source = source.name if source is not None else SIMULATOR
    # SIGTERM and SIGHUP stop the graph as Ctrl-C does (the nodes also die with this
    # process: the supervisor sets their parent-death signal).
    previous = {sig: signal.signal(sig, _interrupt) for sig in (signal.SIGTERM, signal.SIGHUP)}
    console = Console()
    live = (console.is_terminal if live is None else live) and "view" in side.roles
    env = network.environment(dict(os.environ), log_dir) if network else dict(os.environ)
    saved = dict(os.environ)
    # This process's own node (the view) joins the same network as the nodes it starts.
    os.environ.clear()
    os.environ.update(env)
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    executor = SingleThreadedExecutor(context=context)
    # The source's duration is known on its own side only.
    duration_s = (request.duration_s or 0.0) if side.source_here else 0.0
    view = LiveView(context, request.config.name, duration_s, DEFAULT.window_s, result.source)
    executor.add_node(view.node)
    graph = Graph(log_dir, env)
    pending: dict[str, float] = {}  # consumers to start again, and when
    try:
        specs = node_specs(
            request,
            record,
            foxglove,
            simulator_params,
            source,
            analyser_params,
            recorder_params,
            side,
        )
        for spec in specs:
            graph.start(spec)
        watch = _peer_watch(side, result.source) if side.split else None
        _watch(graph, executor, view, console if live else None, result, pending, watch)
    finally:
        _stop(graph, previous, result, pending)
        result.reports = view.reports
        result.last_report = view.last
        result.diagnostics = view.diag
        executor.shutdown()
        view.node.destroy_node()
        rclpy.try_shutdown(context=context)
        os.environ.clear()
        os.environ.update(saved)
    if record is not None:
        _read_back(record, result)
    return result


def _read_back(bag: Path, result: UpResult) -> None:
    """The closed bag's counts and losses: the summary states what the bag holds."""
    try:
        reader = BagReader(bag)
    except InputError as exc:
        result.failure = result.failure or f"the bag cannot be read back: {exc}"
        result.exit_code = result.exit_code or 1
        return
    result.recorded = {t: info.message_count for t, info in reader.topics.items()}
    losses = {loss.topic: loss for loss in reader.losses}
    short = shortfall(result, losses.get(SIGNALS.name))
    if short is not None:
        losses[SIGNALS.name] = short
    result.lost = [loss for loss in losses.values() if loss.lost]
    if result.lost and result.exit_code == 0:
        result.exit_code = EXIT_DATA_LOST


def shortfall(result: UpResult, recorded: TopicLoss | None) -> TopicLoss | None:
    """The signal blocks the source reported published (its last ``last_sequence``) that
    the closed bag neither holds nor names as lost: a loss at the tail, which no later
    block revealed (a recorder killed before it could say so). None: nothing short.
    ``recorded``: the bag's own loss record of the topic."""
    src = result.diagnostics.get(f"{NAMESPACE}/{result.source}", {})
    try:
        last = int(src["last_sequence"])
    except (KeyError, ValueError):
        return None
    held = result.recorded.get(SIGNALS.name, 0)
    gaps = list(recorded.gaps) if recorded else []
    lost = sum(b - a + 1 for a, b in gaps)
    missing = last + 1 - held - lost
    if missing <= 0 or (recorded is not None and recorded.restarts):
        return None
    return TopicLoss(SIGNALS.name, held, [*gaps, (last + 1 - missing, last)])


def _count(values: dict[str, str], key: str) -> int:
    try:
        return int(values.get(key, -1))
    except ValueError:
        return -1


def drained(
    diag: dict[str, dict[str, str]], source: str, running: set[str], view_reports: int
) -> bool:
    """Whether the consumers in ``running`` have taken the source's last block (the
    ``last_sequence`` of its diagnostics: signals and, where it sends them, encoders), and
    the recorder and the view every report the analyser says it sent: then the graph can
    stop with nothing in flight."""
    last = _count(diag.get(f"{NAMESPACE}/{source}", {}), "last_sequence")
    ana = diag.get(ANALYSER_STATUS, {})
    reports = max(0, _count(ana, "reports"))
    if ANALYSER in running:
        if _count(ana, "last_sequence") < last or view_reports < reports:
            return False
        # The last window may be completed by the last encoder block, after the signals'.
        encoders = _count(ana, "last_encoder_sequence")
        if 0 <= encoders < last:
            return False
    if RECORDER in running:
        rec = diag.get(RECORDER_STATUS, {})
        if _count(rec, f"last {SIGNALS.name}") < last:
            return False
        # Every numbered topic it has had a message of (the encoders, where the source
        # sends them) up to the same block: their last may come after the signals' last.
        for key in rec:
            seen = key.startswith("last ") and _count(rec, "received " + key[5:]) > 0
            if seen and _count(rec, key) < last:
                return False
        if ANALYSER in running and _count(rec, f"received {TUNING_REPORT.name}") < reports:
            return False
    return True


def _peer_watch(side: Side, source: str) -> PeerWatch:
    if side.source_here:
        names = ", ".join(ROLES[r] for r in side.wait_for) or "none"
        other = f"the consumers' side (subscribers {names} of {SIGNALS.name})"
    else:
        other = f"the rig's side ({source}, publishing {SIGNALS.name})"
    return PeerWatch(side, other, time.monotonic())


def _other_side_present(node: Node, side: Side) -> bool:
    """Whether the other half of a split graph shows on the graph now."""
    if not side.source_here:
        return node.count_publishers(SIGNALS.name) > 0
    names = {i.node_name for i in node.get_subscriptions_info_by_topic(SIGNALS.name)}
    return all(n in names for n in side.wait_for_nodes())


def _say(console: Console | None, line: str) -> None:
    if console is not None:
        console.print(line)
    else:
        print(line, flush=True)


def _drain(
    graph: Graph,
    executor: SingleThreadedExecutor,
    view: LiveView,
    result: UpResult,
    pending: dict[str, float],
) -> None:
    """Serve the view until the consumers here hold the source's last block and report."""
    end = time.monotonic() + DRAIN_TIMEOUT_S
    while time.monotonic() < end:
        running = {n for n, c in graph.children.items() if c.proc.poll() is None}
        if drained(view.diag, result.source, running - set(pending), view.reports):
            result.drained = True
            return
        executor.spin_once(timeout_sec=0.1)


def _watch(
    graph: Graph,
    executor: SingleThreadedExecutor,
    view: LiveView,
    console: Console | None,
    result: UpResult,
    pending: dict[str, float],
    watch: PeerWatch | None = None,
) -> None:
    """Serve the view until the source is done, a node fails, the other side of a split
    graph (``watch``) did not come, or Ctrl-C; the table lives on ``console`` (None: a
    headline every 2 s, for a log). ``pending``: the consumers that died, to be started
    again, and when."""
    display = Live(view.render(), console=console, refresh_per_second=4) if console else None
    last_print = start = time.monotonic()
    if display is not None:
        display.start()
    try:
        while True:
            now = time.monotonic()
            for name, due in list(pending.items()):
                if now >= due:
                    graph.restart(name)
                    del pending[name]
            executor.spin_once(timeout_sec=0.1)
            if display is not None:
                display.update(view.render())
            elif time.monotonic() - last_print > 2.0:
                print(view.headline(), flush=True)
                last_print = time.monotonic()
            bad = graph.failed(skip=pending)
            if bad is not None:
                name, how = bad.spec.name, Graph.describe_exit(bad.proc.returncode)
                n = graph.restarts.get(name, 0)
                # Status 2 is bad input (a parameter, a namesake on the graph): the same again.
                usage = bad.proc.returncode == EXIT_USAGE
                if bad.spec.respawn and not usage and n < len(RESPAWN_DELAYS_S):
                    delay = RESPAWN_DELAYS_S[n]
                    line = (
                        f"node {name} {how} after {now - start:.1f} s; starting it again in "
                        f"{delay:g} s ({n + 1} of {len(RESPAWN_DELAYS_S)})"
                    )
                    result.respawns.append(line)
                    if console is not None:
                        console.print(line)
                    else:
                        print(line, file=sys.stderr, flush=True)
                    pending[name] = now + delay
                    continue
                result.exit_code = Graph.exit_status(bad.proc.returncode)
                result.failed_node = bad.spec.name
                result.failure = f"{how}\n{graph.tail(name)}"
                return
            if watch is not None:
                present = _other_side_present(view.node, watch.side)
                name = f"{NAMESPACE}/{result.source}"
                src, heard = view.diag.get(name, {}), view.heard.get(name)
                for line in watch.update(time.monotonic(), present, src, heard):
                    _say(console, line)
                if watch.failure:
                    # Gone mid-run, the rest of the run is missing; never there, nothing is.
                    gone = watch.gone_since_s is not None
                    result.exit_code = EXIT_DATA_LOST if gone else 1
                    result.failure = watch.failure
                    return
                if not watch.side.source_here and watch.done:
                    _drain(graph, executor, view, result, pending)
                    return
            if result.source in graph.children and graph.exited(result.source):
                _drain(graph, executor, view, result, pending)
                return
    except KeyboardInterrupt:
        result.exit_code = 130
    finally:
        if display is not None:
            display.update(view.render())
            display.stop()


def _stop(graph: Graph, previous: dict, result: UpResult, pending: dict[str, float]) -> None:
    """Stop every node in order, put the signal handlers back, and record how each ended
    (a consumer still waiting to be started again is not a failure of the run)."""
    # A second Ctrl-C must not cut the stop short (the recorder is closing its bag).
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        graph.stop_all(drained=result.drained)
    finally:
        signal.signal(signal.SIGINT, signal.default_int_handler)
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    for name, child in graph.children.items():
        code = child.proc.returncode
        result.node_exit[name] = code
        if name in pending:
            continue
        if code not in (0, None) and not result.failed_node and result.exit_code == 0:
            result.exit_code, result.failed_node = Graph.exit_status(code), name
            result.failure = f"{Graph.describe_exit(code)}\n{graph.tail(name)}"


def _summary_line(text: str, file) -> None:
    """One line of the summary, wrapped to :data:`SUMMARY_COLUMNS` (its continuation
    indented under it; a word longer than a line, a path, is not cut)."""
    lead = len(text) - len(text.lstrip(" "))
    lines = textwrap.wrap(
        text,
        SUMMARY_COLUMNS,
        subsequent_indent=" " * (lead + 4),
        break_long_words=False,
        break_on_hyphens=False,
    )
    for line in lines or [""]:
        print(line, file=file)


def print_summary(result: UpResult, file=sys.stdout) -> None:
    """The run in a few lines: blocks, reports, agreement, the bag's path; each wrapped to
    :data:`SUMMARY_COLUMNS` (a long path may still run over)."""
    sim = result.diagnostics.get(f"{NAMESPACE}/{result.source}", {})
    ana = result.diagnostics.get(ANALYSER_STATUS, {})
    model = (
        f", model {sim.get('model_speed_factor', '?')}x real time"
        if result.source == SIMULATOR
        else ""
    )
    _summary_line(
        f"blocks published {sim.get('blocks_published', '?')} "
        f"(real-time factor {sim.get('real_time_factor', '?')}{model})",
        file=file,
    )
    _summary_line(
        f"tuning reports {result.reports}, gaps {ana.get('gaps', '?')}, "
        f"bad blocks {ana.get('bad_blocks', '?')}",
        file=file,
    )
    if result.source != SIMULATOR and sim.get("_message", "streaming") != "streaming":
        _summary_line(f"source: {sim['_message']}", file=file)
    r = result.last_report
    if r is not None:
        disagree = [e for e in r.entries if not e.agree]
        _summary_line(
            f"last report: {len(r.entries)} entries, {len(disagree)} disagree with the law, "
            f"{r.indeterminate_count} indeterminate: "
            + ("all agree" if r.all_agree else "see the table"),
            file=file,
        )
        for e in disagree:
            causes = "/".join(c for c in (e.translational_cause, e.rotational_cause) if c)
            _summary_line(
                f"  stage {e.stage} l={e.harmonic} {e.member}: measured {e.translational} "
                f"{e.rotational}, predicted {e.predicted_translational} {e.predicted_rotational}"
                f" ({causes})",
                file=file,
            )
        for v in r.verdicts:
            alt = (
                f"N={v.alternative_planets} r={v.alternative_residue} {v.alternative_score:.2f}"
                if v.alternative_planets
                else "none"
            )
            _summary_line(
                f"  verdict stage {v.stage} {v.direction}: {v.verdict} (score {v.score:.2f}, "
                f"best other law {alt}, margin {v.margin:+.2f})",
                file=file,
            )
        if r.verdict:
            _summary_line(f"verdict on the law: {r.verdict}", file=file)
    for line in result.respawns:
        _summary_line(line, file=file)
    if result.bag is not None:
        counts = ", ".join(f"{t} {n}" for t, n in result.recorded.items())
        _summary_line(f"bag: {result.bag} ({counts or 'nothing recorded'})", file=file)
        for loss in result.lost:
            _summary_line(f"DATA LOST: {loss.describe()}", file=file)
    _summary_line(f"node logs: {result.log_dir}", file=file)
