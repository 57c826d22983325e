"""``planetary-rig analyse BAG --all``: every window of a recorded run, in constant memory.

The bag is read message by message (the MCAP reader holds one chunk at a time) and fed to
the streaming analyser (:class:`planetary_ros.dsp.streaming.StreamingAnalyser`, one window
of samples and edges held), with a hop of one window: back-to-back windows over the whole
run; the bag's chunks are read and decompressed on a second thread, ahead of the
analysis (:meth:`planetary_ros.bag.reader.BagReader.messages` in file order). What comes
out is a tally per (mesh family, harmonic, member): how many windows read each class,
against the predicted classes, so a long measured run shows whether its judgement holds
or wanders (a speed change, a warming gearbox, a fault growing), and a record per window:
its time, the input speed the encoder measured over it, and each judged line's class,
cause and level. A run-up is read this way: every window is order-tracked at its own
mean speed (the lines' frequencies are the window's), and the records are what the
Campbell and waterfall figures draw (report.run_up). ``keep_spectra`` also keeps each
window's judged spectra, cut to a band and pooled to a few thousand bins, for the
waterfall.
"""

from __future__ import annotations

import functools
import math
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from planetary_ros.bag.errors import BagError
from planetary_ros.bag.reader import BagReader
from planetary_ros.dsp.analysis import RigLines, judged_channels
from planetary_ros.dsp.settings import DEFAULT, AnalysisSettings
from planetary_ros.dsp.streaming import StreamingAnalyser, StreamReport, WindowJob
from planetary_ros.gears.config import GearConfig
from planetary_ros.msgs.blocks import ENCODER_BLOCK, SIGNAL_BLOCK, EncoderBlockData, SignalBlockData
from planetary_ros.runs.analyse import check_window, speed_ignored
from planetary_ros.runs.bag_rig import bag_rig, topics_by_type
from planetary_ros.runs.window_pool import WindowPool
from planetary_ros.tuning_class import TuningClass


@dataclass
class EntryTally:
    """How often each class was measured for one (family, harmonic, member)."""

    stage: int
    harmonic: int
    member: str
    predicted_translational: TuningClass | None
    predicted_rotational: TuningClass | None
    translational: Counter[TuningClass] = field(default_factory=Counter)
    rotational: Counter[TuningClass] = field(default_factory=Counter)
    agree: int = 0
    translational_causes: Counter[str] = field(default_factory=Counter)
    rotational_causes: Counter[str] = field(default_factory=Counter)

    def to_dict(self) -> dict[str, Any]:
        return {
            "stage": self.stage,
            "harmonic": self.harmonic,
            "member": self.member,
            "predicted_translational": str(self.predicted_translational or ""),
            "predicted_rotational": str(self.predicted_rotational or ""),
            "translational": {str(k): v for k, v in self.translational.items()},
            "rotational": {str(k): v for k, v in self.rotational.items()},
            "agree_windows": self.agree,
            "translational_causes": dict(self.translational_causes),
            "rotational_causes": dict(self.rotational_causes),
        }


@dataclass(frozen=True)
class LineRecord:
    """One judged line of one window."""

    stage: int
    harmonic: int
    member: str
    frequency_hz: float  # l f_m at the window's mean speed
    translational: str
    rotational: str
    translational_cause: str
    rotational_cause: str
    translational_frequency_hz: float
    translational_amplitude: float
    translational_snr_db: float
    rotational_amplitude: float
    rotational_snr_db: float
    rotational_channel: str

    def to_dict(self) -> dict[str, Any]:
        return {
            k: (None if isinstance(v, float) and v != v else v) for k, v in self.__dict__.items()
        }


@dataclass(frozen=True)
class WindowRecord:
    """One analysed window of a run.

    Attributes:
        start_s, end_s: the window in the run's time (from the first window's start) [s].
        input_speed_rpm: the input speed the encoder measured over the window [rpm].
        all_agree: every entry agrees with the law; verdict: the window's verdict ("").
        lines: each judged (family, harmonic, member).
        spectra: the window's judged spectra by channel (``keep_spectra``): (start Hz,
            step Hz, amplitudes), pooled.
    """

    start_s: float
    end_s: float
    input_speed_rpm: float
    all_agree: bool
    verdict: str
    lines: tuple[LineRecord, ...]
    spectra: dict[str, tuple[float, float, np.ndarray]] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        return {
            "start_s": self.start_s,
            "end_s": self.end_s,
            "input_speed_rpm": self.input_speed_rpm,
            "all_agree": self.all_agree,
            "verdict": self.verdict,
            "harmonics": [ln.to_dict() for ln in self.lines],
        }


@dataclass(frozen=True)
class _Window:
    """What is kept of a window's report: the report without its spectra, and the spectra
    pooled for the waterfall (made where the window was judged: a worker sends back kB,
    not the full spectra)."""

    report: StreamReport
    spectra: dict[str, tuple[float, float, np.ndarray]]


def _kept(keep: tuple[float, int] | None, report: StreamReport) -> _Window:
    spectra = {}
    if keep is not None:
        max_hz, bins = keep
        for name, spec in report.result.spectra.items():
            spectra[name] = _pooled(
                spec.frequency_start_hz,
                spec.frequency_step_hz,
                np.asarray(spec.amplitude),
                max_hz,
                bins,
            )
    return _Window(replace(report, result=replace(report.result, spectra={})), spectra)


def _record(window: _Window, origin_ns: int) -> WindowRecord:
    report = window.report
    r = report.result
    lines = tuple(
        LineRecord(
            e.stage,
            e.harmonic,
            e.member,
            e.rotational.line.frequency_hz,
            str(e.translational.measured),
            str(e.rotational.measured),
            str(e.translational.cause or ""),
            str(e.rotational.cause or ""),
            e.translational.line.frequency_hz,
            e.translational.line.amplitude,
            e.translational.line.snr_db,
            e.rotational.line.amplitude,
            e.rotational.line.snr_db,
            e.rotational.channel,
        )
        for e in r.entries
    )
    return WindowRecord(
        (report.window_start_ns - origin_ns) / 1e9,
        (report.window_end_ns - origin_ns) / 1e9,
        r.measured_input_hz * 60.0,
        r.all_agree,
        str(r.verdict or ""),
        lines,
        window.spectra,
    )


def _pooled(
    start_hz: float, step_hz: float, amplitude: np.ndarray, max_hz: float, bins: int
) -> tuple[float, float, np.ndarray]:
    """The spectrum to ``max_hz`` in at most ``bins`` bins, each the largest it pools (a
    line keeps its height; a waterfall of many windows stays small)."""
    n = amplitude.size
    if math.isfinite(max_hz):
        n = min(n, int((max_hz - start_hz) / step_hz) + 1)
    a = amplitude[:n].astype(np.float32)
    k = max(1, -(-n // bins))
    m = -(-n // k) * k
    padded = np.zeros(m, dtype=np.float32)
    padded[:n] = a
    return start_hz, step_hz * k, padded.reshape(-1, k).max(axis=1)


@dataclass
class RunAnalysis:
    """Every window of a run."""

    config_name: str
    window_s: float
    windows: int = 0
    windows_all_agree: int = 0
    gaps: int = 0
    failed_windows: int = 0
    tallies: dict[tuple[int, int, str], EntryTally] = field(default_factory=dict)
    #: Windows per verdict, per (stage, direction).
    verdicts: dict[tuple[int, str], Counter[str]] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    #: Every window, in order (a few kB each; spectra only with ``keep_spectra``).
    records: list[WindowRecord] = field(default_factory=list)
    #: The rig's lines and the bag's gear set (for the Campbell diagram's orders and modes).
    lines: RigLines | None = None
    config: GearConfig | None = field(default=None, repr=False)
    #: (max Hz, bins) of the spectra each record keeps (None: none).
    keep_spectra: tuple[float, int] | None = field(default=None, repr=False)
    _origin_ns: int | None = field(default=None, repr=False)

    def to_json(self) -> dict[str, Any]:
        return {
            "config": self.config_name,
            "window_s": self.window_s,
            "windows": self.windows,
            "windows_all_agree": self.windows_all_agree,
            "gaps": self.gaps,
            "failed_windows": self.failed_windows,
            "entries": [t.to_dict() for t in self.tallies.values()],
            "verdict": [
                {"stage": s, "direction": d, "windows": dict(c)}
                for (s, d), c in self.verdicts.items()
            ],
            "warnings": self.warnings,
            "per_window": [w.to_dict() for w in self.records],
        }

    def add(self, window: _Window) -> None:
        """Count one window's classes, and keep its record."""
        report = window.report
        if self._origin_ns is None:
            self._origin_ns = report.window_start_ns
        self.records.append(_record(window, self._origin_ns))
        self.windows += 1
        self.windows_all_agree += report.result.all_agree
        for entry in report.result.entries:
            key = (entry.stage, entry.harmonic, entry.member)
            tr, ro = entry.translational, entry.rotational
            t = self.tallies.get(key)
            if t is None:
                t = self.tallies[key] = EntryTally(*key, tr.predicted, ro.predicted)
            t.translational[tr.measured] += 1
            t.rotational[ro.measured] += 1
            t.agree += entry.agree
            t.translational_causes[str(tr.cause or "")] += 1
            t.rotational_causes[str(ro.cause or "")] += 1
        for v in report.result.verdicts:
            self.verdicts.setdefault((v.stage, str(v.direction)), Counter())[str(v.verdict)] += 1


def analyse_whole_bag(
    path: str | Path,
    settings: AnalysisSettings = DEFAULT,
    config: str | None = None,
    keep_spectra: tuple[float, int] | None = None,
    speed_rpm: float | None = None,
    hop_s: float | None = None,
    workers: int = 0,
) -> RunAnalysis:
    """Analyse windows of ``settings.window_s`` over the whole bag, back to back, or one
    every ``hop_s`` (overlapping, for a run through changing speed: a line's level is
    then seen at more speeds than the windows that fit end to end).
    ``keep_spectra`` = (max Hz, bins): keep each window's judged spectra to max Hz, pooled
    to at most that many bins (for a waterfall). ``speed_rpm``, the input speed of data
    without an encoder, is checked and, the whole-run analysis needing the input encoder,
    warned of as ignored, as :func:`planetary_ros.runs.analyse.analyse_bag` does.
    ``workers`` > 0 judges the windows on that many processes while this one reads the bag
    (:mod:`planetary_ros.runs.window_pool`): the result is the same for any number.

    Raises:
        BagError: no signal and encoder blocks, or no rig description.
        RunError: a window or a speed that cannot be.
    """
    check_window(settings.window_s, speed_rpm)
    reader = BagReader(path)
    by_type = topics_by_type(reader)
    rig = bag_rig(reader, by_type, config, settings.harmonics)
    if SIGNAL_BLOCK not in by_type or ENCODER_BLOCK not in by_type:
        raise BagError(
            f"{reader.path}: the whole-run analysis needs SignalBlock and EncoderBlock topics"
        )
    signals, encoders = by_type[SIGNAL_BLOCK][0], by_type[ENCODER_BLOCK][0]
    window_s = settings.window_s
    analyser = StreamingAnalyser(
        rig.lines,
        rig.law,
        replace(settings, hop_s=window_s if hop_s is None else hop_s),
        # Only the judged channels are held, not every channel of the DAQ.
        channels=judged_channels(settings.members),
        keep_spectra=keep_spectra is not None,
    )
    run = RunAnalysis(
        rig.config_name, window_s, lines=rig.lines, config=rig.config, keep_spectra=keep_spectra
    )

    def windows() -> Iterator[list[WindowJob]]:
        # File order: the analyser needs each topic's own order only.
        for raw in reader.messages([signals, encoders], log_time_order=False):
            if raw.topic == signals:
                b = SignalBlockData.from_cdr(raw.data)
                yield analyser.feed_signals(
                    b.sequence, b.stamp_ns, b.sample_rate_hz, b.channel_names, b.data
                )
            else:
                e = EncoderBlockData.from_cdr(raw.data)
                yield analyser.feed_encoders(
                    e.counter_clock_hz, e.counter_epoch_ns, e.window_end_ticks, e.shafts
                )

    finish = functools.partial(_kept, keep_spectra)
    failed = 0
    with WindowPool(analyser.judge, finish, workers) as pool:
        for judged in pool.judged(windows()):
            if judged.value is None:
                failed += 1
            else:
                run.add(judged.value)
    run.warnings = list(reader.warnings)  # after reading: a corrupt chunk is found then
    if speed_rpm is not None:
        run.warnings.append(speed_ignored(speed_rpm))
    run.gaps = analyser.gaps
    run.failed_windows = failed
    if failed:
        run.warnings.append(f"{failed} window(s) could not be judged")
    return run
