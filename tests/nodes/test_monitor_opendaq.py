"""`monitor --source opendaq:daq.nd://127.0.0.1:PORT`: a real openDAQ server in another
process (the SDK's reference device, its channels set to sines at mesh-harmonic lines of the
rig, served over openDAQ's native streaming protocol) analysed live: each line seen at its
frequency and amplitude, on the device's own clock (1e6/39 Hz, not the 25600 Hz it was set
to); the server killed and started again mid-run: the gap named with its time, the
recording kept, the reports going on after it."""

import math
import re
import select
import signal
import socket
import time

import numpy as np
import pytest
import yaml

from planetary_ros.bag import BagReader
from planetary_ros.dsp.harmonics import tone_amplitudes
from planetary_ros.gears.config import load_config
from planetary_ros.gears.kinematics import kinematics
from planetary_ros.msgs import topics
from planetary_ros.msgs.blocks import SignalBlockData
from tests.helpers.run_signals import read_run

pytestmark = [pytest.mark.ros, pytest.mark.timeout(300)]

#: The reference device samples on a 1 us tick: 25600 Hz set is 39 ticks a sample.
DEVICE_HZ = 1e6 / 39
KIN = kinematics(load_config("rig"))
S1, S2 = KIN.stages
#: (device channel, rig channel, unit, quantity, scale, line [Hz], amplitude in the unit,
#: the report's (stage, harmonic, member) for the line, or None).
CHANNELS = (
    ("RefCh0", "sun1_acc_x", "m/s^2", "acceleration", 1.0, 3 * S1.mesh_hz + S1.carrier_hz, 2.0,
     (1, 3, "sun1")),
    ("AI1", "sun2_acc_x", "m/s^2", "acceleration", 1.0, 2 * S2.mesh_hz + S2.carrier_hz, 0.5,
     (2, 2, "sun2")),
    ("RefCh2", "input_torque", "N*m", "torque", 10.0, S1.mesh_hz, 1.5, None),
)  # fmt: skip


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def device_map(tmp_path):
    path = tmp_path / "map.yaml"
    path.write_text(
        yaml.safe_dump(
            {
                "device": {
                    "channels": [
                        {"channel": c, "name": n, "unit": u, "quantity": q, "scale": s}
                        for c, n, u, q, s, *_ in CHANNELS
                    ]
                }
            }
        )
    )
    return path


def _serve(processes, port: int, sines: list[str]):
    proc = processes.start(
        "-m", "tests.helpers.opendaq_server", "--port", str(port), "--rate", "25600", *sines
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        ready, _, _ = select.select([proc.stdout], [], [], 1.0)
        if ready and proc.stdout.readline().strip() == "ready":
            return proc
        assert proc.poll() is None, proc.stderr.read()
    raise AssertionError("the openDAQ server did not start")


def _sines() -> list[str]:
    out = []
    for _c, _n, _u, _q, scale, f, amp, _k in CHANNELS:
        out += ["--sine", f"{f!r}:{amp / scale!r}"]
    return out


def _monitor(processes, port: int, device_map, out, duration_s: float):
    return processes.cli(
        "monitor",
        "rig",
        "--source",
        f"opendaq:daq.nd://127.0.0.1:{port}",
        "--map",
        str(device_map),
        "--record",
        str(out),
        "--duration",
        str(duration_s),
    )


def _lines_within(report, db: float) -> None:
    entries = {(e.stage, e.harmonic, e.member): e for e in report.entries}
    for *_, amp, key in CHANNELS:
        if key is not None:
            e = entries[key]
            got = 20 * math.log10(e.translational_amplitude / amp)
            assert abs(got) <= db, (key, got)
            assert e.translational == "TE"


def test_a_served_device_s_lines_are_seen_at_their_frequency_and_amplitude(
    processes, device_map, tmp_path
):
    port = _free_port()
    _serve(processes, port, _sines())
    out = tmp_path / "live"
    monitor = _monitor(processes, port, device_map, out, 4.0)
    stdout, stderr = monitor.communicate(timeout=240)
    assert monitor.returncode == 0, stderr
    assert f"at {DEVICE_HZ:.6g} Hz" in stdout
    reader = BagReader(out)
    reports = [reader.decode(m) for m in reader.messages([topics.TUNING_REPORT.name])]
    assert reports, stdout
    for r in reports:
        _lines_within(r, 0.1)
    # The recording is on the device's clock, every channel in the map's unit and scale.
    run = read_run(out)
    assert run.rate_hz == pytest.approx(DEVICE_HZ, rel=1e-9)
    assert next(iter(run.channels.values())).size >= 4.0 * DEVICE_HZ - 1
    for _c, name, *_, f, amp, _k in CHANNELS:
        fit = tone_amplitudes(run.channels[name], run.rate_hz, [f])
        assert 20 * math.log10(fit.amplitude[0] / amp) == pytest.approx(0, abs=0.1), name
    (record,) = reader.metadata_records("planetary_rig_source")
    assert record["source"] == f"opendaq:daq.nd://127.0.0.1:{port}"
    assert record["channels"] == "RefCh0, AI1, RefCh2"
    assert float(record["sample_rate_hz"]) == pytest.approx(DEVICE_HZ)


def test_a_server_killed_and_started_again_is_a_gap_named_and_the_run_goes_on(
    processes, device_map, tmp_path
):
    port = _free_port()
    server = _serve(processes, port, _sines())
    out = tmp_path / "live"
    monitor = _monitor(processes, port, device_map, out, 10.0)
    log = out.parent / f"{out.name}.logs" / "opendaq_source.log"
    deadline = time.monotonic() + 120
    while not (log.exists() and "stream started" in log.read_text()):
        assert time.monotonic() < deadline and monitor.poll() is None, monitor.stderr.read()
        time.sleep(0.2)
    time.sleep(3.0)
    server.send_signal(signal.SIGKILL)
    server.wait(10)
    time.sleep(2.0)
    _serve(processes, port, _sines())
    stdout, stderr = monitor.communicate(timeout=240)
    # The run went through; the bag misses the blocks of the gap: DATA LOST, status 3.
    assert monitor.returncode == 3, stderr
    assert re.search(r"DATA LOST: /rig/signals: \d+ of \d+ lost in 1 gap", stdout), stdout
    text = log.read_text()
    assert "disconnected after" in text and "connected again after" in text
    at = re.search(r"(\d+) samples lost at ([\d.]+)-([\d.]+) s of the run", text)
    assert at is not None, text
    first, last = float(at[2]), float(at[3])
    # Named where it was: the server's down time (2 s and its start) in the run's middle.
    assert 1.0 < first < 6.0 and last - first >= 2.0
    # The count and the range agree (the range printed to the millisecond).
    assert int(at[1]) == pytest.approx((last - first) * DEVICE_HZ, abs=0.001 * DEVICE_HZ)
    # The recording kept: blocks before the gap and after it, the reports going on.
    reader = BagReader(out)
    blocks = [
        SignalBlockData.from_message(reader.decode(m))
        for m in reader.messages([topics.SIGNALS.name])
    ]
    seqs = [b.sequence for b in blocks]
    assert seqs == sorted(seqs) and seqs[0] == 0
    assert np.count_nonzero(np.diff(seqs) > 1) == 1
    origin_ns = blocks[0].stamp_ns
    reports = [reader.decode(m) for m in reader.messages([topics.TUNING_REPORT.name])]
    starts = [_s(r.window_start, origin_ns) for r in reports]
    after = [r for r, t in zip(reports, starts, strict=True) if t >= last]
    assert after and any(t < first for t in starts), starts
    for r in after:
        _lines_within(r, 0.1)


def _s(stamp, origin_ns: int) -> float:
    """A message time [s of the run]."""
    return (stamp.sec * 1_000_000_000 + stamp.nanosec - origin_ns) / 1e9
