"""A full disk is one line, never a traceback, and never a half output that looks whole:
`simulate`, `import` and `recover` remove what they began, `analyse --report` leaves no
0-byte file, and a recorder under `up` stops with the bag readable to its last chunk and
the run ended, the recorder named (tests/helpers/full_disk.py: a tmpfs of a few MB)."""

import numpy as np
import pytest
import yaml

from planetary_ros.bag import BagReader
from tests.helpers.cli import REPO
from tests.helpers.full_disk import small_disk

FULL = ("No space left on device", "File too large")  # ENOSPC on a tmpfs, EFBIG by rlimit


def _one_line(out) -> str:
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in out.stderr, out.stderr
    return lines[0]


def test_simulate_on_a_full_disk_is_one_line_and_leaves_no_bag(tmp_path):
    with small_disk(tmp_path, 1.0) as disk:
        out = disk.run("simulate", "rig", "--duration", "4", "--out", str(disk.path / "b"))
        assert out.returncode == 2
        line = _one_line(out)
        assert "cannot write the bag" in line and any(f in line for f in FULL), line
        assert not (disk.path / "b").exists()


def test_import_and_recover_on_a_full_disk_leave_nothing_behind(tmp_path):
    csv = tmp_path / "run.csv"
    rng = np.random.default_rng(1)
    rows = "\n".join(f"{a:.6f},{b:.6f}" for a, b in rng.normal(size=(60000, 2)))
    csv.write_text("a1,a2\n" + rows + "\n")
    m = tmp_path / "map.yaml"
    m.write_text(
        yaml.safe_dump(
            {
                "sample_rate_hz": 25600.0,
                "channels": [
                    {"source": "a1", "name": "sun1_acc_x", "unit": "m/s^2"},
                    {"source": "a2", "name": "sun2_acc_x", "unit": "m/s^2"},
                ],
            }
        )
    )
    with small_disk(tmp_path, 0.3) as disk:
        out = disk.run(
            "import", str(csv), "--config", "rig", "--map", str(m), "--out", str(disk.path / "i")
        )
        assert out.returncode == 2 and any(f in _one_line(out) for f in FULL), out.stderr
        assert not (disk.path / "i").exists()
        out = disk.run("recover", str(REPO / "bags" / "rig_clean"), "--out", str(disk.path / "r"))
        assert out.returncode == 2 and any(f in _one_line(out) for f in FULL), out.stderr
        assert not (disk.path / "r").exists()


def test_a_report_on_a_full_disk_is_one_line_and_no_empty_file(tmp_path):
    """The line names the option, the path and the reason (not "None: cannot write"), and
    no 0-byte or temporary file is left behind."""
    with small_disk(tmp_path, 0.1) as disk:
        report = disk.path / "r.html"
        out = disk.run("analyse", str(REPO / "bags" / "rig_clean"), "--report", str(report))
        assert out.returncode == 2
        line = _one_line(out)
        assert f"--report: '{report}': cannot write" in line and any(f in line for f in FULL)
        assert not report.exists() and not list(disk.path.glob(".r.html.*"))


@pytest.mark.ros
@pytest.mark.timeout(180)
def test_a_recorder_on_a_full_disk_ends_the_run_and_its_bag_reads_back(tmp_path):
    with small_disk(tmp_path, 3.0) as disk:
        bag = disk.path / "run"
        up = disk.popen("up", "rig", "--duration", "20", "--record", str(bag))
        _, err = up.communicate(timeout=150)
        assert up.returncode == 1, err  # the recorder's status: it could not go on
        assert "planetary-rig: error: node bag_recorder exited with status 1" in err
        assert "Traceback" not in err
        reader = BagReader(bag)  # unfinished, read to its last complete chunk
        signals = [reader.decode(m).sequence for m in reader.messages(["/rig/signals"])]
        assert signals and signals == list(range(len(signals)))
