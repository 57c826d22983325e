"""Fuzzing gear-set files: any value at any key of the rig's config (numbers of every size
and sign, NaN, infinity, strings, lists, nothing), and random bytes as a file. A config
either loads, and then its law and its modes are computed with finite numbers, or it is
refused with one InputError line that names the file; never another exception."""

import math

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planetary_ros.errors import InputError
from planetary_ros.gears.config import load_config
from planetary_ros.gears.modes import natural_modes
from planetary_ros.gears.summary import tuning_summary
from planetary_ros.paths import config_dir

RIG = yaml.safe_load((config_dir() / "rig.yaml").read_text())


def _leaves(node, path=()):
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _leaves(v, (*path, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _leaves(v, (*path, i))
    else:
        yield path


LEAVES = [p for p in _leaves(RIG) if p]

VALUES = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(-1e12, 1e12),
    st.integers(-(10**6), 10**6),
    st.sampled_from([0, 1, -1, 1e-300, 1e300, 0.5, 2, 3, 4]),
    st.text(max_size=8),
    st.none(),
    st.lists(st.integers(0, 5), max_size=3),
)


def _set(data, path, value):
    node = data
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value


def _check(path) -> None:
    try:
        cfg = load_config(path)
    except InputError as exc:
        text = str(exc)
        assert "\n" not in text and (str(path) in text or str(path.resolve()) in text), text
        return
    summary = tuning_summary(cfg, 5)
    assert all(math.isfinite(s["mesh_frequency_hz"]) for s in summary["stages"])
    modes = natural_modes(cfg)
    assert modes and all(math.isfinite(m.frequency_hz) and m.frequency_hz >= 0 for m in modes)


@settings(
    max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(edits=st.lists(st.tuples(st.sampled_from(LEAVES), VALUES), min_size=1, max_size=3))
def test_any_value_at_any_key_loads_or_is_one_line(tmp_path, edits):
    data = yaml.safe_load(yaml.safe_dump(RIG))
    for path, value in edits:
        _set(data, path, value)
    f = tmp_path / "fuzz.yaml"
    f.write_text(yaml.safe_dump(data, allow_unicode=True))
    _check(f)


@settings(
    max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(raw=st.binary(max_size=200))
def test_any_bytes_as_a_config_file_are_one_line(tmp_path, raw):
    f = tmp_path / "bytes.yaml"
    f.write_bytes(raw)
    _check(f)
