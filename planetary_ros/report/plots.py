"""Pictures of an analysed run: spectra like the paper's Figs. 10-12 and time views.

For each sun, two panels: the translational spectrum (its housing accelerometer, x, in
the fixed frame) and the rotational one (the torsion of its shaft from the encoder, as
angular acceleration), each with a marker at every judged line, labelled with the measured
class (TE/TS/T?, RE/RS/R?) and coloured by its cause: tuning-excited black, error-excited
blue (the paper's Fig. 16b), missing red, suppressed grey. A time view
shows the first mesh periods of each accelerometer. Every figure comes with the data it
drew (:class:`Panel`), so tests check what a picture shows, not only that it exists.
The Agg backend renders without a display.
"""

from __future__ import annotations

import base64
import io
from dataclasses import dataclass, field
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from planetary_ros.dsp.spectrum import amplitude_spectrum
from planetary_ros.dsp.torsional import torsional_spectra, torsional_vibration
from planetary_ros.report.output_files import check_new, write_file
from planetary_ros.runs.analyse import BagAnalysis
from planetary_ros.tuning_class import TuningClass

#: Upper end of the plotted band: harmonic 5 of the fastest mesh and its sidebands.
BAND_MARGIN = 1.15
#: Marker colours by cause: tuning-excited lines black and error-excited ones blue, as the
#: paper's Fig. 16b marks them; a missing line (a real disagreement) red.
CAUSE_COLOUR = {
    "tuning": "black",
    "error": "tab:blue",
    "missing": "tab:red",
    "suppressed": "0.6",
    "indeterminate": "tab:orange",
}
CAUSE_LABEL = {
    "tuning": "tuning-excited",
    "error": "error-excited",
    "missing": "missing (predicted excited)",
    "suppressed": "suppressed as predicted",
    "indeterminate": "indeterminate",
}


@dataclass
class Marker:
    """A judged line: where, what was measured there, and whether it agrees with the law."""

    frequency_hz: float
    label: TuningClass  # the measured class
    stage: int
    harmonic: int
    agree: bool
    cause: str = ""  # dsp.causes.Cause value; "" where the law does not cover the line


@dataclass
class Panel:
    """What one axis shows: a spectrum (or a time trace) and its markers."""

    title: str
    x: np.ndarray
    y: np.ndarray
    unit: str
    markers: list[Marker] = field(default_factory=list)


def _agrees(measured: TuningClass, predicted: TuningClass | None) -> bool:
    """A marker's colour: this channel's class against its own prediction (not the
    entry's, which a disagreement on the other channel would turn red)."""
    return not measured.determinate or predicted is None or measured == predicted


def _markers(entries: list, side: str) -> list[Marker]:
    """A marker per entry at its ``side`` ("translational" or "rotational") line."""
    out = []
    for e in entries:
        measured = getattr(e, side)
        out.append(
            Marker(
                getattr(e, f"{side}_line").frequency_hz,
                measured,
                e.stage,
                e.harmonic,
                _agrees(measured, getattr(e, f"predicted_{side}")),
                str(getattr(e, f"{side}_cause") or ""),
            )
        )
    return out


def spectrum_panels(analysis: BagAnalysis) -> list[Panel]:
    """The translational and rotational spectra of every judged member, with markers."""
    panels = []
    entries = analysis.result.entries
    top = BAND_MARGIN * max(
        max(e.translational_line.frequency_hz, e.rotational_line.frequency_hz) for e in entries
    )
    fs = analysis.sample_rate_hz
    torsion = None
    enc = analysis.encoders.get("input")
    if enc is not None:
        sig = torsional_vibration(
            enc.first_edge_index, enc.ticks, enc.counter_clock_hz, enc.edges_per_revolution, fs
        )
        torsion = torsional_spectra(sig).acceleration
    for member in dict.fromkeys(e.member for e in entries):
        mine = [e for e in entries if e.member == member]
        channel = mine[0].translational_channel
        spec = amplitude_spectrum(analysis.signals[channel], fs)
        keep = spec.frequency_hz <= top
        panels.append(
            Panel(
                f"{member}: translation ({channel})",
                spec.frequency_hz[keep],
                spec.amplitude[keep],
                "m/s^2",
                _markers(mine, "translational"),
            )
        )
        if torsion is not None:
            keep = torsion.frequency_hz <= top
            panels.append(
                Panel(
                    f"{member}: rotation (input encoder, angular acceleration)",
                    torsion.frequency_hz[keep],
                    torsion.amplitude[keep],
                    "rad/s^2",
                    _markers(mine, "rotational"),
                )
            )
    return panels


def time_panels(analysis: BagAnalysis, periods: int = 6) -> list[Panel]:
    """The first ``periods`` periods of the slowest mesh of each judged accelerometer."""
    entries = analysis.result.entries
    f_mesh = min(e.rotational_line.frequency_hz for e in entries if e.harmonic == 1)
    n = int(periods / f_mesh * analysis.sample_rate_hz)
    panels = []
    for channel in dict.fromkeys(e.translational_channel for e in entries):
        x = analysis.signals[channel][:n]
        t_ms = 1e3 * np.arange(x.size) / analysis.sample_rate_hz
        panels.append(Panel(f"{channel}: first {periods} mesh periods", t_ms, x, "m/s^2"))
    return panels


def _draw(panels: list[Panel], log: bool, xlabel: str, title: str) -> bytes:
    fig, axes = plt.subplots(len(panels), 1, figsize=(10, 2.6 * len(panels)), squeeze=False)
    for ax, p in zip(axes[:, 0], panels, strict=True):
        ax.plot(p.x, p.y, lw=0.6, color="0.2")
        if log:
            ax.set_yscale("log")
        for m in p.markers:
            colour = CAUSE_COLOUR.get(m.cause) or ("tab:green" if m.agree else "tab:red")
            ax.axvline(m.frequency_hz, color=colour, lw=0.6, alpha=0.5)
            ax.annotate(
                f"{m.label} {m.stage}/{m.harmonic}",
                (m.frequency_hz, 1.0),
                xycoords=("data", "axes fraction"),
                rotation=90,
                fontsize=6,
                va="top",
                ha="right",
                color=colour,
            )
        ax.set_title(p.title, fontsize=9)
        ax.set_ylabel(p.unit)
        ax.grid(alpha=0.3)
    causes = sorted({m.cause for p in panels for m in p.markers if m.cause in CAUSE_COLOUR})
    if causes:
        handles = [
            matplotlib.lines.Line2D([], [], color=CAUSE_COLOUR[c], label=CAUSE_LABEL[c])
            for c in causes
        ]
        axes[0, 0].legend(handles=handles, fontsize=7, loc="upper right", ncol=len(handles))
    axes[-1, 0].set_xlabel(xlabel)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    return buf.getvalue()


@dataclass
class Figure:
    """One PNG and the panels it drew."""

    name: str
    png: bytes
    panels: list[Panel]

    def data_uri(self) -> str:
        return "data:image/png;base64," + base64.b64encode(self.png).decode()


def figures(analysis: BagAnalysis) -> list[Figure]:
    """The run's figures: spectra (markers: measured class, stage/harmonic; green where
    that channel's class agrees with the law, red where not) and time views."""
    head = f"{analysis.config_name}: {analysis.window_s:g} s window"
    spectra = spectrum_panels(analysis)
    times = time_panels(analysis)
    return [
        Figure("spectra.png", _draw(spectra, True, "frequency [Hz]", head), spectra),
        Figure("time.png", _draw(times, False, "time [ms]", head), times),
    ]


def overlay_figure(a: BagAnalysis, b: BagAnalysis, label_a: str, label_b: str) -> Figure:
    """Translational spectra of two runs over each other, per member both judged (panels
    paired by member, never by position: a run without encoders has no rotation panels)."""
    pa = {p.title.split(":")[0]: p for p in spectrum_panels(a) if "translation" in p.title}
    pb = {p.title.split(":")[0]: p for p in spectrum_panels(b) if "translation" in p.title}
    pairs = [(pa[m], pb[m]) for m in pa if m in pb]
    fig, axes = plt.subplots(len(pairs), 1, figsize=(10, 2.6 * len(pairs)), squeeze=False)
    panels = []
    for ax, (x, y) in zip(axes[:, 0], pairs, strict=True):
        ax.plot(x.x, x.y, lw=0.6, label=label_a)
        ax.plot(y.x, y.y, lw=0.6, label=label_b, alpha=0.8)
        ax.set_yscale("log")
        ax.set_title(x.title, fontsize=9)
        ax.set_ylabel(x.unit)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        panels += [x, y]
    axes[-1, 0].set_xlabel("frequency [Hz]")
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    return Figure("overlay.png", buf.getvalue(), panels)


def write_figures(figs: list[Figure], directory: str | Path, force: bool = False) -> list[Path]:
    """Each figure as a PNG in ``directory`` (made if missing), none written if one would
    replace a file and not ``force``.

    Raises:
        InputError: an existing file (without ``force``), or one that cannot be written.
    """
    out = Path(directory)
    paths = [out / f.name for f in figs]
    for path in paths:
        check_new(path, "--plots", force)
    return [write_file(p, f.png, "--plots") for p, f in zip(paths, figs, strict=True)]
