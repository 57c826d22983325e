"""An openDAQ device opened by the map's device section (runs.daq_device), on the SDK's
reference device in this process: its channels found by any of their names, samples
placed by the domain's ticks and scaled to the map's unit, and a device that does not answer
or lacks a channel refused in one line naming it."""

import time

import numpy as np
import pytest

from planetary_ros.runs.daq_device import DaqDevice
from planetary_ros.runs.errors import RunError
from planetary_ros.runs.import_map import ChannelMap

ACC = ChannelMap("RefCh0", "sun1_acc_x", "m/s^2", "acceleration", 2.0)


def test_the_reference_device_s_channels_read_on_its_clock():
    raw = DaqDevice("daqref://device0", (ChannelMap("AI0", "raw", "V", "other"),), "m.yaml")
    dev = DaqDevice(
        "daqref://device0",
        (ACC, ChannelMap("RefDev0/IO/AI/RefCh1", "input_torque", "N*m", "torque")),
        "m.yaml",
    )
    try:
        # The reference device's default clock: 1 us ticks, 1000 a sample.
        assert dev.rate_hz == pytest.approx(1000.0)
        assert dev.domain.tick_ns == pytest.approx(1e6)
        assert dev.connected
        got: dict[int, list] = {0: [], 1: []}
        raw_values: list = []
        deadline = time.monotonic() + 10
        while min(sum(len(v) for _, v in got[c]) for c in got) < 400:
            assert time.monotonic() < deadline, got
            for ch, first, values in dev.read():
                got[ch].append((first, values))
            raw_values += [v for _, _, v in raw.read()]
            time.sleep(0.02)
        for chunks in got.values():
            firsts = [f for f, _ in chunks]
            ends = [f + len(v) for f, v in chunks]
            assert firsts[1:] == ends[:-1]  # consecutive, no hole on a healthy device
        # Indices count from the first sample read; its time is on the domain's clock,
        # which for the reference device counts from 1970.
        assert min(chunks[0][0] for chunks in got.values()) == 0
        assert dev.domain.epoch_ns == 0 and dev.zero_ns is not None and dev.zero_ns > 0
        # The map's scale applied: the 2 x device-unit sine of RefCh0.
        peak = np.max(np.abs(np.concatenate([v for _, v in got[0]])))
        assert peak == pytest.approx(2 * np.max(np.abs(np.concatenate(raw_values))), rel=0.05)
    finally:
        dev.close()
        raw.close()


def test_a_channel_the_device_lacks_is_named_with_those_it_has():
    with pytest.raises(RunError) as err:
        DaqDevice("daqref://device0", (ACC, ChannelMap("RefCh7", "x", "V", "other")), "m.yaml")
    assert str(err.value) == (
        "m.yaml: device.channels[1].channel: 'RefCh7': daqref://device0 has no such channel "
        "(it has RefCh0, RefCh1)"
    )


def test_a_device_that_does_not_answer_is_one_line():
    with pytest.raises(RunError) as err:
        DaqDevice("daq.nd://127.0.0.1:9", (ACC,), "m.yaml")
    assert str(err.value).startswith("opendaq:daq.nd://127.0.0.1:9: no device answers (")
    assert "\n" not in str(err.value)
