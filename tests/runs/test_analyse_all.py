"""analyse --all: every window of a run, read as it goes."""

import io
import json
import subprocess
import sys

from mcap.data_stream import ReadDataStream
from mcap.reader import make_reader
from mcap.records import Chunk, Message
from mcap.stream_reader import breakup_chunk

from planetary_ros.bag import BagReader
from planetary_ros.gears.config import load_config
from planetary_ros.msgs.blocks import SignalBlockData
from planetary_ros.msgs.topics import SIGNALS
from planetary_ros.runs.analyse_all import analyse_whole_bag
from planetary_ros.runs.request import RunRequest
from planetary_ros.runs.simulate import simulate_to_bag
from tests.helpers.sample_bag import corrupt_middle_chunk


def _signal_blocks_in_chunk(mcap_bytes: bytes, chunk_index) -> list[SignalBlockData]:
    """The signal blocks one chunk of an intact MCAP file holds, read with the mcap library
    from the chunk itself (CRC checked)."""
    f = io.BytesIO(mcap_bytes)
    summary = make_reader(f).get_summary()
    f.seek(chunk_index.chunk_start_offset + 1 + 8)  # past the record's opcode and length
    chunk = Chunk.read(ReadDataStream(f))
    return [
        SignalBlockData.from_cdr(r.data)
        for r in breakup_chunk(chunk, validate_crc=True)
        if isinstance(r, Message) and summary.channels[r.channel_id].topic == SIGNALS.name
    ]


def _whole_windows(blocks: list[SignalBlockData], window_s: float) -> int:
    """Back-to-back windows that fit in the unbroken runs of consecutive blocks."""
    windows, samples, last = 0, 0, None
    for b in blocks:
        if last is not None and b.sequence != last + 1:
            windows += int(samples / b.sample_rate_hz / window_s + 1e-9)
            samples = 0
        samples += b.data.shape[1]
        last = b.sequence
    return windows + int(samples / blocks[-1].sample_rate_hz / window_s + 1e-9)


def test_analyse_all_counts_the_blocks_a_corrupt_chunk_took(tmp_path):
    """The whole-run analysis reads the bag as it goes: a corrupt chunk found half-way is in
    its warnings (they were taken before reading), and the gap it leaves in the middle of
    the run is counted: as many lost blocks as that chunk held (read from the intact file's
    chunk, and missing from what the damaged bag still gives), and only the windows that
    fit between the gaps analysed."""
    bag = tmp_path / "run"
    simulate_to_bag(RunRequest(load_config("rig"), duration_s=4.0), bag)  # two windows
    mcap = next(bag.glob("*.mcap"))
    intact_bytes = mcap.read_bytes()
    reader = BagReader(bag)
    every = [SignalBlockData.from_cdr(m.data) for m in reader.messages([SIGNALS.name])]
    intact = analyse_whole_bag(bag)
    bad = corrupt_middle_chunk(mcap)
    lost = [b.sequence for b in _signal_blocks_in_chunk(intact_bytes, bad)]
    reader = BagReader(bag)
    kept = [SignalBlockData.from_cdr(m.data) for m in reader.messages([SIGNALS.name])]
    assert lost and lost[0] > every[0].sequence and lost[-1] < every[-1].sequence  # inside
    assert sorted({b.sequence for b in every} - {b.sequence for b in kept}) == lost
    run = analyse_whole_bag(bag)
    assert any("corrupt chunk" in w for w in run.warnings), run.warnings
    assert (intact.gaps, intact.windows) == (0, _whole_windows(every, intact.window_s))
    assert run.gaps == len(lost)
    assert run.windows == _whole_windows(kept, run.window_s) < intact.windows


def _analyse_all(bag, *options: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "planetary_ros", "analyse", str(bag), "--all", "--json", *options],
        capture_output=True,
        timeout=300,
        check=False,
    )


def test_analyse_all_json_is_the_same_byte_for_byte_on_any_number_of_workers(tmp_path):
    """The windows of a whole run are judged on worker processes while the bag is read; the
    JSON does not depend on how many: none (the reading process judges them), one, and two
    (forked) print the same bytes, on a bag of many chunks with a corrupt one in the middle
    (a gap, and windows on both sides of it)."""
    bag = tmp_path / "run"
    simulate_to_bag(RunRequest(load_config("rig"), duration_s=8.0), bag)
    mcap = next(bag.glob("*.mcap"))
    chunks = make_reader(io.BytesIO(mcap.read_bytes())).get_summary().chunk_indexes
    corrupt_middle_chunk(mcap)
    one = _analyse_all(bag, "--workers", "0")
    assert one.returncode == 0, one.stderr
    report = json.loads(one.stdout)
    assert len(chunks) > 4 and report["gaps"] > 0 and report["windows"] >= 2, report
    for workers in ("1", "2"):
        many = _analyse_all(bag, "--workers", workers)
        assert many.returncode == 0, many.stderr
        assert many.stdout == one.stdout, f"--workers {workers} printed other JSON"


def test_analyse_all_refuses_a_negative_worker_count(tmp_path):
    out = _analyse_all(tmp_path / "no-bag", "--workers", "-1")
    lines = out.stderr.decode().strip().splitlines()
    assert out.returncode == 2 and len(lines) == 1 and "--workers" in lines[0], lines
