"""Live foreign topics into signal blocks (runs.topic_stream): messages placed by their
stamps whatever order they arrive in, blocks handed on whole and in sequence, and every
lost, late, repeated or reordered message counted and named."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from planetary_ros.runs.errors import RunError
from planetary_ros.runs.foreign_topics import FieldChannel, TopicMap
from planetary_ros.runs.topic_stream import TopicStream, check_fields

RATE = 1000.0
START_NS = 1_700_000_000 * 1_000_000_000
BLOCK = 100  # samples a signal block
CHUNK = 50  # samples a Float32MultiArray message
TOPICS = (
    TopicMap(
        "/imu",
        (FieldChannel("sun1_acc_x", "m/s^2", "acceleration", 1.0, "linear_acceleration.x"),),
        sample_rate_hz=RATE,
    ),
    TopicMap(
        "/daq/block",
        (
            FieldChannel("sun2_acc_x", "m/s^2", "acceleration", 9.80665, row=0),
            FieldChannel("input_torque", "N*m", "torque", 1.0, row=2),
        ),
        sample_rate_hz=RATE,
        rows_total=3,
    ),
)


def _truth(n: int) -> np.ndarray:
    t = np.arange(n) / RATE
    return np.stack(
        [np.sin(2 * math.pi * 37 * t), np.cos(2 * math.pi * 11 * t), 5 + 0.1 * t, 0.5 * t]
    )  # imu x, block rows 0, 1, 2


def _stamp(sample: int) -> SimpleNamespace:
    ns = START_NS + round(sample * 1e9 / RATE)
    return SimpleNamespace(stamp=SimpleNamespace(sec=ns // 10**9, nanosec=ns % 10**9))


def _messages(n: int) -> list[tuple[int, int, object]]:
    """(sample, topic, message): an Imu-like message a sample, a MultiArray-like block of
    three rows (layout.dim 3 x 50) every 50 samples, in stamp order."""
    x = _truth(n)
    out = []
    for k in range(n):
        imu = SimpleNamespace(header=_stamp(k), linear_acceleration=SimpleNamespace(x=x[0, k]))
        out.append((k, 0, imu))
        if k % CHUNK == 0:
            dims = [SimpleNamespace(size=3), SimpleNamespace(size=CHUNK)]
            block = SimpleNamespace(
                header=_stamp(k),
                layout=SimpleNamespace(dim=dims),
                data=(x[1:4, k : k + CHUNK] / [[9.80665], [1.0], [1.0]]).astype(np.float32),
            )
            out.append((k, 1, block))
    return out


def _run(stream: TopicStream, messages) -> list:
    blocks = []
    for _, topic, msg in messages:
        blocks += stream.add(topic, msg, receive_ns=0)
    return blocks + stream.finish()


def _header_less(n: int, sent_ms) -> list[tuple[int, int, object]]:
    """(time sent [ns], topic, message) of :func:`_messages`: the Imu's at its sample, the
    block topic's without a header, sent ``sent_ms(k)`` ms after the start (None: never)."""
    out = []
    for k, topic, msg in _messages(n):
        sent: float | None = k
        if topic == 1:
            del msg.header
            sent = sent_ms(k)
        if sent is not None:
            out.append((START_NS + round(sent * 1e6), topic, msg))
    return out


def _run_sent(stream: TopicStream, messages, first: list | None = None) -> list:
    """Feed (time sent, topic, message) in order, then finish; the blocks handed on."""
    blocks = list(first or [])
    for sent, topic, msg in messages:
        blocks += stream.add(topic, msg, sent)
    return blocks + stream.finish()


def test_messages_in_any_order_make_whole_blocks_in_sequence():
    n = 1000
    messages = _messages(n)
    # Arrival reordered within 150 ms windows (a network's jitter), never further.
    rng = np.random.default_rng(1)
    order = np.argsort([s + rng.uniform(0, 150) for s, _, _ in messages], kind="stable")
    stream = TopicStream(TOPICS, "map.yaml", BLOCK)
    blocks = _run(stream, [messages[i] for i in order])
    # The stream starts where every topic has sent its first message that arrived first
    # (a block message that came late starts it at the next one, 50 samples on).
    start = round((blocks[0].stamp_ns - START_NS) / 1e6)
    assert start in (0, CHUNK)
    assert [b.sequence for b in blocks] == list(range((n - start) // BLOCK))
    data = np.concatenate([b.data for b in blocks], axis=1)
    want = _truth(n)[[0, 1, 3], start : start + data.shape[1]]
    assert np.max(np.abs(data - want)) < 1e-5  # float32 blocks
    assert blocks[0].channel_names == ["sun1_acc_x", "sun2_acc_x", "input_torque"]
    assert blocks[3].stamp_ns == blocks[0].stamp_ns + 3 * BLOCK * 1_000_000
    assert sum(loss.out_of_order for loss in stream.losses) > 0
    assert all(loss.lost_samples == loss.late == loss.duplicate == 0 for loss in stream.losses)


def test_a_lost_message_skips_its_block_and_is_named():
    n = 2000
    messages = [m for m in _messages(n) if not (m[1] == 1 and m[0] == 1250)]
    stream = TopicStream(TOPICS, "map.yaml", BLOCK)
    blocks = _run(stream, messages)
    seq = [b.sequence for b in blocks]
    assert 12 not in seq and seq == [k for k in range(n // BLOCK) if k != 12]
    imu, daq = stream.losses
    assert imu.lost_samples == 0
    assert (daq.lost_samples, daq.lost_messages) == (CHUNK, 1)
    assert daq.gaps_ns == [(START_NS + 1_250_000_000, START_NS + 1_299_000_000)]
    assert daq.describe() == "/daq/block: 1 message(s) (50 samples) lost"
    # The blocks either side are whole and where they belong.
    data = {b.sequence: b.data for b in blocks}
    assert np.max(np.abs(data[13][1] - _truth(n)[1, 1300:1400])) < 1e-5


def test_late_and_repeated_messages_are_counted_not_taken():
    n = 2000
    messages = _messages(n)
    held = next(m for m in messages if m[1] == 1 and m[0] == 300)
    messages = [m for m in messages if m is not held]
    messages.append(held)  # arrives after its block was given up
    messages.insert(40, messages[10])  # an Imu message twice
    stream = TopicStream(TOPICS, "map.yaml", BLOCK)
    blocks = _run(stream, messages)
    imu, daq = stream.losses
    assert imu.duplicate == 1 and imu.lost_samples == 0
    assert daq.late == 1 and daq.lost_messages == 1
    assert 3 not in {b.sequence for b in blocks}
    assert "1 late" in daq.describe()


def test_a_topic_that_stops_loses_every_block_after_it_named_as_one_gap():
    n = 2000
    messages = [m for m in _messages(n) if not (m[1] == 0 and 1000 <= m[0] < 1500)]
    stream = TopicStream(TOPICS, "map.yaml", BLOCK)
    blocks = _run(stream, messages)
    imu, _ = stream.losses
    assert imu.lost_samples == 500 and imu.lost_messages == 500
    assert imu.gaps_ns == [(START_NS + 1_000_000_000, START_NS + 1_499_000_000)]
    assert [b.sequence for b in blocks if 10 <= b.sequence < 15] == []


@pytest.mark.parametrize(
    ("topics", "needle"),
    [
        ((TopicMap("/imu", TOPICS[0].channels),), "topics[0].sample_rate_hz: missing"),
        (
            (TOPICS[0], TopicMap("/b", TOPICS[1].channels, sample_rate_hz=500.0, rows_total=3)),
            "different rates (1000, 500 Hz)",
        ),
    ],
)
def test_a_live_topic_needs_its_rate_and_one_clock(topics, needle):
    with pytest.raises(RunError) as err:
        TopicStream(topics, "map.yaml", BLOCK)
    assert needle in str(err.value) and "map.yaml" in str(err.value)


def test_blocks_without_a_header_run_on_and_a_lost_one_shows_in_their_arrival():
    """std_msgs MultiArrays carry no stamp: each block is placed after the previous one
    (arrival jitter of a third of a block changes nothing), and one that never came shows
    as a block-long hole when the next arrives a block late."""
    n = 2000
    rng = np.random.default_rng(2)

    def sent_ms(k: int) -> float | None:
        # Sent once its last sample is in, give or take a third of a block; 1250 lost.
        sent = k + CHUNK + rng.uniform(-1, 1) * CHUNK / 3
        return None if k == 1250 else sent

    stream = TopicStream(TOPICS, "map.yaml", BLOCK)
    blocks = _run_sent(stream, _header_less(n, sent_ms))
    _, daq = stream.losses
    assert (daq.lost_messages, daq.lost_samples) == (1, CHUNK)
    assert 12 not in {b.sequence for b in blocks}
    # Contiguous after the hole: the blocks from 13 on are the truth shifted by one
    # constant, the first block's arrival jitter (at most a third of a block).
    after = np.concatenate([b.data[1] for b in blocks if 13 <= b.sequence < 19])
    start = round((blocks[0].stamp_ns - START_NS) / 1e6) + 13 * BLOCK
    shifts = [
        d
        for d in range(-CHUNK // 3 - 1, CHUNK // 3 + 2)
        if np.max(np.abs(after - _truth(n)[1, start + d : start + d + after.size])) < 1e-5
    ]
    assert len(shifts) == 1


def test_a_topic_that_lags_behind_the_others_loses_nothing():
    """The executor may take a busy per-sample topic's queue long after the block topic's:
    its messages come a second late, in a burst, and are placed where they belong."""
    n = 2000
    messages = _messages(n)
    blocks_first = sorted(messages, key=lambda m: (m[0] + (1000 if m[1] == 0 else 0), m[1]))
    stream = TopicStream(TOPICS, "map.yaml", BLOCK)
    blocks = _run(stream, blocks_first)
    assert [b.sequence for b in blocks] == list(range(n // BLOCK))
    assert all(loss.lost_samples == 0 for loss in stream.losses)


def test_a_stalled_topic_is_given_up_while_the_others_go_on():
    n = 2000
    messages = [m for m in _messages(n) if not (m[1] == 0 and m[0] >= 1000)]
    stream = TopicStream(TOPICS, "map.yaml", BLOCK)
    blocks = []
    for _, topic, msg in messages:
        blocks += stream.add(topic, msg, receive_ns=0)
    assert max(b.sequence for b in blocks) == 9  # waiting for the Imu, nothing given up
    assert stream.losses[0].lost_samples == 0
    blocks += stream.stall(0)  # its publisher went silent
    imu, _ = stream.losses
    assert imu.lost_samples > 0 and imu.gaps_ns[0][0] == START_NS + 1_000_000_000


def test_a_header_less_block_held_up_on_the_way_is_a_delay_not_a_loss():
    """One block sent 0.7 of a block late, the next on time: nothing lost, nothing moved
    (a block that never came makes its successors late too: the test of a lost one above)."""
    n = 2000
    messages = _header_less(n, lambda k: k + CHUNK + (0.7 * CHUNK if k == 600 else 0))
    stream = TopicStream(TOPICS, "map.yaml", BLOCK)
    blocks = _run_sent(stream, messages)
    assert all(loss.lost_samples == 0 for loss in stream.losses)
    start = round((blocks[0].stamp_ns - START_NS) / 1e6)
    data = np.concatenate([b.data for b in blocks], axis=1)
    assert np.max(np.abs(data[1] - _truth(n)[1, start : start + data.shape[1]])) < 1e-5


def test_stamps_on_another_clock_are_put_on_the_header_less_topics_one():
    """A bag played again: the Imu's header stamps are a day old, the header-less blocks
    are timed by their sending now. The stamped topic goes onto the sending clock by the
    least gap of its first 0.5 s, and the two meet as if recorded live."""
    n = 2000
    day = 86_400 * 1_000_000_000
    messages = _header_less(n, lambda k: k + CHUNK)
    for _, topic, msg in messages:
        if topic == 0:
            ns = START_NS - day + (msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec)
            ns -= START_NS
            msg.header.stamp = SimpleNamespace(sec=ns // 10**9, nanosec=ns % 10**9)
    stream = TopicStream(TOPICS, "map.yaml", BLOCK)
    blocks = _run_sent(stream, messages)
    # A day, less a sample: a message is taken to be sent once its sample is in.
    assert stream.rebased_ns == {0: day - 1_000_000}
    assert [b.sequence for b in blocks] == list(range(len(blocks))) and len(blocks) >= 18
    assert all(loss.lost_samples == loss.bad_stamps == 0 for loss in stream.losses)
    start = round((blocks[0].stamp_ns - START_NS) / 1e6)
    data = np.concatenate([b.data for b in blocks], axis=1)
    want = _truth(n)[[0, 1, 3], start : start + data.shape[1]]
    # This Imu was sent at its sample's instant, not after it: by its first message it
    # lands a sample early against the blocks (its first sample's latency, as live).
    assert np.max(np.abs(data[1:] - want[1:])) < 1e-5
    assert np.max(np.abs(data[0, :-1] - want[0, 1:])) < 1e-5


def test_a_stamped_topic_of_another_clock_that_falls_silent_does_not_hold_the_start():
    """Its hold is watched by every topic's messages: one message of it, then only
    header-less blocks, and the stream still starts (the stamped topic then stalls)."""
    day = 86_400 * 1_000_000_000
    every = _header_less(2000, lambda k: k + CHUNK)
    first_imu = next(msg for _, topic, msg in every if topic == 0)
    messages = [m for m in every if m[1] == 1 or m[2] is first_imu]
    first_imu.header.stamp = SimpleNamespace(sec=(START_NS - day) // 10**9, nanosec=0)
    stream = TopicStream(TOPICS, "map.yaml", BLOCK)
    for sent, topic, msg in messages:
        stream.add(topic, msg, sent)
    assert stream.origin_ns is not None and 0 in stream.rebased_ns


def test_a_driver_falling_behind_bit_by_bit_loses_nothing():
    """Each block sent a tenth of a block later than the one before (a driver whose own
    work between blocks outlasts the block, on a loaded host): 3 blocks behind by the end,
    with no step of two blocks anywhere, so nothing is lost and nothing moved."""
    n = 2000
    messages = _header_less(n, lambda k: k + CHUNK + 0.1 * k)
    stream = TopicStream(TOPICS, "map.yaml", BLOCK)
    blocks = _run_sent(stream, messages)
    assert all(loss.lost_samples == 0 for loss in stream.losses)
    assert [b.sequence for b in blocks] == list(range(len(blocks))) and len(blocks) >= 18
    start = round((blocks[0].stamp_ns - START_NS) / 1e6)
    data = np.concatenate([b.data for b in blocks], axis=1)
    assert np.max(np.abs(data[1] - _truth(n)[1, start : start + data.shape[1]])) < 1e-5


def test_header_less_blocks_stay_on_their_samples_over_a_long_run():
    """Placed in sample counts, not in float nanoseconds since 1970 (256 ns apart): 20 s of
    26 channels at 51.2 kHz in 50 ms blocks come out whole, none overlapping the last."""
    rate, n, rows = 51200.0, 2560, 26
    topic = TopicMap(
        "/daq/block",
        tuple(FieldChannel(f"c{r}", "m/s^2", "acceleration", row=r) for r in range(rows)),
        sample_rate_hz=rate,
    )
    stream = TopicStream((topic,), "map.yaml", 5120)
    dims = [SimpleNamespace(size=rows), SimpleNamespace(size=n)]
    blocks = []
    for k in range(400):
        data = np.full((rows, n), float(k), dtype=np.float32)
        msg = SimpleNamespace(layout=SimpleNamespace(dim=dims), data=data)
        sent = START_NS + round((k + 1) * n * 1e9 / rate)
        blocks += stream.add(0, msg, sent)
    blocks += stream.finish()
    assert [b.sequence for b in blocks] == list(range(200))
    (loss,) = stream.losses
    assert loss.duplicate == loss.late == loss.lost_samples == 0
    assert np.array_equal(blocks[-1].data[0], np.repeat([398.0, 399.0], n))


def test_a_field_the_topic_s_type_lacks_is_refused_before_any_message():
    from sensor_msgs.msg import Imu
    from std_msgs.msg import Float32MultiArray

    bad = TopicMap(
        "/imu",
        (FieldChannel("sun1_acc_x", "m/s^2", "acceleration", 1.0, "linear_acceleration.w"),),
        sample_rate_hz=RATE,
    )
    with pytest.raises(RunError) as err:
        check_fields("map.yaml", 0, bad, Imu, "sensor_msgs/msg/Imu")
    assert str(err.value) == (
        "map.yaml: topics[0].fields[0].field: 'linear_acceleration.w': not a numeric field "
        "of sensor_msgs/msg/Imu"
    )
    check_fields("map.yaml", 0, TOPICS[0], Imu, "sensor_msgs/msg/Imu")
    check_fields("map.yaml", 1, TOPICS[1], Float32MultiArray, "std_msgs/msg/Float32MultiArray")
    with pytest.raises(RunError, match=r"topics\[1\]\.array_field: 'data': not a numeric"):
        check_fields("map.yaml", 1, TOPICS[1], Imu, "sensor_msgs/msg/Imu")


def test_stamps_off_the_grid_with_jitter_still_run_on():
    """A host-stamped IMU: stamps 0.3 of a sample off the DAQ's grid, +-0.35 of a sample of
    jitter about that. Each message continues its topic's last one (within 0.75 of a sample
    of where the stamps' running offset puts it), so no block gets a hole or a sample
    twice, where rounding each stamp would."""
    rng = np.random.default_rng(4)
    messages = []
    for k, topic, msg in _messages(1500):
        if topic == 0:
            ns = START_NS + round((k + 0.3 + rng.uniform(-0.35, 0.35)) * 1e6)
            msg.header.stamp = SimpleNamespace(sec=ns // 10**9, nanosec=ns % 10**9)
        messages.append((k, topic, msg))
    stream = TopicStream(TOPICS, "map.yaml", BLOCK)
    blocks = _run(stream, messages)
    assert len(blocks) >= 14
    imu, _ = stream.losses
    assert imu.duplicate == imu.lost_samples == 0


def test_a_stamp_far_ahead_is_counted_and_does_not_poison_the_stream():
    messages = _messages(1500)
    k, topic, msg = messages[400]
    assert topic == 0
    ns = START_NS + 10**12  # 1000 s ahead: a broken stamp
    msg.header.stamp = SimpleNamespace(sec=ns // 10**9, nanosec=ns % 10**9)
    stream = TopicStream(TOPICS, "map.yaml", BLOCK)
    blocks = _run(stream, messages)
    imu, _ = stream.losses
    assert imu.bad_stamps == 1
    assert [b.sequence for b in blocks] == [b for b in range(15) if b != k // BLOCK]
    assert imu.lost_samples == 1  # the sample whose stamp broke


def test_an_empty_block_and_a_burst_after_a_stall_lose_nothing():
    """A driver held up for three blocks sends them back to back: a delay, not a loss. An
    empty MultiArray is nothing to place."""
    n = 2000
    # Blocks 600-749 held up, then sent 1 ns apart when 750's is due.
    messages = _header_less(
        n, lambda k: (750 + CHUNK + (k - 600) * 1e-6) if 600 <= k < 750 else k + CHUNK
    )
    empty = SimpleNamespace(layout=SimpleNamespace(dim=[]), data=np.zeros(0, np.float32))
    stream = TopicStream(TOPICS, "map.yaml", BLOCK)
    blocks = _run_sent(stream, messages, first=stream.add(1, empty, START_NS))
    assert all(loss.lost_samples == 0 for loss in stream.losses)
    assert len(blocks) == n // BLOCK


def test_a_layout_that_contradicts_rows_total_is_refused():
    dims = [SimpleNamespace(size=CHUNK), SimpleNamespace(size=3)]  # samples x channels
    msg = SimpleNamespace(
        header=_stamp(0), layout=SimpleNamespace(dim=dims), data=np.zeros(3 * CHUNK)
    )
    with pytest.raises(RunError, match=r"rows_total 3, but its layout\.dim says 50 x 3"):
        TopicStream(TOPICS, "map.yaml", BLOCK).add(1, msg, 0)
