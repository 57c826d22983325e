"""planetary-rig: bag summaries, and bad input as one line with exit status 2."""

import json

import pytest

from tests.helpers.cli import REPO, run_cli
from tests.helpers.sample_bag import SIGNALS, write_sample


def test_info_json_summarises_a_bag(tmp_path):
    write_sample(tmp_path / "s", blocks=4)
    result = run_cli("info", str(tmp_path / "s"), "--json")
    assert result.returncode == 0, result.stderr
    info = json.loads(result.stdout)
    counts = {t["name"]: t["message_count"] for t in info["topics"]}
    assert counts[SIGNALS] == 4
    assert info["config_name"] == "sample"
    assert info["damaged"] is False


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (("info", "/nonexistent/bag"), "/nonexistent/bag: no such bag"),
        (("info",), "the following arguments are required: bag"),
        (("nosuchcommand",), "invalid choice: 'nosuchcommand'"),
        (("up", "--duration", "-3"), "--duration: -3: must be >= 0 s"),
        (("up", "nosuch"), "config: 'nosuch': not a bundled config"),
        (("up", "--duration", "soon"), "argument --duration: 'soon': not a number"),
        # NaN passes every range check (each comparison with it is false), so `up
        # --duration nan` would never stop; infinite or absurd rates and durations would
        # end in tracebacks further on. All are refused here, in one line.
        (("up", "--duration", "nan"), "argument --duration: 'nan': must be a finite number"),
        (("up", "--sample-rate", "inf"), "argument --sample-rate: 'inf': must be a finite"),
        (("up", "--sample-rate", "1e300"), "--sample-rate: 1e+300: must be in (0, 1e+06] Hz"),
        (("simulate", "rig", "--duration", "inf", "--out", "/tmp/never"), "'inf': must be a"),
        (("simulate", "rig", "--duration", "1e300", "--out", "/tmp/never"), "(0, 86400] s"),
        (("play", "bags/rig_clean", "--rate", "nan"), "argument --rate: 'nan': must be a"),
        (("analyse", "bags/rig_clean", "--window", "inf"), "'inf': must be a finite number"),
        (("play", "/nonexistent/bag"), "/nonexistent/bag: no such bag"),
        (("record",), "the following arguments are required: --out"),
    ],
)
def test_bad_input_is_one_line_exit_2(args, needle):
    result = run_cli(*args)
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert needle in lines[0]
    assert "Traceback" not in result.stderr


def test_info_of_a_corrupt_file_names_it(tmp_path):
    junk = tmp_path / "junk.mcap"
    junk.write_bytes(b"\x00" * 64)
    result = run_cli("info", str(junk))
    assert result.returncode == 2
    assert f"{junk}: not an MCAP file" in result.stderr


def test_tuning_json_follows_the_design_contract():
    result = run_cli("tuning", "model3", "--json", "--harmonics", "6")
    assert result.returncode == 0, result.stderr
    out = json.loads(result.stdout)
    assert out["law"][0] == {
        "stage": 1,
        "harmonic": 1,
        "k": 3,
        "translational": "TE",
        "rotational": "RS",
    }
    assert len(out["law"]) == 12
    assert [round(s["mesh_frequency_hz"], 1) for s in out["stages"]] == [666.3, 602.9]
    assert out["stages"][0]["sun_planet_phases"] == [0.0, 0.75, 0.5, 0.25]
    assert out["stages"][1]["ring_planet_phases"] == [0.0, 0.0, 0.0, 0.0]


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (("tuning", "nosuch"), "config: 'nosuch': not a bundled config"),
        (("tuning", "rig", "--harmonics", "0"), "--harmonics: 0: must be >= 1"),
    ],
)
def test_tuning_bad_input_is_one_line(args, needle):
    result = run_cli(*args)
    assert result.returncode == 2
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith(f"planetary-rig: error: {needle}")


def test_every_command_keeps_the_chunks_after_a_corrupt_one_and_says_so(tmp_path):
    """One flipped bit in a chunk costs that chunk alone: the chunks after it are still
    read, `info` says `damaged: true`, and `analyse` and `recover` name the chunk, so no
    data is thrown away and no loss goes unsaid."""
    from planetary_ros.bag import BagReader
    from planetary_ros.gears.config import load_config
    from planetary_ros.runs.request import RunRequest
    from planetary_ros.runs.simulate import simulate_to_bag
    from tests.helpers.sample_bag import corrupt_middle_chunk

    intact_bag, bag = tmp_path / "intact", tmp_path / "bag"
    simulate_to_bag(RunRequest(load_config("rig"), duration_s=4.0), intact_bag)
    simulate_to_bag(RunRequest(load_config("rig"), duration_s=4.0), bag)
    bad = corrupt_middle_chunk(next(bag.glob("*.mcap")), bits=1)
    needle = f"corrupt chunk at byte {bad.chunk_start_offset}"
    info = run_cli("info", str(bag), "--json")
    assert info.returncode == 0 and needle in info.stderr
    assert json.loads(info.stdout)["damaged"] is True
    analyse = run_cli("analyse", str(bag))  # judged after the lost chunk, or refused: said why
    assert needle in analyse.stderr
    assert analyse.returncode == 0 or len(analyse.stderr.strip().splitlines()) == 1
    fixed = tmp_path / "fixed"
    out = run_cli("recover", str(bag), "--out", str(fixed))
    assert out.returncode == 0 and needle in out.stderr
    intact = BagReader(intact_bag)
    kept = BagReader(fixed)
    signals = "/rig/signals"
    got = [kept.decode(m).sequence for m in kept.messages([signals])]
    assert got[-1] == intact.topics[signals].message_count - 1  # the chunks after it too
    assert 0 < intact.topics[signals].message_count - len(got) <= 10


def test_bytes_that_are_not_utf8_are_one_line_or_a_warning_never_a_traceback(tmp_path):
    """A flipped byte in a schema, a binary metadata.yaml or a binary config never ends in
    a UnicodeDecodeError traceback. A config is refused in one line; a bag is read as far
    as it can be: a topic whose schema is corrupt is skipped with a warning, and
    an unreadable metadata.yaml gives way to the storage files."""
    import shutil

    config = tmp_path / "cfg.yaml"
    config.write_bytes(b"\xff\xfe\x00\x81name: x\n")
    out = run_cli("tuning", str(config))
    assert out.returncode == 2
    assert out.stderr.strip() == f"planetary-rig: error: {config}: not UTF-8 text (byte 0 is 0xff)"

    schema = tmp_path / "schema"
    shutil.copytree(REPO / "bags" / "rig_clean", schema)
    mcap = next(schema.glob("*.mcap"))
    data = bytearray(mcap.read_bytes())
    data[data.find(b"# One block of uniformly sampled") + 2] = 0xFF  # SignalBlock's schema
    mcap.write_bytes(bytes(data))
    for args in (["info", str(schema)], ["recover", str(schema), "--out", str(tmp_path / "r")]):
        out = run_cli(*args)
        assert out.returncode == 0, out.stderr
        assert "topic '/rig/signals' skipped: its schema is corrupt" in out.stderr
        assert "Traceback" not in out.stderr
    out = run_cli("analyse", str(schema))  # no signals left to judge: one line that says why
    assert out.returncode == 2 and "no SignalBlock topic" in out.stderr
    assert "Traceback" not in out.stderr

    meta = tmp_path / "meta"
    shutil.copytree(REPO / "bags" / "rig_clean", meta)
    (meta / "metadata.yaml").write_bytes(b"\xff\xfe\x00binary\x80")
    out = run_cli("analyse", str(meta), "--json")
    assert out.returncode == 0, out.stderr
    assert "metadata.yaml: not UTF-8 text (byte 0 is 0xff); reading the storage files" in out.stderr
    assert json.loads(out.stdout)["run_verdict"] == "confirmed"


def test_a_report_or_plot_never_replaces_a_file_unasked(tmp_path):
    """--report and --plots refuse an existing file unless --force, so a slip such as
    `analyse BAG --report BAG/metadata.yaml` cannot overwrite the bag's metadata with HTML;
    --report into a folder that does not exist yet creates it."""
    import shutil

    bag = tmp_path / "bag"
    shutil.copytree(REPO / "bags" / "rig_clean", bag)
    meta = (bag / "metadata.yaml").read_bytes()
    out = run_cli("analyse", str(bag), "--report", str(bag / "metadata.yaml"))
    assert (
        out.returncode == 2
        and "already exists; refusing to overwrite it unless forced" in out.stderr
    )
    assert (bag / "metadata.yaml").read_bytes() == meta
    report = tmp_path / "new" / "sub" / "r.html"
    assert run_cli("analyse", str(bag), "--report", str(report)).returncode == 0
    first = report.read_bytes()
    assert first.startswith(b"<!DOCTYPE html>") or b"<html" in first[:200]
    assert run_cli("analyse", str(bag), "--report", str(report)).returncode == 2
    assert run_cli("analyse", str(bag), "--report", str(report), "--force").returncode == 0
    plots = tmp_path / "plots"
    assert run_cli("analyse", str(bag), "--plots", str(plots)).returncode == 0
    pngs = sorted(plots.glob("*.png"))
    assert pngs
    out = run_cli("analyse", str(bag), "--plots", str(plots))
    assert out.returncode == 2 and "--plots" in out.stderr and "already exists" in out.stderr
    assert run_cli("analyse", str(bag), "--plots", str(plots), "--force").returncode == 0


def test_version_and_a_run_too_short_for_the_window_are_said(tmp_path):
    out = run_cli("--version")
    assert out.returncode == 0 and out.stdout.startswith("planetary-rig ")
    short = tmp_path / "short"
    assert run_cli("simulate", "rig", "--duration", "1.5", "--out", str(short)).returncode == 0
    out = run_cli("analyse", str(short))  # 1.5 s against the default 2 s window
    assert out.returncode == 2 and "a shorter window fits (at least 1 s)" in out.stderr
    assert run_cli("analyse", str(short), "--window", "1.2").returncode == 0


def test_a_worker_killed_under_a_command_is_one_line_and_exit_1(tmp_path, monkeypatch, capsys):
    """``analyse --all --workers 1`` whose worker dies (the kernel's out-of-memory killer,
    made here by the worker killing itself): one line saying what to do, status 1."""
    import importlib
    import os
    import signal

    from planetary_ros.gears.config import load_config
    from planetary_ros.runs import window_pool
    from planetary_ros.runs.request import RunRequest
    from planetary_ros.runs.simulate import simulate_to_bag

    bag = tmp_path / "run"
    simulate_to_bag(RunRequest(load_config("rig"), duration_s=4.0), bag)
    # The forked worker inherits the patch; this process judges nothing itself. The
    # command's process settings (BLAS threads in the environment, malloc's) are its own,
    # not this test session's.
    monkeypatch.setattr(window_pool, "_outcome", lambda *a: os.kill(os.getpid(), signal.SIGKILL))
    entry = importlib.import_module("planetary_ros.cli.main")  # the module, not its main
    monkeypatch.setattr(entry, "one_blas_thread", lambda: None)
    monkeypatch.setattr(entry, "keep_window_arrays_in_heap", lambda: None)
    code = entry.main(["analyse", str(bag), "--all", "--workers", "1"])
    err = capsys.readouterr().err
    assert code == 1, err
    assert err.splitlines() == [
        "planetary-rig: error: a worker process judging the windows ended abruptly (killed: "
        "by hand, or by the kernel when memory ran out): run again, or with --workers 0 to "
        "judge them here"
    ]
