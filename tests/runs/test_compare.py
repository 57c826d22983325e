"""``compare`` of two tuning designs: model1 against model3 differ exactly where their laws
do (the second stage flips between translational and rotational excitation)."""

import json

import pytest

from planetary_ros.dsp.settings import AnalysisSettings
from planetary_ros.gears.config import load_config
from planetary_ros.runs.compare import compare_bags
from planetary_ros.runs.request import RunRequest
from planetary_ros.runs.simulate import simulate_to_bag
from tests.helpers.cli import run_cli


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("cmp")
    for name in ("model1", "model3"):
        simulate_to_bag(RunRequest(load_config(name), duration_s=2.2), d / name)
    return d / "model1", d / "model3"


def test_model1_against_model3_differs_where_the_laws_do(runs):
    cmp = compare_bags(*runs, AnalysisSettings(harmonics=5))
    assert len(cmp.pairs) == 20
    for p in cmp.pairs:
        stage = p.key[0]
        if stage == 1:  # the first stages share their law
            assert p.predicted_equal
        if not p.predicted_equal:
            # Measured classes flip as the laws do: model1 tuned, model3 in phase.
            for _, j in p.a.judgements():
                assert j.measured == j.predicted
            assert (p.b.translational.measured, p.b.rotational.measured) == ("TS", "RE")
            assert not p.classes_equal
    # Stage 2, l = 1, 3, 5: translation in model1 (TE), rotation in model3 (RE).
    flipped = {p.key[:2] for p in cmp.pairs if not p.predicted_equal}
    assert {(2, 1), (2, 3), (2, 5)} <= flipped
    assert cmp.classes_differ == cmp.predicted_differ == 8
    assert cmp.differences_as_predicted
    d = {p.key: p.to_dict() for p in cmp.pairs}
    # Where model1's second stage excites translation and model3's does not, the level
    # falls by tens of dB; its rotation rises by tens of dB.
    assert d[(2, 1, "sun1")]["translational_db_difference"] < -40
    assert d[(2, 1, "sun1")]["rotational_db_difference"] > 40


def test_a_bag_against_itself_differs_nowhere_and_the_json_says_so(runs):
    out = run_cli("compare", str(runs[0]), str(runs[0]), "--json", "--harmonics", "5")
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["summary"] == {
        "entries": 20,
        "classes_differ": 0,
        "predicted_differ": 0,
        "differences_as_predicted": True,
    }
    assert all(e["translational_db_difference"] == 0 for e in report["entries"])


def test_a_floor_against_a_floor_is_marked_in_the_json_and_the_table(runs):
    """A line suppressed in both runs compares one floor with another: the JSON flags it
    and the table prints its difference in brackets; a line excited in either run not."""
    args = ("compare", str(runs[0]), str(runs[1]), "--harmonics", "5")
    report = json.loads(run_cli(*args, "--json").stdout)
    text = run_cli(*args).stdout.splitlines()
    rows = {tuple(line.split()[:3]): line for line in text if line[:2].strip().isdigit()}
    floors = 0
    for e in report["entries"]:
        both = e["a_translational"] == e["b_translational"] == "TS"
        assert e["translational_floor_against_floor"] is both
        assert e["rotational_floor_against_floor"] is (
            e["a_rotational"] == e["b_rotational"] == "RS"
        )
        line = rows[(str(e["stage"]), str(e["harmonic"]), e["member"])]
        dt = f"({e['translational_db_difference']:.1f})"
        assert (dt in line) is both, line
        floors += both
    assert floors >= 4


def test_the_two_bags_read_side_by_side_compare_as_one_after_the_other(runs):
    """With two workers bag B is analysed on a forked process while A is read here: the
    comparison is the same, to the last digit of its JSON."""
    settings = AnalysisSettings(harmonics=5)
    one = compare_bags(*runs, settings, workers=1).to_json()
    two = compare_bags(*runs, settings, workers=2).to_json()
    assert json.dumps(two) == json.dumps(one)
