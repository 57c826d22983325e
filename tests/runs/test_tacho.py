"""Speed from a tacho: pulse edges timed finer than a sample, one edge a pulse, and a run-up
order-tracked from 1 or 60 pulses a revolution as from the encoder."""

import math

import numpy as np
import pytest
import yaml

from planetary_ros.dsp.errors import SignalError
from planetary_ros.dsp.tacho import PulseTracker, TachoSettings, pulse_times
from planetary_ros.gears.config import load_config
from planetary_ros.gears.profile import ramp
from planetary_ros.runs.analyse import analyse_bag
from planetary_ros.runs.daq_import import import_file
from planetary_ros.runs.errors import RunError
from planetary_ros.runs.import_map import load_map
from planetary_ros.runs.request import RunRequest
from planetary_ros.runs.simulate import simulate_to_bag
from tests.helpers.run_signals import read_run

FS = 25600.0
CFG = load_config("rig")
#: Lines compared: this far over their floor, and within this of their channel's strongest
#: [dB].
SNR_DB = 40.0
WITHIN_DB = 30.0


def _angle(t: np.ndarray) -> np.ndarray:
    """A shaft at 23.3 rev/s with a 1 % swing at 1.7 Hz [rev]."""
    return 23.3 * t + 0.023 * np.sin(2 * math.pi * 1.7 * t) / (2 * math.pi * 1.7) * 2 * math.pi


def _pulses(theta: np.ndarray, per_rev: int, sharpness: float) -> np.ndarray:
    """A pickup's 0-5 V pulses, rising where the angle crosses each 1/per_rev of a turn."""
    return 2.5 * (1 + np.tanh(sharpness * np.sin(2 * math.pi * per_rev * theta)))


def _true_edges(per_rev: int, count: int) -> np.ndarray:
    """The instants the angle reaches n / per_rev, n = 1..count (Newton on the smooth angle)."""
    n = np.arange(1, count + 1) / per_rev
    t = n / 23.3
    for _ in range(20):
        speed = 23.3 + 0.023 * 2 * math.pi * np.cos(2 * math.pi * 1.7 * t)
        t -= (_angle(t) - n) / speed
    return t


@pytest.mark.parametrize(("per_rev", "sharpness"), [(1, 8.0), (60, 2.0)])
def test_edges_are_timed_to_a_small_fraction_of_a_sample(per_rev, sharpness):
    t = np.arange(round(2.0 * FS)) / FS
    x = _pulses(_angle(t), per_rev, sharpness)
    got = pulse_times(x, FS, TachoSettings(per_rev))
    want = _true_edges(per_rev, got.size)
    assert got.size == math.floor(_angle(t[-1]) * per_rev)
    assert np.max(np.abs(got - want)) * FS < 0.02  # samples


def test_hysteresis_counts_a_noisy_slow_edge_once():
    """Noise of 2 % of the swing on an edge rising 0.04 of the swing a sample crosses the
    threshold many times; the trigger's band counts one edge a pulse, and the mean of its
    crossings times it within the noise's own few samples."""
    t = np.arange(round(2.0 * FS)) / FS
    rng = np.random.default_rng(3)
    x = _pulses(_angle(t), 1, 3.0) + 0.1 * rng.standard_normal(t.size)
    got = pulse_times(x, FS, TachoSettings())
    assert got.size == math.floor(_angle(t[-1]))
    assert np.max(np.abs(got - _true_edges(1, got.size))) * FS < 4.0
    plain = pulse_times(x, FS, TachoSettings(hysteresis=0.0))
    assert plain.size > got.size  # without the band, the noise makes extra edges


def test_falling_edges_and_a_signal_without_pulses():
    t = np.arange(round(1.0 * FS)) / FS
    x = _pulses(_angle(t), 1, 8.0)
    falling = pulse_times(x, FS, TachoSettings(rising=False))
    # The pulse falls half a turn after it rises.
    half = _true_edges(2, 2 * falling.size + 1)[0::2][: falling.size]
    assert np.max(np.abs(falling - half)) * FS < 0.01
    assert pulse_times(np.zeros(1000), FS, TachoSettings(threshold=1.0)).size == 0
    with pytest.raises(SignalError, match="never leaves"):
        pulse_times(np.ones(1000), FS, TachoSettings(threshold=1.0, hysteresis=0.5))


@pytest.mark.parametrize("size", [37, 2560, 5000])
def test_a_stream_of_blocks_of_any_size_gives_the_same_edges(size):
    """Live, a tacho comes a block at a time: an edge across two blocks is found once, and
    the threshold, set from the first second, is held."""
    t = np.arange(round(3.0 * FS)) / FS
    x = _pulses(_angle(t), 1, 8.0)
    tracker = PulseTracker(FS, TachoSettings())
    got = np.concatenate([tracker.add(x[i : i + size], i) for i in range(0, x.size, size)])
    want = _true_edges(1, math.floor(_angle(t[-1])))
    assert got.size == want.size
    assert np.max(np.abs(got / FS - want)) * FS < 0.02
    assert tracker.settled_until <= x.size


@pytest.fixture(scope="module")
def run_up(tmp_path_factory):
    """A run-up of the rig from 1700 to 2000 rpm over 2.4 s: the accelerometers and the
    input encoder's edge times, read back from the simulated bag."""
    tmp = tmp_path_factory.mktemp("tacho")
    bag = tmp / "run"
    profile = ramp(1700.0, 2000.0, 2.4, CFG.operating.load_torque_nm)
    simulate_to_bag(RunRequest(CFG, duration_s=2.4, profile=profile), bag)
    run = read_run(bag)
    theta, epr = run.input_turns(), run.edges_per_revolution
    return (
        tmp,
        {
            "a1": run.channels["sun1_acc_x"],
            "a2": run.channels["sun2_acc_x"],
            "e_in": run.input_edges_s,
            "tacho1": _pulses(theta, 1, 8.0),
            "tacho60": _pulses(theta, 60, 2.0),
            "sample_rate_hz": FS,
        },
        epr,
    )


def _import(tmp, arrays, name: str, **speed) -> dict:
    npz = tmp / f"{name}.npz"
    np.savez(npz, **arrays)
    m = {
        "channels": [
            {"source": "a1", "name": "sun1_acc_x", "unit": "m/s^2", "quantity": "acceleration"},
            {"source": "a2", "name": "sun2_acc_x", "unit": "m/s^2", "quantity": "acceleration"},
        ],
        **speed,
    }
    path = tmp / f"{name}.yaml"
    path.write_text(yaml.safe_dump(m))
    out = tmp / f"{name}-bag"
    if not out.exists():
        import_file(npz, CFG, load_map(path), out)
    result = analyse_bag(out).result
    return {(e.member, e.stage, e.harmonic): e for e in result.entries}


@pytest.mark.parametrize("per_rev", [1, 60])
def test_a_run_up_tracked_from_a_tacho_reads_the_encoders_levels(run_up, per_rev):
    tmp, arrays, epr = run_up
    encoder_entries = _import(
        tmp,
        arrays,
        "encoder",
        encoders=[{"source": "e_in", "shaft": "input", "lines_per_revolution": epr // 4}],
    )
    tacho_entries = _import(
        tmp,
        arrays,
        f"tacho{per_rev}",
        tachos=[{"source": f"tacho{per_rev}", "shaft": "input", "pulses_per_revolution": per_rev}],
    )
    encoder = {k: e.translational.line for k, e in encoder_entries.items()}
    tacho = {k: e.translational.line for k, e in tacho_entries.items()}
    # Lines plainly above the floor (a line 20 dB over it moves a few tenths of a dB with
    # the noise under it as the grid moves, whatever measures the angle) and not far under
    # their channel's strongest: 60 pulses sample the shaft's torsion up to order 30 only,
    # the mesh's second harmonic (order 40) aliases into the angle, and the sidebands it
    # puts on a strong line move a neighbour 37 dB weaker by 0.3 dB.
    top = {}
    for (member, *_), line in encoder.items():
        top[member] = max(top.get(member, 0.0), line.amplitude)
    plain = {
        k: line
        for k, line in encoder.items()
        if line.snr_db >= SNR_DB and line.amplitude >= top[k[0]] * 10 ** (-WITHIN_DB / 20)
    }
    assert len(plain) >= 10
    worst = max(
        abs(20 * math.log10(tacho[k].amplitude / line.amplitude)) for k, line in plain.items()
    )
    assert worst <= 0.2, worst
    if per_rev == 1:
        # Pulses sample the shaft's torsion at their count a revolution: no rotational line
        # (the rig's first mesh is order 20) lies under half of it, none is judged.
        assert {str(e.rotational.measured) for e in tacho_entries.values()} == {"R?"}


@pytest.mark.parametrize(
    ("entry", "needle"),
    [
        ({"source": "t", "shaft": "input", "pulses_per_revolution": 0}, "pulses_per_revolution"),
        ({"source": "t", "shaft": "input", "hysteresis": -1}, "must be a number >= 0"),
        ({"source": "t", "shaft": "input", "edge": "both"}, "expected rising or falling"),
        ({"source": "t", "shaft": "input", "ppr": 60}, "tachos[0].ppr: 60: unknown key"),
        ({"source": "missing", "shaft": "input"}, "tachos[0].source: 'missing': not in"),
    ],
)
def test_a_bad_tacho_entry_names_the_map_key(tmp_path, entry, needle):
    npz = tmp_path / "x.npz"
    np.savez(npz, a=np.zeros(100), t=np.zeros(100), sample_rate_hz=FS)
    path = tmp_path / "map.yaml"
    path.write_text(
        yaml.safe_dump(
            {
                "channels": [{"source": "a", "name": "sun1_acc_x", "unit": "m/s^2"}],
                "tachos": [entry],
            }
        )
    )
    with pytest.raises(RunError) as err:
        import_file(npz, CFG, load_map(path), tmp_path / "bag")
    assert needle in str(err.value)
    assert str(path) in str(err.value)


def test_a_hole_while_the_threshold_is_set_starts_its_estimate_again():
    t = np.arange(round(3.0 * FS)) / FS
    x = _pulses(_angle(t), 1, 8.0)
    tracker = PulseTracker(FS, TachoSettings())
    got = [tracker.add(x[i : i + 2560], i) for i in range(0, 10240, 2560)]
    # A block lost at 0.4 s: the estimate restarts after it, and edges come from there on.
    got += [tracker.add(x[i : i + 2560], i) for i in range(12800, x.size, 2560)]
    edges = np.concatenate(got) / FS
    want = _true_edges(1, math.floor(_angle(t[-1])))
    assert edges.size and edges[0] > 0.5
    assert np.max(np.abs(edges - want[-edges.size :])) * FS < 0.02
