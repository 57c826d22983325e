"""`planetary-rig identify` and the verdict lines of `analyse`, as a user runs them."""

import json

from tests.helpers.cli import run_cli


def test_identify_names_each_stage_of_the_measured_like_sample_bag():
    out = run_cli("identify", "bags/rig_measured_like", "--json", timeout=180)
    assert out.returncode == 0, out.stderr
    got = json.loads(out.stdout)
    best = [(s["best"]["planets"], s["best"]["residue"]) for s in got["stages"]]
    # Stage 1: N = 4, Zs = 27: r = 3, told from its mirror r = 1 by the sidebands its
    # translational lines sit on; stage 2 in phase (r = 0, the same lines for every N:
    # named by the smallest).
    assert best[0] == (4, 3)
    assert best[1][1] == 0
    assert [4, 0] in got["stages"][1]["candidates"][0]["equivalent"]
    assert "N - r" in got["note"]
    text = run_cli("identify", "bags/rig_measured_like", "--top", "2", timeout=180)
    assert text.returncode == 0, text.stderr
    assert "stage 1 (mesh 666.27 Hz): N=4 r=3" in text.stdout
    assert "tooth counts not read" in text.stdout


def test_identify_refuses_a_planet_count_out_of_range_in_one_line():
    out = run_cli("identify", "bags/rig_clean", "--max-planets", "1", timeout=60)
    assert out.returncode == 2
    assert out.stderr.strip().splitlines() == [
        "planetary-rig: error: --max-planets: 1: must be in 2..32"
    ]


def test_analyse_prints_causes_and_the_verdict():
    out = run_cli("analyse", "bags/rig_measured_like", timeout=180)
    assert out.returncode == 0, out.stderr
    assert "err/tun" in out.stdout  # the stage 2 l = 1 translation, error-excited
    assert "4 entries differ; classes: 4 error-excited, 0 missing" in out.stdout
    # Stage 2's in-phase translation: its one loud line is the l = 1 one errors excite,
    # where a tuned rival puts excitation; the rest confirm, and each verdict says why.
    assert out.stdout.count(" confirmed ") >= 3
    assert " contradicted " not in out.stdout
    assert out.stdout.count("decided by: ") == 4
    assert "1f_m input_torque 0 dB (law E, rival S: law)" in out.stdout


def test_identify_a_three_and_five_planet_set_from_its_signals(tmp_path):
    """A 3-planet and a 5-planet stage (config/examples/rig_3_5_planets.yaml), identified
    from a simulated bag: each stage's best candidate has the stage's true classes, and the
    mesh frequency it reports is the one the gear set runs at."""
    from planetary_ros.gears.config import load_config
    from planetary_ros.gears.kinematics import kinematics
    from planetary_ros.runs.request import RunRequest
    from planetary_ros.runs.simulate import simulate_to_bag
    from planetary_ros.tuning_class import pattern
    from tests.helpers.cli import REPO

    cfg = load_config(REPO / "config" / "examples" / "rig_3_5_planets.yaml")
    bag = tmp_path / "r35"
    simulate_to_bag(RunRequest(cfg, duration_s=2.5), bag)
    out = run_cli("identify", str(bag), "--json", timeout=180)
    assert out.returncode == 0, out.stderr
    stages = json.loads(out.stdout)["stages"]
    for got, stage, sk in zip(stages, cfg.stages, kinematics(cfg).stages, strict=True):
        best = got["best"]
        assert pattern(best["planets"], best["residue"], 5) == pattern(stage.planets, stage.zs, 5)
        assert abs(got["mesh_frequency_hz"] - sk.mesh_hz) < 1e-3 * sk.mesh_hz
    assert [s["best"]["planets"] for s in stages] == [3, 5]
