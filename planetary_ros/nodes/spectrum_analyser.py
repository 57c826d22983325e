"""The ``spectrum_analyser`` node: the live tuning judgement.

Subscribes to ``signals``, ``encoders`` and ``rig_info`` in its namespace (default
``/rig``) and feeds :class:`planetary_ros.dsp.streaming.StreamingAnalyser`. At every hop it
publishes a ``tuning_report`` (TuningReport), and every ``spectrum_interval_s`` the
``spectrum`` (Spectrum) of each judged member's translation and rotation with its judged
lines (:mod:`planetary_ros.dsp.judged_spectra`), and ``/diagnostics`` once a second.

The gear set comes from the rig info; the ``config`` parameter stands in where no rig info
comes (a foreign publisher, an old bag). Blocks that do not fit the stream (another channel
layout, rate or unit while the sequence continues, a malformed message) are logged,
counted and skipped; a publisher restart (the sequence starts over) is followed; gaps are
counted and the analysis restarts after them. Nothing here raises out of a callback.

Parameters: :data:`PARAMETERS` (``ros2 param describe`` shows each; docs/interfaces.md).
"""

from __future__ import annotations

import array
import dataclasses
import math
import time
from collections import deque

import numpy as np
import rclpy
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from planetary_rig_msgs.msg import (
    EncoderBlock,
    HarmonicEntry,
    RigInfo,
    SignalBlock,
    Spectrum,
    SpectrumLine,
    StageVerdict,
    TuningReport,
)
from rclpy.node import Node

from planetary_ros.dsp.analysis import judged_channels, rotational_unit
from planetary_ros.dsp.judged_spectra import MemberSpectrum, member_spectra, shown_band_hz
from planetary_ros.dsp.settings import DEFAULT, AnalysisSettings
from planetary_ros.dsp.streaming import StreamingAnalyser, StreamReport
from planetary_ros.gears.config import load_config
from planetary_ros.msgs.blocks import EncoderBlockData, SignalBlockData
from planetary_ros.msgs.definitions import installed
from planetary_ros.msgs.riginfo import (
    RIG_INFO_TYPE,
    RigDescription,
    rig_description,
    rig_from_info,
)
from planetary_ros.msgs.topics import (
    DIAGNOSTICS,
    ENCODERS,
    RIG_INFO,
    SIGNALS,
    TUNING_REPORT,
    spectrum_topic,
)
from planetary_ros.nodes.diagnostics import OK, WARN, QuietStatus, publish_status
from planetary_ros.nodes.errors import ParameterError
from planetary_ros.nodes.parameters import Param, declare
from planetary_ros.nodes.process import Stop, exit_process, run_node
from planetary_ros.nodes.qos import LATCHED, RECORDER, RELIABLE
from planetary_ros.tuning_class import Direction

NAME = "spectrum_analyser"
PARAMETERS = (
    Param("config", "", "gear set used only where no rig info arrives"),
    Param("window_s", DEFAULT.window_s, "analysis window [s] (>= 1 s for 1 Hz lines)", 1.0),
    Param("hop_s", DEFAULT.hop_s, "report interval [s], in (0, window_s]"),
    Param(
        "harmonics",
        DEFAULT.harmonics,
        "judge harmonics 1..L of each mesh frequency at most (0: every one in band)",
        0,
    ),
    Param(
        "spectrum_max_hz",
        0.0,
        "band of the published spectra [Hz] (0: past the highest judged line and 99 % of each "
        "accelerometer's power, to Nyquist)",
        0.0,
    ),
    Param(
        "name_check",
        True,
        "stop if another node of this name started before this one (off for a node started "
        "again, which takes over from its dead predecessor)",
    ),
    Param(
        "encoders",
        True,
        "the stream carries encoder blocks (false: a rig without encoders; each window is "
        "read at the rig info's speed when full, rotation not judged)",
    ),
    Param(
        "spectrum_interval_s",
        1.0,
        "least time between published spectra [s] of the data's time (0: every report)",
        0.0,
    ),
)
_NS = 1_000_000_000
#: Units the judged channels must carry (the analysis works in SI).
REQUIRED_UNIT = {"acceleration": "m/s^2"}
#: Signal and encoder blocks held while no rig info has come (4 s of 50 ms blocks).
HELD_BLOCKS = 160
#: Stamps after 2001 are wall-clock time; sim time starts at 0.
WALL_CLOCK_NS = 1_000_000_000 * 1_000_000_000
#: A report later than this after its window is not live data (a replayed bag) [ns].
LIVE_NS = 60 * _NS
#: The analyser's start time, latched on a topic of its own name: a namesake that finds an
#: earlier start there is the newcomer and stops. Discovery on a loaded machine can take
#: seconds, so a look at the graph at one moment missed a namesake found later; a latched
#: start time reaches the newcomer whenever discovery completes, and only the newcomer
#: stops. (Across hosts the wall clocks must agree to better than the two starts' gap.)
STARTED = "~/started"


def _nan(x: float | None) -> float:
    """A message field has no None: an unknown value is NaN."""
    return math.nan if x is None else x


def _time(ns: int) -> tuple[int, int]:
    return divmod(int(ns), _NS)


class SpectrumAnalyser(Node):
    def __init__(self, context: rclpy.Context, stop: Stop) -> None:
        super().__init__(NAME, namespace="rig", context=context)
        self.stop = stop
        p = declare(self, PARAMETERS)
        self.spectrum_max_hz = p["spectrum_max_hz"]
        self.encoders = p["encoders"]
        self.spectrum_interval_ns = round(p["spectrum_interval_s"] * _NS)
        self._last_spectrum_ns: int | None = None
        window_s, hop_s = p["window_s"], p["hop_s"]
        if not 0 < hop_s <= window_s:
            raise ParameterError.at("parameter hop_s", hop_s, "must be in (0, window_s]")
        self.settings = AnalysisSettings(window_s=window_s, hop_s=hop_s, harmonics=p["harmonics"])
        self.analyser: StreamingAnalyser | None = None
        self._held: deque = deque(maxlen=HELD_BLOCKS)
        self.config_name = ""
        if p["config"]:
            cfg = load_config(p["config"])
            self._start(rig_description(cfg, self.settings.harmonics), "config parameter")
        self._layout: tuple | None = None
        self._last_seq: int | None = None
        #: The newest signal block's sequence number, analysed or skipped (-1: none yet).
        self.seen_sequence = -1
        #: The newest encoder block's sequence number taken (-1: none yet).
        self.seen_encoder_sequence = -1
        self.bad_blocks = 0
        self.waiting_blocks = 0
        self.reports = 0
        self.last_latency_ms = float("nan")
        self.last_analysis_ms = float("nan")
        self.busy_s = 0.0  # time in the analysis, for diagnostics beside the process's CPU
        self.last_error = ""
        self._store = installed().typestore(RIG_INFO_TYPE)
        sub = self.create_subscription
        sub(SignalBlock, SIGNALS.relative, self._on_signals, RECORDER, raw=True)
        sub(EncoderBlock, ENCODERS.relative, self._on_encoders, RECORDER, raw=True)
        sub(RigInfo, RIG_INFO.relative, self._on_info, LATCHED, raw=True)
        self._report = self.create_publisher(TuningReport, TUNING_REPORT.relative, RELIABLE)
        # Every spectrum's publisher from the start, so that a recorder finds them at once.
        self._spectra = {
            t: self.create_publisher(Spectrum, t.relative, RELIABLE)
            for t in (spectrum_topic(m, d) for m in self.settings.members for d in Direction)
        }
        self._diag = self.create_publisher(DiagnosticArray, DIAGNOSTICS.name, RELIABLE)
        self._started_ns = time.time_ns()
        self._started = self.create_publisher(Time, STARTED, LATCHED)
        self._started.publish(Time(sec=self._started_ns // _NS, nanosec=self._started_ns % _NS))
        if p["name_check"]:
            self.create_subscription(Time, STARTED, self._check_name, LATCHED)
        self.create_timer(1.0, self._diagnose)
        self._quiet = QuietStatus(self, self._diagnose)

    def _start(self, rig: RigDescription, source: str) -> None:
        self.config_name = rig.config_name
        self.analyser = StreamingAnalyser(
            rig.lines,
            rig.law,
            self.settings,
            # Only the judged channels are buffered and handed to each window (4 of the
            # 26 channels at the stress rate: a window of all of them was 21 MB, copied
            # every hop).
            channels=judged_channels(self.settings.members),
            keep_spectra=True,
            encoders=self.encoders,
        )
        self.get_logger().info(f"analysing {rig.config_name!r} (gear set from the {source})")
        # Blocks that came before the rig info (DDS does not order topics, and the
        # executor may serve the blocks' subscription first) are analysed now, in order.
        held, self._held = list(self._held), deque(maxlen=HELD_BLOCKS)
        for callback, raw in held:
            callback(raw)

    def _hold(self, callback, raw: bytes) -> None:
        """Keep a block until the gear set is known (the oldest drop out, counted)."""
        if len(self._held) == self._held.maxlen:
            self.waiting_blocks += 1
        self._held.append((callback, raw))

    # -- input ------------------------------------------------------------------------

    def _on_info(self, raw: bytes) -> None:
        try:
            rig = rig_from_info(self._store.deserialize_cdr(raw, RIG_INFO_TYPE))
        except Exception as exc:  # anything a foreign publisher sends: never a crash
            self._bad(f"rig info not readable: {exc}")
            return
        if self.analyser is None or self.analyser.rig != rig.lines:
            self._start(rig, "rig info")

    def _bad(self, why: str) -> None:
        self.bad_blocks += 1
        self.last_error = why
        self.get_logger().warning(f"skipped: {why}", throttle_duration_sec=5.0)

    def _on_signals(self, raw: bytes) -> None:
        self._quiet.heard()
        try:
            block = SignalBlockData.from_cdr(raw)
        except Exception as exc:  # rosbags raises its own SerdeError on short buffers
            self._bad(f"malformed signal block: {exc}")
            return
        if self.analyser is not None:  # a held block is seen when it is analysed
            self.seen_sequence = block.sequence
        layout = (tuple(block.channel_names), tuple(block.units), block.sample_rate_hz)
        # Only a block that continues the sequence must keep the layout; after a gap or a
        # restart (any other sequence number) a new layout starts a new stream.
        continues = self._last_seq is not None and block.sequence == self._last_seq + 1
        if self._layout is not None and layout != self._layout and continues:
            self._bad(
                f"signal block {block.sequence}: channels, units or rate changed mid-stream "
                f"({len(block.channel_names)} channels at {block.sample_rate_hz:g} Hz)"
            )
            return
        for name, unit, quantity in zip(
            block.channel_names, block.units, block.quantities, strict=True
        ):
            want = REQUIRED_UNIT.get(quantity)
            if name.endswith("_acc_x") and want is not None and unit != want:
                self._bad(f"signal block {block.sequence}: {name} in {unit!r}, expected {want!r}")
                return
        if self.analyser is None:
            self._hold(self._on_signals, raw)
            return
        t = time.perf_counter()
        try:
            reports = self.analyser.add_signals(
                block.sequence,
                block.stamp_ns,
                block.sample_rate_hz,
                block.channel_names,
                block.data,
            )
        except Exception as exc:  # a block the stream cannot take: count, skip, go on
            self._bad(f"signal block {block.sequence}: {exc}")
            return
        self._layout = layout
        self._last_seq = block.sequence
        self._publish(reports, time.perf_counter() - t)

    def _on_encoders(self, raw: bytes) -> None:
        self._quiet.heard()
        if self.analyser is None:
            self._hold(self._on_encoders, raw)
            return
        try:
            block = EncoderBlockData.from_cdr(raw)
        except Exception as exc:
            self._bad(f"malformed encoder block: {exc}")
            return
        self.seen_encoder_sequence = block.sequence
        t = time.perf_counter()
        try:
            reports = self.analyser.add_encoders(
                block.counter_clock_hz,
                block.counter_epoch_ns,
                block.window_end_ticks,
                block.shafts,
            )
        except Exception as exc:
            self._bad(f"encoder block {block.sequence}: {exc}")
            return
        self._publish(reports, time.perf_counter() - t)

    # -- output -----------------------------------------------------------------------

    def _publish(self, reports: list[StreamReport], analysis_s: float) -> None:
        self.busy_s += analysis_s
        if reports:
            self.last_analysis_ms = 1e3 * analysis_s / len(reports)
        for report in reports:
            self._report.publish(report_message(report, self.config_name))
            self._publish_spectra(report)
            self.reports += 1
            # Meaningful when the data are stamped in wall time as they are made (not sim
            # time from 0, not a replayed bag's old stamps: 397 s was reported for those).
            latency_ns = time.time_ns() - report.window_end_ns
            live = report.window_end_ns > WALL_CLOCK_NS and 0 <= latency_ns < LIVE_NS
            self.last_latency_ms = latency_ns / 1e6 if live else float("nan")

    def _publish_spectra(self, report: StreamReport) -> None:
        last = self._last_spectrum_ns
        # A restarted stream (time going back) publishes at once.
        if last is not None and last <= report.window_end_ns < last + self.spectrum_interval_ns:
            return
        self._last_spectrum_ns = report.window_end_ns
        members = self.settings.members
        result = report.result
        if self.spectrum_max_hz:
            specs = member_spectra(result, members, self.spectrum_max_hz)
        else:  # where the lines and the power are, as analyse's spectra.png shows them
            nyquist_hz = self._layout[2] / 2 if self._layout else result.band_edge_hz
            wide = member_spectra(result, members, nyquist_hz)
            specs = member_spectra(result, members, shown_band_hz(result, wide, nyquist_hz))
        for spec in specs:
            topic = spectrum_topic(spec.member, spec.direction)
            self._spectra[topic].publish(_spectrum_msg(spec, report.window_end_ns))

    def _check_name(self, started: Time) -> None:
        """A second analyser of the same name doubles every report in a bag and in `up`'s
        count: the one that finds an earlier namesake's start stops, saying how to name it
        (its own start, and a later one's, leave it running)."""
        if started.sec * _NS + started.nanosec < self._started_ns:
            self.get_logger().error(
                f"another node {self.get_fully_qualified_name()} is on the graph (ROS domain "
                f"{self.context.get_domain_id()}): stopping; give a second analyser its own "
                "name (--ros-args -r __node:=spectrum_analyser_2)"
            )
            self.stop.exit_code = 2
            self.stop()

    def _diagnose(self) -> None:
        a = self.analyser
        counters = {
            "reports": self.reports,
            "gaps": a.gaps if a else 0,
            "bad_blocks": self.bad_blocks,
            "failed_windows": a.failed_windows if a else 0,
            "dropped_windows": a.dropped_windows if a else 0,
            "encoder_restarts": a.encoder_restarts if a else 0,
            "blocks_dropped_waiting_for_rig_info": self.waiting_blocks,
        }
        level = OK
        message = "analysing"
        if a is None:
            level, message = WARN, "waiting for rig info (or a config parameter)"
        elif self.bad_blocks or (a.failed_windows if a else 0):
            level = WARN
            message = self.last_error or (a.last_error if a else "")
        values = {k: str(v) for k, v in counters.items()}
        values["last_sequence"] = str(self.seen_sequence)
        # A window can wait on its encoder block, which may come after the signals' block:
        # ``up`` stops the graph only once both are in (nodes/up.py, drained).
        values["last_encoder_sequence"] = str(self.seen_encoder_sequence)
        values["report_latency_ms"] = f"{self.last_latency_ms:.1f}"
        values["analysis_ms"] = f"{self.last_analysis_ms:.1f}"
        values["analysis_s"] = f"{self.busy_s:.2f}"
        values["process_cpu_s"] = f"{time.process_time():.2f}"
        publish_status(
            self,
            self._diag,
            level=level,
            name=self.get_fully_qualified_name(),
            message=message,
            hardware_id=self.config_name,
            values=values,
        )


def report_message(report: StreamReport, config_name: str) -> TuningReport:
    """The TuningReport of one hop (also what the live view's tests feed it)."""
    msg = TuningReport()
    msg.header.stamp.sec, msg.header.stamp.nanosec = _time(report.window_end_ns)
    msg.window_start.sec, msg.window_start.nanosec = _time(report.window_start_ns)
    msg.window_end.sec, msg.window_end.nanosec = _time(report.window_end_ns)
    msg.resolution_hz = 1e9 / (report.window_end_ns - report.window_start_ns)
    msg.input_speed_rpm = report.result.measured_input_hz * 60.0
    msg.config_name = config_name
    result = report.result
    for e in result.entries:
        t, r = e.translational, e.rotational
        msg.entries.append(
            HarmonicEntry(
                stage=e.stage,
                harmonic=e.harmonic,
                member=e.member,
                frequency_hz=r.line.frequency_hz,
                translational_channel=t.channel,
                rotational_channel=r.channel,
                translational=str(t.measured),
                rotational=str(r.measured),
                predicted_translational=str(t.predicted or ""),
                predicted_rotational=str(r.predicted or ""),
                translational_amplitude=t.line.amplitude,
                translational_unit="m/s^2",
                rotational_amplitude=r.line.amplitude,
                rotational_unit=rotational_unit(r.channel),
                translational_snr_db=t.line.snr_db,
                rotational_snr_db=r.line.snr_db,
                agree=e.agree,
                translational_cause=str(t.cause or ""),
                rotational_cause=str(r.cause or ""),
                translational_depth_db=_nan(t.depth_db),
                rotational_depth_db=_nan(r.depth_db),
            )
        )
    msg.indeterminate_count = result.indeterminate
    msg.gaps_detected = report.gaps
    msg.all_agree = result.all_agree
    for v in result.verdicts:
        alt = v.best_alternative
        msg.verdicts.append(
            StageVerdict(
                stage=v.stage,
                direction=str(v.direction),
                verdict=str(v.verdict),
                score=v.score,
                direction_score=v.direction_score,
                alternative_planets=alt.planets if alt else 0,
                alternative_residue=alt.residue if alt else 0,
                alternative_score=alt.score if alt else math.nan,
                margin=v.margin if math.isfinite(v.margin) else math.nan,
            )
        )
    msg.verdict = str(result.verdict or "")
    return msg


def _floats(values: np.ndarray) -> array.array:
    """A float32[] field's value: rosidl's setter copies an ``array.array`` whole, where it
    turns a numpy array into one element by element, about half the analyser's time at
    the stress rate (docs/performance.md, "Live")."""
    return array.array("f", np.ascontiguousarray(values, dtype=np.float32).tobytes())


def _spectrum_msg(spec: MemberSpectrum, stamp_ns: int) -> Spectrum:
    msg = Spectrum()
    msg.header.stamp.sec, msg.header.stamp.nanosec = _time(stamp_ns)
    msg.member, msg.direction = spec.member, str(spec.direction)
    msg.channel, msg.unit, msg.window = spec.channel, spec.unit, spec.window
    msg.order_tracked = spec.order_tracked
    msg.speed_rpm = 60.0 * spec.speed_hz
    msg.frequency_start_hz = spec.frequency_start_hz
    msg.frequency_step_hz = spec.frequency_step_hz
    db = spec.amplitude_db
    msg.amplitudes = _floats(spec.amplitude)
    msg.frequencies_hz = _floats(spec.frequency_hz)
    msg.amplitudes_db = _floats(db)
    for name, marks in spec.marks_db(db).items():
        setattr(msg, f"{name}_db", _floats(marks))
    # JudgedLine has SpectrumLine's fields, named alike (docs/interfaces.md).
    msg.lines = [SpectrumLine(**dataclasses.asdict(ln)) for ln in spec.lines]
    return msg


def main(argv: list[str] | None = None) -> int:
    return run_node(NAME, SpectrumAnalyser, argv)


if __name__ == "__main__":
    exit_process(main())
