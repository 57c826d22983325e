"""analyse --all: every window of a run, read as it goes."""

import io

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
