"""Node parameters: declared with descriptions and ranges that rclpy enforces, a value out
of range refused in one line, and docs/interfaces.md listing each with its default."""

import importlib
import re
import subprocess

import pytest

from tests.helpers.cli import REPO

pytestmark = [pytest.mark.ros, pytest.mark.timeout(120)]

NODES = (
    "rig_simulator",
    "spectrum_analyser",
    "ros_source",
    "opendaq_source",
    "bag_recorder",
    "bag_player",
    "foxglove_bridge",
)


def _documented(node: str) -> dict[str, tuple[str, str]]:
    """{parameter: (default, range)} from the node's table in docs/interfaces.md."""
    text = (REPO / "docs" / "interfaces.md").read_text()
    section = text.split(f"### `{node}`", 1)[1].split("\n### ", 1)[0]
    rows = re.findall(r"^\| `(\w+)` \| `(.*?)` \| (.*?) \|", section, flags=re.MULTILINE)
    return {name: (default, rng.strip()) for name, default, rng in rows}


def _written(value) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, list):
        return "[" + ", ".join(v if v else '""' for v in value) + "]"
    return '""' if value == "" else repr(value)


@pytest.mark.parametrize("node", NODES)
def test_every_parameter_is_documented_with_its_default_and_range(node):
    params = importlib.import_module(f"planetary_ros.nodes.{node}").PARAMETERS
    docs = _documented(node)
    assert list(docs) == [p.name for p in params]
    for p in params:
        default, rng = docs[p.name]
        assert default == _written(p.default), p.name
        assert rng == p.range, p.name


@pytest.mark.parametrize(
    ("node", "param", "line"),
    [
        ("spectrum_analyser", "window_s:=0.5", "parameter window_s: 0.5: must be >= 1"),
        ("rig_simulator", "duration_s:=-1.0", "parameter duration_s: -1: must be in [0, 86400]"),
        ("bag_player", "rate:=0.0", "parameter rate: 0: must be > 0"),
        ("bag_player", "rate:=-1.0", "parameter rate: -1: must be > 0"),
        (
            "rig_simulator",
            "block_duration_s:=2.0",
            "parameter block_duration_s: 2: must be in (0, 1]",
        ),
        ("bag_recorder", "flush_period_s:=10", "parameter flush_period_s: expected a float"),
        # NaN passes every range comparison: refused by name.
        ("rig_simulator", "duration_s:=.nan", "parameter duration_s: nan: must be in [0, 86400]"),
        ("bag_player", "rate:=.inf", "parameter rate: inf: must be"),
        (
            "rig_simulator",
            "integrator:=euler",
            "parameter integrator: 'euler': must be one of rk4, rk4-switch",
        ),
        # The node's run request names the parameter whose value the run cannot take.
        (
            "rig_simulator",
            "sample_rate_hz:=1000.0",
            "parameter sample_rate_hz: 1000: must exceed twice the highest analysed line",
        ),
        (
            "rig_simulator",
            "duration_s:=1e6",
            "parameter duration_s: 1000000: must be in [0, 86400]",
        ),
        ("rig_simulator", "config:=nosuch", "parameter config: 'nosuch': not a bundled config"),
    ],
)
def test_a_value_out_of_range_or_type_is_one_line_and_exit_2(processes, node, param, line):
    args = ["-m", f"planetary_ros.nodes.{node}", "--ros-args", "-p", param]
    proc = processes.start(*args, stderr=subprocess.STDOUT)
    out, _ = proc.communicate(timeout=60)
    assert proc.returncode == 2, out
    errors = [ln for ln in out.splitlines() if ln.startswith(f"{node}: error:")]
    assert len(errors) == 1 and line in errors[0], out
