"""The verdict on a law (dsp.verdict): its statistic, its candidates, and its answers on
signals that follow the law, contradict it, or come from another gear set."""

import math

import numpy as np
import pytest

from planetary_ros.dsp.analysis import analyse_window, compare
from planetary_ros.dsp.causes import Cause
from planetary_ros.dsp.classify import LineLevel, LineState
from planetary_ros.dsp.verdict import (
    Observation,
    StageEvidence,
    VerdictSettings,
    candidates,
    evidence,
    judge,
    ranked,
)
from planetary_ros.gears import phasing
from planetary_ros.gears.config import load_config
from planetary_ros.tuning_class import Direction, Prediction, pattern
from tests.dsp.test_classify import BUNDLED, window
from tests.helpers.cli import REPO
from tests.helpers.synthetic_law import rig_lines, synthesise

REPO_3_5 = str(REPO / "config" / "examples" / "rig_3_5_planets.yaml")


def _line(db: float, detected: bool = True) -> LineLevel:
    amp = 10 ** (db / 20)
    snr = 40.0 if detected else 0.0
    state = LineState.EXCITED if detected else LineState.SUPPRESSED
    return LineLevel(100.0, amp, amp / 10 ** (snr / 20), snr, state)


def _observations(levels_db: list[float], detected: list[bool] | None = None) -> list:
    """One translational channel's lines (significance 1e-4, as an accelerometer's)."""
    detected = detected or [True] * len(levels_db)
    return [
        Observation(1, h, Direction.TRANSLATIONAL, "acc", _line(db, det), 1e-4)
        for h, (db, det) in enumerate(zip(levels_db, detected, strict=True), start=1)
    ]


def _evidence(levels_db: list[float], detected: list[bool] | None = None) -> StageEvidence:
    return evidence(_observations(levels_db, detected), VerdictSettings())[0]


def test_a_perfect_separation_scores_one_and_its_reverse_zero():
    ev = _evidence([0.0, -80.0, -10.0, -80.0, -5.0])
    excited = (True, False, True, False, True)
    assert ev.direction_score(Direction.TRANSLATIONAL, excited) == 1.0
    assert ev.direction_score(Direction.TRANSLATIONAL, tuple(not e for e in excited)) == 0.0


def test_lines_under_the_detection_limit_are_no_evidence_between_themselves():
    # Three undetected lines: whichever two of them a law calls excited, nothing tells.
    ev = _evidence([0.0, -80.0, -80.0, -80.0, -80.0], [True, False, False, False, False])
    a = ev.direction_score(Direction.TRANSLATIONAL, (True, True, False, False, False))
    b = ev.direction_score(Direction.TRANSLATIONAL, (True, False, True, False, False))
    assert a == pytest.approx(b)
    assert 0.5 < a < 1.0


def test_the_anchor_scores_a_law_that_calls_every_line_suppressed():
    quiet = _evidence([-100.0] * 5, [False] * 5)  # nothing detected, far under significance
    assert quiet.direction_score(Direction.TRANSLATIONAL, (False,) * 5) == 1.0
    assert quiet.direction_score(Direction.TRANSLATIONAL, (True,) * 5) == 0.0


def test_candidates_merge_laws_that_no_measurement_can_tell_apart():
    cands = candidates((1, 2, 3, 4, 5), 8)
    names = [n for group in cands.values() for n in group]
    assert len(names) == sum(range(2, 9))  # every (N, r), once
    for group in cands.values():
        for n, r in group:  # r and N - r are always in one group
            assert (n, (n - r) % n) in group
    # The rig's stage 1 (N = 4, Zs = 27: r = 3) is the pattern of (4, 1), its mirror.
    rig1 = next(p for p, names in cands.items() if (4, 3) in names)
    assert (4, 1) in cands[rig1]


def _judge_synthetic(config: str, true_laws, claimed_laws, seed: int):
    rig = rig_lines(config)
    signals, encoders, start = synthesise(rig, true_laws, seed)
    result = analyse_window(signals, 25600.0, encoders, rig, signal_start_s=start)
    law = {
        (s + 1, h + 1): p
        for s, (n, r) in enumerate(claimed_laws)
        for h, p in enumerate(pattern(n, r, 5))
    }
    return compare(result, law)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_signals_of_another_residue_contradict_the_law_and_confirm_their_own(seed):
    """Signals synthesised at the rig's true mesh frequencies with the patterns of other
    residues (stage 1 r = 2 instead of 3, stage 2 r = 1 instead of 0): the rig's law is
    contradicted in every stage and direction, the residues they follow are confirmed."""
    cfg = load_config("rig")
    truth = [(s.planets, s.zs % s.planets) for s in cfg.stages]
    other = [(4, 2), (4, 1)]
    against_rig = _judge_synthetic("rig", other, truth, seed)
    assert [str(v.verdict) for v in against_rig.verdicts] == ["contradicted"] * 4
    best = {
        (v.stage, v.best_alternative.planets, v.best_alternative.residue)
        for v in against_rig.verdicts
    }
    assert best <= {(1, 4, 2), (2, 4, 1), (2, 4, 3)}
    own = _judge_synthetic("rig", other, other, seed)
    verdicts = {(v.stage, str(v.direction)): str(v.verdict) for v in own.verdicts}
    assert "contradicted" not in verdicts.values()
    # Their translations single them out; a rotation whose nearest rival differs in one
    # line of the five may stay inconclusive (docs/analysis.md: the margin of one line).
    assert verdicts[1, "translational"] == verdicts[2, "translational"] == "confirmed"


def test_a_three_planet_pattern_judged_as_four_planets_is_contradicted():
    result = _judge_synthetic("rig", [(3, 1), (4, 0)], [(4, 3), (4, 0)], seed=4)
    stage1 = {str(v.direction): v for v in result.verdicts if v.stage == 1}
    assert {str(v.verdict) for v in stage1.values()} == {"contradicted"}
    alt = stage1["translational"].best_alternative
    names = [(alt.planets, alt.residue), *alt.equivalent]
    assert pattern(*names[0], 5) == pattern(3, 1, 5)  # the three-planet law explains them
    stage2 = [str(v.verdict) for v in result.verdicts if v.stage == 2]
    assert stage2 == ["confirmed", "confirmed"]


@pytest.mark.parametrize("name", [*BUNDLED, REPO_3_5])
def test_clean_runs_confirm_their_law_with_no_error_excited_line(name):
    _, signals, encoders, rig = window(name)
    result = analyse_window(signals, 25600.0, encoders, rig)
    result = compare(result, phasing.predicted(load_config(name), 5))
    assert [str(v.verdict) for v in result.verdicts] == ["confirmed"] * 4
    assert Cause.ERROR not in result.causes and Cause.MISSING not in result.causes
    assert result.indeterminate <= 4  # at most 5 % of the 80 classes


@pytest.mark.parametrize("name", [*BUNDLED, REPO_3_5])
def test_identify_names_a_law_with_the_true_classes(name):
    """From the signals and mesh frequencies alone: the best candidate's classes are the
    stage's (its name may be any equivalent, r and N - r above all)."""
    cfg = load_config(name)
    _, signals, encoders, rig = window(name)
    result = analyse_window(signals, 25600.0, encoders, rig)
    for ev, stage in zip(
        evidence(result.observations(), VerdictSettings()), cfg.stages, strict=True
    ):
        best = ranked(ev, 8)[0]
        assert pattern(best.planets, best.residue, 5) == pattern(stage.planets, stage.zs, 5)
        names = [(best.planets, best.residue), *best.equivalent]
        assert (stage.planets, stage.zs % stage.planets) in names


def test_a_stage_not_measured_in_one_direction_is_judged_in_the_other():
    # A quiet translation (nothing detected, far under significance): the in-phase law
    # (N = 4, r = 0: every harmonic TS) is confirmed from translation alone.
    obs = _observations([-100.0] * 5, [False] * 5)
    law = {(1, h + 1): Prediction(*p) for h, p in enumerate(pattern(4, 0, 5))}
    (v,) = judge(obs, law)
    assert (str(v.direction), str(v.verdict)) == ("translational", "confirmed")
    assert math.isfinite(v.margin) and v.best_alternative is not None
    assert np.isclose(v.score, v.direction_score)
    # The tuned law (TE at l = 1, 3, 5) on the same silence is contradicted.
    tuned = {(1, h + 1): Prediction(*p) for h, p in enumerate(pattern(4, 3, 5))}
    (w,) = judge(obs, tuned)
    assert str(w.verdict) == "contradicted"
