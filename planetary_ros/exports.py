"""A package's public API named in its ``__init__``, each name imported when first used.

``from planetary_ros.gears import Simulator`` should work as rosbags' ``from
rosbags.rosbag2 import Reader`` does, without every import of the package paying for all of
it: reading a config (``planetary_ros.gears.config``) imports the package first, and an
``__init__`` that imported the simulator would compile-load the model's numba kernels into
every command and node that only reads a gear set. :func:`lazy_exports` gives a package its
``__all__`` and a module ``__getattr__`` (PEP 562) that imports a name's module on first use.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any


def lazy_exports(
    package: str, names: Mapping[str, str]
) -> tuple[list[str], Callable[[str], Any], Callable[[], list[str]]]:
    """``__all__``, ``__getattr__`` and ``__dir__`` of ``package``, whose public ``names``
    map to the module (relative to the package) that defines each.

    Returns:
        what the package's ``__init__`` assigns: ``__all__, __getattr__, __dir__ = ...``.
    """
    public = list(names)

    def getattr_(name: str) -> Any:
        module = names.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f"{package}.{module}"), name)
        setattr(importlib.import_module(package), name, value)  # found directly from now on
        return value

    def dir_() -> list[str]:
        return sorted({*public, *vars(importlib.import_module(package))})

    return public, getattr_, dir_
