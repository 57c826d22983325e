"""The ``rig_simulator`` node: the emulated rig's DAQ on ROS 2 topics.

Publishes, in its namespace (default ``/rig``): ``signals`` (SignalBlock) and ``encoders``
(EncoderBlock) every block, ``rig_info`` (RigInfo, transient_local) once, ``/diagnostics``
every second, and ``/clock`` when ``publish_clock`` is set (the data's time base then
starts at 0, sim time). Blocks are reliable with a deep queue: a block is 50 ms of the
rig, and a lost one is a gap in every analysis window it touches (docs/interfaces.md).

Real time: block k goes out when the wall clock reaches its last sample, like a DAQ. If the
model falls behind, the blocks go out late, in order, each with its sequence number (none
is skipped) and diagnostics say how far behind it is.

Parameters: :data:`PARAMETERS` (``ros2 param describe`` shows each; docs/interfaces.md).
``wait_for_subscribers`` (a count) and ``wait_for_nodes`` (names, for consumers on another
host) hold the stream until they matched (at most ``subscriber_wait_s``), so the graph's
recorder and analyser see block 0.
"""

from __future__ import annotations

import dataclasses
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from planetary_rig_msgs.msg import EncoderBlock, RigInfo, SignalBlock
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from planetary_ros.gears.sensors import MAX_SAMPLE_RATE_HZ
from planetary_ros.msgs.definitions import installed
from planetary_ros.msgs.qos import BLOCK_S, HISTORY_S, block_stream
from planetary_ros.msgs.riginfo import RIG_INFO_TYPE, rig_info_message
from planetary_ros.msgs.sim_blocks import encoder_block, signal_block
from planetary_ros.msgs.topics import CLOCK, DIAGNOSTICS, ENCODERS, RIG_INFO, SIGNALS
from planetary_ros.nodes.diagnostics import DONE, OK, WARN, publish_status
from planetary_ros.nodes.gate import GATE, gate_of, stop_when_acked
from planetary_ros.nodes.parameters import Param, declare
from planetary_ros.nodes.process import Stop, exit_process, run_node
from planetary_ros.nodes.qos import LATCHED, RELIABLE, to_rclpy
from planetary_ros.nodes.simulator_request import request_of
from planetary_ros.runs.request import MAX_DURATION_S, RunRequest

NAME = "rig_simulator"
_NS = 1_000_000_000

PARAMETERS = (
    Param("config", "rig", "bundled gear set (model1, model2, model3, rig) or a YAML path"),
    Param(
        "sample_rate_hz",
        RunRequest.sample_rate_hz,
        "DAQ rate [Hz]",
        above=0.0,
        at_most=MAX_SAMPLE_RATE_HZ,
    ),
    Param("block_duration_s", BLOCK_S, "block length [s]", at_most=1.0, above=0.0),
    Param("real_time", True, "paced to the wall clock; false: as fast as possible"),
    Param("publish_clock", False, "publish /clock (sim time; data stamps then start at 0)"),
    Param(
        "measured_like",
        RunRequest.measured_like,
        "gear errors, drive speed ripple, sensor noise (seeded)",
    ),
    Param(
        "accuracy_grade",
        0,
        "gears of ISO 1328-1:2013 flank tolerance class 1..11 and sensor noise (0: off; "
        "not with measured_like)",
        at_least=0,
        at_most=11,
    ),
    Param("seed", RunRequest.seed, "seed of noise and errors", 0),
    Param(
        "duration_s",
        0.0,
        "stop after this many seconds [s] (0: run until stopped)",
        0.0,
        MAX_DURATION_S,
    ),
    Param(
        "harmonics",
        RunRequest.harmonics,
        "analysed harmonics: the sample rate must cover them (0: every one in band)",
        0,
    ),
    *GATE,
    Param("reference_channels", True, "also publish the model's own member motions"),
    Param(
        "profile",
        "",
        "set speed and load over the run: a YAML or CSV profile file (gears.profile; '': "
        "the config's operating point)",
    ),
    Param(
        "integrator",
        RunRequest.integrator,
        "rk4-switch (steps end on every mesh-stiffness switch) or rk4 (fixed steps, faster, "
        "not converged: docs/model.md, Integrators)",
    ),
    Param(
        "history_s",
        HISTORY_S,
        "blocks kept for readers that have not acknowledged them [s]: a recorder stalled "
        "this long loses nothing",
        above=0.0,
        at_most=600.0,
    ),
)


class RigSimulator(Node):
    """Streams the simulated rig; stops itself after ``duration_s`` (when > 0)."""

    def __init__(self, context: rclpy.Context, stop: Stop) -> None:
        super().__init__(NAME, namespace="rig", context=context)
        self.stop = stop
        p = declare(self, PARAMETERS)
        request = request_of(p)
        rate, block_s = request.sample_rate_hz, p["block_duration_s"]
        self.real_time, self.publish_clock = p["real_time"], p["publish_clock"]
        self.duration_s = request.duration_s or 0.0
        self.block_samples = max(1, round(block_s * rate))
        self.block_s = self.block_samples / rate
        self.total = round(self.duration_s / self.block_s) if self.duration_s > 0 else None
        self.t0_ns = 0 if self.publish_clock else time.time_ns()
        # Reliable keep-last: a reader that stalls gets every block back that is still in
        # the history; an older one is gone (and the recorder reports the gap).
        history = to_rclpy(block_stream(p["history_s"], self.block_s))
        self._signals = self.create_publisher(SignalBlock, SIGNALS.relative, history)
        self._encoders = self.create_publisher(EncoderBlock, ENCODERS.relative, history)
        self._info = self.create_publisher(RigInfo, RIG_INFO.relative, LATCHED)
        publishers = [self._signals, self._encoders]
        self._gate = gate_of(self, publishers, p)
        self._diag = self.create_publisher(DiagnosticArray, DIAGNOSTICS.name, RELIABLE)
        self._clock_pub = (
            self.create_publisher(Clock, CLOCK.name, RELIABLE) if self.publish_clock else None
        )
        # The model after the publishers: its build (numba's compiled integrator loaded from
        # the cache, about a second) overlaps the discovery of their subscribers, which
        # runs on DDS's own threads.
        self.sim = request.simulator()
        cfg = self.sim.cfg  # at the profile's first operating point
        # The rig's DAQ channels (accelerometers, torques), and the model's own motions
        # unless switched off.
        self._rows = [
            i
            for i, c in enumerate(self.sim.channels)
            if p["reference_channels"] or c.quantity in ("acceleration", "torque")
        ]
        store = installed().typestore(RIG_INFO_TYPE)
        info = rig_info_message(cfg, time.time_ns(), request.harmonics, request.sample_rate_hz)
        self._info.publish(bytes(store.serialize_cdr(info, RIG_INFO_TYPE)))
        self.published = 0
        self.late = 0
        self.compute_s = 0.0
        self.lag_s = 0.0
        # Held by the gate, the stream starts (and says so) when the gate opens.
        self._begin_stream(announce=not self._gate.waiting)
        self._finished_at: float | None = None
        self._behind_since: float | None = None
        self._next_block = None
        period = min(self.block_s / 4, 0.005) if self.real_time else 0.0
        self.create_timer(period, self._tick)
        self.create_timer(1.0, self._diagnose)
        self.get_logger().info(
            f"{cfg.name}: {rate:g} Hz, {self.block_samples} samples a block, "
            f"{'real time' if self.real_time else 'as fast as possible'}"
            + (f", {self.duration_s:g} s" if self.total else "")
        )

    def _begin_stream(self, announce: bool = True) -> None:
        """The stream's clock starts now: sample 0 is stamped with this wall time (0 in
        sim time), so a report's latency is its publish time minus its window's end.
        ``announce``: log "stream started" (what a reader of the log, and the tests, wait
        for)."""
        self._start = time.monotonic()
        if not self.publish_clock:
            self.t0_ns = time.time_ns()
        if announce:
            self.get_logger().info("stream started")

    def _tick(self) -> None:
        if self._gate.waiting:
            if not self._gate.ready():
                return
            self._begin_stream()
        if self._finished_at is not None:
            stop_when_acked([self._signals, self._encoders], self.stop, status=self._diag)
            return
        elapsed = time.monotonic() - self._start
        due = int(elapsed / self.block_s) if self.real_time else self.published + 1
        if self.total is not None:
            due = min(due, self.total)
        if due - self.published > 1:
            self.late += 1
        # At most a few blocks per tick, so diagnostics and shutdown are still served.
        for _ in range(min(due - self.published, 4)):
            self._publish_one()
        self.lag_s = max(0.0, elapsed - self.published * self.block_s) if self.real_time else 0.0
        self._note_lag()
        if (
            self.real_time
            and self._next_block is None
            and (self.total is None or self.published < self.total)
        ):
            self._prepare()
        if self.total is not None and self.published >= self.total:
            self._finished_at = time.monotonic()
            self._diagnose()

    def _note_lag(self) -> None:
        """Log falling behind real time (a stalled or starved process) and catching up: the
        blocks are all sent, late, none skipped."""
        behind = self.real_time and self.lag_s > 2 * self.block_s
        if behind and self._behind_since is None:
            self._behind_since = time.monotonic()
            self.get_logger().warning(
                f"cannot keep up: {self.lag_s:.2f} s behind real time at block "
                f"{self.published}; catching up (no block is skipped)"
            )
        elif not behind and self._behind_since is not None:
            self.get_logger().info(
                f"caught up after {time.monotonic() - self._behind_since:.2f} s at block "
                f"{self.published}"
            )
            self._behind_since = None

    def _prepare(self) -> None:
        """Simulate the next block ahead of its time: like a DAQ, it is then sent the moment
        its last sample is due, and the integrator's time does not add to the latency."""
        t = time.perf_counter()
        self._next_block = self.sim.next_block(self.block_samples)
        self.compute_s += time.perf_counter() - t

    def _publish_one(self) -> None:
        seq = self.published
        if self._next_block is None:
            self._prepare()
        block = self._next_block
        self._next_block = None
        if len(self._rows) < len(block.channels):
            block = dataclasses.replace(
                block,
                channels=[block.channels[i] for i in self._rows],
                data=block.data[self._rows],
            )
        self._signals.publish(signal_block(block, seq, self.t0_ns).to_cdr())
        self._encoders.publish(encoder_block(block, seq, self.t0_ns, self.sim).to_cdr())
        self.published += 1
        if self._clock_pub is not None:
            msg = Clock()
            end_ns = self.t0_ns + round(self.published * self.block_s * _NS)
            msg.clock.sec, msg.clock.nanosec = divmod(end_ns, _NS)
            self._clock_pub.publish(msg)

    def _set_point(self, t_s: float) -> tuple[float, float]:
        """The set speed [rpm] and load [N m] at stream time ``t_s``."""
        if self.sim.profile is None:
            op = self.sim.cfg.operating
            return op.input_speed_rpm, op.load_torque_nm
        speed, load = self.sim.profile.at(t_s)
        return float(speed), float(load)

    def _diagnose(self) -> None:
        # The streamed span: frozen when the run has streamed its duration.
        wall = (self._finished_at or time.monotonic()) - self._start
        simulated = self.published * self.block_s
        behind = self.real_time and self.lag_s > 2 * self.block_s
        set_rpm, set_nm = self._set_point(simulated)
        publish_status(
            self,
            self._diag,
            level=WARN if behind else OK,
            name=self.get_fully_qualified_name(),
            message=(
                f"cannot keep up: {self.lag_s:.2f} s behind real time"
                if behind
                else "waiting for subscribers"
                if self._gate.waiting
                else "streaming"
            ),
            hardware_id=self.sim.cfg.name,
            values={
                "blocks_published": str(self.published),
                # The newest block's sequence number: a recorder that holds less at the end
                # lost the rest (bag_recorder).
                "last_sequence": str(self.published - 1),
                # The stream is whole: a consumer on another host stops on it.
                DONE: "true" if self._finished_at is not None else "false",
                # The run's length (0: until stopped), for a view on another host.
                "duration_s": f"{self.duration_s:g}",
                "simulated_s": f"{simulated:.3f}",
                "real_time_factor": f"{simulated / wall:.3f}" if wall > 0 else "0",
                "model_speed_factor": (
                    f"{simulated / self.compute_s:.2f}" if self.compute_s else "0"
                ),
                "lag_s": f"{self.lag_s:.3f}",
                "late_ticks": str(self.late),
                "contact_losses": str(int(self.sim.contact_losses.sum())),
                # Sample 0's stamp: a viewer places a report's window in the run with it.
                "stream_start_ns": str(self.t0_ns),
                # What the drive and the dynamometer are set to now (a profile's).
                "set_speed_rpm": f"{set_rpm:.1f}",
                "set_load_nm": f"{set_nm:.1f}",
            },
        )


def main(argv: list[str] | None = None) -> int:
    return run_node(NAME, RigSimulator, argv)


if __name__ == "__main__":
    exit_process(main())
