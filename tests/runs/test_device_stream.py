"""A DAQ device's samples into signal blocks (runs.device_stream): channels aligned by their
sample indices whatever order their packets come in, blocks handed on whole and in
sequence, and a hole (a disconnect, a dropped packet) counted and named by its time range."""

import numpy as np
import pytest

from planetary_ros.runs.device_stream import HOLD_BLOCKS, DeviceStream

RATE = 1000.0
ZERO_NS = 1_700_000_000 * 1_000_000_000
BLOCK = 100


def _stream() -> DeviceStream:
    s = DeviceStream(
        "daq.nd://rig",
        RATE,
        1e9 / RATE,
        ["sun1_acc_x", "input_torque"],
        ["m/s^2", "N*m"],
        ["acceleration", "torque"],
        BLOCK,
    )
    s.zero_ns = ZERO_NS
    return s


def _truth(n: int) -> np.ndarray:
    t = np.arange(n) / RATE
    return np.stack([np.sin(2 * np.pi * 37 * t), 3 + t])


def _feed(s: DeviceStream, packets) -> list:
    out = []
    for ch, a, b in packets:
        out += s.add(ch, a, _truth(b)[ch, a:b])
    return out


def test_channels_are_aligned_by_index_whatever_their_packets():
    s = _stream()
    # Channel 1 starts 30 samples later and comes in other packet sizes: the stream starts
    # where both have samples, each block whole.
    packets = [(0, a, a + 64) for a in range(0, 1024, 64)]
    packets += [(1, a, min(a + 45, 1030)) for a in range(30, 1030, 45)]
    packets.sort(key=lambda p: p[2])
    blocks = _feed(s, packets)
    assert [b.sequence for b in blocks] == list(range(len(blocks)))
    assert len(blocks) == (1024 - 30) // BLOCK
    assert s.origin_ns == ZERO_NS + 30_000_000
    got = np.concatenate([b.data for b in blocks], axis=1)
    want = _truth(1030)[:, 30 : 30 + got.shape[1]]
    np.testing.assert_allclose(got, want, rtol=1e-6)
    assert blocks[3].stamp_ns == ZERO_NS + (30 + 3 * BLOCK) * 1_000_000
    assert s.losses.lost_samples == 0 and s.losses.describe(RATE).endswith("complete")


def test_a_disconnect_is_a_hole_of_whole_blocks_named_by_its_time():
    s = _stream()
    # Both channels stop at sample 250 and resume at 1730 (the device came back).
    packets = [(ch, a, a + 50) for a in range(0, 250, 50) for ch in (0, 1)]
    packets += [(ch, a, a + 50) for a in range(1730, 3000, 50) for ch in (0, 1)]
    blocks = _feed(s, packets)
    seqs = [b.sequence for b in blocks]
    assert seqs[:2] == [0, 1]
    # Block 2 (200-299) is half there, 3-16 are not, 17 (1700-1799) is part there.
    assert 2 not in seqs and 17 not in seqs and seqs[2] == 18
    assert seqs == sorted(seqs) and seqs[-1] == 3000 // BLOCK - 1
    assert s.losses.lost_samples == 1730 - 250
    assert s.losses.gaps_ns == [(ZERO_NS + 250_000_000, ZERO_NS + 1_729_000_000)]
    assert "1480 samples (1.480 s) lost in 1 gap" in s.losses.describe(RATE)
    np.testing.assert_allclose(blocks[2].data, _truth(1900)[:, 1800:1900], rtol=1e-6)


def test_a_channel_s_lost_packet_is_given_up_once_the_others_are_past_it():
    s = _stream()
    packets = [(ch, a, a + 50) for a in range(0, 2000, 50) for ch in (0, 1)]
    packets.remove((1, 550, 600))  # channel 1's packet of samples 550-599 never came
    blocks = []
    for p in packets:
        blocks += _feed(s, [p])
        if p[2] <= (5 + 1 + HOLD_BLOCKS) * BLOCK:
            # Until the stream is HOLD_BLOCKS past the hole, block 5 may still fill.
            assert all(b.sequence < 5 for b in blocks)
    seqs = [b.sequence for b in blocks]
    assert 5 not in seqs and seqs == [k for k in range(20) if k != 5]
    assert s.losses.gaps_ns == [(ZERO_NS + 550_000_000, ZERO_NS + 599_000_000)]
    assert s.losses.lost_samples == 50


def test_repeats_and_late_samples_are_counted_not_placed_twice():
    s = _stream()
    packets = [(ch, a, a + 50) for a in range(0, 1500, 50) for ch in (0, 1)]
    packets.insert(7, (0, 100, 150))  # a repeat, in time for its block
    blocks = _feed(s, packets)
    blocks += _feed(s, [(1, 0, 50)])  # block 0 long handed on
    assert [b.sequence for b in blocks] == list(range(15))
    assert s.losses.duplicate == 50 and s.losses.late == 50
    assert "50 late, 50 duplicate" in s.losses.describe(RATE)


def test_the_end_hands_on_what_is_whole_and_drops_the_block_still_filling():
    s = _stream()
    packets = [(ch, a, a + 50) for a in range(0, 450, 50) for ch in (0, 1)]
    packets.remove((0, 100, 150))
    blocks = _feed(s, packets)
    assert [b.sequence for b in blocks] == [0]  # 1 has a hole, 2-3 wait behind it
    blocks += s.finish()
    # Block 1 given up (its hole named), 2 and 3 handed on; 4 (400-449) was still filling
    # when the run stopped: not a loss.
    assert [b.sequence for b in blocks] == [0, 2, 3]
    assert s.losses.lost_samples == 50


def test_no_block_before_every_channel_has_sent():
    s = _stream()
    assert _feed(s, [(0, a, a + 50) for a in range(0, 2000, 50)]) == []
    assert s.origin_ns is None


@pytest.mark.parametrize("chunk", [1, 7, 100, 333])
def test_any_packet_size_gives_the_same_blocks(chunk):
    s = _stream()
    packets = [(ch, a, min(a + chunk, 1000)) for a in range(0, 1000, chunk) for ch in (0, 1)]
    blocks = _feed(s, packets)
    assert [b.sequence for b in blocks] == list(range(10))
    np.testing.assert_allclose(
        np.concatenate([b.data for b in blocks], axis=1), _truth(1000), rtol=1e-6
    )


def test_samples_from_before_the_stream_s_start_after_it_began_are_late():
    s = _stream()
    blocks = _feed(s, [(ch, a, a + 50) for a in range(1000, 1500, 50) for ch in (0, 1)])
    assert [b.sequence for b in blocks] == [0, 1, 2, 3, 4]
    # A device whose clock went back (restarted): counted, never placed.
    assert _feed(s, [(0, 0, 50)]) == []
    assert s.losses.late == 50 and s.losses.lost_samples == 0


def test_a_long_read_is_placed_whole_before_any_block_is_given_up():
    """A read after a stall holds more than the hold's 8 blocks of every channel: each
    channel's piece is placed before any block is judged, so none is taken for late."""
    s = _stream()
    blocks = s.add_read([(ch, 0, _truth(100)[ch]) for ch in (0, 1)])
    blocks += s.add_read([(ch, 100, _truth(1100)[ch, 100:]) for ch in (0, 1)])
    assert [b.sequence for b in blocks] == list(range(11))
    assert s.losses.lost_samples == s.losses.late == 0


def test_the_channels_not_heard_from_are_named():
    s = _stream()
    s.add_read([(0, 0, _truth(100)[0])])
    assert s.waiting_for == ["input_torque"]
    s.add_read([(1, 0, _truth(100)[1])])
    assert s.waiting_for == []
