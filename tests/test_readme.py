"""The README stands on its own: its layout section names exactly the package's folders and
top-level modules, and its notebook example runs."""

import re
import subprocess
import sys
import tomllib

from tests.helpers.cli import REPO

README = (REPO / "README.md").read_text()


def _section(title: str) -> str:
    return README.split(f"\n## {title}\n", 1)[1].split("\n## ", 1)[0]


def test_the_layout_names_every_package_folder_and_module_and_no_other():
    listed = set(re.findall(r"^(planetary_ros/[\w.]+/?)", _section("Layout"), re.MULTILINE))
    package = REPO / "planetary_ros"
    actual = {
        f"planetary_ros/{p.name}/" for p in package.iterdir() if (p / "__init__.py").is_file()
    }
    actual |= {
        f"planetary_ros/{p.name}"
        for p in package.glob("*.py")
        if p.name not in ("__init__.py", "__main__.py")
    }
    assert listed == actual


def test_the_layout_lists_the_layers_in_the_order_the_contracts_enforce():
    contracts = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["importlinter"]
    layers = next(c for c in contracts["contracts"] if c["id"] == "layers")["layers"]
    folders = [n for layer in layers for n in re.findall(r"planetary_ros\.(\w+)", layer)]
    listed = re.findall(r"^planetary_ros/(\w+)", _section("Layout"), re.MULTILINE)
    assert [f for f in listed if f in folders] == folders


def _notebook() -> str:
    return _section("In a notebook, without ROS").split("```python\n", 1)[1].split("```", 1)[0]


def test_the_notebook_example_runs():
    code = _notebook()
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=REPO, timeout=300
    )
    assert out.returncode == 0, out.stderr
    assert "True" in out.stdout.splitlines()[-1]


def test_the_notebook_example_imports_each_package_by_its_face():
    """A user imports ``from planetary_ros.gears import ...``, never a module deeper."""
    ours = [
        ln.split()[1]
        for ln in _notebook().splitlines()
        if ln.startswith("from planetary_ros") or ln.startswith("import planetary_ros")
    ]
    assert ours, "the example imports nothing of ours"
    assert all(m.count(".") == 1 for m in ours), ours


def test_no_document_holds_an_unfilled_template():
    """A figure pasted as ``{table}`` or ``{t['right']}`` instead of its value is a bug."""
    pattern = re.compile(r"\{[a-z_]+(\[[^\]]*\])*(\.get\([^)]*\))?\}")
    for path in [REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))]:
        found = pattern.findall(path.read_text())
        assert not pattern.search(path.read_text()), f"{path.name}: {found[:3]}"
