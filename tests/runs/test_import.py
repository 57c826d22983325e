"""Import of measured data: a known synthetic signal from CSV, WAV and NPZ comes back, through
the bag and the analyser, with harmonic amplitudes within 0.1 dB of the truth."""

import math

import numpy as np
import pytest
import yaml
from scipy.io import wavfile

from planetary_ros.bag import BagError, BagReader
from planetary_ros.errors import InputError
from planetary_ros.gears.config import load_config
from planetary_ros.gears.kinematics import kinematics
from planetary_ros.runs.analyse import analyse_bag
from planetary_ros.runs.daq_import import import_file
from planetary_ros.runs.errors import RunError
from planetary_ros.runs.import_map import load_map

FS = 25600.0
SECONDS = 2.3
G = 9.80665
CFG = load_config("rig")
KIN = kinematics(CFG)
# Truth: per (member, stage, harmonic) the amplitude [m/s^2] at the line l f_m + f_c.
TRUTH = {
    ("sun1", 1, 1): 2.0,
    ("sun1", 1, 3): 0.7,
    ("sun1", 2, 1): 0.4,
    ("sun2", 1, 1): 1.1,
    ("sun2", 2, 3): 0.9,
    ("sun2", 2, 5): 0.3,
}


def _line(stage, harmonic):
    s = KIN.stages[stage - 1]
    return harmonic * s.mesh_hz + abs(s.carrier_hz)


def _signals():
    t = np.arange(round(SECONDS * FS)) / FS
    out = {}
    for member in ("sun1", "sun2"):
        x = np.zeros_like(t)
        for (m, stage, harmonic), a in TRUTH.items():
            if m == member:
                x += a * np.cos(2 * math.pi * _line(stage, harmonic) * t + 0.3 * harmonic)
        out[member] = x
    return t, out


def _map(tmp_path, sources, **extra):
    m = {
        "channels": [
            {
                "source": sources[0],
                "name": "sun1_acc_x",
                "unit": "m/s^2",
                "quantity": "acceleration",
                "scale": G,
            },
            {
                "source": sources[1],
                "name": "sun2_acc_x",
                "unit": "m/s^2",
                "quantity": "acceleration",
                "scale": G,
            },
        ],
        **extra,
    }
    path = tmp_path / "map.yaml"
    path.write_text(yaml.safe_dump(m))
    return load_map(path)


def _check(bag):
    result = analyse_bag(bag)
    for e in result.result.entries:
        truth = TRUTH.get((e.member, e.stage, e.harmonic))
        if truth is not None:
            db = 20 * math.log10(e.translational.line.amplitude / truth)
            assert abs(db) < 0.1, (e.member, e.stage, e.harmonic, db)
            assert e.translational.measured == "TE"
    return result


def test_csv_with_a_time_column_in_g(tmp_path):
    t, x = _signals()
    csv = tmp_path / "run.csv"
    table = np.column_stack([t + 5.0, x["sun1"] / G, x["sun2"] / G])
    np.savetxt(csv, table, delimiter=",", header="time_s,a1,a2", comments="", fmt="%.9g")
    m = _map(tmp_path, ["a1", "a2"], time_column="time_s", start_time="2026-05-04T10:00:00Z")
    out = tmp_path / "bag"
    import_file(csv, CFG, m, out)
    reader = BagReader(out)
    first = reader.decode(next(iter(reader.messages(["/rig/signals"]))))
    # Timestamps kept: 10:00:00 UTC plus the file's first time, 5 s.
    assert first.header.stamp.sec == 1777888800 + 5
    assert reader.config[0] == "rig"
    result = _check(out)
    assert any("no encoder blocks" in w for w in result.warnings)
    assert all(e.rotational.measured == "R?" for e in result.result.entries)


@pytest.mark.parametrize("pcm", [False, True])
def test_multichannel_wav_float_and_16_bit_pcm(tmp_path, pcm):
    _, x = _signals()
    data = np.stack([x["sun1"] / G, x["sun2"] / G], axis=1)
    wav = tmp_path / "run.wav"
    full_scale = 4.0  # g at 32767 for the 16-bit file
    if pcm:
        wavfile.write(wav, int(FS), np.round(data / full_scale * 32767).astype(np.int16))
    else:
        wavfile.write(wav, int(FS), data.astype(np.float32))
    m = _map(tmp_path, [0, 1])
    if pcm:  # PCM reads as a fraction of full scale; the map's scale is the full scale
        for c in m.channels:
            object.__setattr__(c, "scale", G * full_scale * 32767 / 32768)
    out = tmp_path / "bag"
    import_file(wav, CFG, m, out)
    _check(out)


def test_npz_with_encoder_edges_is_order_tracked_and_judges_rotation(tmp_path):
    _, x = _signals()
    epr = 4096
    n_edges = int(SECONDS * KIN.input_hz * epr)
    edges_in = (np.arange(1, n_edges) / epr) / KIN.input_hz
    edges_out = (np.arange(1, int(SECONDS * KIN.output_hz * epr)) / epr) / KIN.output_hz
    npz = tmp_path / "run.npz"
    np.savez(
        npz, a1=x["sun1"] / G, a2=x["sun2"] / G, sample_rate_hz=FS, e_in=edges_in, e_out=edges_out
    )
    m = _map(
        tmp_path,
        ["a1", "a2"],
        encoders=[
            {"source": "e_in", "shaft": "input", "lines_per_revolution": 1024},
            {"source": "e_out", "shaft": "output", "lines_per_revolution": 1024},
        ],
    )
    out = tmp_path / "bag"
    import_file(npz, CFG, m, out)
    result = _check(out)
    assert not any("no encoder blocks" in w for w in result.warnings)
    assert result.result.measured_input_hz == pytest.approx(KIN.input_hz, rel=1e-6)
    # A steady shaft: no torsional line at all, and none is invented (a channel with no line
    # reads suppressed only where its floor is below significance; the quantisation floor of
    # an 80 MHz counter is not, so indeterminate).
    assert all(e.rotational.measured in ("RS", "R?") for e in result.result.entries)
    assert all(e.rotational.channel == "input_encoder" for e in result.result.entries)


@pytest.mark.parametrize(
    ("content", "needle"),
    [
        ({"channels": []}, "channels: []: expected a non-empty list"),
        ({"channels": [{"source": "a", "name": "x"}]}, "channels[0].unit: None: missing"),
        (
            {"channels": [{"source": "a", "name": "x", "unit": "g", "quantity": "loudness"}]},
            "channels[0].quantity: 'loudness'",
        ),
        (
            {"sample_rate_hz": -3, "channels": [{"source": 0, "name": "x", "unit": "V"}]},
            "sample_rate_hz: -3",
        ),
        ({"chanels": []}, "chanels: []: unknown key"),
        ({"device": {"channels": []}}, "device.channels: []: expected a non-empty list"),
        ({"device": [{"channel": "AI0"}]}, "device: [{'channel': 'AI0'}]: expected a mapping"),
        (
            {"device": {"channels": [{"channel": "AI0", "name": "x", "unit": "V", "gain": 2}]}},
            "device.channels[0].gain: 2: unknown key",
        ),
        (
            {"device": {"channels": [{"channel": "AI0", "name": "x", "unit": "V", "scale": 0}]}},
            "device.channels[0].scale: 0: must be a finite non-zero number",
        ),
        ({"device": {"channels": [{"channel": "AI0", "unit": "V"}]}}, "channels[0].name: None"),
        (
            {
                "device": {"channels": [{"channel": "AI0", "name": "x", "unit": "V"}]},
                "tachos": [{"source": "AI1", "shaft": "input"}],
            },
            "tachos[0].source: 'AI1': not a channel of the device (its name)",
        ),
        (
            {
                "device": {"channels": [{"channel": "AI0", "name": "x", "unit": "V"}]},
                "sample_rate_hz": 25600.0,
            },
            "sample_rate_hz: 25600: a device map has none (the device's clock)",
        ),
    ],
)
def test_a_bad_map_names_the_file_key_and_value(tmp_path, content, needle):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(content))
    with pytest.raises(RunError) as err:
        load_map(path)
    assert str(err.value).startswith(f"{path}: ") and needle in str(err.value)


def test_a_source_missing_from_the_file_names_the_map_key(tmp_path):
    _t, x = _signals()
    csv = tmp_path / "run.csv"
    np.savetxt(
        csv, np.column_stack([x["sun1"], x["sun2"]]), delimiter=",", header="a1,a2", comments=""
    )
    m = _map(tmp_path, ["a1", "acc_sun2"], sample_rate_hz=FS)
    with pytest.raises(RunError, match=r"channels\[1\]\.source: 'acc_sun2': not in"):
        import_file(csv, CFG, m, tmp_path / "bag")


def test_foreign_topics_of_a_rosbags_bag_imu_per_sample_and_multiarray_blocks(tmp_path):
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    T = store.types
    _, x = _signals()
    t0 = 1_777_888_800_000_000_000
    src = tmp_path / "lab_bag"
    with Writer(src, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        imu = writer.add_connection("/imu/sun1", "sensor_msgs/msg/Imu", typestore=store)
        block = writer.add_connection(
            "/daq/block", "std_msgs/msg/Float64MultiArray", typestore=store
        )
        zero3 = T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
        quat = T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)
        cov = np.zeros(9)
        for i, a in enumerate(x["sun1"] / G):  # the IMU reports in g: scale in the map
            ns = t0 + round(i * 1e9 / FS)
            stamp = T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
            msg = T["sensor_msgs/msg/Imu"](
                header=T["std_msgs/msg/Header"](stamp=stamp, frame_id="sun1"),
                orientation=quat,
                orientation_covariance=cov,
                angular_velocity=zero3,
                angular_velocity_covariance=cov,
                linear_acceleration=T["geometry_msgs/msg/Vector3"](x=float(a), y=0.0, z=0.0),
                linear_acceleration_covariance=cov,
            )
            writer.write(imu, ns, store.serialize_cdr(msg, "sensor_msgs/msg/Imu"))
        n = 2560
        for k in range(0, x["sun2"].size, n):
            rows = np.stack([x["sun2"][k : k + n], np.ones(min(n, x["sun2"].size - k))])
            dims = [
                T["std_msgs/msg/MultiArrayDimension"](label="channel", size=2, stride=rows.size),
                T["std_msgs/msg/MultiArrayDimension"](
                    label="sample", size=rows.shape[1], stride=rows.shape[1]
                ),
            ]
            msg = T["std_msgs/msg/Float64MultiArray"](
                layout=T["std_msgs/msg/MultiArrayLayout"](dim=dims, data_offset=0),
                data=rows.ravel(),
            )
            ns = t0 + round(k * 1e9 / FS)
            writer.write(block, ns, store.serialize_cdr(msg, "std_msgs/msg/Float64MultiArray"))
    m_path = tmp_path / "lab.yaml"
    m_path.write_text(
        yaml.safe_dump(
            {
                "topics": [
                    {
                        "topic": "/imu/sun1",
                        "fields": [
                            {
                                "field": "linear_acceleration.x",
                                "name": "sun1_acc_x",
                                "unit": "m/s^2",
                                "quantity": "acceleration",
                                "scale": G,
                            }
                        ],
                    },
                    {
                        "topic": "/daq/block",
                        "sample_rate_hz": FS,
                        "rows": [
                            {
                                "row": 0,
                                "name": "sun2_acc_x",
                                "unit": "m/s^2",
                                "quantity": "acceleration",
                            }
                        ],
                    },
                ]
            }
        )
    )
    out = tmp_path / "bag"
    result = import_file(src, CFG, load_map(m_path), out)
    assert result.channels == ["sun1_acc_x", "sun2_acc_x"]
    reader = BagReader(out)
    first = reader.decode(next(iter(reader.messages(["/rig/signals"]))))
    assert (first.header.stamp.sec, first.header.stamp.nanosec) == (t0 // 10**9, t0 % 10**9)
    _check(out)


def test_times_printed_to_the_microsecond_are_uniform_and_a_gap_is_not(tmp_path):
    t, x = _signals()
    csv = tmp_path / "run.csv"
    np.savetxt(
        csv,
        np.column_stack([t, x["sun1"], x["sun2"]]),
        delimiter=",",
        header="time_s,a1,a2",
        comments="",
        fmt=["%.6f", "%.9g", "%.9g"],
    )
    import_file(csv, CFG, _map(tmp_path, ["a1", "a2"], time_column="time_s"), tmp_path / "b1")
    gap = np.delete(np.column_stack([t, x["sun1"], x["sun2"]]), 1000, axis=0)
    np.savetxt(csv, gap, delimiter=",", header="time_s,a1,a2", comments="", fmt="%.9g")
    with pytest.raises(RunError, match="time_column"):
        import_file(csv, CFG, _map(tmp_path, ["a1", "a2"], time_column="time_s"), tmp_path / "b2")


def test_an_empty_cell_is_refused_with_its_place(tmp_path):
    _, x = _signals()
    csv = tmp_path / "run.csv"
    rows = np.column_stack([x["sun1"], x["sun2"]]).astype(object)
    rows[500, 1] = ""
    with csv.open("w") as f:
        f.write("a1,a2\n")
        f.writelines(f"{a},{b}\n" for a, b in rows)
    with pytest.raises(RunError, match=r"'a2' \(channel sun2_acc_x\): 1 empty .* sample 500"):
        import_file(csv, CFG, _map(tmp_path, ["a1", "a2"], sample_rate_hz=FS), tmp_path / "b")


def test_a_run_without_encoders_against_one_with_compares_translation_only(tmp_path):
    from planetary_ros.report.plots import compare_figure
    from planetary_ros.runs.compare import compare_bags
    from planetary_ros.runs.request import RunRequest
    from planetary_ros.runs.simulate import simulate_to_bag

    sim = tmp_path / "sim"
    simulate_to_bag(RunRequest(CFG, duration_s=2.2), sim)
    reader = BagReader(sim)
    blocks = [reader.decode(m) for m in reader.messages(["/rig/signals"])]
    names = list(blocks[0].channel_names)
    data = np.concatenate(
        [np.asarray(b.data, np.float64).reshape(len(names), -1) for b in blocks], axis=1
    )
    npz = tmp_path / "acc.npz"
    np.savez(npz, a1=data[names.index("sun1_acc_x")], a2=data[names.index("sun2_acc_x")])
    m = _map(tmp_path, ["a1", "a2"], sample_rate_hz=FS)
    object.__setattr__(m.channels[0], "scale", 1.0)
    object.__setattr__(m.channels[1], "scale", 1.0)
    import_file(npz, CFG, m, tmp_path / "acc")
    cmp = compare_bags(sim, tmp_path / "acc")
    # The same accelerometer signals: no class differs where both runs judged it (the
    # rotation of the encoder-less run is indeterminate, not a difference).
    assert cmp.classes_differ == 0
    fig = compare_figure(cmp.a, cmp.b, "sim", "acc")
    titles = [p.title.split(" |")[:2] for p in fig.panels[:-1]]
    assert titles == [
        ["A: sim", " sun1 translation: housing accelerometer sun1_acc_x"],
        ["B: acc", " sun1 translation: housing accelerometer sun1_acc_x"],
        ["A: sim", " sun2 translation: housing accelerometer sun2_acc_x"],
        ["B: acc", " sun2 translation: housing accelerometer sun2_acc_x"],
    ]


def test_an_import_stopped_half_way_leaves_no_bag(tmp_path, monkeypatch):
    """A failure while writing (here the third block; a full disk or Ctrl-C alike) removes
    the half-written bag: nothing at --out looks like a whole import."""
    from planetary_ros.msgs import blocks

    _, x = _signals()
    path = tmp_path / "run.npz"
    np.savez(path, a1=x["sun1"] / G, a2=x["sun2"] / G, sample_rate_hz=FS)
    m = _map(tmp_path, ["a1", "a2"])
    written = []
    real = blocks.SignalBlockData.to_cdr

    def failing(self):
        if len(written) == 2:
            raise OSError(28, "No space left on device")
        written.append(self.sequence)
        return real(self)

    monkeypatch.setattr(blocks.SignalBlockData, "to_cdr", failing)
    out = tmp_path / "bag"
    with pytest.raises(OSError, match="No space"):
        import_file(path, CFG, m, out)
    assert written == [0, 1] and not out.exists()
    monkeypatch.setattr(blocks.SignalBlockData, "to_cdr", real)
    import_file(path, CFG, m, out)  # and the path is free for the rerun
    _check(out)
    # An existing bag at --out is refused and left as it was (never removed).
    before = sorted(p.name for p in out.iterdir())
    with pytest.raises(BagError, match="already exists"):
        import_file(path, CFG, m, out)
    assert sorted(p.name for p in out.iterdir()) == before


def test_csv_column_names_are_taken_as_written_and_a_short_header_is_refused(tmp_path):
    """DAQ exports name columns like "time (s)" or "acc sun1 [g]": the map's sources are
    those names as written (surrounding spaces dropped)."""
    t, x = _signals()
    csv = tmp_path / "run.csv"
    table = np.column_stack([t, x["sun1"] / G, x["sun2"] / G])
    header = "time (s), acc sun1 [g],acc sun2 [g]"
    np.savetxt(csv, table, delimiter=",", header=header, comments="", fmt="%.9g")
    m = _map(tmp_path, ["acc sun1 [g]", "acc sun2 [g]"], time_column="time (s)")
    import_file(csv, CFG, m, tmp_path / "bag")
    _check(tmp_path / "bag")
    np.savetxt(csv, table, delimiter=",", header="time (s),a1", comments="", fmt="%.9g")
    with pytest.raises(RunError, match="2 column names in the header, 3 columns of data"):
        import_file(csv, CFG, m, tmp_path / "bag2")


def _wav_24_bit(path, rate, frames):
    """A 24-bit PCM WAV (scipy writes none): frames (samples, channels) of int in +-2^23."""
    import struct

    channels = frames.shape[1]
    raw = frames.astype("<i4").reshape(-1).view(np.uint8).reshape(-1, 4)[:, :3].tobytes()
    fmt = struct.pack("<HHIIHH", 1, channels, rate, rate * 3 * channels, 3 * channels, 24)
    body = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt
    body += b"data" + struct.pack("<I", len(raw)) + raw
    path.write_bytes(b"RIFF" + struct.pack("<I", len(body)) + body)


@pytest.mark.parametrize("width", [8, 24, 32])
def test_wav_pcm_of_any_width_reads_as_a_fraction_of_full_scale(tmp_path, width):
    """8-bit (unsigned), 24-bit (read whole: scipy cannot memory-map it) and 32-bit PCM:
    the same amplitudes, the map's scale being the sensor's full scale."""
    from planetary_ros.runs.daq_files import read_wav

    _, x = _signals()
    full_scale = 4.0  # g
    data = np.stack([x["sun1"] / G, x["sun2"] / G], axis=1) / full_scale  # +-1
    wav = tmp_path / "run.wav"
    top = 2 ** (width - 1)
    if width == 8:
        wavfile.write(wav, int(FS), (np.round(data * 127) + 128).astype(np.uint8))
    elif width == 24:
        _wav_24_bit(wav, int(FS), np.round(data * (top - 1)).astype(np.int64))
    else:
        wavfile.write(wav, int(FS), np.round(data * (top - 1)).astype(np.int32))
    m = _map(tmp_path, [0, 1])
    for c in m.channels:
        object.__setattr__(c, "scale", G * full_scale)
    if width != 8:  # 8 bits: 48 dB of range, too coarse for the weakest truth line
        import_file(wav, CFG, m, tmp_path / "bag")
        _check(tmp_path / "bag")
    samples = read_wav(wav, m)
    block = samples.data[:, 1000:1100]
    want = np.stack([x["sun1"], x["sun2"]])[:, 1000:1100]
    step = G * full_scale / (127 if width == 8 else top - 1)  # one PCM count
    np.testing.assert_allclose(block, want, atol=1.01 * step)
    # Memory-mapped (the file's samples are not copied whole), except 24-bit PCM.
    assert all(_on_a_memory_map(src) for src in samples.data.sources) == (width != 24)


def _on_a_memory_map(a):
    while a is not None:
        if isinstance(a, np.memmap):
            return True
        a = a.base
    return False


def test_csv_edge_cases_a_byte_order_mark_one_column_and_an_empty_wav(tmp_path):
    """Excel's UTF-8 CSV starts with a BOM; a one-column file's bad cell is named; a WAV
    without samples is one line, not a traceback."""
    _, x = _signals()
    csv = tmp_path / "bom.csv"
    rows = "\n".join(f"{a:.9g},{b:.9g}" for a, b in zip(x["sun1"] / G, x["sun2"] / G, strict=True))
    csv.write_bytes(b"\xef\xbb\xbf" + ('"a1", "a2"\n' + rows + "\n").encode())
    import_file(csv, CFG, _map(tmp_path, ["a1", "a2"], sample_rate_hz=FS), tmp_path / "b1")
    _check(tmp_path / "b1")
    one = tmp_path / "one.csv"
    one.write_text("a1\n1\n2\nn/a\n4\n")
    m1 = _map(tmp_path, ["a1", "a1"], sample_rate_hz=FS)
    with pytest.raises(RunError, match=r"'a1' \(channel sun1_acc_x\): 1 empty .* sample 2"):
        import_file(one, CFG, m1, tmp_path / "b2")
    empty = tmp_path / "empty.wav"
    wavfile.write(empty, int(FS), np.zeros((0, 2), np.int16))
    with pytest.raises(RunError, match="0 samples"):
        import_file(empty, CFG, _map(tmp_path, [0, 1]), tmp_path / "b3")
    assert not (tmp_path / "b2").exists() and not (tmp_path / "b3").exists()


def _wav_header(channels: int, rate: int, frames: int = 4) -> bytes:
    """A PCM-16 WAV whose fmt chunk says ``channels`` and ``rate`` (a writer would refuse
    0): what a damaged or hand-made file can hold."""
    import struct

    block = max(channels, 1) * 2
    data = b"\x00" * (frames * block)
    fmt = struct.pack("<HHIIHH", 1, channels, rate, rate * block, block, 16)
    body = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt
    body += b"data" + struct.pack("<I", len(data)) + data
    return b"RIFF" + struct.pack("<I", len(body)) + body


@pytest.mark.parametrize(("channels", "rate"), [(0, 25600), (2, 0)])
def test_a_wav_with_no_channels_or_no_rate_is_one_line(tmp_path, channels, rate):
    """Both are named in one line with the file, not a ZeroDivisionError from the rate."""
    bad = tmp_path / "bad.wav"
    bad.write_bytes(_wav_header(channels, rate))
    with pytest.raises(RunError, match=r"bad\.wav: "):
        import_file(bad, CFG, _map(tmp_path, [0, 1]), tmp_path / "b")
    assert not (tmp_path / "b").exists()


def test_bytes_that_are_not_utf8_are_named_in_a_csv_and_a_map(tmp_path):
    csv = tmp_path / "latin1.csv"
    csv.write_bytes(b"a1,a2\n1,2\n3,4\n5,6\n" + b"\xe9\n")
    with pytest.raises(RunError, match=r"latin1\.csv: not UTF-8 text \(byte 18 is 0xe9\)"):
        import_file(csv, CFG, _map(tmp_path, ["a1", "a2"], sample_rate_hz=FS), tmp_path / "b")
    binary = tmp_path / "map.yaml"
    binary.write_bytes(b"\x89PNG\r\n\x1a\n")
    with pytest.raises(RunError, match=r"map\.yaml: not UTF-8 text \(byte 0 is 0x89\)"):
        load_map(binary)


def test_a_value_beyond_float32_after_its_scale_is_refused_with_its_place(tmp_path):
    """A value beyond float32 once scaled (1e308, or 1e38 times g) would be stored as inf
    without a word; it is refused with its place instead."""
    csv = tmp_path / "big.csv"
    csv.write_text("a1,a2\n1,2\n3,4\n1e38,5\n6,7\n")
    with pytest.raises(
        RunError, match=r"'a1' \(channel sun1_acc_x\): 1 values beyond float32 .* sample 2"
    ):
        import_file(csv, CFG, _map(tmp_path, ["a1", "a2"], sample_rate_hz=FS), tmp_path / "b")
    assert not (tmp_path / "b").exists()
    csv.write_text("a1,a2\n1,2\n3,1e308\n4,5\n")
    with pytest.raises(RunError, match=r"'a2' \(channel sun2_acc_x\).*sample 1"):
        import_file(csv, CFG, _map(tmp_path, ["a1", "a2"], sample_rate_hz=FS), tmp_path / "b")


def test_a_map_with_a_repeated_key_or_broken_yaml_is_one_line(tmp_path):
    path = tmp_path / "map.yaml"
    path.write_text("sample_rate_hz: 100.0\nsample_rate_hz: 200.0\nchannels: []\n")
    with pytest.raises(RunError, match=r"key 'sample_rate_hz' appears twice \(lines 1 and 2\)"):
        load_map(path)
    path.write_text("channels: [\n  {source: a\n")
    with pytest.raises(RunError) as info:
        load_map(path)
    assert "\n" not in str(info.value) and "not valid YAML: line" in str(info.value)


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("a1,a2\n1,2\n3\n4,5\n", r"line 3 has 1 fields, the header 2"),
        ('a1,a2\n"1,5","2,5"\n3,4\n', r"line 2: '1,5' has a decimal comma"),
        ("a1;a2\n1;2\n3;4\n", r"the header 'a1;a2' is separated by ';'"),
        ("a1,a2\n", r"no rows of data under it"),
    ],
)
def test_csv_shapes_a_person_saves_by_mistake_are_named_in_one_line(tmp_path, text, needle):
    """Each is one line naming what is wrong, never a multi-line numpy error or a leaked
    numpy warning."""
    import warnings

    csv = tmp_path / "x.csv"
    csv.write_text(text)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nothing leaks as a warning
        with pytest.raises(RunError, match=needle) as info:
            import_file(csv, CFG, _map(tmp_path, ["a1", "a2"], sample_rate_hz=FS), tmp_path / "b")
    assert "\n" not in str(info.value)


def test_a_time_column_going_back_names_the_csv_and_the_sample(tmp_path):
    csv = tmp_path / "t.csv"
    csv.write_text("t,a1,a2\n0,1,2\n0.01,1,2\n0.005,1,2\n0.03,1,2\n")
    with pytest.raises(RunError, match=r"t\.csv: time column 't' does not increase at sample 2"):
        import_file(csv, CFG, _map(tmp_path, ["a1", "a2"], time_column="t"), tmp_path / "b")


def test_a_wav_cut_short_is_refused_not_read_in_part(tmp_path):
    import struct

    full = tmp_path / "full.wav"
    wavfile.write(full, int(FS), np.zeros((100, 2), np.int16))
    data = bytearray(full.read_bytes())
    i = data.find(b"data")
    struct.pack_into("<I", data, i + 4, 200 * 4)  # the header claims 200 frames, holds 100
    short = tmp_path / "short.wav"
    short.write_bytes(bytes(data))
    with pytest.raises(RunError, match=r"claims 800 bytes of samples, the file holds 400"):
        import_file(short, CFG, _map(tmp_path, [0, 1]), tmp_path / "b")


def test_data_without_encoders_is_read_at_the_speed_given(tmp_path):
    """Data without an encoder are read at the speed given, not always at the config's:
    the same lines recorded at 1500 rpm are found at the given 1500 rpm (within 0.1 dB),
    missed at the nominal 2000 rpm, whose warning asks for the test's speed."""
    f = 1500.0 / (KIN.input_hz * 60)
    t = np.arange(round(SECONDS * FS)) / FS
    x = {m: np.zeros_like(t) for m in ("sun1", "sun2")}
    for (m, stage, harmonic), a in TRUTH.items():
        x[m] += a * np.cos(2 * math.pi * _line(stage, harmonic) * f * t)
    csv = tmp_path / "slow.csv"
    rows = "\n".join(f"{a:.9g},{b:.9g}" for a, b in zip(x["sun1"] / G, x["sun2"] / G, strict=True))
    csv.write_text("a1,a2\n" + rows + "\n")
    import_file(csv, CFG, _map(tmp_path, ["a1", "a2"], sample_rate_hz=FS), tmp_path / "b")
    at = analyse_bag(tmp_path / "b", speed_rpm=1500.0)
    assert any("read at the given input speed, 1500 rpm" in w for w in at.warnings)
    nominal = analyse_bag(tmp_path / "b")
    assert any("give the test's input speed" in w for w in nominal.warnings)
    # (At 1500 rpm more harmonics fit under the band's edge than at 2000: pair by key.)
    nominal_of = {(e.member, e.stage, e.harmonic): e for e in nominal.result.entries}
    for e_at in at.result.entries:
        e_nom = nominal_of.get((e_at.member, e_at.stage, e_at.harmonic))
        if e_nom is None:
            continue
        truth = TRUTH.get((e_at.member, e_at.stage, e_at.harmonic))
        if truth is not None:
            db = 20 * math.log10(e_at.translational.line.amplitude / truth)
            assert abs(db) < 0.1, (e_at.member, e_at.stage, e_at.harmonic, db)
            assert e_nom.translational.line.amplitude < 0.1 * truth  # missed at 2000 rpm
    with pytest.raises(InputError, match=r"^speed_rpm: 0: must be in \[10, 10000\] rpm$"):
        analyse_bag(tmp_path / "b", speed_rpm=0.0)


def test_speed_rpm_is_ignored_with_a_warning_where_an_encoder_measures_it():
    from tests.helpers.cli import REPO

    plain = analyse_bag(REPO / "bags" / "rig_clean")
    assert not plain.warnings  # an encoder: no word about the speed
    given = analyse_bag(REPO / "bags" / "rig_clean", speed_rpm=1500.0)
    assert given.warnings == [
        "the given input speed, 1500 rpm, is ignored: the bag's input encoder measures the speed"
    ]
    assert given.result.measured_input_hz == plain.result.measured_input_hz


def test_a_foreign_bag_with_a_nan_or_a_value_beyond_float32_is_refused(tmp_path):
    """Foreign bags get the same finite, float32-range check as imported files."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    T = store.types
    src = tmp_path / "lab_bag"
    with Writer(src, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        block = writer.add_connection(
            "/daq/block", "std_msgs/msg/Float64MultiArray", typestore=store
        )
        for k in range(3):
            data = np.ones(2 * 2560)
            if k == 1:
                data[7] = 1e308  # row 0, sample 2560 + 7
            dims = [
                T["std_msgs/msg/MultiArrayDimension"](label="channel", size=2, stride=data.size),
                T["std_msgs/msg/MultiArrayDimension"](label="sample", size=2560, stride=2560),
            ]
            msg = T["std_msgs/msg/Float64MultiArray"](
                layout=T["std_msgs/msg/MultiArrayLayout"](dim=dims, data_offset=0), data=data
            )
            ns = 1_777_888_800_000_000_000 + k * 100_000_000
            writer.write(block, ns, store.serialize_cdr(msg, "std_msgs/msg/Float64MultiArray"))
    m_path = tmp_path / "lab.yaml"
    rows = [{"row": r, "name": f"sun{r + 1}_acc_x", "unit": "m/s^2"} for r in (0, 1)]
    m_path.write_text(
        yaml.safe_dump({"topics": [{"topic": "/daq/block", "sample_rate_hz": FS, "rows": rows}]})
    )
    with pytest.raises(RunError, match=r"not finite or beyond float32, the first at sample 2567"):
        import_file(src, CFG, load_map(m_path), tmp_path / "bag")
    assert not (tmp_path / "bag").exists()


@pytest.mark.parametrize(
    ("key", "value", "needle"),
    [
        ("start_time", float("inf"), "must be between 1970 and 2262"),
        ("start_time", 1e20, "must be between 1970 and 2262"),
        ("start_time", "9999-01-01", "must be between 1970 and 2262"),
        ("start_time", -1.0, "must be between 1970 and 2262"),
    ],
)
def test_map_numbers_beyond_a_bag_s_range_are_one_line(tmp_path, key, value, needle):
    """A start time a bag's nanosecond stamps cannot hold is one line, not an
    OverflowError or struct.error."""
    with pytest.raises(RunError, match=needle):
        _map(tmp_path, ["a1", "a2"], sample_rate_hz=FS, **{key: value})
