"""The HTML report as a user sees it: opened in headless Chromium (Debian's chromium, which
`make test` installs where it is missing) in a 1280 px wide window. The page loads inside
an iframe of a probe page whose script reads what the browser laid out: every image
decoded (a broken data URI decodes to nothing), and the page no wider than the window (no
sideways scrolling). The probe is shown to catch both faults on spoilt copies of the
report."""

import json
import re
import shutil
import subprocess

import matplotlib.image as mpimg
import pytest

from tests.helpers.cli import REPO, run_cli

WIDTH_PX = 1280

PROBE = """<!doctype html><html><body style="margin:0">
<iframe id="f" src="{page}" style="width:{width}px;height:900px;border:0"></iframe>
<pre id="out">pending</pre>
<script>
document.getElementById("f").addEventListener("load", () => {{
  const d = document.getElementById("f").contentDocument;
  const images = [...d.images].map(i => ({{
    alt: i.alt, complete: i.complete, width: i.naturalWidth, height: i.naturalHeight,
    shown: i.getBoundingClientRect().width}}));
  document.getElementById("out").textContent = JSON.stringify({{
    scrollWidth: d.documentElement.scrollWidth, clientWidth: d.documentElement.clientWidth,
    images: images}});
}});
</script></body></html>
"""


def _chromium() -> str:
    found = shutil.which("chromium")
    if found is None:
        pytest.fail("chromium not found: `make setup-test` installs it (tools/setup.sh browser)")
    return found


def _run(args: list[str], tmp_path) -> subprocess.CompletedProcess:
    profile = f"--user-data-dir={tmp_path / 'profile'}"
    base = [
        _chromium(),
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--hide-scrollbars",
        profile,
        "--allow-file-access-from-files",
    ]
    return subprocess.run(base + args, capture_output=True, text=True, timeout=120, check=False)


def _layout(page, tmp_path) -> dict:
    """What Chromium laid out for ``page`` in a WIDTH_PX wide frame."""
    probe = page.parent / f"probe_{page.stem}.html"
    probe.write_text(PROBE.format(page=page.name, width=WIDTH_PX))
    out = _run(["--virtual-time-budget=15000", "--dump-dom", probe.as_uri()], tmp_path)
    found = re.search(r'<pre id="out">(.*?)</pre>', out.stdout, re.S)
    assert found and found.group(1) != "pending", out.stderr[-2000:]
    return json.loads(found.group(1).replace("&quot;", '"').replace("&amp;", "&"))


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    done = run_cli(
        "analyse",
        str(REPO / "bags" / "rig_measured_like"),
        "--report",
        str(out / "r.html"),
        timeout=180,
    )
    assert done.returncode == 0, done.stderr
    return out / "r.html"


def test_the_report_shows_every_image_and_fits_1280_px(report, tmp_path):
    layout = _layout(report, tmp_path)
    assert [i["alt"] for i in layout["images"]] == ["spectra.png", "harmonics.png", "time.png"]
    for image in layout["images"]:
        assert image["complete"] and image["width"] >= 1000 and image["height"] >= 500, image
        assert image["shown"] <= WIDTH_PX
    assert layout["scrollWidth"] <= layout["clientWidth"], layout
    shot = tmp_path / "shot.png"
    out = _run(
        [f"--window-size={WIDTH_PX},3000", f"--screenshot={shot}", report.as_uri()], tmp_path
    )
    assert shot.exists(), out.stderr[-2000:]
    img = mpimg.imread(shot)
    assert img.shape[1] == WIDTH_PX and img[..., :3].std() > 0.05


def test_the_probe_sees_a_broken_image_and_a_page_too_wide(report, tmp_path):
    page = report.read_text()
    broken = report.parent / "broken.html"
    broken.write_text(
        re.sub(r"data:image/png;base64,[^']+", "data:image/png;base64,AAAA", page, count=1)
    )
    images = _layout(broken, tmp_path)["images"]
    assert images[0]["width"] == 0 and images[1]["width"] > 0
    wide = report.parent / "wide.html"
    wide.write_text(
        page.replace("<h2>Figures</h2>", "<pre>" + "x" * 400 + "</pre><h2>Figures</h2>")
    )
    layout = _layout(wide, tmp_path)
    assert layout["scrollWidth"] > layout["clientWidth"]
