"""Foxglove's own decoders as a test client (tools/foxglove/decode.mjs, Node).

``assert_foxglove_reads(bag)`` decodes every message of a bag with @mcap/core,
@foxglove/rosmsg and @foxglove/rosmsg2-serialization, then holds the counts and each
topic's first message against what this project's reader decodes. It never skips: `make
test` (`make setup-test`) installs Node's packages, and a machine without Node fails the
test loudly.
"""

from __future__ import annotations

import dataclasses
import json
import math
import shutil
import subprocess
from pathlib import Path
from typing import Any

import numpy as np

from planetary_ros.bag import BagReader
from tests.helpers.cli import REPO

DECODER = REPO / "tools" / "foxglove" / "decode.mjs"
ITEMS = 64  # the decoder lists at most this many items of an array


def node_binary() -> str:
    """Node.js, with Foxglove's packages installed beside the clients (never a skip)."""
    node = shutil.which("node")
    assert node, "node not found: `make setup-test` installs Node.js (tools/setup.sh node)"
    assert (DECODER.parent / "node_modules").is_dir(), "run `make setup-test` (npm ci)"
    return node


def run_client(script: Path, *args: str, timeout: float = 120) -> tuple[int, dict[str, Any]]:
    """Run one of tools/foxglove's Node scripts: its exit status and the JSON it printed."""
    out = subprocess.run(
        [node_binary(), str(script), *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )
    assert out.stdout, out.stderr
    return out.returncode, json.loads(out.stdout)


def foxglove_decode(bag: Path, all_of: str | None = None) -> dict[str, Any]:
    code, got = run_client(DECODER, str(bag), *(["--all", all_of] if all_of else []))
    assert code == 0 and not got["errors"], got["errors"][:5]
    return got


def _same(ours: Any, theirs: Any, where: str) -> None:
    if dataclasses.is_dataclass(ours):
        # ROS 2 field names are lower case and constants upper case (rosbags keeps both, and
        # its own __msgtype__); a decoded message holds the fields alone.
        names = [f.name for f in dataclasses.fields(ours)]
        for name in (n for n in names if not n.startswith("__") and not n.isupper()):
            assert name in theirs, f"{where}.{name}: not decoded by Foxglove"
            _same(getattr(ours, name), theirs[name], f"{where}.{name}")
    elif isinstance(ours, np.ndarray):
        values = ours.reshape(-1)[:ITEMS].tolist()
        _same(values, theirs, where)
    elif isinstance(ours, (list, tuple)):
        assert len(theirs) == min(len(ours), ITEMS), f"{where}: {len(theirs)} items"
        for i, (a, b) in enumerate(zip(ours, theirs, strict=False)):
            _same(a, b, f"{where}[{i}]")
    elif isinstance(ours, float):
        if math.isnan(ours):
            assert theirs == "NaN", f"{where}: {theirs!r} for NaN"
        else:
            assert float(theirs) == ours, f"{where}: {theirs!r} != {ours!r}"
    elif isinstance(ours, bool) or ours is None:
        assert theirs == ours, f"{where}: {theirs!r} != {ours!r}"
    elif isinstance(ours, int):
        assert int(theirs) == ours, f"{where}: {theirs!r} != {ours!r}"
    else:
        assert theirs == ours, f"{where}: {theirs!r} != {ours!r}"


def assert_foxglove_reads(bag: Path) -> dict[str, Any]:
    """Foxglove decodes every message of ``bag``: the same topics and counts as this
    project's reader, and each topic's first message field for field."""
    got = foxglove_decode(bag)
    reader = BagReader(bag)
    assert set(got["topics"]) == set(reader.topics)
    for topic, info in reader.topics.items():
        decoded = got["topics"][topic]
        assert decoded["count"] == info.message_count, topic
        assert (decoded["schema_encoding"], decoded["message_encoding"]) == ("ros2msg", "cdr")
        first = next(iter(reader.messages([topic])), None)
        if first is not None:
            _same(reader.decode(first), decoded["first"], topic)
    return got
