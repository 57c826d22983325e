"""A `simulate` that fails after it began its bag leaves no bag behind: an empty,
valid-looking bag at --out would pass for a run, and a rerun would be refused with
"already exists"."""

import pytest

from planetary_ros.errors import InputError
from planetary_ros.gears.config import load_config
from planetary_ros.gears.simulator import Simulator
from planetary_ros.runs.request import RunRequest
from planetary_ros.runs.simulate import simulate_to_bag


@pytest.mark.parametrize("error", [InputError("a bad setting"), KeyboardInterrupt()])
def test_a_failed_run_removes_its_bag(tmp_path, monkeypatch, error):
    calls = []

    def fail(self, n):
        calls.append(n)
        if len(calls) == 3:
            raise error
        return real(self, n)

    real = Simulator.next_block
    monkeypatch.setattr(Simulator, "next_block", fail)
    out = tmp_path / "run"
    with pytest.raises(type(error)):
        simulate_to_bag(RunRequest(load_config("rig"), duration_s=1.0), out)
    assert not out.exists()
    monkeypatch.setattr(Simulator, "next_block", real)
    simulate_to_bag(RunRequest(load_config("rig"), duration_s=0.2), out)  # the rerun is not refused
    assert (out / "metadata.yaml").is_file()
