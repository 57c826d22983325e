"""Repair the interpreter paths baked into the ROS 2 Jazzy wheels' CMake exports.

The wheels are built under manylinux, so their exported CMake targets name the builder's
interpreter (``/opt/python/cp311-cp311/include/python3.11`` and its numpy include
directory). CMake refuses targets that include non-existent paths, so an interface package
cannot configure until those strings point at this interpreter. The rewrite is idempotent:
a file already repaired has nothing left to replace.

Usage: python tools/repair_ros_cmake.py PREFIX
"""

from __future__ import annotations

import re
import sys
import sysconfig
from pathlib import Path

import numpy

# The builder's interpreter root, for any CPython minor version the wheels were built for.
_BUILDER = re.compile(r"/opt/python/cp3\d+-cp3\d+")


def repair(prefix: Path) -> int:
    """Rewrite builder paths in every ``*.cmake`` file under ``prefix/share``.

    Returns:
        The number of files changed.
    """
    include_dir = sysconfig.get_paths()["include"]
    numpy_include = numpy.get_include()
    builder_numpy = re.compile(
        _BUILDER.pattern + r"/lib/python3\.\d+/site-packages/numpy/_?core/include"
    )
    builder_include = re.compile(_BUILDER.pattern + r"/include/python3\.\d+")
    changed = 0
    for path in (prefix / "share").rglob("*.cmake"):
        text = path.read_text(encoding="utf-8", errors="surrogateescape")
        if "/opt/python/cp3" not in text:
            continue
        new = builder_numpy.sub(numpy_include, text)
        new = builder_include.sub(include_dir, new)
        if new != text:
            path.write_text(new, encoding="utf-8", errors="surrogateescape")
            changed += 1
    return changed


def main() -> int:
    if len(sys.argv) != 2:
        print("usage: repair_ros_cmake.py PREFIX", file=sys.stderr)
        return 2
    n = repair(Path(sys.argv[1]))
    print(f"repair_ros_cmake: {n} CMake file(s) repaired")
    return 0


if __name__ == "__main__":
    sys.exit(main())
