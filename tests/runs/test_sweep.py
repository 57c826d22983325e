"""Sweeps on Dask: the same table serially, on an embedded cluster of 2 worker processes
and on a real `dask scheduler` with two `dask worker` processes on 127.0.0.1; a worker
killed mid-sweep has its points rerun; an interrupted sweep computes only what is missing;
a failing point is a row with its error, so one bad point never stops a sweep."""

import json
import os
import signal
import time

import pyarrow.parquet as pq
import pytest

from planetary_ros.runs import sweep as sweep_module
from planetary_ros.runs.sweep import SweepSettings, run_sweep, sweep_points
from tests.helpers.cli import run_cli

pytestmark = pytest.mark.timeout(600)

# Harmonics 1..5: the table's rows are counted (every harmonic in band would give 7-8).
SETTINGS = SweepSettings(duration_s=2.1, sample_rate_hz=12_800.0, window_s=2.0, harmonics=5)


def _points(speeds=(1800.0, 2000.0, 2200.0), seeds=(0, 1)):
    return sweep_points(["rig"], list(speeds), None, list(seeds), SETTINGS, measured_like=True)


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    return run_sweep(_points(), tmp_path_factory.mktemp("serial"), serial=True)


def test_a_serial_sweep_gives_one_sorted_table_of_every_point(serial):
    t = serial.table
    assert serial.computed == 6 and serial.failed == 0
    assert t.num_rows == 6 * 20  # 2 stages x 5 harmonics x 2 suns a point
    assert set(t.column("key").to_pylist()) == {p.key for p in _points()}
    assert pq.read_table(serial.out / "sweep.parquet").equals(t)
    assert (serial.out / "sweep.csv").read_text().splitlines()[0].startswith('"key","design"')
    speeds = t.column("measured_speed_rpm").to_pylist()
    assert all(
        abs(m - s) < 0.5 for m, s in zip(speeds, t.column("speed_rpm").to_pylist(), strict=True)
    )
    # No point contradicts the law (gear errors excite l = 1 against it here and there).
    assert "contradicted" not in set(t.column("run_verdict").to_pylist())
    stage = set(t.column("stage_translational_verdict").to_pylist()) | set(
        t.column("stage_rotational_verdict").to_pylist()
    )
    assert "confirmed" in stage and "contradicted" not in stage


def test_an_embedded_cluster_of_two_workers_gives_the_same_table(serial, tmp_path):
    result = run_sweep(_points(), tmp_path, workers=2)
    assert result.computed == 6
    assert result.table.equals(serial.table)
    timing = (tmp_path / "timing.csv").read_text().splitlines()
    pids = {line.split(",")[-1] for line in timing[1:]}
    assert len(pids) == 2  # both worker processes took points


def _cluster(processes, tmp_path, workers: int = 2):
    """A real scheduler and ``workers`` worker processes on 127.0.0.1, started here."""
    file = tmp_path / "scheduler.json"
    scheduler = processes.start(
        *("-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0"),
        *("--scheduler-file", str(file), "--no-dashboard"),
    )
    deadline = time.monotonic() + 60
    while not file.exists():
        assert time.monotonic() < deadline and scheduler.poll() is None, "dask scheduler"
        time.sleep(0.2)
    address = json.loads(file.read_text())["address"]
    procs = [
        processes.start(
            "-m",
            "distributed.cli.dask_worker",
            address,
            "--nworkers",
            "1",
            "--nthreads",
            "1",
            "--host",
            "127.0.0.1",
            "--no-dashboard",
            "--no-nanny",
        )
        for _ in range(workers)
    ]
    from distributed import Client

    with Client(address, timeout="30s") as client:
        client.wait_for_workers(workers, timeout=90)
    return address, procs


def test_a_real_scheduler_and_two_workers_give_the_same_table(serial, processes, tmp_path):
    address, _ = _cluster(processes, tmp_path)
    result = run_sweep(_points(), tmp_path / "out", scheduler=address)
    assert result.computed == 6 and result.table.equals(serial.table)


def test_a_worker_killed_mid_sweep_has_its_points_rerun(processes, tmp_path):
    points = _points(speeds=(1600.0, 1800.0, 2000.0, 2200.0))  # 8 points
    address, workers = _cluster(processes, tmp_path)
    killed = []

    def progress(done, total, point, error):
        if not killed:
            # One worker is busy with its next point: kill it, mid-simulation.
            workers[0].send_signal(signal.SIGKILL)
            killed.append(done)

    result = run_sweep(points, tmp_path / "out", scheduler=address, progress=progress)
    assert killed and workers[0].wait(10) == -signal.SIGKILL
    assert result.computed == 8 and result.failed == 0
    # After the kill every point was computed by the survivor, the killed one's too.
    pids = [
        line.split(",")[-1]
        for line in (tmp_path / "out" / "timing.csv").read_text().splitlines()[1:]
    ]
    by_survivor = sum(float(p) == workers[1].pid for p in pids)
    assert by_survivor >= 8 - killed[0]
    serial = run_sweep(points, tmp_path / "serial", serial=True)
    assert result.table.equals(serial.table)


def test_an_interrupted_sweep_computes_only_the_missing_points(serial, tmp_path):
    def stop_after_two(done, total, point, error):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(_points(), tmp_path, serial=True, progress=stop_after_two)
    assert len(list((tmp_path / "points").glob("*.parquet"))) == 2
    seen = []
    again = run_sweep(
        _points(), tmp_path, serial=True, progress=lambda d, t, p, e: seen.append(p.key)
    )
    assert (again.computed, again.already_done) == (4, 2)
    assert len(seen) == 4
    assert again.table.equals(serial.table)


def test_a_failing_point_is_a_row_with_its_error_and_the_rest_go_on(tmp_path, monkeypatch):
    from planetary_ros.runs import simulate

    real = simulate.simulate_to_bag

    def flaky(request, *args, **kwargs):
        if request.profile.speed_rpm[0] == 2000.0:
            raise RuntimeError("the rig caught fire")
        return real(request, *args, **kwargs)

    monkeypatch.setattr(simulate, "simulate_to_bag", flaky)
    result = run_sweep(_points(seeds=(0,)), tmp_path, serial=True)
    assert result.failed == 1 and result.computed == 3
    bad = [r for r in result.table.to_pylist() if r["error"]]
    assert len(bad) == 1 and bad[0]["speed_rpm"] == 2000.0
    assert bad[0]["error"] == "RuntimeError: the rig caught fire"
    assert result.table.num_rows == 2 * 20 + 1
    # A rerun tries the failed point again (the fire is out), and only that one.
    monkeypatch.setattr(simulate, "simulate_to_bag", real)
    again = run_sweep(_points(seeds=(0,)), tmp_path, serial=True)
    assert (again.computed, again.already_done, again.failed) == (1, 2, 0)
    assert again.table.num_rows == 3 * 20


def test_a_range_and_a_bad_one(tmp_path):
    from planetary_ros.errors import InputError

    assert sweep_module.parse_range("1000:2000:500", "--speeds") == [1000.0, 1500.0, 2000.0]
    assert sweep_module.parse_range("1,2.5", "--loads") == [1.0, 2.5]
    with pytest.raises(InputError, match=r"--speeds: '2000:1000:5': A:B:STEP needs STEP > 0"):
        sweep_module.parse_range("2000:1000:5", "--speeds")
    with pytest.raises(InputError, match=r"speed_rpm: 20000: must be in"):
        sweep_points(["rig"], [20000.0], None, [0], SETTINGS)
    assert os.cpu_count()


def test_the_sweep_figures_draw_the_table(serial):
    from planetary_ros.report.sweep_plots import levels_figure, tuning_map_figure

    rows = [r for r in serial.table.to_pylist() if r["member"] == "sun1"]
    _, png, cells, problems = tuning_map_figure(serial.table)
    assert png.startswith(b"\x89PNG")
    assert problems == []  # report.visual_grammar: nothing off the canvas, over another, small
    marks = {"tuning", "error", "suppressed", "missing"}
    seen: dict[tuple, set[str]] = {}
    for r in serial.table.to_pylist():
        # Translation of each sun; the rotation they share, on sun 1's rows.
        for direction in ("translational", "rotational"):
            if direction == "rotational" and r["member"] != "sun1":
                continue
            cause = r[f"{direction}_cause"]
            key = ("rig", r["stage"], direction, r["member"], r["speed_rpm"], r["harmonic"])
            seen.setdefault(key, set()).add(cause if cause in marks else "undecided")
    assert set(cells) == set(seen)
    for key, shown in cells.items():
        # One of the seeds' marks; a disagreement wins over an agreement.
        assert shown in seen[key]
        if seen[key] & {"error", "missing"}:
            assert shown in ("error", "missing")
    _, png, drawn, problems = levels_figure(serial.table)
    assert png.startswith(b"\x89PNG")
    assert problems == []
    # The predicted-excited harmonics, and those gear errors excited though suppressed.
    excited = {(r["stage"], r["harmonic"]) for r in rows if r["predicted_translational"] == "TE"}
    every = serial.table.to_pylist()
    excited |= {(r["stage"], r["harmonic"]) for r in every if r["translational_cause"] == "error"}
    got = {(k[2], k[4]) for k in drawn if k[3] == "translational"}
    assert got == excited
    for pts in drawn.values():
        assert [s for s, _ in pts] == [1800.0, 2000.0, 2200.0]


@pytest.mark.parametrize(
    ("args", "line"),
    [
        (["--window", "0"], "planetary-rig: error: --window: 0: must be > 0 s"),
        (["--duration", "1"], "planetary-rig: error: --duration: 1: must cover the window (2 s)"),
        (
            ["--sample-rate", "1000"],
            "planetary-rig: error: --sample-rate: 1000: must exceed twice the highest analysed",
        ),
        (
            ["--sample-rate", "5000", "--harmonics", "5"],
            "planetary-rig: error: --sample-rate: 5000: must exceed twice the highest analysed",
        ),
        (["--harmonics", "0"], "planetary-rig sweep: error: argument --harmonics: '0': must be"),
    ],
)
def test_a_sweep_that_cannot_run_is_one_line_naming_the_option(tmp_path, args, line):
    out = run_cli("sweep", "rig", "--serial", "--out", str(tmp_path / "s"), *args, timeout=120)
    assert out.returncode == 2
    (got,) = out.stderr.strip().splitlines()
    assert got.startswith(line), got
    assert not (tmp_path / "s").exists()
