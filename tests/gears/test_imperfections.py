"""Gear errors, drive speed ripple and sensor noise: off by default, deterministic for a
seed, independent of block sizes, and visible where physics puts them."""

import numpy as np
import pytest

from planetary_ros.errors import InputError
from planetary_ros.gears.config import load_config
from planetary_ros.gears.imperfections import Imperfections
from planetary_ros.gears.sensors import SensorConfig
from planetary_ros.gears.simulator import Simulator
from tests.helpers.gear_signals import line_amplitude

RIPPLE = Imperfections(speed_ripple=0.01, speed_ripple_hz=2.0)
NOISY = SensorConfig(
    accel_noise_m_s2=0.05, torque_noise_nm=0.5, encoder_jitter_s=5e-9, noise_seed=7
)


def _run(imp=None, sensors=None, seconds=1.0, cfg="rig"):
    sim = Simulator(load_config(cfg), sensors, settle_s=0.1, imperfections=imp)
    blocks = [sim.next_block(2560) for _ in range(round(seconds / 0.1))]
    return sim, blocks, np.concatenate([b.data for b in blocks], axis=1)


def _channel(sim, data, name):
    return data[[c.name for c in sim.channels].index(name)]


def test_defaults_are_perfect():
    sim = Simulator(load_config("model2"), settle_s=0.0)
    assert sim.model.mesh_errors.shape[1] == 0
    assert tuple(sim.model.ripple) == (0.0, 0.0)
    assert sim.sensors.accel_noise_m_s2 == 0.0 and sim.sensors.encoder_jitter_s == 0.0


def test_speed_ripple_shows_in_the_encoder_speed():
    _, blocks, _ = _run(RIPPLE)
    ticks = np.concatenate([e.ticks for b in blocks for e in b.encoders if e.shaft == "input"])
    speed = (2 * np.pi / 4096) / (np.diff(ticks.astype(np.int64)) / 80e6)
    smooth = np.convolve(speed, np.ones(256) / 256, mode="valid")
    swing = (smooth.max() - smooth.min()) / 2 / smooth.mean()
    assert swing == pytest.approx(0.01, rel=0.1)


def test_speed_ripple_smears_the_mesh_lines_of_a_fixed_frequency_reading():
    sim, _, steady = _run(None, seconds=2.0)
    _, _, rippled = _run(RIPPLE, seconds=2.0)
    f = 4 * sim.model.kin.stages[0].mesh_hz  # the stage-1 RE harmonic
    a0 = line_amplitude(_channel(sim, steady, "sun1_theta"), 25600, f)
    a1 = line_amplitude(_channel(sim, rippled, "sun1_theta"), 25600, f)
    assert 20 * np.log10(a1 / a0) < -6


def test_sun_eccentricity_loads_the_sun_once_per_turn():
    imp = Imperfections(sun_eccentricity_m=1e-6, seed=1)
    sim, _, ecc = _run(imp, seconds=2.0)
    _, _, clean = _run(None, seconds=2.0)
    f_s = sim.model.kin.input_hz
    a_ecc = line_amplitude(_channel(sim, ecc, "sun1_x"), 25600, f_s)
    a_clean = line_amplitude(_channel(sim, clean, "sun1_x"), 25600, f_s)
    assert a_ecc > 100 * a_clean


def test_gear_errors_and_noise_are_deterministic_per_seed():
    imp = Imperfections(
        planet_eccentricity_m=3e-7, profile_error_m=1e-7, profile_spread=0.3, seed=4
    )
    _, _, a = _run(imp, NOISY, seconds=0.3, cfg="model1")
    _, _, b = _run(imp, NOISY, seconds=0.3, cfg="model1")
    np.testing.assert_array_equal(a, b)
    other = Imperfections(
        planet_eccentricity_m=3e-7, profile_error_m=1e-7, profile_spread=0.3, seed=5
    )
    _, _, c = _run(other, NOISY, seconds=0.3, cfg="model1")
    assert not np.array_equal(a, c)


def test_noise_does_not_depend_on_block_sizes():
    cfg = load_config("model2")
    a = Simulator(cfg, NOISY, settle_s=0.05)
    b = Simulator(cfg, NOISY, settle_s=0.05)
    one = a.next_block(1000)
    parts = [b.next_block(n) for n in (300, 700)]
    np.testing.assert_array_equal(np.concatenate([p.data for p in parts], axis=1), one.data)
    np.testing.assert_array_equal(
        np.concatenate([p.encoders[0].ticks for p in parts]), one.encoders[0].ticks
    )


def test_noise_has_the_stated_rms():
    sim, _, noisy = _run(None, NOISY, seconds=0.5, cfg="model2")
    sim0, _, clean = _run(None, None, seconds=0.5, cfg="model2")
    residual = _channel(sim, noisy, "sun2_acc_y") - _channel(sim0, clean, "sun2_acc_y")
    assert residual.std() == pytest.approx(0.05, rel=0.05)
    torque = _channel(sim, noisy, "output_torque") - _channel(sim0, clean, "output_torque")
    assert torque.std() == pytest.approx(0.5, rel=0.05)


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"sun_eccentricity_m": -1e-6}, "imperfections.sun_eccentricity_m: -1e-06: must be >= 0"),
        ({"speed_ripple": 0.7}, "imperfections.speed_ripple: 0.7: must be in [0, 0.5)"),
        ({"speed_ripple": 0.01}, "imperfections.speed_ripple_hz: 0: must be > 0 with a ripple"),
    ],
)
def test_bad_imperfections_name_the_key(kwargs, needle):
    with pytest.raises(InputError, match=__import__("re").escape(needle)):
        Imperfections(**kwargs)


def test_housing_seat_filter_matches_its_continuous_model_in_band():
    from scipy import signal

    from planetary_ros.gears.sensors import housing_sos

    cfg = SensorConfig()
    f = np.array([100.0, 667.0, 1333.0, 2000.0, 3333.0, 4000.0, 5000.0])
    wn = 2 * np.pi * cfg.housing_frequency_hz
    s = 1j * 2 * np.pi * f
    h_cont = np.abs(
        s**2 / (cfg.housing_mass_kg * (s**2 + 2 * cfg.housing_damping_ratio * wn * s + wn**2))
    )
    _, h = signal.sosfreqz(housing_sos(cfg), worN=f, fs=cfg.internal_rate_hz)
    np.testing.assert_allclose(20 * np.log10(np.abs(h) / h_cont), 0.0, atol=0.02)
