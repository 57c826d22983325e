"""The example maps in config/maps read as the docs say: a file's columns, a device's
channels with a tacho among them."""

from planetary_ros.runs.import_map import load_map
from tests.helpers.cli import REPO

MAPS = REPO / "config" / "maps"


def test_the_file_map_names_columns_and_a_start_time():
    m = load_map(MAPS / "example_daq.yaml")
    assert [c.name for c in m.channels][:3] == ["sun1_acc_x", "sun1_acc_y", "sun2_acc_x"]
    assert m.sample_rate_hz == 25600.0 and not m.device


def test_the_device_map_names_channels_and_its_tacho():
    m = load_map(MAPS / "example_opendaq.yaml")
    assert [c.source for c in m.device] == ["AI0", "AI1", "AI2", "AI3"]
    assert m.channels == m.device
    assert m.device[0].scale == 98.0665 and m.device[0].unit == "m/s^2"
    (tacho,) = m.tachos
    assert (tacho.source, tacho.shaft, tacho.settings.pulses_per_revolution) == (
        "input_tacho",
        "input",
        1,
    )
