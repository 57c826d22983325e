"""``planetary-rig analyse BAG --all``: every window of a recorded run, in constant memory.

The bag is read message by message (the MCAP reader holds one chunk at a time) and fed to
the streaming analyser (:class:`planetary_ros.dsp.streaming.StreamingAnalyser`, one window
of samples and edges held), with a hop of one window: back-to-back windows over the whole
run; the bag's chunks are read and decompressed on a second thread, ahead of the
analysis (:meth:`planetary_ros.bag.reader.BagReader.messages` in file order). What comes
out is a tally per (mesh family, harmonic, member): how many windows read each class,
against the predicted classes, so a long measured run shows whether its judgement holds
or wanders (a speed change, a warming gearbox, a fault growing).
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from planetary_ros.bag.analyse_bag import bag_rig, topics_by_type
from planetary_ros.bag.blocks import ENCODER_BLOCK, SIGNAL_BLOCK, EncoderBlockData, SignalBlockData
from planetary_ros.bag.errors import BagError
from planetary_ros.bag.reader import BagReader
from planetary_ros.dsp.analysis import MEMBERS, translational_channel
from planetary_ros.dsp.streaming import StreamingAnalyser


@dataclass
class EntryTally:
    stage: int
    harmonic: int
    member: str
    predicted_translational: str
    predicted_rotational: str
    translational: Counter = field(default_factory=Counter)
    rotational: Counter = field(default_factory=Counter)
    agree: int = 0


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
    warnings: list[str] = field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        return {
            "config": self.config_name,
            "window_s": self.window_s,
            "windows": self.windows,
            "windows_all_agree": self.windows_all_agree,
            "gaps": self.gaps,
            "failed_windows": self.failed_windows,
            "entries": [
                {
                    "stage": t.stage,
                    "harmonic": t.harmonic,
                    "member": t.member,
                    "predicted_translational": t.predicted_translational,
                    "predicted_rotational": t.predicted_rotational,
                    "translational": dict(t.translational),
                    "rotational": dict(t.rotational),
                    "agree_windows": t.agree,
                }
                for t in self.tallies.values()
            ],
            "warnings": self.warnings,
        }


def analyse_whole_bag(
    path: str | Path, window_s: float = 2.0, harmonics: int = 5, config: str | None = None
) -> RunAnalysis:
    """Analyse back-to-back windows over the whole bag.

    Raises:
        BagError: no signal and encoder blocks, or no rig description.
    """
    reader = BagReader(path)
    by_type = topics_by_type(reader)
    name, rig, law = bag_rig(reader, by_type, config)
    if SIGNAL_BLOCK not in by_type or ENCODER_BLOCK not in by_type:
        raise BagError(f"{reader.path}: --all needs SignalBlock and EncoderBlock topics")
    signals, encoders = by_type[SIGNAL_BLOCK][0], by_type[ENCODER_BLOCK][0]
    analyser = StreamingAnalyser(
        rig,
        law,
        window_s,
        window_s,
        harmonics=harmonics,
        # Only the judged accelerometers are held: a quarter of the DAQ's 8.
        channels=tuple(translational_channel(m) for m in MEMBERS),
    )
    run = RunAnalysis(name, window_s)
    # File order: the analyser needs each topic's own order only.
    for raw in reader.messages([signals, encoders], log_time_order=False):
        if raw.topic == signals:
            b = SignalBlockData.from_cdr(raw.data)
            reports = analyser.add_signals(
                b.sequence, b.stamp_ns, b.sample_rate_hz, b.channel_names, b.data
            )
        else:
            e = EncoderBlockData.from_cdr(raw.data)
            reports = analyser.add_encoders(
                e.counter_clock_hz, e.counter_epoch_ns, e.window_end_ticks, e.shaft_edges()
            )
        for report in reports:
            run.windows += 1
            run.windows_all_agree += report.result.all_agree
            for entry in report.result.entries:
                key = (entry.stage, entry.harmonic, entry.member)
                t = run.tallies.get(key)
                if t is None:
                    t = run.tallies[key] = EntryTally(
                        *key, entry.predicted_translational, entry.predicted_rotational
                    )
                t.translational[entry.translational] += 1
                t.rotational[entry.rotational] += 1
                t.agree += entry.agree
    run.warnings = list(reader.warnings)  # after reading: a corrupt chunk is found then
    run.gaps = analyser.gaps
    run.failed_windows = analyser.failed_windows
    if analyser.failed_windows:
        run.warnings.append(f"{analyser.failed_windows} window(s) could not be judged")
    return run
