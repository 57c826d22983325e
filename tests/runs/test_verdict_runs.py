"""The verdict on simulated runs as a user makes them (a bag, `analyse`): measured-like and
graded gear errors never contradict the right law, a wrong law is never confirmed, and the
Monte Carlo calibration of bench/verdict_calibration.py holds at reduced size."""

import importlib.util
from collections import Counter

import pytest

from planetary_ros.dsp.verdict import VerdictSettings
from planetary_ros.gears.config import load_config
from planetary_ros.runs.analyse import analyse_bag
from planetary_ros.runs.request import RunRequest
from planetary_ros.runs.simulate import simulate_to_bag
from tests.helpers.cli import REPO

SEEDS = range(10)
KINDS = ("measured_like", "grade5", "grade7")


def _calibration():
    spec = importlib.util.spec_from_file_location(
        "verdict_calibration", REPO / "bench" / "verdict_calibration.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def calibration():
    return _calibration()


@pytest.fixture(scope="module")
def rig_runs(calibration, tmp_path_factory):
    """The rig at 10 seeds of --measured-like and of ISO 1328 classes 5 and 7, simulated and
    analysed as `simulate` and `analyse` do (2.5 s, the first 2 s window)."""
    cache = str(tmp_path_factory.mktemp("verdict_runs"))
    return {
        kind: [calibration.run_case(("rig", kind, seed, cache)) for seed in SEEDS] for kind in KINDS
    }


def _verdicts(run, calibration):
    from planetary_ros.dsp.verdict import judge

    law = calibration._law(run["planets"], run["residues"], 5)
    return judge(run["observations"], law, VerdictSettings(), run["planets"])


def test_gear_errors_never_contradict_the_rigs_law(rig_runs, calibration):
    got = Counter()
    for kind, runs in rig_runs.items():
        for run in runs:
            for v in _verdicts(run, calibration):
                got[kind, str(v.verdict)] += 1
    assert sum(n for (kind, verdict), n in got.items() if verdict == "contradicted") == 0
    # Sub-micron errors leave every margin: all 10 seeds x 2 stages x 2 directions.
    assert got["measured_like", "confirmed"] == 40
    # Graded errors (several um on a ~1 um mesh deflection: the meshes rattle) blur the law:
    # confirmed where the margin allows, else inconclusive.
    assert got["grade5", "confirmed"] >= 10
    assert got["grade5", "confirmed"] + got["grade5", "inconclusive"] == 40
    assert got["grade7", "confirmed"] + got["grade7", "inconclusive"] == 40


def test_the_l1_lines_that_errors_excite_are_named_error_excited(rig_runs):
    """The lines that disagree with the law on measured-like runs are the l = 1 lines the
    paper's Fig. 15 says gear errors excite above all: cause `error`, never `missing`."""
    disagreeing = Counter()
    for run in rig_runs["measured_like"]:
        for e in run["entries"]:
            for _, j in e.judgements():
                if j.measured.determinate and j.measured != j.predicted:
                    disagreeing[e.harmonic, str(j.cause)] += 1
    assert disagreeing, "measured-like runs show error-excited lines"
    assert {cause for _, cause in disagreeing} == {"error"}
    per_harmonic = Counter()
    for (h, _), n in disagreeing.items():
        per_harmonic[h] += n
    assert per_harmonic[1] >= 0.8 * sum(per_harmonic.values())


def test_monte_carlo_calibration_at_reduced_size(rig_runs, calibration, tmp_path):
    """bench/verdict_calibration.py on a few runs: the right law is never contradicted, and
    another law is confirmed in at most 1 % of its judgements (docs/analysis.md has the
    full figures)."""
    cache = str(tmp_path)
    runs = [
        *rig_runs["measured_like"][:3],
        *rig_runs["grade5"][:3],
        calibration.run_case(("rig_3_5", "clean", 0, cache)),
        calibration.run_case(("rig_3_5", "measured_like", 0, cache)),
        calibration.run_case(("model2", "clean", 0, cache)),
    ]
    counts = calibration.evaluate(runs, VerdictSettings())
    right, other = counts["right"], counts["other"]
    assert right["contradicted"] == 0
    assert other["confirmed"] <= 0.01 * sum(other.values())
    assert other["contradicted"] >= 0.5 * sum(other.values())
    assert right["confirmed"] >= 0.75 * sum(right.values())


def test_a_run_analysed_against_another_designs_config(tmp_path):
    """model1's signals with --config model3: the shared first stage (27/77/25) is
    confirmed, the second (39/77/19 against 36/76/20) never is."""
    bag = tmp_path / "model1"
    simulate_to_bag(RunRequest(load_config("model1"), duration_s=2.5), bag)
    result = analyse_bag(bag, config="model3").result
    verdict = {(v.stage, str(v.direction)): str(v.verdict) for v in result.verdicts}
    assert verdict[1, "translational"] == verdict[1, "rotational"] == "confirmed"
    assert "confirmed" not in {verdict[2, "translational"], verdict[2, "rotational"]}
    own = analyse_bag(bag).result
    assert {str(v.verdict) for v in own.verdicts} == {"confirmed"}
