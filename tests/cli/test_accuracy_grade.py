"""``--accuracy-grade Q`` on ``simulate`` and ``up``: a graded run, and one-line refusals."""

import re

import pytest

from planetary_ros.bag.reader import BagReader
from planetary_ros.runs.simulate import RUN_RECORD, RUN_RESULT
from tests.helpers.cli import run_cli


def test_a_grade_6_run_reports_and_records_its_contact_losses(tmp_path):
    out = tmp_path / "g6"
    done = run_cli(
        "simulate",
        "rig",
        "--duration",
        "0.5",
        "--out",
        str(out),
        "--accuracy-grade",
        "6",
        "--seed",
        "2",
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    printed = int(re.search(r"(\d+) mesh contact losses", done.stdout).group(1))
    reader = BagReader(out)
    (result,) = reader.metadata_records(RUN_RESULT)
    assert int(result["contact_losses"]) == printed
    per_mesh = [int(n) for n in result["contact_losses_per_mesh"].split()]
    assert len(per_mesh) == 16 and sum(per_mesh) == printed
    (record,) = reader.metadata_records(RUN_RECORD)
    assert "accuracy_grade: 6" in record["imperfections"]
    assert "seed: 2" in record["imperfections"]


@pytest.mark.parametrize("command", ["simulate", "up"])
def test_measured_like_and_a_grade_are_mutually_exclusive(tmp_path, command):
    args = ["rig", "--measured-like", "--accuracy-grade", "6"]
    if command == "simulate":
        args += ["--duration", "0.1", "--out", str(tmp_path / "x")]
    done = run_cli(command, *args)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        f"planetary-rig {command}: error: argument --accuracy-grade: not allowed with "
        "argument --measured-like"
    ] or done.stderr.strip().splitlines() == [
        f"planetary-rig {command}: error: argument --measured-like: not allowed with "
        "argument --accuracy-grade"
    ]
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize(
    ("command", "grade"), [("simulate", "0"), ("simulate", "12"), ("simulate", "x"), ("up", "12")]
)
def test_a_bad_grade_is_one_line_naming_the_option_and_value(tmp_path, command, grade):
    args = ["rig", "--accuracy-grade", grade]
    if command == "simulate":
        args += ["--duration", "0.1", "--out", str(tmp_path / "x")]
    done = run_cli(command, *args)
    assert done.returncode == 2
    (line,) = done.stderr.strip().splitlines()
    assert "--accuracy-grade" in line and grade in line and "1..11" in line
