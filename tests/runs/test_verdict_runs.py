"""The verdict on simulated runs as a user makes them (a bag, `analyse`): gear errors of the
accuracy classes most gearboxes are made to never contradict the right law, another
residue is confirmed in at most 1 % of its judgements, and the calibration bench's
confusion counts come from the same assessments the analyser makes."""

import importlib.util
from collections import Counter

import pytest

from planetary_ros.dsp.verdict import Verdict, VerdictSettings
from planetary_ros.gears.config import load_config
from planetary_ros.runs.analyse import analyse_bag
from planetary_ros.runs.request import RunRequest
from planetary_ros.runs.simulate import simulate_to_bag
from tests.helpers.cli import REPO

#: The rig at ISO 1328 class 5 over 50 seeds (the held-out half of the calibration's seeds
#: is odd; these are 1000-1049, never used to choose a threshold).
CLASS5_SEEDS = range(1000, 1050)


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


def _run(tmp_path, design: str, seed: int, **errors) -> dict:
    """One 3 s run of ``design`` simulated and analysed as `simulate` and `analyse` do."""
    cfg = load_config(design)
    bag = tmp_path / f"{cfg.name}-{seed}"
    simulate_to_bag(RunRequest(cfg, duration_s=3.0, seed=seed, **errors), bag)
    analysis = analyse_bag(bag)
    return {
        "design": design,
        "seed": seed,
        "observations": analysis.result.observations(),
        "result": analysis.result,
    }


@pytest.fixture(scope="module")
def class5(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("class5")
    return [_run(tmp, "rig", seed, accuracy_grade=5) for seed in CLASS5_SEEDS]


def test_seeds_that_once_contradicted_the_rigs_law_no_longer_do(tmp_path):
    """At class 5, seeds 4242 and 4249 had stage 2 contradicted by a seven-planet law on a
    four-planet gearbox; the rivals are now the residues of the rig's own four planets."""
    for seed in (4242, 4249):
        result = _run(tmp_path, "rig", seed, accuracy_grade=5)["result"]
        verdicts = [v for v in result.verdicts]
        assert len(verdicts) == 4
        assert Verdict.CONTRADICTED not in {v.verdict for v in verdicts}, seed
        for v in verdicts:
            alt = v.best_alternative
            assert alt is None or alt.errors_alone or alt.planets == 4


def test_the_rig_at_class_5_is_never_contradicted_and_mostly_confirmed(class5, calibration):
    cfgs = {"rig": load_config("rig")}
    got = Counter()
    for run in class5:
        for right, a in calibration.assessments(run, cfgs):
            got[right, str(a.verdict(VerdictSettings()))] += 1
    right = sum(n for (r, _), n in got.items() if r)
    other = sum(n for (r, _), n in got.items() if not r)
    assert right == 4 * len(CLASS5_SEEDS)
    assert got[True, "contradicted"] == 0
    assert got[False, "confirmed"] <= 0.01 * other
    # Measured 74 % (148 of 200; docs/analysis.md): what stays inconclusive is mostly
    # stage 2's translation, in phase, whose lines class-5 errors excite plainly.
    assert got[True, "confirmed"] >= 0.7 * right


def test_sub_micron_errors_confirm_nearly_every_direction(tmp_path, calibration):
    cfgs = {"rig": load_config("rig")}
    got = Counter()
    for seed in range(6):
        run = _run(tmp_path, "rig", seed, measured_like=True)
        for right, a in calibration.assessments(run, cfgs):
            got[right, str(a.verdict(VerdictSettings()))] += 1
    assert got[True, "contradicted"] == 0 and got[False, "confirmed"] == 0
    assert got[True, "confirmed"] >= 22  # of 24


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
    assert "contradicted" not in {str(v.verdict) for v in own.verdicts}
