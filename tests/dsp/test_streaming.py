"""The streaming analyser: any block size gives the offline answer; gaps restart it."""

from functools import cache

import numpy as np
import pytest

from planetary_ros.dsp.analysis import RigLines, StageLines, analyse_window, compare
from planetary_ros.dsp.causes import Cause
from planetary_ros.dsp.settings import AnalysisSettings
from planetary_ros.dsp.streaming import EdgeBuffer, StreamingAnalyser, window_edges
from planetary_ros.gears.config import load_config
from planetary_ros.gears.phasing import predicted
from planetary_ros.gears.simulator import Simulator
from planetary_ros.msgs.riginfo import LAW_HARMONICS
from planetary_ros.msgs.sim_blocks import encoder_block, signal_block

T0 = 1_760_000_000_000_000_000


@cache
def run(name="model3", seconds=2.6):
    sim = Simulator(load_config(name))
    blocks = [sim.next_block(2560) for _ in range(round(seconds / 0.1))]
    sig = [signal_block(b, i, T0) for i, b in enumerate(blocks)]
    enc = [encoder_block(b, i, T0, sim) for i, b in enumerate(blocks)]
    kin = sim.model.kin
    rig = RigLines(tuple(StageLines(s.mesh_hz, s.carrier_hz) for s in kin.stages), kin.input_hz)
    pred = predicted(sim.cfg, LAW_HARMONICS)
    return sig, enc, rig, pred


def offline(sig, enc, rig, pred, start_ns, end_ns):
    data = np.concatenate([s.data for s in sig], axis=1).astype(np.float64)
    i0 = round((start_ns - sig[0].stamp_ns) * 25600 / 1e9)
    n = round((end_ns - start_ns) * 25600 / 1e9)
    signals = {c: data[k, i0 : i0 + n] for k, c in enumerate(sig[0].channel_names)}
    encoders = {}
    for j, shaft in enumerate(("input", "output")):
        buf = EdgeBuffer(enc[0].counter_clock_hz, enc[0].counter_epoch_ns, 4096)
        for e in enc:
            edges = e.shafts[j]
            assert buf.extend(
                e.counter_clock_hz,
                e.counter_epoch_ns,
                4096,
                edges.first_edge_index,
                edges.edge_ticks,
                e.window_end_ticks,
            )
        encoders[shaft] = window_edges(buf, start_ns, end_ns, 25600.0)
    start_s = (start_ns - enc[0].counter_epoch_ns) / 1e9
    result = analyse_window(signals, 25600.0, encoders, rig, signal_start_s=start_s)
    return compare(result, pred)


def stream(sig, enc, rig, pred, sizes, drop=None, lead_s=0.0, drop_encoder=None, channels=None):
    analyser = StreamingAnalyser(rig, pred, channels=channels)
    data = np.concatenate([s.data for s in sig], axis=1).astype(np.float64)
    names = sig[0].channel_names
    reports = []
    pos, seq, k, next_enc = 0, 0, 0, 0
    while pos < data.shape[1]:
        n = sizes[k % len(sizes)]
        k += 1
        stamp = T0 + round(pos * 1e9 / 25600)
        # Encoder blocks arrive once their window has passed (as from the live node).
        while next_enc < len(enc) and enc[next_enc].stamp_ns <= stamp + lead_s * 1e9:
            e = enc[next_enc]
            if next_enc == drop_encoder:
                next_enc += 1
                continue
            reports += analyser.add_encoders(
                e.counter_clock_hz,
                e.counter_epoch_ns,
                e.window_end_ticks,
                e.shafts,
            )
            next_enc += 1
        if drop is None or seq != drop:
            reports += analyser.add_signals(seq, stamp, 25600.0, names, data[:, pos : pos + n])
        pos += n
        seq += 1
    for e in enc[next_enc:]:
        reports += analyser.add_encoders(
            e.counter_clock_hz,
            e.counter_epoch_ns,
            e.window_end_ticks,
            e.shafts,
        )
    return analyser, reports


def _same(a, b):
    def classes(r):
        return [
            (e.stage, e.harmonic, e.member, e.translational.measured, e.rotational.measured)
            for e in r.entries
        ]

    assert classes(a) == classes(b)
    for x, y in zip(a.entries, b.entries, strict=True):
        for (_, jx), (_, jy) in zip(x.judgements(), y.judgements(), strict=True):
            assert jx.line.amplitude == pytest.approx(jy.line.amplitude, rel=1e-9)


@pytest.mark.parametrize("sizes", [[25, 26], [5120]], ids=["1ms", "200ms"])
def test_streaming_matches_offline_whatever_the_block_size(sizes):
    sig, enc, rig, pred = run()
    _, reports = stream(sig, enc, rig, pred, sizes)
    assert len(reports) >= 2
    first = reports[0]
    assert first.window_start_ns == T0
    assert first.window_end_ns == T0 + 2_000_000_000
    _same(first.result, offline(sig, enc, rig, pred, first.window_start_ns, first.window_end_ns))
    assert Cause.ERROR not in first.result.causes
    second = reports[1]
    assert second.window_start_ns - first.window_start_ns == 250_000_000  # the 0.25 s hop
    _same(second.result, offline(sig, enc, rig, pred, second.window_start_ns, second.window_end_ns))


def test_a_gap_is_counted_and_the_analysis_restarts_after_a_full_window():
    sig, enc, rig, pred = run()
    analyser, reports = stream(sig, enc, rig, pred, [2560], drop=3)
    assert analyser.gaps == 1
    # Restarted at block 4 (0.4 s): the first full window after it ends at 2.4 s.
    assert reports and reports[0].window_start_ns == T0 + 400_000_000
    assert reports[0].gaps == 1
    _same(
        reports[0].result,
        offline(sig, enc, rig, pred, reports[0].window_start_ns, reports[0].window_end_ns),
    )


def test_a_block_without_a_judged_channel_is_refused_and_the_stream_goes_on():
    """A block that lacks a judged member's accelerometer could never be judged: it is
    refused whole, naming the channel, before any of it is taken, so the stream carries on
    from the next good block as if the bad one had not come (no gap, the same reports)."""
    from planetary_ros.dsp.errors import SignalError

    sig, enc, rig, pred = run()
    _, clean = stream(sig, enc, rig, pred, [2560])
    analyser = StreamingAnalyser(rig, pred)
    names = list(sig[0].channel_names)
    keep = [i for i, n in enumerate(names) if n != "sun2_acc_x"]
    reports = []
    for k, (s, e) in enumerate(zip(sig, enc, strict=True)):
        data = s.data.astype(np.float64)
        if k == 4:  # the same block without one channel, then the block itself
            with pytest.raises(SignalError, match=r"^signal block 4: channel: 'sun2_acc_x': "):
                analyser.add_signals(4, s.stamp_ns, 25600.0, [names[i] for i in keep], data[keep])
        reports += analyser.add_signals(k, s.stamp_ns, 25600.0, names, data)
        reports += analyser.add_encoders(
            e.counter_clock_hz, e.counter_epoch_ns, e.window_end_ticks, e.shafts
        )
    assert analyser.gaps == 0 and analyser.failed_windows == 0
    assert [r.window_start_ns for r in reports] == [r.window_start_ns for r in clean]
    for got, want in zip(reports, clean, strict=True):
        _same(got.result, want.result)
    # Encoders without the input shaft, which every window is tracked against: refused too.
    with pytest.raises(SignalError, match=r"^encoder block: shafts: \['output'\]: none is"):
        e = enc[0]
        analyser.add_encoders(
            e.counter_clock_hz, e.counter_epoch_ns, e.window_end_ticks, e.shafts[1:]
        )


def test_encoders_running_ahead_of_the_signals_change_nothing():
    sig, enc, rig, pred = run()
    _, reports = stream(sig, enc, rig, pred, [2560], lead_s=1.5)
    first = reports[0]
    _same(first.result, offline(sig, enc, rig, pred, first.window_start_ns, first.window_end_ns))


def test_a_lost_encoder_block_restarts_the_edges_without_a_crash():
    sig, enc, rig, pred = run("model3", 3.2)
    analyser, reports = stream(sig, enc, rig, pred, [2560], drop_encoder=5)
    assert analyser.encoder_restarts >= 1
    # Windows needing the lost edges cannot be judged (counted); later ones are, and agree.
    assert analyser.failed_windows >= 1
    assert "cover only" in analyser.last_error
    assert reports and all(r.window_start_ns >= T0 + 600_000_000 for r in reports)
    for r in reports:
        assert Cause.ERROR not in r.result.causes


def test_back_to_back_windows_keep_the_edges_they_need():
    """A hop as long as the window (as ``analyse --all`` runs): every window is judged, none
    fails for edges trimmed too early (the next window's start, not now minus a hop)."""
    sig, enc, rig, pred = run()
    analyser = StreamingAnalyser(rig, pred, AnalysisSettings(window_s=1.0, hop_s=1.0))
    reports = []
    for s, e in zip(sig, enc, strict=True):
        reports += analyser.add_signals(
            s.sequence, s.stamp_ns, s.sample_rate_hz, s.channel_names, s.data
        )
        reports += analyser.add_encoders(
            e.counter_clock_hz,
            e.counter_epoch_ns,
            e.window_end_ticks,
            e.shafts,
        )
    assert analyser.failed_windows == 0, analyser.last_error
    assert len(reports) == 2  # 2.6 s: windows [0, 1) and [1, 2) s
    assert all(Cause.ERROR not in r.result.causes for r in reports)


def test_the_edge_buffer_hands_out_slices_that_stay_valid_and_trims_by_time():
    """Edges live in one contiguous array: a window's edges are a slice, still right after
    later blocks move the store, and trimming keeps the index of the oldest edge right."""
    clock, epoch = 80e6, 0
    buf = EdgeBuffer(clock, epoch, 4096)
    per_block = 5000
    all_ticks = np.cumsum(np.full(40 * per_block, 100, dtype=np.uint64)).astype(np.uint64)
    views = []
    for b in range(40):
        block = all_ticks[b * per_block : (b + 1) * per_block]
        assert buf.extend(clock, epoch, 4096, b * per_block, block, int(block[-1]) + 1)
        views.append((buf.first_index, buf.ticks))
        if b % 7 == 6:  # keep the newest ~2 blocks' time
            buf.trim_before(round((int(block[0]) - 2 * per_block * 100) / clock * 1e9))
    for first, view in views:
        np.testing.assert_array_equal(view, all_ticks[first : first + view.size])
    assert buf.ticks.size < 10 * per_block  # trimmed: bounded
    np.testing.assert_array_equal(buf.ticks, all_ticks[buf.first_index :])
    # A window's edges: the slice between two instants, with its cumulative index.
    enc = window_edges(
        buf,
        round(int(all_ticks[-3000]) / clock * 1e9),
        round(int(all_ticks[-1]) / clock * 1e9),
        25600.0,
    )
    assert enc.ticks[0] >= all_ticks[-3001] and enc.ticks[-1] <= all_ticks[-1]
    np.testing.assert_array_equal(
        enc.ticks, all_ticks[enc.first_edge_index : enc.first_edge_index + enc.ticks.size]
    )
    # A block that does not continue (a lost one) is refused, nothing appended.
    held = buf.ticks.size
    assert not buf.extend(clock, epoch, 4096, 10**9, all_ticks[-10:] + 10**6, 0)
    assert buf.ticks.size == held


def test_holding_only_the_judged_channels_gives_the_same_judgement():
    """A whole-bag analysis holds only the judged channels: same entries, and its
    buffer holds those channels alone."""
    sig, enc, rig, pred = run()
    every_analyser, every = stream(sig, enc, rig, pred, [5120])
    held = ("sun1_acc_x", "sun2_acc_x", "input_torque")
    held_analyser, judged = stream(sig, enc, rig, pred, [5120], channels=held)
    assert len(every) == len(judged) >= 2
    for a, b in zip(every, judged, strict=True):
        _same(a.result, b.result)
    assert set(held_analyser._names) == set(held)
    assert len(every_analyser._names) > len(held)


def test_a_stream_without_encoders_is_read_at_the_rigs_speed_when_each_window_is_full():
    """A rig without encoders (``encoders=False``): each window is analysed the moment it is
    full, as the offline analysis reads a window without edges; one that waits for
    encoders that never come reports nothing."""
    sig, _, rig, pred = run()
    data = np.concatenate([s.data for s in sig], axis=1).astype(np.float64)
    names = sig[0].channel_names
    waiting = StreamingAnalyser(rig, pred)
    free = StreamingAnalyser(rig, pred, encoders=False)
    got, held = [], []
    for seq, pos in enumerate(range(0, data.shape[1], 2560)):
        stamp = T0 + round(pos * 1e9 / 25600)
        block = data[:, pos : pos + 2560]
        got += free.add_signals(seq, stamp, 25600.0, names, block)
        held += waiting.add_signals(seq, stamp, 25600.0, names, block)
    assert held == [] and len(got) == 3  # windows ending at 2.0, 2.25, 2.5 s
    n = 2 * 25600
    window = {c: data[k, :n] for k, c in enumerate(names)}
    _same(got[0].result, compare(analyse_window(window, 25600.0, {}, rig), pred))
    assert {e.rotational.measured for e in got[0].result.entries} == {"R?"}
