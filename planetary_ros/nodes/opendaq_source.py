"""The ``opendaq_source`` node: an openDAQ device in the simulator's place.

Connects to the device (``connection``: ``daq.nd://HOST``, ``daqref://device0``, ...),
reads the channels the import map's ``device`` section names (:mod:`planetary_ros.runs.
daq_device`) and republishes them as the graph's own stream, in its namespace (default
``/rig``): ``signals`` (SignalBlock, one sequence, on the device's clock: :mod:`planetary_ros.
runs.device_stream`), ``encoders`` where the map names a tacho channel, and ``rig_info``
(RigInfo of the config, latched), with ``/diagnostics`` every second. A device that stops
or disconnects is logged, read again when the SDK has reconnected it, and what it did not
deliver is a skipped sequence number (the analyser and the recorder see a gap), logged
with its time range; gone longer than ``reconnect_wait_s``, the run ends (status 3).

Parameters: :data:`PARAMETERS`. The device's samples are thrown away until the source's
own subscribers (the analyser, the recorder) have matched, so they see its first block.
"""

from __future__ import annotations

import time

import rclpy
from rclpy.node import Node

from planetary_ros.errors import InputError
from planetary_ros.gears.config import load_config
from planetary_ros.nodes.diagnostics import DONE, ERROR, OK, WARN, publish_status
from planetary_ros.nodes.parameters import Param, declare
from planetary_ros.nodes.process import Stop, run_node
from planetary_ros.nodes.rig_outputs import CONFIG, HISTORY, STREAM, Absence, Away, RigOutputs
from planetary_ros.runs.daq_device import DaqDevice
from planetary_ros.runs.device_stream import DeviceStream
from planetary_ros.runs.import_map import load_map

NAME = "opendaq_source"
_NS = 1_000_000_000
#: The run's status when the device did not come back.
EXIT_DEVICE_GONE = 3
#: How often the connection's state is asked [s].
CHECK_S = 0.1
#: How often the device's samples are read [s]: its native streaming sends every 20 ms.
READ_S = 0.02
#: The longest a mapped channel may send nothing while the others deliver [s].
CHANNEL_WAIT_S = 10.0

PARAMETERS = (
    CONFIG,
    Param("map", "", "the import map whose device section names the device's channels"),
    Param("connection", "", "openDAQ connection string (daq.nd://HOST, daqref://device0)"),
    *STREAM,
    Param("reconnect_wait_s", 60.0, "longest wait for a disconnected device [s]", above=0.0),
    HISTORY,
)


class OpendaqSource(Node):
    """Republishes an openDAQ device's channels as the graph's signal blocks."""

    def __init__(self, context: rclpy.Context, stop: Stop) -> None:
        super().__init__(NAME, namespace="rig", context=context)
        self.stop = stop
        p = declare(self, PARAMETERS)
        if not p["map"]:
            raise InputError.at("parameter map", "", "an import map with a device section")
        if not p["connection"]:
            raise InputError.at("parameter connection", "", "an openDAQ connection string")
        self.cfg = load_config(p["config"])
        self.map = load_map(p["map"])
        if not self.map.device:
            raise InputError.of(f"{self.map.path}: device", "the map needs a device section")
        self.device = DaqDevice(p["connection"], self.map.device, self.map.path)
        self.rate_hz = self.device.rate_hz
        chans = self.map.device
        block = max(1, round(p["block_duration_s"] * self.rate_hz))
        self.stream = DeviceStream(
            p["connection"],
            self.rate_hz,
            self.device.domain.tick_ns,
            [c.name for c in chans],
            [c.unit for c in chans],
            [c.quantity for c in chans],
            block,
        )
        self.reconnect_wait_s = p["reconnect_wait_s"]
        self.out = RigOutputs(
            self, self.cfg, p, self.rate_hz, block, list(self.stream.channel_names),
            self.map.tachos,
        )  # fmt: skip
        self._start: float | None = None
        self._done = False
        self._away = Absence(self.reconnect_wait_s)  # the device's, once connected
        self._gaps_logged = 0
        self._checked = 0.0  # when the connection's state was last asked
        self.create_timer(READ_S, self._tick)
        self.create_timer(1.0, self._diagnose)
        self.get_logger().info(
            f"{self.cfg.name}: {len(chans)} channel(s) of {p['connection']} "
            f"({', '.join(str(c.source) for c in chans)}), {self.rate_hz:.6g} Hz from its "
            f"clock, {block} samples a block"
        )

    def _tick(self) -> None:
        if self._done:
            self.out.stop_when_acked(self.stop)
            return
        chunks = self.device.read()
        if not self.out.gate.ready():
            return  # before the audience is there: not part of the run
        if self._start is None:
            self._start = time.monotonic()
            chunks = []  # read while the gate was shut
            self.get_logger().info("stream started")
        if self.device.zero_ns is not None:
            self.stream.zero_ns = self.device.zero_ns
        if time.monotonic() - self._checked > CHECK_S:
            self._checked = time.monotonic()
            self._watch_connection()
        self._publish(self.stream.add_read(chunks))
        if self._done:
            return
        waiting = self.stream.waiting_for
        if (
            waiting
            and self.stream.losses.packets
            and time.monotonic() - self._start > (CHANNEL_WAIT_S)
        ):
            # The stream starts once every channel has sent: one that never does is named.
            raise InputError.at(
                f"{self.map.path}: device.channels",
                waiting[0],
                f"no sample within {CHANNEL_WAIT_S:g} s while the others deliver",
            )
        self._log_gaps()

    def _watch_connection(self) -> None:
        """Log the device's going and coming back; end the run if it stays away."""
        change, away_s = self._away.update(time.monotonic(), self.device.connected)
        if change is Away.GONE:
            self.get_logger().warning(
                f"{self.device.connection}: disconnected after {self._data_s():.3f} s of data; "
                f"waiting up to {self.reconnect_wait_s:g} s for it to come back"
            )
        elif change is Away.BACK:
            self.get_logger().info(
                f"{self.device.connection}: connected again after {away_s:.1f} s"
            )
            changed = self.device.clock_changed()
            if changed:  # its samples would be placed on the old clock
                self.get_logger().error(
                    f"{self.device.connection}: came back on another clock ({changed}): the "
                    f"run ends after {self._data_s():.3f} s of data"
                )
                self.stop.exit_code = EXIT_DEVICE_GONE
                self._finish()
        elif change is Away.GIVEN_UP:
            self.get_logger().error(
                f"{self.device.connection}: gone for {away_s:.0f} s: the run "
                f"ends after {self._data_s():.3f} s of data"
            )
            self.stop.exit_code = EXIT_DEVICE_GONE
            self._finish()

    def _data_s(self) -> float:
        return (self.out.last_sequence + 1) * self.out.block_s

    def _publish(self, blocks: list) -> None:
        for b in blocks:
            if self._done:
                return
            if self.out.send(b, self.stream.origin_ns or 0):
                self._finish(final=False)

    def _log_gaps(self, final: bool = False) -> None:
        gaps = self.stream.losses.gaps_ns
        origin = self.stream.origin_ns or 0
        # The last range may still grow while the device is away: logged once closed.
        closed = len(gaps) if final or self._away.since_s is None else len(gaps) - 1
        for a, b in gaps[self._gaps_logged : closed]:
            self.get_logger().warning(
                f"{self.device.connection}: {round((b - a) / _NS * self.rate_hz) + 1} samples "
                f"lost at {(a - origin) / _NS:.3f}-{(b - origin) / _NS:.3f} s of the run"
            )
        self._gaps_logged = max(self._gaps_logged, closed)
        if final:
            self.get_logger().info(self.stream.losses.describe(self.rate_hz))

    def _finish(self, final: bool = True) -> None:
        """The run's data is in: what is still open handed on, what is lost named."""
        if self._done:
            return
        if final:
            self._publish(self.stream.finish())
        self._done = True
        self._log_gaps(final=True)
        self._diagnose()

    def destroy_node(self) -> None:
        self.device.close()
        super().destroy_node()

    def _diagnose(self) -> None:
        data_s = self._data_s()
        wall = time.monotonic() - self._start if self._start else 0.0
        losses = self.stream.losses
        values = {
            "blocks_published": str(self.out.last_sequence + 1),
            "last_sequence": str(self.out.last_sequence),
            DONE: "true" if self._done else "false",
            "simulated_s": f"{data_s:.3f}",
            "real_time_factor": f"{data_s / wall:.3f}" if wall > 0 else "0",
            "stream_start_ns": str(self.stream.origin_ns or 0),
            "sample_rate_hz": f"{self.rate_hz:.6f}",
            "connected": str(self.device.connected).lower(),
            "packets": str(losses.packets),
            "lost_samples": str(losses.lost_samples),
            "gaps": str(len(losses.gaps_ns)),
            "late": str(losses.late),
            "duplicate": str(losses.duplicate),
        }
        away = self._away.since_s is not None
        publish_status(
            self,
            self.out.diag,
            level=ERROR if away else WARN if losses.lost_samples or losses.late else OK,
            name=self.get_fully_qualified_name(),
            message="device disconnected: reconnecting"
            if away
            else "waiting for the audience"
            if self._start is None
            else losses.describe(self.rate_hz)
            if losses.lost_samples or losses.late
            else "streaming",
            hardware_id=self.cfg.name,
            values=values,
        )


def _finish(node: OpendaqSource) -> None:
    node._finish()


def main(argv: list[str] | None = None) -> int:
    return run_node(NAME, OpendaqSource, argv, finish=_finish)


if __name__ == "__main__":
    raise SystemExit(main())
