"""The verdict on a law (dsp.verdict): its statistic, its candidates, and its answers on
signals that follow the law, contradict it, or come from another gear set."""

import math

import numpy as np
import pytest

from planetary_ros.dsp.analysis import analyse_window, compare
from planetary_ros.dsp.causes import Cause
from planetary_ros.dsp.classify import LineLevel, LineState
from planetary_ros.dsp.settings import AnalysisSettings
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
from planetary_ros.msgs.riginfo import LAW_HARMONICS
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


def _rotation(levels_db: list[float]) -> list:
    """One rotational channel's lines of stage 1, harmonics 1.. (an encoder's significance)."""
    return [
        Observation(1, h, Direction.ROTATIONAL, "enc", _line(db), 1e-9)
        for h, db in enumerate(levels_db, start=1)
    ]


def test_an_in_phase_rotation_is_weighed_by_its_lines_not_by_its_strongest():
    """An in-phase stage (N = 4, r = 0) calls every rotational line excited. Harmonic 1 lifted
    35 dB over the rest (a profile error does that at ISO class 5) puts every other line
    under the anchor; with no sign of the suppression a rival claims (odd harmonics as
    strong as even ones), the law is confirmed. Where the odd harmonics do lie 20 dB under
    the even ones, as r = 2 (k = mod(2 l, 4)) would have them, the rivals show the
    suppression they claim, and the in-phase law is not confirmed."""
    law = {(1, h + 1): p for h, p in enumerate(pattern(4, 0, 12))}
    ripple = [0.0, -2.0, 1.5, -1.0, 0.5, -2.5, 1.0, 0.0, -1.5, 2.0, -0.5, 1.0]
    flat = [-35.0 + x for x in ripple]
    flat[0] = 0.0
    (v,) = judge(_rotation(flat), law)
    assert str(v.verdict) == "confirmed"
    assert v.direction_score == 1.0  # every line detected
    # The old reading, every line against the anchor 30 dB under the strongest, could not.
    ev = evidence(_rotation(flat), VerdictSettings())[0]
    assert ev.direction_score(Direction.ROTATIONAL, (True,) * 12) < 0.2
    suppressed_odd = [x - (20.0 if h % 2 else 0.0) for h, x in enumerate(flat, start=1)]
    suppressed_odd[0] = 0.0
    (w,) = judge(_rotation(suppressed_odd), law)
    assert str(w.verdict) != "confirmed"
    assert w.best_alternative.planets == 4 and w.best_alternative.residue != 0


def _sideband_observations(levels_db: dict[tuple[int, int], float]) -> list:
    """Translational lines of one channel by (harmonic, side); the rest undetected."""
    out = []
    for h in range(1, 6):
        for side in (1, -1):
            db = levels_db.get((h, side))
            line = _line(-100.0 if db is None else db, db is not None)
            out.append(Observation(1, h, Direction.TRANSLATIONAL, "acc", line, 1e-4, side))
    return out


def test_candidates_merge_laws_that_no_measurement_can_tell_apart():
    # Lines read without their side: r and N - r give the same classes, one candidate.
    cands = candidates(_evidence([0.0, -80.0, -10.0, -80.0, -5.0]), 8)
    names = [n for group in cands.values() for n in group]
    assert len(names) == sum(range(2, 9))  # every (N, r), once
    for group in cands.values():
        for n, r in group:  # r and N - r are always in one group
            assert (n, (n - r) % n) in group
    # Both sidebands read: the side a tuned line sits on tells r from N - r.
    ev = evidence(_sideband_observations({(1, -1): 0.0, (3, 1): -10.0}), VerdictSettings())[0]
    sides = candidates(ev, 8)
    rig1 = next(names for names in sides.values() if (4, 3) in names)
    assert (4, 1) not in rig1


def test_the_sidebands_tell_a_residue_from_its_mirror():
    """The rig's stage 1 (N = 4, r = 3: k = 3, 2, 1, 0, 3) puts 1 f_m and 5 f_m at - f_c and
    3 f_m at + f_c; the mirror r = 1 the other way round. Lines on the law's sides confirm
    it against the mirror; the same lines on the other sides contradict it."""
    law = {(1, h + 1): p for h, p in enumerate(pattern(4, 3, 5))}
    on_law = {(1, -1): 0.0, (3, 1): -6.0, (5, -1): -3.0}
    mirrored = {(h, -s): db for (h, s), db in on_law.items()}
    (t,) = judge(_sideband_observations(on_law), law)
    assert str(t.verdict) == "confirmed"
    (m,) = judge(_sideband_observations(mirrored), law)
    assert str(m.verdict) == "contradicted"
    assert (m.best_alternative.planets, m.best_alternative.residue) == (4, 1)
    # The lines that decided are the sidebands the two put apart.
    assert {(d.harmonic, d.side) for d in m.deciding} <= set(on_law) | set(mirrored)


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
    contradicted in every stage and direction by a rival with the signals' lines there,
    and the residues they follow are confirmed."""
    cfg = load_config("rig")
    truth = [(s.planets, s.zs % s.planets) for s in cfg.stages]
    other = [(4, 2), (4, 1)]
    against_rig = _judge_synthetic("rig", other, truth, seed)
    verdicts = [str(v.verdict) for v in against_rig.verdicts]
    # A rival must score 0.85 to contradict (the calibration's closest rival of a right
    # law reached 0.83): a rotation of one excited harmonic in five may fall short of it.
    assert "confirmed" not in verdicts and verdicts.count("contradicted") >= 3
    for v in (v for v in against_rig.verdicts if str(v.verdict) == "contradicted"):
        alt = v.best_alternative
        got = pattern(alt.planets, alt.residue, 5)
        want = pattern(*other[v.stage - 1], 5)
        d = 0 if v.direction == Direction.TRANSLATIONAL else 1
        assert [(p[d], p.sidebands if d == 0 else None) for p in got] == [
            (p[d], p.sidebands if d == 0 else None) for p in want
        ]
    own = _judge_synthetic("rig", other, other, seed)
    verdicts = {(v.stage, str(v.direction)): str(v.verdict) for v in own.verdicts}
    assert "contradicted" not in verdicts.values()
    assert verdicts[1, "translational"] == verdicts[2, "translational"] == "confirmed"


def test_a_three_planet_pattern_judged_as_four_planets_is_not_confirmed_and_found():
    """The verdict weighs a law against its own planet count's residues; the blind search
    over N = 2..8 (``identify``) is what finds the three planets the signals follow."""
    result = _judge_synthetic("rig", [(3, 1), (4, 0)], [(4, 3), (4, 0)], seed=4)
    stage1 = {str(v.direction): v for v in result.verdicts if v.stage == 1}
    assert "confirmed" not in {str(v.verdict) for v in stage1.values()}
    stage2 = [str(v.verdict) for v in result.verdicts if v.stage == 2]
    assert stage2 == ["confirmed", "confirmed"]
    rig = rig_lines("rig")
    signals, encoders, start = synthesise(rig, [(3, 1), (4, 0)], 4)
    analysed = analyse_window(
        signals, 25600.0, encoders, rig, AnalysisSettings(harmonics=5), signal_start_s=start
    )
    best = ranked(evidence(analysed.observations(), VerdictSettings())[0], 8)[0]
    assert (3, 1) in [(best.planets, best.residue), *best.equivalent]


@pytest.mark.parametrize("name", [*BUNDLED, REPO_3_5])
def test_clean_runs_confirm_their_law_with_no_error_excited_line(name):
    _, signals, encoders, rig = window(name)
    result = analyse_window(signals, 25600.0, encoders, rig)
    result = compare(result, phasing.predicted(load_config(name), LAW_HARMONICS))
    verdicts = [str(v.verdict) for v in result.verdicts]
    assert "contradicted" not in verdicts and verdicts.count("confirmed") >= 3
    assert Cause.ERROR not in result.causes
    assert result.indeterminate <= 0.06 * len(result.causes)


@pytest.mark.parametrize("name", [*BUNDLED, REPO_3_5])
def test_identify_names_the_true_law_from_its_lines_and_sides(name):
    """From the signals and mesh frequencies alone, both sidebands of harmonics 1..5: the best
    candidate is the stage's own (N, r), or a law no line tells from it. (To the band's
    edge an in-phase stage's rotation is weak above 4 kHz, where a six-planet rival calling
    every third harmonic excited can rank first: a blind search weighs no planet count.)"""
    cfg = load_config(name)
    _, signals, encoders, rig = window(name)
    result = analyse_window(signals, 25600.0, encoders, rig, AnalysisSettings(harmonics=5))
    for ev, stage in zip(
        evidence(result.observations(), VerdictSettings()), cfg.stages, strict=True
    ):
        best = ranked(ev, 8)[0]
        names = [(best.planets, best.residue), *best.equivalent]
        assert (stage.planets, stage.zs % stage.planets) in names


def test_a_stage_not_measured_in_one_direction_is_judged_in_the_other():
    # A quiet translation (nothing detected, far under significance) and no rotation: the
    # in-phase law (N = 4, r = 0: every harmonic TS) fits it, but silence at every line of
    # the stage confirms nothing (a config of another gear set reads where nothing is).
    obs = _observations([-100.0] * 5, [False] * 5)
    law = {(1, h + 1): Prediction(*p) for h, p in enumerate(pattern(4, 0, 5))}
    (v,) = judge(obs, law)
    assert (str(v.direction), str(v.verdict)) == ("translational", "inconclusive")
    assert math.isfinite(v.margin) and v.best_alternative is not None
    assert np.isclose(v.score, v.direction_score)
    # The tuned law (TE at l = 1, 3, 5) on the same silence: its excited lines are absent.
    tuned = {(1, h + 1): Prediction(*p) for h, p in enumerate(pattern(4, 3, 5))}
    (w,) = judge(obs, tuned)
    assert str(w.verdict) == "contradicted"


@pytest.mark.parametrize("name", ["rig", REPO_3_5])
def test_a_tuned_line_stands_on_the_side_its_k_drives(name):
    """Clean runs: every detected tuning-excited translational line's driven sideband (k = 1:
    l f_m + f_c, k = N - 1: |l f_m - f_c|) stands at least 20 dB over the other (64-117 dB
    measured on the rig, docs/analysis.md, "Sidebands")."""
    _, signals, encoders, rig = window(name)
    result = compare(
        analyse_window(signals, 25600.0, encoders, rig),
        phasing.predicted(load_config(name), LAW_HARMONICS),
    )
    law = phasing.predicted(load_config(name), LAW_HARMONICS)
    checked = 0
    for e in result.entries:
        p = law[e.stage, e.harmonic]
        t = e.translational
        if len(p.sidebands) != 1 or t.measured != "TE" or t.sideband_db is None:
            continue
        (side,) = p.sidebands
        assert side * t.sideband_db >= 20.0, (e.stage, e.harmonic, e.member, t.sideband_db)
        checked += 1
    assert checked >= 10
