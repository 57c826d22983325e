"""The project's own launcher: one process per node, started, watched and stopped by PID.

Why a process per node: the machine has two cores and the simulator's integrator wants one
of them to itself; separate processes run the simulator, the analyser and the recorder in
parallel (one process would serialise them on the GIL), a recorder killed outright leaves
the others running (and its bag readable), and it is the model ``ros2 launch`` uses, so a
colcon user running ``ros2 run`` gets the same nodes. Each child's output goes to a log
file; a child that fails is reported with how it ended and the last lines of its log. A
node marked ``respawn`` (a consumer: the analyser, the Foxglove bridge) may be started again
by the caller (:meth:`Graph.restart`, as ``ros2 launch``'s ``respawn``), its log continued;
the others are stopped: SIGINT, then SIGTERM, then SIGKILL, each to that child's PID only.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import subprocess
import sys
import time
from collections.abc import Container
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import yaml

from planetary_ros.nodes import NODE_PROCESS_ENV

_PR_SET_PDEATHSIG = 1


def _die_with_parent() -> None:
    """In the child, before exec: SIGTERM when the supervisor dies, however it dies (even
    SIGKILL), so no node outlives its graph (Linux; elsewhere a no-op)."""
    try:
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
    except OSError:
        pass


def ros_value(value: Any) -> str:
    """A parameter value as ``-p name:=value`` wants it (floats keep their point)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return (
            "[" + ", ".join(_quoted(v) if isinstance(v, str) else ros_value(v) for v in value) + "]"
        )
    if isinstance(value, str):
        # Quoted unless YAML reads it back as this very string ("123", "true", "a:=b" not).
        plain = not any(ch in value for ch in ":,[]{}#'\"") and value.strip() == value
        return value if plain and value and yaml.safe_load(value) == value else _quoted(value)
    return str(value)


def _quoted(text: str) -> str:
    """A YAML single-quoted string (``:=`` or commas inside a value confuse rcl's parser)."""
    return "'" + text.replace("'", "''") + "'"


@dataclass
class NodeSpec:
    """One node process: its module (``planetary_ros.nodes.<name>``) and the parameters it
    is given (the rest keep the node's declared defaults)."""

    name: str
    params: dict[str, Any] = field(default_factory=dict)
    #: Start it again when it dies: it only consumes, so the rest of the graph goes on.
    respawn: bool = False
    #: Parameters a node started again gets on top of ``params``.
    restart_params: dict[str, Any] = field(default_factory=dict)

    def command(self) -> list[str]:
        cmd = [sys.executable, "-m", f"planetary_ros.nodes.{self.name}", "--ros-args"]
        for key, value in self.params.items():
            cmd += ["-p", f"{key}:={ros_value(value)}"]
        return cmd


@dataclass
class Child:
    spec: NodeSpec
    proc: subprocess.Popen
    log: Path


class Graph:
    """Node processes of one run. Use as a context manager: every child is stopped on exit."""

    def __init__(self, log_dir: Path, env: dict[str, str] | None = None) -> None:
        self.log_dir = log_dir
        #: The nodes' environment (None: this process's): the network they join.
        self.env = env
        self.children: dict[str, Child] = {}
        #: Times each node was started again.
        self.restarts: dict[str, int] = {}

    def start(self, spec: NodeSpec, *, append: bool = False) -> Child:
        self.log_dir.mkdir(parents=True, exist_ok=True)
        log = self.log_dir / f"{spec.name}.log"
        with log.open("ab" if append else "wb") as out:
            if append:
                out.write(f"--- {spec.name} started again ---\n".encode())
                out.flush()
            proc = subprocess.Popen(
                spec.command(),
                stdout=out,
                stderr=subprocess.STDOUT,
                env=dict(os.environ if self.env is None else self.env) | {NODE_PROCESS_ENV: "1"},
                preexec_fn=_die_with_parent,
            )
        child = Child(spec, proc, log)
        self.children[spec.name] = child
        return child

    def restart(self, name: str) -> Child:
        """Start a node that ended again, with its ``restart_params`` on top of its
        parameters; its log goes on."""
        self.restarts[name] = self.restarts.get(name, 0) + 1
        spec = self.children[name].spec
        params = {**spec.params, **spec.restart_params}
        return self.start(replace(spec, params=params), append=True)

    def failed(self, skip: Container[str] = ()) -> Child | None:
        """A child that exited with a non-zero status, if any (``skip``: names already
        being dealt with)."""
        for name, c in self.children.items():
            if name not in skip and c.proc.poll() not in (None, 0):
                return c
        return None

    def exited(self, name: str) -> bool:
        return self.children[name].proc.poll() is not None

    def stop(self, names: list[str] | None = None, timeout_s: float = 8.0) -> None:
        """Stop children (default: all), in the order given: each gets SIGINT, then they
        are waited for together; whoever is left gets SIGTERM, then SIGKILL."""
        procs = [self.children[n].proc for n in (names or list(self.children))]
        for sig, wait_s in (
            (signal.SIGINT, timeout_s),
            (signal.SIGTERM, 3.0),
            (signal.SIGKILL, 3.0),
        ):
            running = [p for p in procs if p.poll() is None]
            if not running:
                return
            for p in running:
                p.send_signal(sig)
            deadline = time.monotonic() + wait_s
            for p in running:
                with contextlib.suppress(subprocess.TimeoutExpired):
                    p.wait(max(0.0, deadline - time.monotonic()))

    def stop_all(self, drained: bool = False) -> None:
        """Stop every child: the sources first (simulator, a rig's source, player), then the
        analyser, the recorder last, so it records what the others still send. ``drained``:
        the consumers hold everything sent (the caller saw it in their diagnostics), so
        nothing is left to record and they stop together, each process's stop beside the
        others'."""
        order = {
            "rig_simulator": 0,
            "ros_source": 0,
            "opendaq_source": 0,
            "bag_player": 0,
            "spectrum_analyser": 1,
            "bag_recorder": 2,
        }

        def rank(name: str) -> int:
            r = order.get(name, 3)
            return min(r, 1) if drained else r

        for r in sorted({rank(n) for n in self.children}):
            self.stop([n for n in self.children if rank(n) == r])

    @staticmethod
    def describe_exit(code: int | None) -> str:
        """How a child ended, in words: ``killed by SIGKILL (status 137)``."""
        if code is None:
            return "still running"
        if code < 0:
            try:
                name = signal.Signals(-code).name
            except ValueError:
                name = f"signal {-code}"
            return f"killed by {name} (status {128 - code})"
        return f"exited with status {code}"

    @staticmethod
    def exit_status(code: int | None) -> int:
        """A child's status as a shell reports it (killed by signal N: 128 + N)."""
        if code is None:
            return 1
        return 128 - code if code < 0 else code

    def tail(self, name: str, lines: int = 5) -> str:
        text = self.children[name].log.read_text(errors="replace").strip().splitlines()
        return "\n".join(text[-lines:])

    def __enter__(self) -> Graph:
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop_all()
