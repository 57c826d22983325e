"""Fuzzing imports: CSV text of any shape and content, WAV files with any header fields,
NPZ archives of any arrays, and import maps of any content. Each either imports, into a bag
that reads back with finite samples, or is refused with one InputError line, and then
leaves no bag; never another exception."""

import io
import shutil
import struct

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planetary_ros.bag import BagReader
from planetary_ros.errors import InputError
from planetary_ros.gears.config import load_config
from planetary_ros.msgs.blocks import SignalBlockData
from planetary_ros.runs.daq_import import import_file
from planetary_ros.runs.import_map import load_map

CFG = load_config("rig")
FUZZ = settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)


def _map(tmp_path, sources, **extra):
    m = {
        "channels": [
            {"source": sources[0], "name": "sun1_acc_x", "unit": "m/s^2"},
            {"source": sources[1], "name": "sun2_acc_x", "unit": "m/s^2"},
        ],
        **extra,
    }
    path = tmp_path / "map.yaml"
    path.write_text(yaml.safe_dump(m))
    return load_map(path)


def _import(tmp_path, data_path, m) -> None:
    out = tmp_path / "bag"  # one per example: hypothesis reuses the test's tmp_path
    try:
        import_file(data_path, CFG, m, out)
    except InputError as exc:
        assert "\n" not in str(exc), str(exc)
        assert not out.exists()
        return
    try:
        reader = BagReader(out)
        for raw in reader.messages(["/rig/signals"]):
            assert np.isfinite(SignalBlockData.from_message(reader.decode(raw)).data).all()
    finally:
        shutil.rmtree(out)


CELL = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.integers(-(10**9), 10**9).map(str),
    st.sampled_from(["", " ", "n/a", "1,5", "1e308", "-0", "0x10", '"2"', "1;2"]),
)


@FUZZ
@given(
    header=st.lists(st.sampled_from(["a1", "a2", "t", " a1", "x"]), min_size=0, max_size=4),
    rows=st.lists(st.lists(CELL, min_size=0, max_size=4), max_size=12),
    timed=st.booleans(),
)
def test_any_csv_imports_or_is_one_line(tmp_path, header, rows, timed):
    text = ",".join(header) + "\n" + "\n".join(",".join(r) for r in rows) + "\n"
    path = tmp_path / "fuzz.csv"
    path.write_text(text)
    extra = {"time_column": "t"} if timed else {"sample_rate_hz": 1000.0}
    _import(tmp_path, path, _map(tmp_path, ["a1", "a2"], **extra))


def _wav(channels, rate, bits, fmt_tag, frames, claimed):
    block = max(channels * bits // 8, 1)
    data = bytes(frames * block)
    fmt = struct.pack("<HHIIHH", fmt_tag, channels, rate, (rate * block) & 0xFFFFFFFF, block, bits)
    body = b"WAVE" + b"fmt " + struct.pack("<I", len(fmt)) + fmt
    body += b"data" + struct.pack("<I", claimed if claimed is not None else len(data)) + data
    return b"RIFF" + struct.pack("<I", len(body)) + body


@FUZZ
@given(
    channels=st.integers(0, 4),
    rate=st.sampled_from([0, 1, 1000, 25600, 2**31 - 1]),
    bits=st.sampled_from([0, 8, 16, 24, 32, 64]),
    fmt_tag=st.sampled_from([1, 3, 0xFFFE, 7]),
    frames=st.integers(0, 50),
    claimed=st.one_of(st.none(), st.integers(0, 10_000)),
)
def test_any_wav_header_imports_or_is_one_line(
    tmp_path, channels, rate, bits, fmt_tag, frames, claimed
):
    path = tmp_path / "fuzz.wav"
    path.write_bytes(_wav(channels, rate, bits, fmt_tag, frames, claimed))
    _import(tmp_path, path, _map(tmp_path, [0, 1]))


ARRAYS = st.one_of(
    st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=20).map(np.array),
    st.lists(st.integers(-5, 5), max_size=20).map(lambda v: np.array(v, dtype=np.int64)),
    st.just(np.zeros((3, 4))),
    st.just(np.array("text")),
    st.just(np.array([])),
)


@FUZZ
@given(
    a1=ARRAYS,
    a2=ARRAYS,
    rate=st.one_of(st.none(), st.sampled_from([0.0, -1.0, 1000.0, float("nan"), float("inf")])),
)
def test_any_npz_imports_or_is_one_line(tmp_path, a1, a2, rate):
    buf = io.BytesIO()
    arrays = {"a1": a1, "a2": a2}
    if rate is not None:
        arrays["sample_rate_hz"] = np.array(rate)
    np.savez(buf, **arrays)
    path = tmp_path / "fuzz.npz"
    path.write_bytes(buf.getvalue())
    try:
        m = _map(tmp_path, ["a1", "a2"]) if rate is not None else None
        m = m or _map(tmp_path, ["a1", "a2"], sample_rate_hz=1000.0)
    except InputError:
        return
    _import(tmp_path, path, m)


MAP_VALUES = st.recursive(
    st.one_of(
        st.none(),
        st.booleans(),
        st.floats(allow_nan=True, allow_infinity=True),
        st.integers(-5, 5),
        st.sampled_from(["a1", "sun1_acc_x", "m/s^2", "acceleration", "input", ""]),
    ),
    lambda inner: st.one_of(
        st.lists(inner, max_size=3),
        st.dictionaries(
            st.sampled_from(["source", "name", "unit", "quantity", "scale", "channels", "x"]),
            inner,
            max_size=4,
        ),
    ),
    max_leaves=10,
)


@FUZZ
@given(
    content=st.dictionaries(
        st.sampled_from(
            ["channels", "sample_rate_hz", "time_column", "start_time_ns", "encoders", "bogus"]
        ),
        MAP_VALUES,
        max_size=4,
    )
)
def test_any_map_loads_or_is_one_line(tmp_path, content):
    path = tmp_path / "fuzz_map.yaml"
    path.write_text(yaml.safe_dump(content))
    try:
        load_map(path)
    except InputError as exc:
        assert "\n" not in str(exc) and str(path) in str(exc), str(exc)


@pytest.mark.parametrize("n", [0, 1, 7, 64])
def test_random_bytes_as_each_kind_of_file_are_one_line(tmp_path, n):
    rng = np.random.default_rng(n)
    m = _map(tmp_path, ["a1", "a2"], sample_rate_hz=1000.0)
    for suffix in (".csv", ".wav", ".npz", ".mcap"):
        path = tmp_path / f"junk{suffix}"
        path.write_bytes(rng.integers(0, 256, n, dtype=np.uint8).tobytes())
        _import(tmp_path, path, m)
