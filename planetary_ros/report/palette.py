"""The colours that are not cause colours (report.mark_style owns those): stages, orders,
traces, floors. Plain hex strings and arithmetic, no matplotlib, so the Foxglove layout and
the live view take them without loading a plotting library."""

from __future__ import annotations

#: Stage 1 and stage 2 (order lines, level curves, sweep lines): apart from every cause colour.
STAGE_COLOURS = {1: "#6a3d9a", 2: "#8c564b"}
#: Orders or harmonics of one stage told apart (light to dark, stage 1's hue then 2's).
ORDER_COLOURS = ("#cab2d6", "#9e7cc1", "#6a3d9a", "#3f1f66", "#e3c1a8", "#c49373", "#8c564b")
#: Spectra and time traces, and the two runs of a comparison (A, B).
TRACE_COLOURS = {"trace": "#9e9e9e", "A": "#4d4d4d", "B": "#b8860b"}
#: Differences between two floors (nothing measured on either side): greyed.
FLOOR_COLOUR = "#d9d9d9"


def stage_shade(stage: int, lighten: float) -> str:
    """Stage ``stage``'s colour (:data:`STAGE_COLOURS`) lightened toward white by ``lighten``
    in [0, 1): the harmonics or lines of one stage told apart, never a cause colour."""
    base = STAGE_COLOURS[1 if stage == 1 else 2]
    rgb = [int(base[i : i + 2], 16) for i in (1, 3, 5)]
    return "#" + "".join(f"{round(c + (255 - c) * lighten):02x}" for c in rgb)
