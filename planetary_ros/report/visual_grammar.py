"""The visual grammar every figure keeps to (docs/figures.md, "Visual grammar"), and the
check of a drawn figure against it.

- Cause colours (report.mark_style: excited as the law predicts, against it, suppressed,
  missing, indeterminate) mean a judged line's class and nothing else: an artist that
  wears one is a cause artist (:func:`as_cause`); stages, orders, runs and traces take
  their colours from :data:`STAGE_COLOURS`, :data:`ORDER_COLOURS` and :data:`TRACE_COLOURS`.
- No text under :data:`MIN_FONT_PT` at the saved size.
- No legend, title or label outside the canvas, and no two texts over each other.
- A label left out is said (:func:`dropped_note`); an empty panel says why (:func:`empty`).

:func:`check` lists what a figure breaks of it once drawn, as sentences; a figure's
:class:`planetary_ros.report.plots.Figure` carries the list, and the tests hold every
figure kind to an empty one. Saving never fails on it: a picture that breaks a rule is
still the best one the data allow, and the list says where.
"""

from __future__ import annotations

import copy
import io
import itertools
import math

import matplotlib
import matplotlib.transforms

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.artist import Artist
from matplotlib.collections import Collection
from matplotlib.colors import to_hex
from matplotlib.figure import Figure as MplFigure
from matplotlib.legend import Legend
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.text import Text

from planetary_ros.report.mark_style import MARK_COLOUR
from planetary_ros.report.palette import (  # noqa: F401  (the grammar's palettes, one import)
    FLOOR_COLOUR,
    ORDER_COLOURS,
    STAGE_COLOURS,
    TRACE_COLOURS,
    stage_shade,
)

#: The smallest text at the saved size [pt].
MIN_FONT_PT = 8.0
#: The five cause colours (report.mark_style), which nothing but a cause artist wears.
CAUSE_COLOURS = frozenset(to_hex(c) for c in MARK_COLOUR.values())
_CAUSE_GID = "cause"
#: Overlap tolerated between two texts' boxes [px]: anti-aliasing, not a collision.
_OVERLAP_PX = 1.0


def as_cause(*artists: Artist) -> None:
    """Mark artists as cause artists: they may wear a cause colour."""
    for a in artists:
        a.set_gid(_CAUSE_GID)
        arrow = getattr(a, "arrow_patch", None)  # an annotation's leader
        if arrow is not None:
            arrow.set_gid(_CAUSE_GID)


def dropped_note(
    ax: matplotlib.axes.Axes, dropped: int, what: str = "labels", corner: str = "right"
) -> Text | None:
    """Say, in the panel's lower ``corner`` ("right" or "left"), how many labels did not
    fit (none: nothing)."""
    if dropped <= 0:
        return None
    x, ha = (0.995, "right") if corner == "right" else (0.005, "left")
    return ax.text(
        x,
        0.02,
        f"{dropped} {what} left out: no room",
        transform=ax.transAxes,
        ha=ha,
        va="bottom",
        fontsize=MIN_FONT_PT,
        color="0.35",
        zorder=6,
        bbox={"facecolor": "white", "edgecolor": "none", "pad": 0.5},
    )


def empty(ax: matplotlib.axes.Axes, why: str) -> None:
    """An empty panel that says why, with no axes that pretend to a scale."""
    ax.set_xticks([])
    ax.set_yticks([])
    ax.text(
        0.5,
        0.5,
        why,
        transform=ax.transAxes,
        ha="center",
        va="center",
        fontsize=MIN_FONT_PT + 1,
        color="0.35",
        wrap=True,
    )


def _legend_columns(fig: MplFigure, labels: list[str], fontsize: float) -> int:
    """How many legend entries a row holds so that the rows fit the figure's width."""
    renderer = fig.canvas.get_renderer()
    width = fig.bbox.width * 0.98
    px_per_pt = fig.dpi / 72.0
    probe = [fig.text(0, 0, label, fontsize=fontsize) for label in labels]
    # handle (2 em), its pad (0.8 em) and the spacing to the next column (2 em)
    widths = [t.get_window_extent(renderer).width + 4.8 * fontsize * px_per_pt for t in probe]
    for t in probe:
        t.remove()
    ncol = len(labels)
    while ncol > 1:
        rows = [widths[i : i + ncol] for i in range(0, len(widths), ncol)]
        cols = [max(r[c] for r in rows if c < len(r)) for c in range(ncol)]
        if sum(cols) <= width:
            break
        ncol -= 1
    return max(ncol, 1)


def legend_rows(width_in: float, handles: list[Artist], fontsize: float = MIN_FONT_PT) -> int:
    """How many rows :func:`legend` takes for these handles on a figure ``width_in`` wide
    (laid out on a scratch figure), so a figure can leave the room before its panels are."""
    if not handles:
        return 0
    scratch = plt.figure(figsize=(width_in, 2.0), dpi=100)
    try:
        leg = legend(scratch, [copy.copy(h) for h in handles], top_in=0.0, fontsize=fontsize)
        ncol = leg._ncols
    finally:
        plt.close(scratch)
    return math.ceil(len(handles) / ncol)


#: One legend row's height [in] at :data:`MIN_FONT_PT` (the text and the row spacing).
LEGEND_ROW_IN = 0.2


def legend(
    fig: MplFigure,
    handles: list[Artist],
    *,
    top_in: float,
    fontsize: float = MIN_FONT_PT,
) -> Legend:
    """The figure's legend as rows under its title, ``top_in`` inches from the top: as many
    entries a row as fit the figure's width, so none runs off the canvas (the rows it takes:
    :func:`legend_rows`); a handle marked with :func:`as_cause` stays one in the legend."""
    ncol = _legend_columns(fig, [h.get_label() for h in handles], fontsize)
    renderer = fig.canvas.get_renderer()
    while True:  # the estimate, then as measured: a row narrower until the legend fits
        leg = fig.legend(
            handles=handles,
            loc="upper center",
            ncol=ncol,
            fontsize=fontsize,
            bbox_to_anchor=(0.5, 1 - top_in / fig.get_figheight()),
            frameon=False,
            borderaxespad=0.0,
        )
        if ncol == 1 or leg.get_window_extent(renderer).width <= fig.bbox.width * 0.98:
            break
        leg.remove()
        ncol -= 1
    for source, drawn in zip(handles, leg.legend_handles, strict=False):
        if source.get_gid() == _CAUSE_GID and drawn is not None:
            as_cause(drawn)
    return leg


def wrap(fig: MplFigure, text: str, fontsize: float, width_px: float | None = None) -> str:
    """``text`` broken at spaces into lines that each fit ``width_px`` (default: 98 % of the
    figure's width) at ``fontsize``, so a long title wraps rather than runs off."""
    renderer = fig.canvas.get_renderer()
    width = fig.bbox.width * 0.98 if width_px is None else width_px
    probe = fig.text(0, 0, "", fontsize=fontsize)

    def fits(line: str) -> bool:
        probe.set_text(line)
        return probe.get_window_extent(renderer).width <= width

    lines: list[str] = []
    try:
        for paragraph in text.split("\n"):
            line = ""
            for word in paragraph.split(" "):
                candidate = f"{line} {word}" if line else word
                if line and not fits(candidate):
                    lines.append(line)
                    line = word
                else:
                    line = candidate
            lines.append(line)
    finally:
        probe.remove()
    return "\n".join(lines)


def place_apart(wanted: list[float], size: float, lo: float, hi: float) -> list[float | None]:
    """Positions along one axis for labels ``size`` long that want to be at ``wanted``
    (display px): none closer to another than ``size``, all within [lo, hi], each as near
    its wish as the others allow (pushed up from below, then down from the top); where
    they cannot all fit, every so many is left out (None: say so with :func:`dropped_note`)."""
    order = sorted(range(len(wanted)), key=lambda k: wanted[k])
    room = int((hi - lo) // size) if hi > lo else 0
    if len(order) > room:  # keep an even spread of them
        keep = {order[round(j * (len(order) - 1) / max(room - 1, 1))] for j in range(room)}
        order = [i for i in order if i in keep]
    at = [float(wanted[i]) for i in order]
    for j in range(len(at)):
        floor = lo + size / 2 if j == 0 else at[j - 1] + size
        at[j] = max(at[j], floor)
    for j in range(len(at) - 1, -1, -1):
        ceiling = hi - size / 2 if j == len(at) - 1 else at[j + 1] - size
        at[j] = min(at[j], ceiling)
    out: list[float | None] = [None] * len(wanted)
    for i, y in zip(order, at, strict=True):
        out[i] = y
    return out


class Room:
    """Texts put where they clear every text put before (and the axes' frame): a label
    that finds no free place among a few tried around its point is not drawn."""

    #: Offsets tried around the point [pt]: above, below, right, left.
    OFFSETS = (
        (0, 6, "center", "bottom"),
        (0, -6, "center", "top"),
        (6, 0, "left", "center"),
        (-6, 0, "right", "center"),
    )

    def __init__(self, fig: MplFigure) -> None:
        self.fig = fig
        self.boxes: list = []

    def put(self, ax: matplotlib.axes.Axes, x: float, y: float, text: str, **kwargs) -> bool:
        """Draw ``text`` near (x, y) in data units where it is free; False where not."""
        renderer = self.fig.canvas.get_renderer()
        frame = ax.get_window_extent(renderer)
        for dx, dy, ha, va in self.OFFSETS:
            t = ax.annotate(
                text,
                (x, y),
                xytext=(dx, dy),
                textcoords="offset points",
                ha=ha,
                va=va,
                zorder=6,
                bbox={"facecolor": "white", "edgecolor": "none", "pad": 0.2, "alpha": 0.8},
                **kwargs,
            )
            t.update_positions(renderer)  # an annotation places its text when drawn
            b = Text.get_window_extent(t, renderer)
            inside = b.x0 >= frame.x0 and b.x1 <= frame.x1 and b.y0 >= frame.y0 and b.y1 <= frame.y1
            if inside and not any(b.overlaps(o) for o in self.boxes):
                self.boxes.append(b)
                return True
            t.remove()
        return False

    def note(self, ax: matplotlib.axes.Axes, dropped: int, what: str = "labels") -> None:
        """:func:`dropped_note` in the first corner of ``ax`` free of the texts put."""
        if dropped <= 0:
            return
        renderer = self.fig.canvas.get_renderer()
        text = f"{dropped} {what} left out: no room"
        for x, y, ha, va in (
            (1, 0, "right", "bottom"),
            (0, 0, "left", "bottom"),
            (1, 1, "right", "top"),
            (0, 1, "left", "top"),
        ):
            t = ax.annotate(
                text,
                (x, y),
                xycoords="axes fraction",
                textcoords="offset points",
                xytext=(3 - 6 * x, 3 - 6 * y),
                ha=ha,
                va=va,
                fontsize=MIN_FONT_PT,
                color="0.35",
                zorder=6,
                bbox={"facecolor": "white", "edgecolor": "none", "pad": 0.5},
            )
            t.update_positions(renderer)
            b = Text.get_window_extent(t, renderer)
            if not any(b.overlaps(o) for o in self.boxes):
                self.boxes.append(b)
                return
            t.remove()
        dropped_note(ax, dropped, what)


def end_labels(
    ax: matplotlib.axes.Axes, ends: list[tuple[float, str, str]], fontsize: float = MIN_FONT_PT
) -> tuple[list[str], int]:
    """Name lines in the right margin of ``ax`` at their last value: ``ends`` are (y in data
    units, text, colour); the names spread apart (:func:`place_apart`), those without room
    left out. Returns the names drawn and how many were left out."""
    ax.autoscale_view()  # the limits the data set, for the names' places
    box = ax.get_window_extent(ax.figure.canvas.get_renderer())
    at = place_apart(
        [ax.transData.transform((0, y))[1] for y, _, _ in ends],
        fontsize * ax.figure.dpi / 72 * 1.3,
        box.y0,
        box.y1,
    )
    margin = matplotlib.transforms.blended_transform_factory(ax.transAxes, ax.transData)
    drawn = []
    for (_, text, colour), y in zip(ends, at, strict=True):
        if y is not None:
            yd = ax.transData.inverted().transform((0, y))[1]
            ax.text(
                1.01,
                yd,
                text,
                transform=margin,
                fontsize=fontsize,
                color=colour,
                ha="left",
                va="center",
            )
            drawn.append(text)
    return drawn, sum(y is None for y in at)


def cause_patch(mark: str, label: str, **kwargs) -> Patch:
    """A legend handle of a cause colour."""
    p = Patch(color=MARK_COLOUR[mark], label=label, **kwargs)
    as_cause(p)
    return p


# -- the check ----------------------------------------------------------------------------


def _drawn_texts(fig: MplFigure) -> list[Text]:
    """Draw ``fig`` and return the texts it drew (a tick label beyond the axis' view, or a
    text clipped away, is an artist too but not on the picture)."""
    drawn: dict[int, Text] = {}
    original = Text.draw

    def record(self: Text, renderer) -> None:
        if self.get_visible() and self.get_text().strip():
            drawn[id(self)] = self
        return original(self, renderer)

    Text.draw = record
    try:
        fig.canvas.draw()
    finally:
        Text.draw = original
    return list(drawn.values())


def _is_cause(a: Artist) -> bool:
    return a.get_gid() == _CAUSE_GID


def _colours(a: Artist) -> set[str]:
    """The colours an artist paints with (fully transparent ones left out)."""
    out: set[str] = set()

    def add(c) -> None:
        try:
            rgba = matplotlib.colors.to_rgba(c)
        except (ValueError, TypeError):
            return
        if rgba[3] > 0:
            out.add(to_hex(rgba))

    if isinstance(a, Line2D):
        if a.get_linestyle() not in ("None", "none", "") and a.get_linewidth() > 0:
            add(a.get_color())
        if a.get_marker() not in (None, "None", "none", ""):
            add(a.get_markerfacecolor())
            add(a.get_markeredgecolor())
    elif isinstance(a, Patch):
        add(a.get_facecolor())
        if a.get_linewidth() > 0:
            add(a.get_edgecolor())
    elif isinstance(a, Collection):
        for c in itertools.chain(a.get_facecolors(), a.get_edgecolors()):
            add(c)
    elif isinstance(a, Text):
        add(a.get_color())
    return out


def check(fig: MplFigure) -> list[str]:
    """What ``fig`` breaks of the grammar, drawn as it will be saved: text outside the
    canvas, two texts over each other, text under :data:`MIN_FONT_PT`, a cause colour on
    an artist that is not a cause artist."""
    texts = _drawn_texts(fig)
    renderer = fig.canvas.get_renderer()
    canvas = fig.bbox
    problems: list[str] = []
    boxes = []
    for t in texts:
        name = repr(t.get_text()[:40])
        if t.get_fontsize() < MIN_FONT_PT - 1e-6:
            problems.append(f"text {name} at {t.get_fontsize():g} pt, under {MIN_FONT_PT:g}")
        box = Text.get_window_extent(t, renderer)  # an annotation's text, not its leader
        if (
            box.x0 < canvas.x0 - 0.5
            or box.y0 < canvas.y0 - 0.5
            or box.x1 > canvas.x1 + 0.5
            or box.y1 > canvas.y1 + 0.5
        ):
            problems.append(f"text {name} reaches outside the canvas")
        boxes.append((name, box))
    for (n1, b1), (n2, b2) in itertools.combinations(boxes, 2):
        dx = min(b1.x1, b2.x1) - max(b1.x0, b2.x0)
        dy = min(b1.y1, b2.y1) - max(b1.y0, b2.y0)
        if dx > _OVERLAP_PX and dy > _OVERLAP_PX:
            problems.append(f"texts {n1} and {n2} overlap")
    for a in fig.findobj(lambda x: isinstance(x, (Line2D, Patch, Collection, Text))):
        if not a.get_visible() or a is fig.patch or _is_cause(a):
            continue
        used = _colours(a) & CAUSE_COLOURS
        if used:
            what = a.get_text()[:30] if isinstance(a, Text) else a.get_label()
            problems.append(f"{type(a).__name__} {what!r} wears the cause colour {sorted(used)[0]}")
    return problems


def save(fig: MplFigure, dpi: int) -> tuple[bytes, list[str]]:
    """The figure as PNG bytes, with what it breaks of the grammar; the figure is closed."""
    problems = check(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    plt.close(fig)
    return buf.getvalue(), problems
