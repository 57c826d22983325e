"""Calibrated spectra and exact-frequency tone amplitudes on synthetic tones."""

import numpy as np
import pytest

from planetary_ros.dsp.harmonics import tone_amplitudes
from planetary_ros.dsp.spectrum import amplitude_spectrum, zoom_spectrum
from planetary_ros.errors import InputError

FS = 25600.0
N = 25600  # the default 1 s window: 1 Hz bins


def db(a, b):
    return 20 * np.log10(a / b)


def tone(f, amp=1.0, phase=0.3, n=N):
    t = np.arange(n) / FS
    return amp * np.cos(2 * np.pi * f * t + phase)


def test_on_bin_amplitude_within_0_05_db():
    x = tone(667.0, 2.5)
    spec = amplitude_spectrum(x, FS)
    assert abs(db(spec.at(667.0), 2.5)) < 0.05
    fit = tone_amplitudes(x, FS, [667.0])
    assert abs(db(fit.amplitude[0], 2.5)) < 0.05


@pytest.mark.parametrize("offset_hz", [20.0, -20.0])
def test_equal_tone_20_hz_away_costs_under_0_1_db(offset_hz):
    x = tone(667.0) + tone(667.0 + offset_hz, phase=1.1)
    spec = amplitude_spectrum(x, FS)
    assert abs(db(spec.at(667.0), 1.0)) < 0.1
    # Off-bin too, with the neighbour unknown to the fit.
    y = tone(666.35) + tone(666.35 + offset_hz, phase=1.1)
    fit = tone_amplitudes(y, FS, [666.35])
    assert abs(db(fit.amplitude[0], 1.0)) < 0.1


def test_joint_fit_separates_listed_tones_closer_than_the_window_would():
    f = np.array([602.88, 611.0, 619.47, 666.35])  # a harmonic with carrier sidebands
    amps = np.array([1.0, 0.01, 0.3, 2.0])
    x = sum(tone(fk, ak, phase=k) for k, (fk, ak) in enumerate(zip(f, amps, strict=True)))
    fit = tone_amplitudes(x, FS, f)
    np.testing.assert_allclose(fit.amplitude, amps, rtol=1e-6)
    assert fit.resolved.all()


def test_unresolvable_frequencies_are_flagged():
    fit = tone_amplitudes(tone(600.0), FS, [600.0, 600.2])
    assert not fit.resolved.any()


@pytest.mark.parametrize("frac", np.linspace(0.0, 0.5, 6))
def test_flattop_reads_within_0_02_db_anywhere_between_bins(frac):
    f = 1000.0 + frac
    spec = amplitude_spectrum(tone(f, 3.0), FS, window="flattop")
    peak = spec.amplitude[int(f) - 3 : int(f) + 4].max()
    assert abs(db(peak, 3.0)) < 0.02


def test_hann_scalloping_is_what_the_fit_avoids():
    x = tone(1000.5)
    spec = amplitude_spectrum(x, FS)
    assert db(spec.amplitude[995:1006].max(), 1.0) < -1.3  # the peak-bin reading loses 1.42 dB
    assert abs(db(tone_amplitudes(x, FS, [1000.5]).amplitude[0], 1.0)) < 0.01


def test_welch_averaging_keeps_the_calibration_and_lowers_noise_variance():
    rng = np.random.default_rng(1)
    x = tone(512.0, 1.0, n=4 * N) + 0.1 * rng.standard_normal(4 * N)
    one = amplitude_spectrum(x, FS, segment_s=1.0, overlap=0.0)
    assert one.segments == 4
    assert abs(db(one.at(512.0), 1.0)) < 0.05
    single = amplitude_spectrum(x[:N], FS)
    band = slice(2000, 4000)
    assert np.std(one.amplitude[band]) < 0.7 * np.std(single.amplitude[band])


def test_zoom_resolves_sidebands_on_a_finer_grid():
    x = tone(602.88) + tone(602.88 + 16.587, 0.5)
    z = zoom_spectrum(x, FS, (590.0, 630.0), 4000)
    assert z.frequency_step_hz == pytest.approx(0.01)
    assert abs(db(z.amplitude.max(), 1.0)) < 0.05
    assert z.frequency_hz[np.argmax(z.amplitude)] == pytest.approx(602.88, abs=0.02)


@pytest.mark.parametrize(
    ("call", "needle"),
    [
        (lambda: amplitude_spectrum(np.zeros(100), FS, window="kaiser9"), "window: 'kaiser9'"),
        (
            lambda: tone_amplitudes(np.zeros(100), FS, [20000.0]),
            r"tone frequency \[Hz\]: 20000: must lie in \(0, 12800\) Hz",
        ),
        (lambda: zoom_spectrum(np.zeros(100), FS, (10.0, 20000.0), 10), "zoom band"),
    ],
)
def test_bad_arguments_are_named(call, needle):
    with pytest.raises(InputError, match=needle):
        call()
