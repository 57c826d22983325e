"""``--integrator`` on ``simulate``: the choice reaches the simulator and the bag's run
record; an unknown name is one line and exit 2."""

import pytest

from planetary_ros.bag.reader import BagReader
from planetary_ros.runs.simulate import RUN_RECORD
from tests.helpers.cli import run_cli


@pytest.mark.parametrize(
    ("args", "recorded"), [((), "rk4-switch"), (("--integrator", "rk4"), "rk4")]
)
def test_the_integrator_is_recorded_with_the_run(tmp_path, args, recorded):
    out = tmp_path / "run"
    done = run_cli("simulate", "rig", "--duration", "0.05", "--out", str(out), *args, timeout=300)
    assert done.returncode == 0, done.stderr
    (record,) = BagReader(out).metadata_records(RUN_RECORD)
    assert f"integrator: {recorded}\n" in record["sensors"]


@pytest.mark.parametrize("command", ["simulate", "up", "sweep"])
def test_an_unknown_integrator_is_one_line_and_exit_2(tmp_path, command):
    args = ["rig", "--integrator", "euler"]
    if command == "simulate":
        args += ["--duration", "0.1", "--out", str(tmp_path / "x")]
    if command == "sweep":
        args += ["--out", str(tmp_path / "x")]
    done = run_cli(command, *args)
    assert done.returncode == 2
    (line,) = done.stderr.strip().splitlines()
    assert "--integrator" in line and "'euler'" in line and "rk4-switch" in line
    assert not (tmp_path / "x").exists()
