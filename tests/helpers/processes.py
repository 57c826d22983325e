"""Child processes of a test, each ended by PID when the test ends, also when it fails.

A test asks the ``processes`` fixture (conftest) for them: ``start`` runs Python with any
arguments, ``node`` one of the project's nodes with ``-p`` parameters, ``cli`` the
``planetary-rig`` command. ``stop`` ends one as Ctrl-C does (SIGINT), then kills it if it
does not go; the fixture stops whatever is left, newest first.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from tests.helpers.cli import REPO


class Processes:
    def __init__(self) -> None:
        self.procs: list[subprocess.Popen] = []
        self._dds: Path | None = None

    def _node_env(self) -> dict[str, str]:
        """The environment ``up`` gives its nodes (nodes.network: localhost, and the Fast DDS
        profile of fast announcements, without which a node started before another may
        find it seconds late and miss a stream's first blocks)."""
        from planetary_ros.nodes.network import Network

        if self._dds is None:
            self._dds = Path(tempfile.mkdtemp(prefix="planetary-test-dds-"))
        return Network().environment(dict(os.environ), self._dds)

    def start(self, *args: str, prefix: list[str] | None = None, **kwargs) -> subprocess.Popen:
        """``python ARGS`` in the repository, output piped unless told otherwise; ``prefix``:
        a command it runs under (``ip netns exec HOST``: another host of the test's)."""
        kwargs.setdefault("stdout", subprocess.PIPE)
        kwargs.setdefault("stderr", subprocess.PIPE)
        kwargs.setdefault("text", True)
        proc = subprocess.Popen([*(prefix or []), sys.executable, *args], cwd=REPO, **kwargs)
        self.procs.append(proc)
        return proc

    def node(self, module: str, *params: str, log: Path | None = None) -> subprocess.Popen:
        """A node process with ``-p`` parameters; its output goes to ``log`` or nowhere (a
        pipe nobody reads could block it)."""
        args = ["-m", f"planetary_ros.nodes.{module}", "--ros-args"]
        for p in params:
            args += ["-p", p]
        out = log.open("wb") if log else subprocess.DEVNULL
        try:
            return self.start(*args, stdout=out, stderr=subprocess.STDOUT, env=self._node_env())
        finally:
            if log:
                out.close()  # the child holds its own descriptor

    def cli(self, *args: str, prefix: list[str] | None = None, **kwargs) -> subprocess.Popen:
        """``planetary-rig ARGS`` as a child (``python -m planetary_ros``), under ``prefix``
        as :meth:`start`."""
        return self.start("-m", "planetary_ros", *args, prefix=prefix, **kwargs)

    @staticmethod
    def stop(proc: subprocess.Popen, timeout_s: float = 10.0) -> None:
        """End one child as Ctrl-C does, then by SIGKILL if it has not gone."""
        if proc.poll() is None:
            proc.send_signal(signal.SIGINT)
            try:
                proc.wait(timeout_s)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(timeout_s)

    def stop_all(self) -> None:
        for proc in reversed(self.procs):
            self.stop(proc)
        if self._dds is not None:
            shutil.rmtree(self._dds, ignore_errors=True)
            self._dds = None


def wait_for_subscribers(topic: str, count: int, timeout_s: float = 60.0) -> bool:
    """Whether ``topic`` had ``count`` subscribers within ``timeout_s`` (a probe node in a
    context of its own watches the graph)."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = rclpy.create_node("subscriber_probe", context=context)
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if node.count_subscribers(topic) >= count:
                return True
            time.sleep(0.1)
        return False
    finally:
        rclpy.try_shutdown(context=context)


def child_pid(parent: int, module: str, timeout_s: float = 60.0) -> int:
    """The PID of ``parent``'s child running ``planetary_ros.nodes.<module>``."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        for entry in Path("/proc").iterdir():
            if not entry.name.isdigit():
                continue
            try:
                stat = (entry / "stat").read_text()
                cmd = (entry / "cmdline").read_bytes().split(b"\0")
            except OSError:
                continue
            ppid = int(stat.rsplit(")", 1)[1].split()[1])
            if ppid == parent and f"planetary_ros.nodes.{module}".encode() in cmd:
                return int(entry.name)
        time.sleep(0.2)
    raise AssertionError(f"no {module} under {parent}")


def wait_for_stream(log: Path, timeout_s: float = 60.0) -> None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if log.exists() and "stream started" in log.read_text(errors="replace"):
            return
        time.sleep(0.2)
    raise AssertionError(f"the stream did not start ({log})")
