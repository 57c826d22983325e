"""The grammar's check finds each kind of break on a figure made to have it, and nothing on
one that keeps the rules."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from planetary_ros.report import visual_grammar as vg
from planetary_ros.report.mark_style import MARK_COLOUR


def _fig():
    fig, ax = plt.subplots(figsize=(6, 4), dpi=100)
    ax.plot([0, 1], [0, 1], color=vg.TRACE_COLOURS["trace"])
    ax.set_title("a clean panel", fontsize=9)
    ax.tick_params(labelsize=8)
    return fig, ax


def test_a_figure_that_keeps_the_rules_has_no_problem():
    fig, ax = _fig()
    (line,) = ax.plot([0.5], [0.5], "v", color=MARK_COLOUR["tuning"])
    vg.as_cause(line)
    vg.legend(fig, [vg.cause_patch("tuning", "excited, as the law predicts")], top_in=0.1)
    fig.tight_layout(rect=(0, 0, 1, 0.9))
    assert vg.check(fig) == []
    plt.close(fig)


def test_text_outside_the_canvas_is_found():
    fig, ax = _fig()
    ax.text(1.05, 0.5, "a label that runs off the right edge", transform=ax.transAxes, fontsize=9)
    found = vg.check(fig)
    assert any("reaches outside the canvas" in p for p in found), found
    plt.close(fig)


def test_overlapping_texts_are_found():
    fig, ax = _fig()
    ax.text(0.3, 0.5, "first label", fontsize=9)
    ax.text(0.32, 0.5, "second label", fontsize=9)
    found = vg.check(fig)
    assert "texts 'first label' and 'second label' overlap" in found, found
    plt.close(fig)


def test_small_text_is_found():
    fig, ax = _fig()
    ax.text(0.1, 0.1, "tiny", fontsize=6)
    assert "text 'tiny' at 6 pt, under 8" in vg.check(fig)
    plt.close(fig)


def test_a_cause_colour_on_another_artist_is_found():
    fig, ax = _fig()
    ax.plot([0, 1], [1, 0], color=MARK_COLOUR["error"], label="stage 1 order")
    found = vg.check(fig)
    assert any("'stage 1 order' wears the cause colour #1f77b4" in p for p in found), found
    plt.close(fig)


def test_the_legend_wraps_into_rows_that_fit_the_canvas():
    fig, _ = _fig()
    labels = [f"a long legend entry number {k} of many" for k in range(8)]
    handles = [vg.cause_patch("suppressed", x) for x in labels]
    leg = vg.legend(fig, handles, top_in=0.05)
    assert leg._ncols < len(handles)
    assert not [p for p in vg.check(fig) if "outside" in p]
    plt.close(fig)


def test_the_palettes_are_apart_from_the_cause_colours():
    from matplotlib.colors import to_hex

    others = [*vg.STAGE_COLOURS.values(), *vg.ORDER_COLOURS, *vg.TRACE_COLOURS.values()]
    assert not {to_hex(c) for c in others} & vg.CAUSE_COLOURS
    assert len(vg.CAUSE_COLOURS) == 5
