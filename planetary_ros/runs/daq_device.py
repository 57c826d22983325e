"""An openDAQ device as the rig's data source: the connection, which device channel is which
rig channel (the import map's ``device`` section), and its samples with their places on
the device's clock.

openDAQ (PyPI ``opendaq``) is the open SDK DAQ vendors ship: ``daqref://device0`` is its
reference device in this process, ``daq.nd://HOST[:PORT]`` a device or server over its
native streaming protocol. The rate and the times come from each channel's domain signal
(tick resolution times the linear rule's step), not from a rate property: the reference
device set to 25600 Hz steps 39 us ticks, 25641.03 Hz. The SDK reconnects by itself when a
device comes back; this module reports the connection's state and leaves the holes to
:mod:`planetary_ros.runs.device_stream`.
"""

from __future__ import annotations

import contextlib
import datetime as dt
import itertools
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from planetary_ros.runs.errors import RunError
from planetary_ros.runs.import_map import ChannelMap, map_error

#: The prefix of a ``--source`` naming an openDAQ device.
PREFIX = "opendaq:"


def _import_opendaq():
    try:
        import opendaq
    except ImportError as exc:  # a wheel for another Python or platform
        raise RunError(f"opendaq: the openDAQ SDK cannot be loaded here ({exc})") from exc
    return opendaq


@dataclass(frozen=True)
class Domain:
    """A channel's clock: sample ``i`` is at ``zero_ns + i * tick_ns``.

    Attributes:
        resolution_s: one domain tick [s] (exact).
        delta_ticks: ticks between samples (the linear rule's step).
        epoch_ns: the domain's origin [ns since 1970].
    """

    resolution_s: Fraction
    delta_ticks: int
    epoch_ns: int

    @property
    def rate_hz(self) -> float:
        return float(1 / (self.resolution_s * self.delta_ticks))

    @property
    def tick_ns(self) -> float:
        """Nanoseconds between samples."""
        return float(self.resolution_s * self.delta_ticks * 1_000_000_000)


def _domain(where: str, signal) -> Domain:
    dom = signal.domain_signal
    if dom is None:
        raise RunError(f"{where}: the channel's signal has no domain (time) signal")
    desc = dom.descriptor
    rule = desc.rule
    if rule is None or str(rule.type).rsplit(".", 1)[-1] != "Linear":
        raise RunError(f"{where}: its time is not sampled uniformly (domain rule {rule})")
    params = rule.parameters
    res = desc.tick_resolution
    origin = str(desc.origin or "1970-01-01T00:00:00Z").replace("Z", "+00:00")
    try:
        epoch = dt.datetime.fromisoformat(origin)
    except ValueError as exc:
        raise RunError(f"{where}: domain origin {origin!r} is not an ISO 8601 time") from exc
    epoch = epoch if epoch.tzinfo else epoch.replace(tzinfo=dt.UTC)
    return Domain(
        Fraction(int(res.numerator), int(res.denominator)),
        int(params["delta"]),
        round(epoch.timestamp() * 1e9),
    )


def _is(ch, name: str) -> bool:
    """Whether a map's ``channel`` names device channel ``ch``: its name or local id
    (``RefCh0``), its first signal's name (``AI0``), or the end of its global id, a whole
    path segment at least (``RefDev0/IO/AI/RefCh0``; a client puts the server's ids under
    its own root)."""
    sigs = ch.signals_recursive
    if name in (str(ch.name), str(ch.local_id)) or (len(sigs) and name == str(sigs[0].name)):
        return True
    return str(ch.global_id).endswith("/" + name.strip("/"))


class DaqDevice:
    """An openDAQ device connected, its mapped channels' readers open.

    Args:
        connection: openDAQ connection string (``daq.nd://127.0.0.1``).
        channels: the map's ``device`` channels (``source`` a device channel).
        map_path: the map, for its errors.

    Raises:
        RunError: a device that does not answer, a channel it lacks, channels on different
            clocks: one line naming the connection or the map key.
    """

    def __init__(self, connection: str, channels: tuple[ChannelMap, ...], map_path: str) -> None:
        daq = _import_opendaq()
        self.connection = connection
        builder = daq.InstanceBuilder()
        # The SDK logs each reconnect attempt once a second: this module reports the
        # connection's state itself, in the node's log.
        builder.global_log_level = daq.LogLevel.Off
        self._instance = builder.build()
        try:
            self._device = self._instance.add_device(connection)
        except RuntimeError as exc:
            raise RunError(f"{PREFIX}{connection}: no device answers ({exc})") from exc
        found = list(self._device.channels_recursive)
        self.channels = channels
        self._scales = np.array([c.scale for c in channels])
        signals = []
        for i, c in enumerate(channels):
            match = [ch for ch in found if _is(ch, str(c.source))]
            if len(match) > 1:
                ids = ", ".join(str(ch.global_id) for ch in match)
                raise map_error(
                    map_path,
                    f"device.channels[{i}].channel",
                    c.source,
                    f"names {len(match)} channels of {connection} ({ids}): give more of the id",
                )
            if not match:
                have = ", ".join(str(ch.name) for ch in found) or "none"
                raise map_error(
                    map_path,
                    f"device.channels[{i}].channel",
                    c.source,
                    f"{connection} has no such channel (it has {have})",
                )
            sigs = match[0].signals_recursive
            if not len(sigs):
                raise map_error(
                    map_path, f"device.channels[{i}].channel", c.source, "it has no signal"
                )
            signals.append(sigs[0])
        domains = [
            _domain(f"{PREFIX}{connection}: {c.source}", s)
            for c, s in zip(channels, signals, strict=True)
        ]
        if len({(d.resolution_s, d.delta_ticks) for d in domains}) > 1:
            rates = ", ".join(
                f"{c.source} {d.rate_hz:g} Hz" for c, d in zip(channels, domains, strict=True)
            )
            raise RunError(f"{PREFIX}{connection}: channels on different clocks ({rates})")
        self.domain = domains[0]
        self._signals = signals
        self._readers = [daq.StreamReader(s) for s in signals]
        self._zero_tick: int | None = None
        self.zero_ns: int | None = None

    @property
    def rate_hz(self) -> float:
        return self.domain.rate_hz

    @property
    def connected(self) -> bool:
        """Every connection of the device (configuration, streaming) up; the SDK retries
        the others by itself."""
        statuses = self._device.connection_status_container.statuses
        return all(str(statuses[k]).rsplit(".", 1)[-1] == "Connected" for k in statuses)

    def clock_changed(self) -> str:
        """What differs in the channels' clocks since the connection was opened (a device
        that came back set otherwise); "" where nothing does."""
        for c, s in zip(self.channels, self._signals, strict=True):
            now = _domain(f"{PREFIX}{self.connection}: {c.source}", s)
            if (now.resolution_s, now.delta_ticks) != (
                self.domain.resolution_s,
                self.domain.delta_ticks,
            ):
                return f"{c.source} now samples at {now.rate_hz:.6g} Hz, not {self.rate_hz:.6g}"
            if now.epoch_ns != self.domain.epoch_ns:
                return f"{c.source}'s clock now counts from another origin"
        return ""

    def read(self) -> list[tuple[int, int, np.ndarray]]:
        """What each channel holds now: ``(channel, first sample index, values in the map's
        unit)``, indices counted in samples from the first sample this device read, by the
        domain ticks (a hole in the ticks is a hole in the indices)."""
        out = []
        delta = self.domain.delta_ticks
        for i, r in enumerate(self._readers):
            # A read of what is there even when that is nothing: a reconnected device
            # first sends its signals' descriptors again, an event the reader holds at
            # (counting nothing available) until a read takes it.
            values, ticks = r.read_with_domain(r.available_count, 0)
            if len(values) == 0:
                values, ticks = r.read_with_domain(r.available_count, 0)
            if len(values) == 0:
                continue
            ticks = np.asarray(ticks, dtype=np.int64)
            if self._zero_tick is None:
                self._zero_tick = int(ticks[0])
                self.zero_ns = self.domain.epoch_ns + round(
                    float(self.domain.resolution_s * self._zero_tick) * 1e9
                )
            index = np.rint((ticks - self._zero_tick) / delta).astype(np.int64)
            vals = np.asarray(values, dtype=np.float64) * self._scales[i]
            steps = np.diff(index)
            if np.all(steps == 1):  # consecutive, as a packet is
                out.append((i, int(index[0]), vals))
                continue
            # Where the ticks jump (samples lost between packets), split at the jump.
            cuts = [0, *(np.flatnonzero(steps != 1) + 1).tolist(), index.size]
            for a, b in itertools.pairwise(cuts):
                out.append((i, int(index[a]), vals[a:b]))
        return out

    def close(self) -> None:
        """Disconnect (the readers first, the device after)."""
        self._readers = []
        with contextlib.suppress(RuntimeError):  # already gone with its connection
            self._instance.remove_device(self._device)
