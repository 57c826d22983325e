"""The tuning classifier judged from signals alone: agreement on clean simulated runs,
disagreement on signals that contradict the law, its false-alarm rate, and noise."""

from functools import cache

import numpy as np
import pytest

from planetary_ros.dsp.analysis import (
    Encoder,
    RigLines,
    StageLines,
    analyse_window,
    compare,
    judged_harmonics,
)
from planetary_ros.dsp.causes import Cause
from planetary_ros.dsp.classify import LineState, Thresholds, classify_channel, robust_floor
from planetary_ros.dsp.harmonics import tone_amplitudes
from planetary_ros.dsp.settings import AnalysisSettings
from planetary_ros.dsp.spectrum import amplitude_spectrum
from planetary_ros.gears import phasing
from planetary_ros.gears.config import load_config
from planetary_ros.gears.sensors import SensorConfig
from planetary_ros.gears.simulator import Simulator
from planetary_ros.msgs.riginfo import LAW_HARMONICS

BUNDLED = ["model1", "model2", "model3", "rig"]
WINDOW_BLOCKS = 20  # 2 s in 100 ms blocks


@cache
def window(name: str, accel_noise: float = 0.0):
    sim = Simulator(load_config(name), SensorConfig(accel_noise_m_s2=accel_noise, noise_seed=2))
    blocks = [sim.next_block(2560) for _ in range(WINDOW_BLOCKS)]
    data = np.concatenate([b.data for b in blocks], axis=1)
    signals = {c.name: data[i] for i, c in enumerate(sim.channels)}
    encoders = {}
    for shaft in ("input", "output"):
        edges = [e for b in blocks for e in b.encoders if e.shaft == shaft]
        encoders[shaft] = Encoder(
            edges[0].first_edge_index, np.concatenate([e.ticks for e in edges]), 80e6, 4096
        )
    kin = sim.model.kin
    rig = RigLines(tuple(StageLines(s.mesh_hz, s.carrier_hz) for s in kin.stages), kin.input_hz)
    return sim, signals, encoders, rig


def predicted(name: str) -> dict:
    return phasing.predicted(load_config(name), LAW_HARMONICS)


@pytest.mark.parametrize("name", BUNDLED)
def test_clean_runs_agree_with_the_law_from_accelerometers_and_encoders(name):
    """Harmonics 1..5 (the paper's Tables 4-8): every class as the law says."""
    _, signals, encoders, rig = window(name)
    result = analyse_window(signals, 25600.0, encoders, rig, AnalysisSettings(harmonics=5))
    result = compare(result, predicted(name))
    assert len(result.entries) == 20  # 2 families x 5 harmonics x 2 suns
    assert result.disagreements == 0
    assert all(e.translational.measured in ("TE", "TS") for e in result.entries)
    # The input torque decides the lines the encoder's floor hides (3.3 kHz and above).
    assert result.indeterminate == 0
    assert {e.translational.channel for e in result.entries} == {"sun1_acc_x", "sun2_acc_x"}
    assert {e.rotational.channel for e in result.entries} <= {"input_encoder", "input_torque"}
    assert "input_encoder" in {e.rotational.channel for e in result.entries}
    # model2's stage 1 rotation (in phase: RE at every l) meets a rival calling only l = 4
    # excited, and l = 4 is its loudest line: that rival's order holds, so it may stay
    # inconclusive; nothing is ever contradicted.
    verdicts = [str(v.verdict) for v in result.verdicts]
    assert verdicts.count("confirmed") >= 3 and "contradicted" not in verdicts
    assert abs(result.measured_input_hz - rig.input_hz) < 1e-4 * rig.input_hz


@pytest.mark.parametrize("name", BUNDLED)
def test_clean_runs_judged_to_the_band_s_edge_show_no_error_excited_line(name):
    """Every harmonic in band (15-17 a family at 25.6 kHz): no line excited against the law;
    a few high harmonics whose tuned lines lie more than 50 dB under the channel's
    strongest read as suppressed (missing), and nothing contradicts the law."""
    _, signals, encoders, rig = window(name)
    result = compare(analyse_window(signals, 25600.0, encoders, rig), predicted(name))
    counts = judged_harmonics(rig, 25600.0)
    assert min(counts) >= 15
    assert len(result.entries) == 2 * sum(counts)
    assert max(e.harmonic for e in result.entries) == max(counts)
    # Every judged line, l f_m + f_c the highest, lies under 0.4 of the rate.
    assert all(e.translational.line.frequency_hz <= 10240.0 for e in result.entries)
    assert Cause.ERROR not in result.causes
    assert result.causes.count(Cause.MISSING) <= 0.05 * len(result.causes)
    assert result.indeterminate <= 0.06 * len(result.causes)
    assert "contradicted" not in {str(v.verdict) for v in result.verdicts}


def test_signals_contradicting_the_law_disagree():
    # model1's signals (both stages tuned) held against model2's law (both in phase).
    _, signals, encoders, rig = window("model1")
    result = analyse_window(signals, 25600.0, encoders, rig)
    result = compare(result, predicted("model2"))
    assert result.disagreements >= 10
    assert not result.all_agree
    # Both stages of model1 are tuned (k = 3, 2, 1, 0, 3), model2's in phase (k = 0): every
    # class of model2's law differs somewhere, and model1's own law explains them better.
    assert {str(v.verdict) for v in result.verdicts} == {"contradicted"}
    assert {(v.best_alternative.planets, v.best_alternative.residue) for v in result.verdicts} <= {
        (4, 1),
        (4, 3),
    }


def test_false_alarm_rate_of_the_detection_threshold_by_monte_carlo():
    rng = np.random.default_rng(11)
    th = Thresholds()
    fs, n = 25600.0, 25600
    trials = 0
    alarms = 0
    for _ in range(120):
        x = rng.standard_normal(n)
        lines = np.sort(rng.uniform(500, 5000, 25))
        fit = tone_amplitudes(x, fs, lines)
        spec = amplitude_spectrum(x, fs)
        for f, a in zip(lines, fit.amplitude, strict=True):
            floor = robust_floor(spec, f, lines, th)
            trials += 1
            alarms += 20 * np.log10(a / floor) >= th.snr_db
    rate = alarms / trials
    # The module text's estimate is about 1e-3 per line at 10 dB over a median floor.
    assert rate < 3e-3
    assert trials == 3000


def test_pure_noise_channel_calls_nothing_excited():
    rng = np.random.default_rng(5)
    x = 1e-3 * rng.standard_normal(25600)
    lines = np.array([666.35, 1332.7, 1999.0, 2665.4, 3331.7])
    spec = amplitude_spectrum(x, 25600.0)
    floors = [robust_floor(spec, f, lines, Thresholds()) for f in lines]
    levels = classify_channel(
        tone_amplitudes(x, 25600.0, lines).amplitude, floors, lines, 0.0, 1e-4
    )
    assert all(level.state != LineState.EXCITED for level in levels)


def test_noise_at_20_db_snr_on_the_weakest_excited_harmonic_calls_no_suppressed_one_excited():
    # Weakest excited translational line of model3 on sun 1, and the noise that puts it at
    # 20 dB over the floor of a 2 s Hann window (per-bin rms 2 sigma sqrt(1.5 / N)).
    _, signals, encoders, rig = window("model3")
    clean = analyse_window(signals, 25600.0, encoders, rig)
    weakest = min(
        e.translational.line.amplitude
        for e in clean.entries
        if e.member == "sun1" and e.translational.measured == "TE"
    )
    n = signals["sun1_acc_x"].size
    sigma = weakest / 10 / (2 * np.sqrt(1.5 / n))
    _, noisy, enc, rig = window("model3", accel_noise=float(sigma))
    result = analyse_window(noisy, 25600.0, enc, rig)
    result = compare(result, predicted("model3"))
    wrong_excited = [
        e
        for e in result.entries
        if (e.translational.predicted, e.translational.measured) == ("TS", "TE")
    ]
    assert wrong_excited == []
    sun1 = [e for e in result.entries if e.member == "sun1" and e.translational.predicted == "TE"]
    assert all(e.translational.measured == "TE" for e in sun1)  # still seen at 20 dB SNR
    assert result.indeterminate >= 0  # reported, allowed


@cache
def rippled(name: str):
    from planetary_ros.gears.imperfections import Imperfections

    sim = Simulator(
        load_config(name), imperfections=Imperfections(speed_ripple=0.01, speed_ripple_hz=1.3)
    )
    blocks = [sim.next_block(2560) for _ in range(WINDOW_BLOCKS)]
    data = np.concatenate([b.data for b in blocks], axis=1)
    signals = {c.name: data[i] for i, c in enumerate(sim.channels)}
    edges = [e for b in blocks for e in b.encoders if e.shaft == "input"]
    encoders = {
        "input": Encoder(
            edges[0].first_edge_index, np.concatenate([e.ticks for e in edges]), 80e6, 4096
        )
    }
    kin = sim.model.kin
    rig = RigLines(tuple(StageLines(s.mesh_hz, s.carrier_hz) for s in kin.stages), kin.input_hz)
    return signals, encoders, rig, blocks[0].start_s - sim.counter_epoch_s


@pytest.mark.parametrize("name", ["model1", "rig"])
def test_order_tracking_keeps_the_judgement_under_a_1_percent_speed_wobble(name):
    signals, encoders, rig, start_s = rippled(name)
    five = AnalysisSettings(harmonics=5)
    fixed = analyse_window(signals, 25600.0, encoders, rig, five)
    tracked = analyse_window(signals, 25600.0, encoders, rig, five, signal_start_s=start_s)
    fixed = compare(fixed, predicted(name))
    tracked = compare(tracked, predicted(name))
    assert tracked.disagreements == 0
    assert tracked.indeterminate == 0
    assert fixed.indeterminate >= 5  # smeared lines read at fixed frequencies
    assert {str(v.verdict) for v in tracked.verdicts} == {"confirmed"}
    # To the band's edge, where a 1 % wobble smears a 10 kHz line over 100 Hz.
    fixed = analyse_window(signals, 25600.0, encoders, rig)
    tracked = analyse_window(signals, 25600.0, encoders, rig, signal_start_s=start_s)
    assert tracked.indeterminate < fixed.indeterminate / 2
