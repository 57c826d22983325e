"""Plots are checked for what they show, in the PNG's own pixels and in the data they drew:
the markers' colours are the class colours, the band holds the signal's energy, no two
labels overlap, and every marked level is the table's (a fixed-frequency FFT beside an
order-tracking analyser reads the 3323 Hz line 4.6 dB low, a fixed band can cut off the
dominant 6 kHz content, and unchecked labels collide near 603-658 Hz)."""

import io
import itertools
import json
import math
import re

import matplotlib.image as mpimg
import numpy as np
import pytest

from planetary_ros.dsp.settings import AnalysisSettings
from planetary_ros.gears.config import load_config
from planetary_ros.report.html_report import render
from planetary_ros.report.mark_style import MARK_COLOUR, UNJUDGED_COLOUR
from planetary_ros.report.plots import compare_figure, figures, spectrum_panels
from planetary_ros.runs.analyse import analyse_bag
from planetary_ros.runs.request import RunRequest
from planetary_ros.runs.simulate import simulate_to_bag
from tests.helpers.cli import REPO, run_cli

MEASURED_LIKE = REPO / "bags" / "rig_measured_like"
LABEL = re.compile(r"^\d+f_m\d([+±-]f_c\d)? \d+ Hz$")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    path = tmp_path_factory.mktemp("plots") / "rig"
    simulate_to_bag(RunRequest(load_config("rig"), duration_s=2.2), path)
    return path


#: The figures' layout is checked on harmonics 1..5, whose lines and labels the tests count;
#: every harmonic in band is drawn by test_plot_files_and_the_report_are_written_and_not_blank.
FIVE = AnalysisSettings(harmonics=5)


@pytest.fixture(scope="module")
def analysed(run):
    return analyse_bag(run, FIVE)


@pytest.fixture(scope="module")
def measured_like():
    return analyse_bag(MEASURED_LIKE, FIVE)


def _rgb(hex_colour: str) -> np.ndarray:
    return np.array([int(hex_colour[i : i + 2], 16) / 255 for i in (1, 3, 5)])


def _entry_level(analysis, member, direction, stage, harmonic):
    e = next(
        e
        for e in analysis.result.entries
        if (e.member, e.stage, e.harmonic) == (member, stage, harmonic)
    )
    return e.judgement(direction).line


@pytest.mark.parametrize("which", ["analysed", "measured_like"])
def test_markers_have_the_class_colours_in_the_png(which, request):
    analysis = request.getfixturevalue(which)
    spectra = figures(analysis)[0]
    img = mpimg.imread(io.BytesIO(spectra.png), format="png")[..., :3]
    assert (img.shape[1], img.shape[0]) == spectra.size_px
    seen = set()
    for p in spectra.panels:
        for m in p.markers:
            x, y = (round(v) for v in m.pixel)
            colour = UNJUDGED_COLOUR if m.mark == "unjudged" else MARK_COLOUR[m.mark]
            # The unjudged 'x' is thin: its centre pixel; the triangles: the centre's 3x3.
            patch = img[y - 1 : y + 2, x - 1 : x + 2].reshape(-1, 3)
            dist = np.min(np.linalg.norm(patch - _rgb(colour), axis=1))
            assert dist < 0.12, (p.title, m.label, colour, patch)
            seen.add(m.mark)
    expected = {"tuning", "suppressed", "unjudged"} | ({"error"} if which != "analysed" else set())
    assert expected <= seen


def test_each_label_names_its_line_and_no_two_labels_overlap(analysed, measured_like):
    for analysis in (analysed, measured_like):
        spectra = figures(analysis)[0]
        w, h = spectra.size_px
        for p in spectra.panels:
            judged = [m for m in p.markers if m.mark != "unjudged"]
            assert len(judged) == 10 and all(LABEL.match(m.label) for m in judged), p.title
            assert len(p.label_boxes) == len(p.markers)
            for (ax0, ay0, ax1, ay1), (bx0, by0, bx1, by1) in itertools.combinations(
                p.label_boxes, 2
            ):
                apart = ax1 <= bx0 or bx1 <= ax0 or ay1 <= by0 or by1 <= ay0
                assert apart, (p.title, (ax0, ay0, ax1, ay1), (bx0, by0, bx1, by1))
            for x0, y0, x1, y1 in p.label_boxes:
                assert 0 <= x0 < x1 <= w and 0 <= y0 < y1 <= h


def _assert_apart(p) -> None:
    for (ax0, ay0, ax1, ay1), (bx0, by0, bx1, by1) in itertools.combinations(p.label_boxes, 2):
        apart = ax1 <= bx0 or bx1 <= ax0 or ay1 <= by0 or by1 <= ay0
        assert apart, (p.title, (ax0, ay0, ax1, ay1), (bx0, by0, bx1, by1))


def test_labels_that_fit_no_row_are_left_out_not_overlapped():
    """Twenty lines within 200 Hz: the rows fill up, the rest go unlabelled, none overlap."""
    from planetary_ros.report.plots import MAX_LABEL_ROWS, Marker, Panel, _draw_spectrum, _stack

    f = np.linspace(0, 8000, 16001)
    a = np.full(f.size, 1e-3)
    markers = []
    for k in range(20):
        fk = 6300 + 10 * k
        a[int(fk * 2)] = 0.1
        markers.append(Marker(fk, 0.1, f"{k + 1}f_m1", f"{k + 1}f_m1-f_c1 {fk:.0f} Hz", "tuning"))
    panel = Panel("crowded", f, a, "m/s^2", markers=markers, xlim=(0.0, 8000.0))
    fig, axes = _stack(1)
    _draw_spectrum(fig, axes[0], panel, db=False)
    assert 0 < len(panel.label_boxes) < len(markers)
    assert len(panel.label_boxes) <= MAX_LABEL_ROWS
    _assert_apart(panel)
    assert all(m.pixel is not None for m in markers)  # every line still marked


def test_the_band_holds_the_signals_energy_and_the_dominant_line_is_named(analysed):
    """The clean rig at 25.6 kHz: most of sun1_acc_x's power is at 9 f_m1 - f_c1 near the
    5992 Hz mode, far above the judged harmonics; the plot reaches it and names it."""
    panels = spectrum_panels(analysed)
    for p in panels:
        spec = analysed.result.spectra[p.channel]
        f = spec.frequency_start_hz + spec.frequency_step_hz * np.arange(spec.amplitude.size)
        power = np.cumsum(spec.amplitude[1:] ** 2)
        judged_top = max(m.frequency_hz for m in p.markers if m.mark != "unjudged")
        assert p.xlim[0] == 0 and p.xlim[1] >= judged_top
        if not p.channel.endswith("encoder"):  # its f^2 quantisation floor runs to Nyquist
            f99 = f[1:][np.searchsorted(power, 0.99 * power[-1])]
            assert p.xlim[1] >= f99, p.title
            assert p.xlim[1] >= f[np.argmax(spec.amplitude)]
    sun1 = next(p for p in panels if p.channel == "sun1_acc_x")
    top = max((m for m in sun1.markers if m.mark == "unjudged"), key=lambda m: m.level)
    assert top.frequency_hz == pytest.approx(5988.5, abs=1.0)
    assert top.label.startswith("9f_m1-f_c1 5988 Hz") and "5992 Hz mode" in top.label


@pytest.mark.parametrize("db", [True, False])
@pytest.mark.parametrize("bag", ["rig_clean", "rig_measured_like"])
def test_the_plotted_level_of_each_judged_line_is_the_tables(bag, db):
    """Where each marker points in the PNG, read back through the drawn y axis, is the
    amplitude `analyse --json` prints for its line, within 0.1 dB; and the spectrum under
    it is the one the analyser judged: its peak at every clear line is within the Hann
    window's scalloping (1.45 dB) of the fitted amplitude."""
    path = MEASURED_LIKE.parent / bag
    out = run_cli("analyse", str(path), "--json", timeout=180)
    table = {
        (h["stage"], h["harmonic"], h["member"]): h for h in json.loads(out.stdout)["harmonics"]
    }
    analysis = analyse_bag(path)
    checked = read_back = 0
    for p in figures(analysis, db=db)[0].panels:
        lo, lo_px, hi, hi_px = p.y_axis_px
        for m in p.markers:
            if not m.from_table:
                continue
            value = lo + (m.anchor[1] - lo_px) * (hi - lo) / (hi_px - lo_px)
            drawn = 10 ** (value / 20) if db else value
            h = table[(m.stage, m.harmonic, p.member)]
            json_amp = h[f"{p.direction}_amplitude"]
            assert abs(20 * math.log10(drawn / json_amp)) < 0.1, (p.title, m.label)
            read_back += 1
            line = _entry_level(analysis, p.member, p.direction, m.stage, m.harmonic)
            if line.snr_db >= 20:
                i = int(np.argmin(np.abs(p.x - m.frequency_hz)))
                peak = p.y[i - 1 : i + 2].max()
                assert abs(20 * math.log10(peak / line.amplitude)) < 1.45, (p.title, m.label)
                checked += 1
    assert checked >= 10 and read_back >= 25


def test_rotation_from_each_suns_own_angle_beside_the_encoders(analysed):
    panels = spectrum_panels(analysed)
    titles = [p.title.split(" |")[0] for p in panels]
    own = (
        "rotation: its own angle {0}_theta (model; marked with the classes judged from the encoder)"
    )
    assert titles == [
        "sun1 translation: housing accelerometer sun1_acc_x",
        "sun1 and sun2 rotation: input encoder (angular acceleration, their shared shaft)",
        "sun1 " + own.format("sun1"),
        "sun2 translation: housing accelerometer sun2_acc_x",
        "sun2 " + own.format("sun2"),
    ]
    own = {p.member: p for p in panels if p.channel.endswith("_theta")}
    assert not np.allclose(own["sun1"].y[: own["sun2"].y.size], own["sun2"].y)
    for p in panels:
        assert "resolution 0.50 Hz, hann, peak amplitude, 2000.0 rpm, order-tracked" in p.title
        assert "window 0.00-2.00 s" in p.title


def test_the_harmonic_bars_show_every_stage_direction_and_harmonic(measured_like):
    bars = figures(measured_like)[1]
    keys = [(p.title.split(":")[0], len(p.markers)) for p in bars.panels]
    # Translation: a bar per sun accelerometer; rotation: one per shaft line.
    assert keys == [
        ("stage 1 translational", 5), ("stage 1 translational", 5),
        ("stage 1 rotational", 5),
        ("stage 2 translational", 5), ("stage 2 translational", 5),
        ("stage 2 rotational", 5),
    ]  # fmt: skip
    error = {
        (m.stage, m.harmonic, p.direction)
        for p in bars.panels
        for m in p.markers
        if m.mark == "error"
    }
    assert error == {(1, 1, "rotational"), (2, 1, "translational")}


def test_db_spectra_are_written_on_request(measured_like, tmp_path):
    out = run_cli("analyse", str(MEASURED_LIKE), "--plots", str(tmp_path), "--db", timeout=180)
    assert out.returncode == 0, out.stderr
    assert {p.name for p in tmp_path.glob("*.png")} == {"spectra.png", "harmonics.png", "time.png"}
    img = mpimg.imread(tmp_path / "spectra.png")
    assert img[..., :3].std() > 0.05


def test_compare_shows_both_runs_named_with_their_markers(analysed, measured_like):
    fig = compare_figure(analysed, measured_like, "runs/a (rig)", "bags/b (rig)")
    spectra = fig.panels[:-1]
    assert [p.title.split(" |")[0] for p in spectra[:2]] == ["A: runs/a (rig)", "B: bags/b (rig)"]
    assert {p.direction for p in spectra} == {"translational", "rotational"}
    assert all(len([m for m in p.markers if m.mark != "unjudged"]) == 10 for p in spectra)
    assert fig.panels[-1].title == "differences"
    assert len(fig.panels[-1].x) == 20  # every (stage, l, member) both judged
    for a, b in zip(spectra[::2], spectra[1::2], strict=True):  # one y scale for A and B
        assert (a.y_axis_px[0], a.y_axis_px[2]) == (b.y_axis_px[0], b.y_axis_px[2])
    for p in spectra:
        _assert_apart(p)


def test_plot_files_and_the_report_are_written_and_not_blank(run, tmp_path):
    out = run_cli(
        "analyse",
        str(run),
        "--plots",
        str(tmp_path / "plots"),
        "--report",
        str(tmp_path / "report.html"),
        timeout=180,
    )
    assert out.returncode == 0, out.stderr
    for name in ("spectra.png", "harmonics.png", "time.png"):
        img = mpimg.imread(tmp_path / "plots" / name)
        assert img.shape[0] > 500 and img.shape[1] > 800
        assert img[..., :3].std() > 0.05  # not a blank canvas
    html = (tmp_path / "report.html").read_text()
    assert html.count("data:image/png;base64,") == 3  # self-contained
    # Every column of the verdict table is explained under it.
    for column in ("Score:", "Direction score:", "Best alternative:", "margin:"):
        assert column in html, column
    # Every harmonic in band, 15 and 16 a family: 62 rows, every one as the law says.
    assert html.count("<tr class='ok'>") == 62
    assert "Verdict on the law: <b>confirmed</b>" in html
    assert html.count("<td class='confirmed'>confirmed</td>") == 4  # 2 stages x 2 directions
    # 9 f_m1 - f_c1 by the 5992 Hz mode, most of sun 1's power, is judged now; the CLI
    # says what share of each judged spectrum the judged lines hold.
    text = run_cli("analyse", str(run), timeout=180).stdout
    share = re.search(r"sun1_acc_x: the judged lines hold (\d+) % of its power", text)
    assert share and int(share.group(1)) >= 95
    assert "9f_m1-f_c1" not in text.split("not judged")[1].split("sun2_acc_x")[0]


def test_report_sets_error_excited_lines_apart_as_the_paper_does(measured_like):
    """bags/rig_measured_like: the l = 1 lines that gear errors excite are marked as such
    (their own colour, as the paper's Fig. 16b), and the law is not contradicted."""
    page = render(measured_like, [], "rig_measured_like")
    assert page.count(f"<b style='color:{MARK_COLOUR['error']}'>err</b>") == 4
    assert "Verdict on the law: <b>contradicted</b>" not in page
    assert page.count("<td class='confirmed'>confirmed</td>") >= 3


def test_compare_plots_a_figure(run, tmp_path):
    out = run_cli("compare", str(run), str(MEASURED_LIKE), "--plots", str(tmp_path), timeout=180)
    assert out.returncode == 0, out.stderr
    assert mpimg.imread(tmp_path / "compare.png")[..., :3].std() > 0.05
    assert "dT dB, dR dB: level of B minus A" in out.stdout.replace("\n", " ")


def test_time_view_shows_the_accelerometers_first_mesh_periods(analysed):
    time_fig = figures(analysed)[2]
    for p in time_fig.panels:
        assert p.x[-1] == pytest.approx(6 / 602.88 * 1e3, rel=0.01)  # 6 periods of mesh 2
        assert np.ptp(p.y) > 0
        assert "RMS" in p.title and "peak" in p.title


@pytest.mark.parametrize("sample", ["rig_clean", "rig_measured_like"])
@pytest.mark.parametrize("settings", [FIVE, AnalysisSettings()], ids=["l1-5", "every-harmonic"])
def test_the_harmonic_bars_keep_the_visual_grammar(sample, settings):
    """No text outside the canvas or over another, none under 8 pt, the cause colours on
    the bars only (report.visual_grammar.check, on the figure as saved)."""
    from planetary_ros.report.plots import harmonics_figure

    fig = harmonics_figure(analyse_bag(REPO / "bags" / sample, settings))
    assert fig.problems == []


def test_the_time_view_draws_the_band_limited_signal_through_its_samples():
    """A line at 0.45 of the sample rate, drawn sample to sample, zigzags under its own
    amplitude; the curve time.png draws passes through every sample and reaches it."""
    from planetary_ros.report.plots import TIME_UPSAMPLING, _band_limited

    fs, amplitude = 12800.0, 0.8
    t = np.arange(4000) / fs
    x = amplitude * np.sin(2 * np.pi * 0.45 * fs * t + 0.3)
    dense = _band_limited(x, 2000, TIME_UPSAMPLING)
    assert dense.size == 1999 * TIME_UPSAMPLING + 1
    assert np.max(np.abs(dense[::TIME_UPSAMPLING] - x[:2000])) < 0.01 * amplitude
    inner = dense[400:-400]
    for k in range(0, inner.size - 8 * 64, 8 * 64):  # every 64 samples (5 ms)
        assert np.max(np.abs(inner[k : k + 8 * 64])) == pytest.approx(amplitude, rel=0.01)


@pytest.mark.parametrize("sample", ["rig_clean", "rig_measured_like"])
def test_the_time_view_keeps_the_visual_grammar_and_one_number_format(sample):
    from planetary_ros.report.plots import time_figure

    fig = time_figure(analyse_bag(REPO / "bags" / sample))
    assert fig.problems == []
    for p in fig.panels:  # three significant digits, trailing zeros kept ("0.800")
        peak = re.search(r"window peak (\S+),", p.title).group(1)
        assert len(peak.replace(".", "").lstrip("0")) == 3, p.title
