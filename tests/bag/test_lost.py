"""The record of what a recording lost: sequence gaps as they arrive, their bag record, and
the sequence read straight from a block's CDR bytes."""

import numpy as np
import pytest

from planetary_ros.bag.lost import SequenceTracker, TopicLoss, lost_record, read_lost
from planetary_ros.msgs.blocks import EncoderBlockData, SignalBlockData, header_sequence
from planetary_ros.msgs.errors import MessageError


def test_the_tracker_counts_gaps_and_restarts():
    t = SequenceTracker("/rig/signals")
    got = [t.add(s) for s in (0, 1, 2, 5, 6, 9, 10, 0, 1, 3)]
    assert got == [None, None, None, (3, 4), None, (7, 8), None, None, None, (2, 2)]
    assert t.loss.gaps == [(3, 4), (7, 8), (2, 2)]
    assert (t.loss.lost, t.loss.received, t.loss.restarts) == (5, 10, 1)
    assert t.loss.describe() == "/rig/signals: 5 of 15 lost in 3 gaps (sequence 3-4, 7-8, 2)"


def test_a_first_block_after_zero_is_not_a_gap():
    """A recorder that starts late sees a stream already running: no gap before its first."""
    t = SequenceTracker("/rig/encoders")
    assert t.add(40) is None and t.add(41) is None
    assert t.loss.lost == 0


def test_the_record_round_trips_and_ignores_what_does_not_parse():
    losses = [TopicLoss("/a", 10, [(3, 4)], 1), TopicLoss("/b", 7)]
    record = lost_record(losses)
    assert all(isinstance(v, str) for v in record.values())
    back = read_lost({**record, "/c": "not json", "/d": '{"gaps": [[1]]}'})
    assert [(x.topic, x.received, x.gaps, x.restarts, x.lost) for x in back] == [
        ("/a", 10, [(3, 4)], 1, 2),
        ("/b", 7, [], 0, 0),
    ]


@pytest.mark.parametrize("frame_id", ["", "h", "housing", "a_frame_of_nine"])
@pytest.mark.parametrize("sequence", [0, 1, 2**32 + 5, 2**63 - 1])
def test_the_sequence_is_read_from_the_bytes_whatever_the_frame_id(frame_id, sequence):
    block = SignalBlockData(
        stamp_ns=123,
        sequence=sequence,
        sample_rate_hz=100.0,
        channel_names=["a"],
        units=["m/s^2"],
        quantities=["acceleration"],
        data=np.zeros((1, 4), np.float32),
        frame_id=frame_id,
    )
    assert header_sequence(block.to_cdr()) == sequence
    enc = EncoderBlockData(123, sequence, 80e6, 0, 0, 10, [])
    assert header_sequence(enc.to_cdr()) == sequence


def test_bytes_too_short_for_a_sequence_are_an_error():
    for raw in (b"", b"\x00\x01\x00\x00" + b"\x00" * 8, b"\x00\x01\x00\x00" + b"\x00" * 12):
        with pytest.raises(MessageError):
            header_sequence(raw)
