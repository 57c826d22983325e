"""The one table of judged harmonics that ``analyse``, the live view and the HTML report show:
the same columns, in the same order, under the same names, with the same legend.

A row is one (mesh family, harmonic, member): where the line sits, what the law predicts and
what was measured in each direction, why they differ (the cause), the amplitudes with their
units and how far each stands over its floor. Numbers are in fixed-width engineering notation
(mantissa 1..999, exponent a multiple of 3) so that 0.0879 and 8.65e-07 line up in one column
and no cell is ever cut. The narrow layout fits an 80-column terminal; the wide one adds the
depths and channels at its end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from planetary_ros.dsp.channels import rotational_unit

if TYPE_CHECKING:  # the live view prints this table without the analysis' imports
    from planetary_ros.dsp.analysis import Entry

#: Cause codes in the table (the words stay in JSON and messages).
CAUSE_CODE = {
    "tuning": "tun",
    "error": "err",
    "missing": "mis",
    "suppressed": "sup",
    "indeterminate": "?",
    "": "-",
}
#: Width of a number in engineering notation: "-123e-03".
NUMBER_WIDTH = 8

LEGEND = (
    "l: harmonic of the stage's mesh frequency f_m (f: l f_m; translation reads at "
    "l f_m +/- f_c). TE/TS, RE/RS: translation, rotation excited/suppressed; ?: the signals "
    "cannot tell. cause T/R: tun excited as the law predicts, err excited though predicted "
    "suppressed (gear errors), mis predicted but absent, sup suppressed as predicted. "
    "T m/s^2, R rad/s^2: peak amplitudes of the translational and rotational lines; SNR: dB "
    "over the local floor after each. ok: measured classes equal the prediction."
)
#: The legend in two lines of at most 80 columns (the live view's).
LEGEND_SHORT = (
    "TE/TS RE/RS: T/R excited/suppressed, ?: cannot tell; SNR: dB over the floor\n"
    "cause: tun as the law, err against it (gear errors), mis missing, sup suppressed"
)


def legend_lines(width: int, wide_from: int = 160) -> list[str]:
    """The legend in lines of at most ``width`` columns, none broken inside a sentence: the
    short one in two lines under ``wide_from`` columns, the whole one, sentences packed
    into lines, from there."""
    if width < wide_from:
        return LEGEND_SHORT.split("\n")
    sentences = [x if x.endswith(".") else x + "." for x in LEGEND.split(". ")]
    lines: list[str] = []
    for sentence in sentences:
        if lines and len(lines[-1]) + 1 + len(sentence) <= width:
            lines[-1] += " " + sentence
        else:
            lines.append(sentence)
    return lines


def eng(x: float, width: int = NUMBER_WIDTH) -> str:
    """``x`` with 3 significant digits and an exponent that is a multiple of 3, right-aligned
    in ``width`` characters ("87.9e-03", " 865e-09"); "-" where not a finite number."""
    if x is None or not math.isfinite(x):
        return "-".rjust(width)
    if x == 0:
        return "0".rjust(width)
    exp = 3 * math.floor(math.log10(abs(x)) / 3)
    m = x / 10.0**exp
    if round(abs(m), 2 if abs(m) < 10 else 1 if abs(m) < 100 else 0) >= 1000:
        exp += 3
        m /= 1000.0
    digits = 2 if abs(m) < 9.995 else 1 if abs(m) < 99.95 else 0
    return f"{m:.{digits}f}e{exp:+03d}".rjust(width)


def _snr(x: float) -> str:
    return "-" if x is None or not math.isfinite(x) else str(round(x))


def _depth(x: float | None) -> str:
    return "-" if x is None or not math.isfinite(x) else f"{x:.1f}"


@dataclass(frozen=True)
class Row:
    """One line of the table: one (mesh family, harmonic, member).

    Attributes:
        stage, harmonic: mesh family (1-based) and harmonic order l.
        frequency_hz: l f_m at the window's mean speed [Hz].
        member: whose response ("sun1").
        predicted, measured: classes per direction, "TE RS" ("" where not predicted).
        cause_t, cause_r: causes (dsp.causes values, "" where not predicted).
        t_amplitude, r_amplitude: peak amplitudes in ``t_unit`` / ``r_unit``.
        t_snr_db, r_snr_db: over the local floor [dB].
        agree: the determinate measured classes equal the prediction.
        t_depth_db, r_depth_db: dB under the family's tuning-excited lines (NaN: none).
        channels: the channels the two directions were judged from.
    """

    stage: int
    harmonic: int
    frequency_hz: float
    member: str
    predicted: str
    measured: str
    cause_t: str
    cause_r: str
    t_amplitude: float
    t_unit: str
    t_snr_db: float
    r_amplitude: float
    r_unit: str
    r_snr_db: float
    agree: bool
    t_depth_db: float = math.nan
    r_depth_db: float = math.nan
    channels: str = ""

    @classmethod
    def from_entry(cls, e: Entry) -> Row:
        def depth(x: float | None) -> float:
            return math.nan if x is None else x

        t, r = e.translational, e.rotational
        return cls(
            stage=e.stage,
            harmonic=e.harmonic,
            frequency_hz=r.line.frequency_hz,
            member=e.member,
            predicted=_pair(t.predicted, r.predicted),
            measured=_pair(t.measured, r.measured),
            cause_t=str(t.cause or ""),
            cause_r=str(r.cause or ""),
            t_amplitude=t.line.amplitude,
            t_unit="m/s^2",
            t_snr_db=t.line.snr_db,
            r_amplitude=r.line.amplitude,
            r_unit=rotational_unit(r.channel),
            r_snr_db=r.line.snr_db,
            agree=e.agree,
            t_depth_db=depth(t.depth_db),
            r_depth_db=depth(r.depth_db),
            channels=", ".join(c for c in (t.channel, r.channel) if c),
        )

    @classmethod
    def from_message(cls, m: Any) -> Row:
        """From a ``HarmonicEntry`` message (any object with its fields)."""
        return cls(
            stage=int(m.stage),
            harmonic=int(m.harmonic),
            frequency_hz=float(m.frequency_hz),
            member=m.member,
            predicted=_pair(m.predicted_translational, m.predicted_rotational),
            measured=_pair(m.translational, m.rotational),
            cause_t=m.translational_cause,
            cause_r=m.rotational_cause,
            t_amplitude=float(m.translational_amplitude),
            t_unit=m.translational_unit or "m/s^2",
            t_snr_db=float(m.translational_snr_db),
            r_amplitude=float(m.rotational_amplitude),
            r_unit=m.rotational_unit,
            r_snr_db=float(m.rotational_snr_db),
            agree=bool(m.agree),
            t_depth_db=float(m.translational_depth_db),
            r_depth_db=float(m.rotational_depth_db),
            channels=", ".join(c for c in (m.translational_channel, m.rotational_channel) if c),
        )


def _pair(t: object, r: object) -> str:
    return f"{t or '--'} {r or '--'}"


@dataclass(frozen=True)
class Column:
    """A column: its header, its widest cell, and which side it aligns to."""

    header: str
    width: int
    right: bool = True


def r_unit(rows: list[Row]) -> str:
    """The rotational unit of the header: the one most rows are in (an encoder's rad/s^2;
    a line judged from a torque sensor carries its own unit in its cell)."""
    units = [r.r_unit for r in rows if r.r_unit]
    return max(dict.fromkeys(units), key=units.count) if units else "rad/s^2"


def _short(unit: str) -> str:
    return unit.replace(" ", "").replace("*", "")


def columns(rows: list[Row], wide: bool = False) -> list[Column]:
    """The table's columns for these rows; the amplitude headers carry the units."""
    unit = r_unit(rows)
    r_head = f"R {unit}"
    others = [len(_short(r.r_unit)) + 1 for r in rows if r.r_unit and r.r_unit != unit]
    cols = [
        Column("st", 2),
        Column("l", 2),
        Column("f [Hz]", 7),
        Column("member", 6, right=False),
        Column("pred", 5, right=False),
        Column("meas", 5, right=False),
        Column("cause", 7, right=False),
        Column("T m/s^2", NUMBER_WIDTH),
        Column("SNR", 3),
        Column(r_head, max([len(r_head), NUMBER_WIDTH] + [NUMBER_WIDTH + n for n in others])),
        Column("SNR", 3),
        Column("ok", 3, right=False),
    ]
    if wide:
        cols += [Column("T depth", 7), Column("R depth", 7), Column("channels", 26, right=False)]
    return cols


def cells(row: Row, wide: bool = False, unit: str = "rad/s^2") -> list[str]:
    """The row's cells, as text, in :func:`columns` order; ``unit``: the rotational
    header's (:func:`r_unit`), which a cell in another unit names after its number."""
    r_amp = eng(row.r_amplitude)
    if row.r_unit and row.r_unit != unit:
        r_amp += " " + _short(row.r_unit)
    out = [
        str(row.stage),
        str(row.harmonic),
        f"{row.frequency_hz:.1f}",
        row.member,
        row.predicted,
        row.measured,
        f"{CAUSE_CODE.get(row.cause_t, row.cause_t)}/{CAUSE_CODE.get(row.cause_r, row.cause_r)}",
        eng(row.t_amplitude),
        _snr(row.t_snr_db),
        r_amp,
        _snr(row.r_snr_db),
        "yes" if row.agree else "NO",
    ]
    if wide:
        out += [_depth(row.t_depth_db), _depth(row.r_depth_db), row.channels]
    return out


def text_lines(rows: list[Row], wide: bool = False) -> list[str]:
    """The table as fixed-width text: a header line and one line per row."""
    cols = columns(rows, wide)
    unit = r_unit(rows)
    body = [cells(r, wide, unit) for r in rows]
    widths = [max([len(c.header)] + [len(b[i]) for b in body]) for i, c in enumerate(cols)]

    def line(values: list[str]) -> str:
        return " ".join(
            v.rjust(w) if c.right else v.ljust(w)
            for v, w, c in zip(values, widths, cols, strict=True)
        ).rstrip()

    return [line([c.header for c in cols])] + [line(b) for b in body]


def _relevance(row: Row) -> int:
    """Which rows a short terminal keeps: disagreements, then excited lines, then the rest."""
    if not row.agree:
        return 0
    return 1 if "E" in (row.measured + row.predicted) else 2


def fit(rows: list[Row], room: int) -> tuple[list[Row], list[Row]]:
    """The rows that fit in ``room`` lines (one kept for the line naming the others), in
    table order, the least relevant left out first."""
    if len(rows) <= room:
        return rows, []
    keep = sorted(range(len(rows)), key=lambda i: (_relevance(rows[i]), rows[i].harmonic))
    kept = set(keep[: max(room - 1, 0)])
    return [r for i, r in enumerate(rows) if i in kept], [
        r for i, r in enumerate(rows) if i not in kept
    ]


def hidden_note(hidden: list[Row], what: str, width: int) -> str:
    """One line naming the rows left out, as many as fit, and how many more."""
    head = f"+{len(hidden)} rows ({what}) not shown:"
    names = [f"{r.member} {r.harmonic}f_m{r.stage}" for r in hidden]
    for n in range(len(names), -1, -1):
        more = f", +{len(names) - n} more" if n < len(names) else ""
        line = f"{head} {', '.join(names[:n])}{more}" if n else f"{head} +{len(names)}"
        if len(line) <= width:
            return line
    return head[:width]
