"""A self-contained HTML report of an analysed run: its figures embedded (data URIs), the
verdict on the law per stage and direction, the harmonic table (measured against
predicted, causes, amplitudes, SNR, depths, channels) and the warnings.
One file to mail or archive; nothing it shows lives elsewhere."""

from __future__ import annotations

import html
from pathlib import Path

from planetary_ros.dsp.analysis import rotational_unit
from planetary_ros.dsp.causes import count
from planetary_ros.report.output_files import check_new, write_file
from planetary_ros.report.plots import Figure
from planetary_ros.runs.analyse import BagAnalysis

#: Row classes by cause: error-excited lines stand apart from the tuning-excited ones, as
#: the paper's Fig. 16b marks them (blue against black); a missing line is a disagreement.
CAUSE_CLASS = {"error": "error", "missing": "missing"}


def _cause_cell(cause: object) -> str:
    c = str(cause or "")
    return f"<td class='{CAUSE_CLASS.get(c, '')}'>{html.escape(c or '-')}</td>"


def _db(x: float | None) -> str:
    return "-" if x is None else f"{x:.1f}"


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


def render(analysis: BagAnalysis, figs: list[Figure], source: str) -> str:
    r = analysis.result
    rows = "\n".join(
        "<tr class='{cls}'><td>{stage}</td><td>{h}</td><td>{m}</td><td>{mt} {mr}</td>"
        "<td>{pt} {pr}</td>{tc}{rc}<td>{ta:.3e}</td><td>{ts:.1f}</td><td>{td}</td>"
        "<td>{ra:.3e} {ru}</td><td>{rs:.1f}</td><td>{rd}</td>"
        "<td>{agree}</td><td>{ch}</td></tr>".format(
            cls="ok" if e.agree else "bad",
            stage=e.stage,
            h=e.harmonic,
            m=html.escape(e.member),
            mt=e.translational,
            mr=e.rotational,
            pt=e.predicted_translational or "",
            pr=e.predicted_rotational or "",
            tc=_cause_cell(e.translational_cause),
            rc=_cause_cell(e.rotational_cause),
            ta=e.translational_line.amplitude,
            ts=e.translational_line.snr_db,
            td=_db(e.translational_depth_db),
            ra=e.rotational_line.amplitude,
            ru=html.escape(rotational_unit(e.rotational_channel)),
            rs=e.rotational_line.snr_db,
            rd=_db(e.rotational_depth_db),
            agree="yes" if e.agree else "NO",
            ch=html.escape(f"{e.translational_channel}, {e.rotational_channel}"),
        )
        for e in r.entries
    )
    images = "\n".join(
        f"<figure><img alt='{html.escape(f.name)}' src='{f.data_uri()}'>"
        f"<figcaption>{html.escape(f.name)}</figcaption></figure>"
        for f in figs
    )
    warnings = "".join(f"<li>{html.escape(w)}</li>" for w in analysis.warnings) or "<li>none</li>"
    causes = count(r.causes)
    verdict = str(r.verdict or "no law compared")
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<title>planetary_ros analysis: {html.escape(source)}</title>
<style>
body {{ font-family: sans-serif; max-width: 1100px; margin: 2em auto; }}
table {{ border-collapse: collapse; font-size: 13px; }}
td, th {{ border: 1px solid #ccc; padding: 2px 6px; text-align: right; }}
tr.bad {{ background: #fdd; }} img {{ max-width: 100%; }}
td.error {{ color: #fff; background: #1f5fbf; }} td.missing {{ color: #fff; background: #b00; }}
td.confirmed {{ background: #cfc; }} td.contradicted {{ background: #f99; }}
td.inconclusive {{ background: #ffc; }}
b.err {{ color: #1f5fbf; }} b.missing {{ color: #b00; }}
</style></head><body>
<h1>Tuning analysis of {html.escape(source)}</h1>
<p>Gear set <b>{html.escape(analysis.config_name)}</b>, {analysis.window_s:g} s window at
{analysis.sample_rate_hz:g} Hz, input speed {r.measured_input_hz * 60:.1f} rpm.
Verdict on the law: <b>{html.escape(verdict)}</b>. {r.disagreements} entries differ from
the predicted classes; of the classes, {causes["error"]} error-excited, {causes["missing"]}
missing, {r.indeterminate} indeterminate.</p>
<h2>Verdict per stage and direction</h2>
<p>Score: how well the stage's measured levels separate as the law says (rank separation of
its predicted-excited over its predicted-suppressed lines; 1 perfect, 0.5 no evidence),
against the best law k = mod(l r, N) with other classes in that direction.</p>
<table><tr><th>stage</th><th>direction</th><th>verdict</th><th>score</th>
<th>direction score</th><th>best alternative</th><th>margin</th></tr>
{_verdict_rows(analysis)}
</table>
<h2>Harmonics</h2>
<p>Cause: <b>tuning</b> excited as the law predicts; <b class="err">error</b> (blue) present
though the tuning suppresses it: excited by gear errors, as the paper's Fig. 16b marks them;
<b class="missing">missing</b> (red) predicted excited but absent; <b>suppressed</b> as
predicted. Depth: dB under the family's strongest tuning-excited line in the same channel.</p>
<table><tr><th>family</th><th>l</th><th>member</th><th>measured</th><th>predicted</th>
<th>T cause</th><th>R cause</th>
<th>T amplitude [m/s^2]</th><th>T SNR [dB]</th><th>T depth [dB]</th>
<th>R amplitude</th><th>R SNR [dB]</th><th>R depth [dB]</th><th>agree</th>
<th>channels</th></tr>
{rows}
</table>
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
        InputError: ``path`` exists (without ``force``) or cannot be written.
    """
    out = Path(path)
    check_new(out, "--report", force)
    return write_file(out, render(analysis, figs, source).encode("utf-8"), "--report")
