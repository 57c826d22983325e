"""The judged spectra of live plots: the spectrum each line was judged on, the lines on it at
their own levels, and the marks a viewer colours by cause."""

from functools import cache

import numpy as np
import pytest

from planetary_ros.dsp.analysis import analyse_window, compare
from planetary_ros.dsp.judged_spectra import FLOOR_DB, MARKS, level_db, member_spectra
from planetary_ros.dsp.streaming import StreamingAnalyser
from planetary_ros.tuning_class import Direction
from tests.dsp.test_streaming import run

MEMBERS = ("sun1", "sun2")


@cache
def reports(keep_spectra: bool):
    sig, enc, rig, pred = run("rig")
    analyser = StreamingAnalyser(rig, pred, keep_spectra=keep_spectra)
    out = []
    for i, (s, e) in enumerate(zip(sig, enc, strict=True)):
        out += analyser.add_signals(i, s.stamp_ns, s.sample_rate_hz, s.channel_names, s.data)
        out += analyser.add_encoders(
            e.counter_clock_hz, e.counter_epoch_ns, e.window_end_ticks, e.shafts
        )
    assert out
    return out


def test_keeping_the_spectra_changes_no_judgement():
    kept, plain = reports(True)[0].result, reports(False)[0].result
    assert not plain.spectra
    assert set(kept.spectra) == {"sun1_acc_x", "sun2_acc_x", "input_encoder", "input_torque"}
    assert [e.to_dict() for e in kept.entries] == [e.to_dict() for e in plain.entries]


def test_each_member_gets_a_translational_and_a_rotational_spectrum_to_the_band():
    result = reports(True)[0].result
    spectra = member_spectra(result, MEMBERS, 4000.0)
    assert [(s.member, s.direction, s.channel) for s in spectra] == [
        ("sun1", Direction.TRANSLATIONAL, "sun1_acc_x"),
        ("sun1", Direction.ROTATIONAL, "input_encoder"),
        ("sun2", Direction.TRANSLATIONAL, "sun2_acc_x"),
        ("sun2", Direction.ROTATIONAL, "input_encoder"),
    ]
    for s in spectra:
        assert s.order_tracked  # the rig has an input encoder: the window is tracked
        # From the first bin above 0 Hz: no empty DC bin for a plot to autoscale down to.
        assert s.frequency_start_hz == pytest.approx(s.frequency_step_hz)
        assert s.amplitude_db.min() > FLOOR_DB + 100
        assert s.frequency_hz[-1] <= 4000.0 < s.frequency_hz[-1] + s.frequency_step_hz
        # The tracked grid is uniform in orders: in Hz its step is the speed over revolutions.
        revolutions = s.speed_hz / s.frequency_step_hz
        assert revolutions == pytest.approx(2.0 * s.speed_hz, rel=0.02)
        # The judged lines to 4 kHz: 2 stages x their harmonics under it.
        assert len(s.lines) == sum(
            e.member == s.member and _line_hz(e, s.direction) <= s.frequency_hz[-1]
            for e in result.entries
        )
        assert all(line.frequency_hz <= 4000.0 for line in s.lines)


def test_clear_lines_sit_on_the_spectrum_at_their_fitted_level():
    """A line well above its floor reads in the judged spectrum (Hann, a bin either side) as
    its tone fit reads it, within the window's 1.42 dB scalloping; rotation as angular
    acceleration, the encoder's torsion differentiated twice bin by bin."""
    result = reports(True)[0].result
    checked = 0
    for s in member_spectra(result, MEMBERS, 5000.0):
        for line in s.lines:
            if line.snr_db < 20 or line.channel != s.channel:
                continue
            i = round((line.frequency_hz - s.frequency_start_hz) / s.frequency_step_hz)
            peak = s.amplitude[i - 1 : i + 2].max()
            assert 20 * np.log10(peak / line.amplitude) == pytest.approx(0.0, abs=1.45), line
            checked += 1
    assert checked >= 12


def test_the_marks_carry_each_line_at_its_bin_in_its_cause_s_array_and_nothing_else():
    result = reports(True)[0].result
    for s in member_spectra(result, MEMBERS, 5000.0):
        marks = s.marks_db()
        assert set(marks) == set(MARKS)
        db = s.amplitude_db
        marked = np.zeros(db.size, dtype=int)
        for arr in marks.values():
            assert arr.shape == db.shape
            on = ~np.isnan(arr)
            np.testing.assert_array_equal(arr[on], db[on])
            marked += on
        assert marked.max() == 1  # no bin in two classes
        for line in s.lines:
            i = round((line.frequency_hz - s.frequency_start_hz) / s.frequency_step_hz)
            assert not np.isnan(marks[line.mark][i])
            assert line.mark == {"tuning": "tuning", "suppressed": "suppressed"}.get(
                line.cause, line.mark
            )
        assert marked.sum() <= 3 * len(s.lines)


def test_causes_map_onto_the_marks_against_a_contradicting_law():
    """With a law that swaps the classes, excited lines are error-excited and the suppressed
    ones missing: the marks say so, whatever the signals' own classes."""
    from planetary_ros.tuning_class import Prediction, TuningClass

    pred = run("rig")[3]
    swapped = {
        key: Prediction(
            TuningClass.TS if p.translational is TuningClass.TE else TuningClass.TE,
            TuningClass.RS if p.rotational is TuningClass.RE else TuningClass.RE,
        )
        for key, p in pred.items()
    }
    result = reports(True)[0].result
    as_analysed = [e.to_dict() for e in result.entries]
    for s in member_spectra(compare(result, swapped), MEMBERS, 5000.0):
        for line in s.lines:
            if line.measured.endswith("E"):
                assert (line.cause, line.mark) == ("error", "error")
            elif line.measured.endswith("S"):
                assert (line.cause, line.mark) == ("missing", "missing")
            else:
                assert line.mark == "undecided"
    assert [e.to_dict() for e in result.entries] == as_analysed  # a new result: this one kept


def test_without_an_encoder_only_translation_is_drawn():
    sig, _, rig, _ = run("rig")
    data = np.concatenate([s.data for s in sig], axis=1)[:, :51200].astype(np.float64)
    signals = {c: data[k] for k, c in enumerate(sig[0].channel_names)}
    result = analyse_window(signals, 25600.0, {}, rig, keep_spectra=True)
    spectra = member_spectra(result, MEMBERS, 5000.0)
    assert [(s.member, s.direction) for s in spectra] == [
        ("sun1", Direction.TRANSLATIONAL),
        ("sun2", Direction.TRANSLATIONAL),
    ]
    assert spectra[0].frequency_step_hz == pytest.approx(0.5)
    assert not spectra[0].order_tracked
    assert all(ln.mark == "undecided" for s in spectra for ln in s.lines)  # no law given


def test_levels_are_db_re_one_unit_and_an_empty_bin_is_finite():
    np.testing.assert_allclose(level_db(np.array([1.0, 0.1, 1e-3])), [0.0, -20.0, -60.0], atol=1e-5)
    assert level_db(0.0) == FLOOR_DB


def _line_hz(entry, direction) -> float:
    return entry.judgement(direction).line.frequency_hz
