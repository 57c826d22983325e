"""Each package names its public API in its ``__init__``: every name there is importable
from the package, is the object its module defines, and costs nothing until used."""

import importlib
import subprocess
import sys

import pytest

PACKAGES = ("gears", "dsp", "msgs", "runs", "report")


@pytest.mark.parametrize("package", PACKAGES)
def test_every_public_name_is_its_modules_own(package):
    pkg = importlib.import_module(f"planetary_ros.{package}")
    assert pkg.__all__, package
    for name in pkg.__all__:
        value = getattr(pkg, name)
        module = importlib.import_module(value.__module__) if hasattr(value, "__module__") else pkg
        assert getattr(module, name, value) is value, (package, name)
        assert name in dir(pkg)


def test_an_unknown_name_is_an_attribute_error():
    import planetary_ros.gears as gears

    with pytest.raises(AttributeError, match="no attribute 'NoSuchThing'"):
        gears.NoSuchThing  # noqa: B018


def test_a_name_is_imported_only_when_used():
    # Reading a gear set imports the gears package: it must not load the model's compiled
    # kernels (numba) that the simulator needs, as an eager __init__ would.
    code = (
        "import sys\n"
        "from planetary_ros.gears import load_config\n"
        "load_config('rig')\n"
        "assert 'numba' not in sys.modules, 'numba imported'\n"
        "from planetary_ros.gears import Simulator\n"
        "assert 'numba' in sys.modules\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)
