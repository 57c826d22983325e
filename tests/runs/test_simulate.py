"""planetary-rig simulate: the run as a bag, exactly what the live node will publish."""

import itertools
import subprocess

import numpy as np
import pytest

from planetary_ros.bag import BagReader
from planetary_ros.dsp.settings import AnalysisSettings
from planetary_ros.gears.config import load_config
from planetary_ros.gears.phasing import law
from planetary_ros.gears.simulator import Simulator
from planetary_ros.msgs import topics
from planetary_ros.msgs.blocks import EncoderBlockData, SignalBlockData
from planetary_ros.runs.request import RunRequest
from planetary_ros.runs.simulate import simulate_to_bag
from tests.helpers.cli import REPO, run_cli

SIGNALS, ENCODERS, RIGINFO = topics.SIGNALS.name, topics.ENCODERS.name, topics.RIG_INFO.name

T0 = 1_750_000_000_000_000_000


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    path = tmp_path_factory.mktemp("sim") / "run"
    simulate_to_bag(RunRequest(load_config("model3"), duration_s=0.5), path, start_ns=T0)
    return path


def test_bag_holds_rig_info_with_the_law(bag):
    reader = BagReader(bag)
    (msg,) = [reader.decode(m) for m in reader.messages([RIGINFO])]
    assert msg.config_name == "model3"
    assert [s.mesh_frequency_hz for s in msg.stages] == pytest.approx([666.346, 602.885], abs=1e-3)
    want = [
        (e.stage, e.harmonic, e.k, e.translational, e.rotational)
        # The rig info's law: every harmonic the analyser judges at the run's 25.6 kHz.
        for e in law(load_config("model3"), 16)
    ]
    got = [(e.stage, e.harmonic, e.k, e.translational, e.rotational) for e in msg.law]
    assert got == want
    assert list(msg.stages[0].sun_planet_phases) == [0.0, 0.75, 0.5, 0.25]
    assert reader.config[0] == "model3"


def test_signal_blocks_are_contiguous_and_equal_the_simulator(bag):
    reader = BagReader(bag)
    blocks = [SignalBlockData.from_message(reader.decode(m)) for m in reader.messages([SIGNALS])]
    assert [b.sequence for b in blocks] == list(range(5))
    assert all(b.samples_per_channel == 2560 for b in blocks)
    stamps = np.array([b.stamp_ns for b in blocks])
    np.testing.assert_array_equal(np.diff(stamps), 100_000_000)
    assert stamps[0] == T0
    sim = Simulator(load_config("model3"))
    direct = np.concatenate([sim.next_block(2560).data for _ in range(5)], axis=1)
    recorded = np.concatenate([b.data for b in blocks], axis=1)
    np.testing.assert_allclose(recorded, direct.astype(np.float32), rtol=0, atol=0)
    assert blocks[0].channel_names[:2] == ["sun1_acc_x", "sun1_acc_y"]
    assert dict(zip(blocks[0].channel_names, blocks[0].units, strict=True))["input_torque"] == "N*m"


def test_encoder_blocks_join_without_gaps(bag):
    reader = BagReader(bag)
    blocks = [EncoderBlockData.from_message(reader.decode(m)) for m in reader.messages([ENCODERS])]
    for a, b in itertools.pairwise(blocks):
        assert b.window_start_ticks == a.window_end_ticks
        for sa, sb in zip(a.shafts, b.shafts, strict=True):
            assert sb.first_edge_index == sa.first_edge_index + sa.edge_ticks.size
            assert int(sb.edge_ticks[0]) > int(sa.edge_ticks[-1])
            assert int(sa.edge_ticks[-1]) < a.window_end_ticks
            assert int(sa.edge_ticks[0]) >= a.window_start_ticks
    assert {s.shaft for s in blocks[0].shafts} == {"input", "output"}
    assert blocks[0].shafts[0].lines_per_revolution == 1024


def _simulate(out) -> subprocess.CompletedProcess:
    return run_cli("simulate", "rig", "--duration", "0.2", "--out", str(out), timeout=300)


def test_simulate_cli_and_its_errors(tmp_path):
    out = tmp_path / "cli"
    ok = _simulate(out)
    assert ok.returncode == 0, ok.stderr
    assert (out / "metadata.yaml").is_file()
    again = _simulate(out)
    assert again.returncode == 2
    assert again.stderr.strip().splitlines() == [
        f"planetary-rig: error: {out}: already exists; refusing to overwrite a bag"
    ]


def test_measured_like_runs_repeat_for_a_seed_and_record_their_settings(tmp_path):
    from planetary_ros.runs.simulate import RUN_RECORD

    def run(name, seed):
        request = RunRequest(load_config("rig"), duration_s=0.2, measured_like=True, seed=seed)
        simulate_to_bag(request, tmp_path / name, start_ns=T0)
        reader = BagReader(tmp_path / name)
        data = np.concatenate(
            [
                SignalBlockData.from_message(reader.decode(m)).data
                for m in reader.messages([SIGNALS])
            ],
            axis=1,
        )
        return reader, data

    reader, a = run("a", 3)
    _, b = run("b", 3)
    _, c = run("c", 4)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    (record,) = reader.metadata_records(RUN_RECORD)
    assert "speed_ripple: 0.005" in record["imperfections"]
    assert "noise_seed: 3" in record["sensors"]


def test_the_first_block_starts_without_a_filter_transient(bag):
    reader = BagReader(bag)
    first = SignalBlockData.from_message(reader.decode(next(iter(reader.messages([SIGNALS])))))
    torque = first.data[first.channel_names.index("input_torque")]
    static = 199.0  # model3 has the rig's tooth counts and load: 199.0 N m at the input
    assert np.all(np.abs(torque - static) < 0.05 * static)


def test_analyse_a_simulated_bag_gives_the_design_json(tmp_path):
    import json

    out = tmp_path / "run"
    simulate_to_bag(RunRequest(load_config("rig"), duration_s=2.2), out, start_ns=T0)
    result = run_cli("analyse", str(out), "--json", timeout=300)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    # Every harmonic in band: 15 and 16 a family, both suns; none against the law.
    assert len(report["harmonics"]) == 62
    assert report["causes"]["error"] == 0
    assert max(h["harmonic"] for h in report["harmonics"]) == 16
    first = report["harmonics"][0]
    for key in (
        "stage",
        "harmonic",
        "member",
        "translational",
        "rotational",
        "predicted_translational",
        "predicted_rotational",
        "agree",
        "translational_channel",
        "rotational_channel",
        "translational_amplitude",
        "translational_snr_db",
    ):
        assert key in first
    assert {h["translational_channel"] for h in report["harmonics"]} == {"sun1_acc_x", "sun2_acc_x"}
    short = run_cli("analyse", str(out), "--window", "5", timeout=300)
    assert short.returncode == 2
    assert "the window needs 5 s" in short.stderr


def test_analyse_order_tracks_a_wobbling_run(tmp_path):
    from planetary_ros.gears.imperfections import Imperfections
    from planetary_ros.gears.simulator import Simulator
    from planetary_ros.runs.analyse import analyse_bag
    from planetary_ros.runs.simulate import write_run

    out = tmp_path / "wobble"
    wobble = Imperfections(speed_ripple=0.01, speed_ripple_hz=1.3)
    write_run(Simulator(load_config("rig"), imperfections=wobble), 2.2, out, start_ns=T0)
    analysis = analyse_bag(out, AnalysisSettings(harmonics=5))
    assert analysis.result.disagreements == 0
    assert analysis.result.indeterminate <= 2
    assert analysis.gaps == 0


def test_the_committed_sample_bags_are_small_and_analysable():
    from planetary_ros.runs.analyse import analyse_bag

    bags = [REPO / "bags" / "rig_clean", REPO / "bags" / "rig_measured_like"]
    size = sum(p.stat().st_size for b in bags for p in b.iterdir())
    assert size <= 2_000_000
    clean = analyse_bag(bags[0])
    assert clean.result.all_agree and not clean.warnings
    noisy = analyse_bag(bags[1])
    assert noisy.result.entries and noisy.config_name == "rig"


def test_a_simulated_bag_offers_its_blocks_as_the_live_simulator_does(tmp_path):
    """A replay of a simulated bag is the live stream again: reliable, keeping the
    simulator's 20 s of 50 ms blocks."""
    from planetary_ros.msgs.qos import block_stream

    out = tmp_path / "qos"
    simulate_to_bag(RunRequest(load_config("rig"), duration_s=0.2), out, start_ns=T0)
    reader = BagReader(out)
    for topic in (SIGNALS, ENCODERS):
        assert reader.topics[topic].offered_qos_profiles == [block_stream(20.0, 0.05)]
    assert block_stream(20.0, 0.05).depth == 400
