"""How every picture colours a judged line: one colour and one legend label per mark class
(dsp.judged_spectra.MARKS), shared by the PNG figures, the HTML report and the Foxglove
layout, so a green line means the same everywhere. Error-excited lines are blue, as the
paper's Fig. 16b sets them apart from the tuning-excited ones."""

from __future__ import annotations

#: (mark, colour, legend label), in the order the Spectrum message carries the arrays.
MARK_STYLE = (
    ("tuning", "#2ca02c", "excited, as the law predicts"),
    ("error", "#1f77b4", "excited against the law (gear errors)"),
    ("suppressed", "#7f7f7f", "suppressed, as predicted"),
    ("missing", "#d62728", "predicted excited, missing"),
    ("undecided", "#ff7f0e", "indeterminate"),
)
MARK_COLOUR = {mark: colour for mark, colour, _ in MARK_STYLE}
MARK_LABEL = {mark: label for mark, _, label in MARK_STYLE}
#: The spectrum under the marks, and the strongest lines the analysis did not judge.
SPECTRUM_COLOUR = "#9e9e9e"
UNJUDGED_COLOUR = "#9467bd"
UNJUDGED_LABEL = "strongest lines not judged"
