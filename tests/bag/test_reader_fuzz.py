"""Fuzzing the reader against the intact file: a bag cut at every chunk boundary, and bits
flipped at random places, read in both orders. Whatever is read is a subsequence of the
intact bag's messages, byte for byte and in order (nothing invented, nothing altered); a
file that cannot be read at all is a BagError, never another exception; every chunk the
damage did not touch is read."""

import io
import os
from functools import cache
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from mcap.reader import make_reader

from planetary_ros.bag import BagError, BagReader, BagWriter
from tests.helpers.sample_bag import SIGNALS, T0, signal_block

BLOCKS = 48


@cache
def _intact(root: str) -> tuple[bytes, list[bytes], list]:
    """A bag of BLOCKS signal blocks in small chunks: its bytes, its messages' bytes in
    order, and its chunk index."""
    path = os.path.join(root, "intact")
    with BagWriter(path, chunk_size=16 * 1024) as bag:
        bag.add_topic(SIGNALS, "planetary_rig_msgs/msg/SignalBlock")
        for seq in range(BLOCKS):
            bag.write(SIGNALS, signal_block(seq).to_cdr(), T0 + seq * 1000)
    data = Path(path, "intact_0.mcap").read_bytes()
    messages = [m.data for m in BagReader(path).messages()]
    with io.BytesIO(data) as f:
        chunks = sorted(
            make_reader(f).get_summary().chunk_indexes, key=lambda c: c.chunk_start_offset
        )
    return data, messages, chunks


@pytest.fixture(scope="module")
def intact(tmp_path_factory):
    return _intact(str(tmp_path_factory.mktemp("fuzz")))


def _read(path, log_time_order: bool) -> list[bytes] | None:
    try:
        reader = BagReader(path)
    except BagError:
        return None
    return [m.data for m in reader.messages(None, log_time_order)]


def _is_subsequence(got: list[bytes], whole: list[bytes]) -> bool:
    it = iter(whole)
    return all(any(g == w for w in it) for g in got)


def test_a_bag_cut_at_every_chunk_boundary_keeps_every_chunk_before_it(tmp_path, intact):
    data, messages, chunks = intact
    assert len(chunks) >= 6
    for k, c in enumerate(chunks):
        for cut in (c.chunk_start_offset, c.chunk_start_offset + c.chunk_length):
            path = tmp_path / f"cut_{cut}.mcap"
            path.write_bytes(data[:cut])
            for order in (True, False):
                got = _read(path, order)
                assert got is not None, cut
                assert _is_subsequence(got, messages) and got == messages[: len(got)]
                whole = k + (cut > c.chunk_start_offset)  # complete chunks before the cut
                assert len(got) >= whole * (BLOCKS // len(chunks)) - 1, (cut, len(got))


@settings(
    max_examples=80, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(flips=st.lists(st.tuples(st.floats(0.0, 1.0), st.integers(0, 7)), min_size=1, max_size=3))
def test_flipped_bits_anywhere_never_invent_or_alter_a_message(tmp_path, intact, flips):
    data, messages, chunks = intact
    bad = bytearray(data)
    hit = set()
    for where, bit in flips:
        i = min(int(where * len(bad)), len(bad) - 1)
        bad[i] ^= 1 << bit
        hit.update(
            k
            for k, c in enumerate(chunks)
            if c.chunk_start_offset <= i < c.chunk_start_offset + c.chunk_length
        )
    path = tmp_path / "flipped.mcap"
    path.write_bytes(bytes(bad))
    for order in (True, False):
        got = _read(path, order)
        if got is None:
            continue  # the header or summary is what broke: refused in one BagError
        assert _is_subsequence(got, messages)
        # A flip inside one chunk costs at most that chunk, when the summary is intact.
        summary_start = chunks[-1].chunk_start_offset + chunks[-1].chunk_length
        if all(int(w * len(bad)) < summary_start for w, _ in flips) and len(hit) == len(flips):
            per_chunk = BLOCKS / len(chunks)
            assert len(got) >= BLOCKS - (len(hit) + 1) * per_chunk - 1
