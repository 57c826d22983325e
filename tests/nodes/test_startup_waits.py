"""The start-up and shut-down of ``up`` wait on events (a subscription matched, a block
received, a child exited, a spin that returns when work arrives), never on a fixed sleep:
an event trace of every ``time.sleep`` the project's code calls in every process of a run
(the supervisor and each node, through a ``sitecustomize`` that wraps ``time.sleep``), and a
scan of the sources for such calls. No timing is asserted."""

import ast
import os
import textwrap

import pytest

from tests.helpers.cli import REPO

PACKAGE = REPO / "planetary_ros"

#: Wraps time.sleep in every Python process that finds it on its path: each call is a line
#: "pid seconds file:line" of its caller in the trace file, each process's start a line
#: "pid started argv0".
TRACER = textwrap.dedent(
    """
    import os, sys, time

    _trace = os.environ.get("PLANETARY_SLEEP_TRACE")
    if _trace:
        _sleep = time.sleep

        def sleep(seconds):
            f = sys._getframe(1)
            with open(_trace, "a") as out:
                out.write(f"{os.getpid()} {seconds} {f.f_code.co_filename}:{f.f_lineno}\\n")
            _sleep(seconds)

        time.sleep = sleep
        with open(_trace, "a") as out:
            out.write(f"{os.getpid()} started {' '.join(sys.argv[:1])}\\n")
    """
)


def _sleep_calls(tree: ast.AST) -> list[int]:
    """Lines that call ``time.sleep`` or a bare ``sleep`` (``from time import sleep``)."""
    lines = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            f = node.func
            if (isinstance(f, ast.Attribute) and f.attr == "sleep") or (
                isinstance(f, ast.Name) and f.id == "sleep"
            ):
                lines.append(node.lineno)
    return lines


def test_the_sources_call_no_sleep():
    found = {
        str(path.relative_to(REPO)): lines
        for path in PACKAGE.rglob("*.py")
        if (lines := _sleep_calls(ast.parse(path.read_text(), str(path))))
    }
    assert found == {}


def test_the_tracer_sees_a_sleep(tmp_path):
    """The trace is not empty by construction: a sleep in a child is written down."""
    import subprocess
    import sys

    (tmp_path / "site").mkdir()
    (tmp_path / "site" / "sitecustomize.py").write_text(TRACER)
    trace = tmp_path / "trace.txt"
    env = _env(tmp_path / "site", trace)
    subprocess.run([sys.executable, "-c", "import time; time.sleep(0.01)"], env=env, check=True)
    assert " 0.01 <string>:1" in trace.read_text()


def _env(site, trace) -> dict[str, str]:
    env = dict(os.environ, PLANETARY_SLEEP_TRACE=str(trace))
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(site), env.get("PYTHONPATH")) if p)
    return env


@pytest.mark.ros
@pytest.mark.timeout(180)
def test_a_run_starts_and_stops_without_a_fixed_sleep(processes, tmp_path):
    (tmp_path / "site").mkdir()
    (tmp_path / "site" / "sitecustomize.py").write_text(TRACER)
    trace = tmp_path / "trace.txt"
    trace.write_text("")
    bag = tmp_path / "run"
    up = processes.cli(
        "up", "rig", "--duration", "3", "--record", str(bag), env=_env(tmp_path / "site", trace)
    )
    assert up.wait(150) == 0, up.stderr.read()
    lines = trace.read_text().splitlines()
    ours = [line for line in lines if " started " not in line and str(PACKAGE) in line]
    assert ours == []
    # Every process of the run was traced: the command and its three nodes at least.
    started = {line.split()[0] for line in lines if " started " in line}
    assert len(started) >= 4, lines
