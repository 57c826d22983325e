"""A self-contained HTML report of an analysed run: its figures embedded (data URIs), the
verdict on the law per stage and direction, the harmonic table in the layout ``analyse`` and
the live view share (report.harmonic_table), what the judged lines leave out (the strongest
other lines, named), and the warnings. One file to mail or archive; nothing it shows lives
elsewhere. It fits a 1280 px browser window without scrolling sideways."""

from __future__ import annotations

import html
from pathlib import Path

from planetary_ros.dsp.causes import count
from planetary_ros.dsp.judged_spectra import mark_of
from planetary_ros.report.energy import channel_contents
from planetary_ros.report.harmonic_table import CAUSE_CODE, LEGEND, Row, cells, columns, r_unit
from planetary_ros.report.mark_style import MARK_COLOUR
from planetary_ros.report.output_files import check_new, write_file
from planetary_ros.report.plots import Figure
from planetary_ros.runs.analyse import BagAnalysis

#: A cause code's cell colour: the marks' colours of the figures, so a cell and a marker
#: of one line look alike.
CODE_MARK = {code: mark_of(cause) for cause, code in CAUSE_CODE.items() if cause}
#: What each figure shows, under it.
CAPTIONS = {
    "spectra.png": "The spectra the analyser judged (order-tracked where it tracked), each "
    "judged line marked on its peak by class and cause, and the strongest lines it did not "
    "judge named by order and nearby natural mode.",
    "harmonics.png": "Harmonics 1..L per stage and direction: each line's level over its "
    "local floor, coloured by measured cause, hatched where the law predicts suppression.",
    "time.png": "The first mesh periods of each judged accelerometer.",
}
DEPTH_LEGEND = "depth: dB under the family's tuning-excited lines in the same channel."


def _verdict_rows(analysis: BagAnalysis) -> str:
    rows = []
    for v in analysis.result.verdicts:
        alt = v.best_alternative
        other = f"N={alt.planets}, r={alt.residue}: {alt.score:.2f}" if alt else "none"
        rows.append(
            f"<tr><td>{v.stage}</td><td>{v.direction}</td>"
            f"<td class='{v.verdict}'>{v.verdict}</td><td>{v.score:.2f}</td>"
            f"<td>{v.direction_score:.2f}</td><td>{html.escape(other)}</td>"
            f"<td>{v.margin:+.2f}</td></tr>"
        )
    return "\n".join(rows)


def _cause_cell(text: str) -> str:
    parts = []
    for code in text.split("/"):
        mark = CODE_MARK.get(code)
        style = f" style='color:{MARK_COLOUR[mark]}'" if mark and mark != "suppressed" else ""
        parts.append(f"<b{style}>{html.escape(code)}</b>" if style else html.escape(code))
    return "/".join(parts)


def harmonic_table(analysis: BagAnalysis) -> str:
    """The harmonic table, in the shared layout (wide form)."""
    rows = [Row.from_entry(e) for e in analysis.result.entries]
    cols = columns(rows, wide=True)
    unit = r_unit(rows)
    head = "".join(f"<th>{html.escape(c.header)}</th>" for c in cols)
    body = []
    for row in rows:
        values = cells(row, wide=True, unit=unit)
        tds = []
        for i, (c, v) in enumerate(zip(cols, values, strict=True)):
            cls = "" if c.right else " class='l'"
            text = _cause_cell(v) if c.header == "cause" else html.escape(v.strip())
            tds.append(f"<td{cls}>{text}</td>" if i else f"<td>{text}</td>")
        body.append(f"<tr class='{'ok' if row.agree else 'bad'}'>{''.join(tds)}</tr>")
    return f"<table class='harmonics'><tr>{head}</tr>\n" + "\n".join(body) + "\n</table>"


def content_table(analysis: BagAnalysis) -> str:
    """Per judged spectrum: the judged lines' share of its power and the strongest others."""
    out = []
    for c in channel_contents(analysis):
        first = True
        lines = c.unjudged or (None,)
        for u in lines:
            lead = (
                f"<td class='l' rowspan='{len(lines)}'>{html.escape(c.channel)}</td>"
                f"<td rowspan='{len(lines)}'>{100 * c.judged_share:.0f} %</td>"
                if first
                else ""
            )
            first = False
            if u is None:
                out.append(f"<tr>{lead}<td colspan='4' class='l'>no other line holds 1 %</td></tr>")
                continue
            out.append(
                f"<tr>{lead}<td>{u.frequency_hz:.1f}</td><td>{u.amplitude:.3g} "
                f"{html.escape(c.unit)}</td><td>{100 * u.power_share:.0f} %</td>"
                f"<td class='l'>{html.escape(u.name)}</td></tr>"
            )
    return (
        "<table><tr><th>spectrum</th><th>judged lines' share of its power</th>"
        "<th>f [Hz]</th><th>amplitude</th><th>share</th><th>what it is</th></tr>\n"
        + "\n".join(out)
        + "\n</table>"
    )


def render(analysis: BagAnalysis, figs: list[Figure], source: str) -> str:
    r = analysis.result
    images = "\n".join(
        f"<figure><img alt='{html.escape(f.name)}' src='{f.data_uri()}' width='{f.size_px[0]}' "
        f"height='{f.size_px[1]}'><figcaption>{html.escape(f.name)}: "
        f"{html.escape(CAPTIONS.get(f.name, ''))}</figcaption></figure>"
        for f in figs
    )
    warnings = "".join(f"<li>{html.escape(w)}</li>" for w in analysis.warnings) or "<li>none</li>"
    causes = count(r.causes)
    verdict = str(r.verdict or "no law compared")
    t0 = analysis.window_start_s
    t1 = t0 + analysis.window_s
    resolution = 1 / analysis.window_s
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>planetary_ros analysis: {html.escape(source)}</title>
<style>
body {{ font-family: sans-serif; max-width: 1200px; margin: 1.5em auto; padding: 0 1em; }}
table {{ border-collapse: collapse; font-size: 12px; margin-bottom: 0.6em; }}
td, th {{ border: 1px solid #ccc; padding: 1px 5px; text-align: right; white-space: nowrap; }}
td.l {{ text-align: left; }} th {{ background: #f3f3f3; }}
table.harmonics td {{ font-family: monospace; }}
tr.bad {{ background: #fdd; }}
img {{ max-width: 100%; height: auto; display: block; }}
figure {{ margin: 1em 0; }} figcaption {{ font-size: 13px; color: #444; }}
td.confirmed {{ background: #cfc; }} td.contradicted {{ background: #f99; }}
td.inconclusive {{ background: #ffc; }}
p.legend {{ font-size: 13px; color: #333; max-width: 70em; }}
</style></head><body>
<h1>Tuning analysis of {html.escape(source)}</h1>
<p>Gear set <b>{html.escape(analysis.config_name)}</b>; window {t0:.2f}-{t1:.2f} s
({analysis.window_s:g} s, resolution {resolution:.2f} Hz) at {analysis.sample_rate_hz:g} Hz;
input speed {r.measured_input_hz * 60:.1f} rpm{", order-tracked" if r.order_tracked else ""}.
Verdict on the law: <b>{html.escape(verdict)}</b>. {r.disagreements} entries differ from
the predicted classes; of the classes, {causes["error"]} error-excited, {causes["missing"]}
missing, {r.indeterminate} indeterminate.</p>
<h2>Verdict per stage and direction</h2>
<p class="legend">Score: how well the stage's measured levels separate as the law says (rank
separation of its predicted-excited over its predicted-suppressed lines, both directions
together; 1 perfect, 0.5 no evidence). Direction score: the same over this row's direction
alone, the one the verdict weighs (for a law that calls every line of the direction
excited, the share of its lines detected). Best alternative: the rival law k = mod(l r, N)
the verdict answers to (N planets, residue r; N=1, r=0: gear errors alone) and its score;
margin: of the pairs of lines that tell the law from that rival, the balance that bear out
the law (+1 all, -1 none).</p>
<table><tr><th>stage</th><th>direction</th><th>verdict</th><th>score</th>
<th>direction score</th><th>best alternative</th><th>margin</th></tr>
{_verdict_rows(analysis)}
</table>
<h2>Harmonics</h2>
{harmonic_table(analysis)}
<p class="legend">{html.escape(LEGEND)} {html.escape(DEPTH_LEGEND)}</p>
<h2>What the judged lines leave out</h2>
<p class="legend">The strongest lines of each judged spectrum that are none of the judged
ones, within the plotted band, named by the mesh order they fit (l f_m &plusmn; k f_c) and
the natural mode they sit near (the gear set's modes, as <code>planetary-rig modes</code>
lists them).</p>
{content_table(analysis)}
<h2>Figures</h2>
{images}
<h2>Warnings</h2><ul>{warnings}</ul>
</body></html>
"""


def write_report(
    analysis: BagAnalysis, figs: list[Figure], source: str, path: str | Path, force: bool = False
) -> Path:
    """The report as one HTML file at ``path`` (its folders made), whole or not at all.

    Raises:
        ReportError: ``path`` exists (without ``force``) or cannot be written.
    """
    out = Path(path)
    check_new(out, "report", force)
    return write_file(out, render(analysis, figs, source).encode("utf-8"), "report")
