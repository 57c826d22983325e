"""A live source's tacho channels as encoder blocks: each signal block's pulses turned into
the shaft's edges (:class:`planetary_ros.dsp.tacho.PulseTracker`), on an encoder counter
as the import's, with the window a DAQ would latch, so the analyser order-tracks a tacho as
it does an encoder."""

from __future__ import annotations

import math

import numpy as np

from planetary_ros.dsp.tacho import PulseTracker
from planetary_ros.msgs.blocks import EncoderBlockData, EncoderEdgesData, SignalBlockData
from planetary_ros.runs.import_map import TachoMap

#: The counter the tachos' edge times are kept on (an encoder's, as the import's).
TACHO_CLOCK_HZ = 80e6


class TachoEdges:
    """The encoder blocks of one stream's tachos.

    Args:
        tachos: the map's tachos (``source``: a channel of the stream, by name).
        names: the stream's channel names, in its blocks' row order.
        rate_hz: the stream's sample rate [Hz].
        block: samples a signal block.
    """

    def __init__(
        self, tachos: tuple[TachoMap, ...], names: list[str], rate_hz: float, block: int
    ) -> None:
        self.rate_hz = rate_hz
        self.block = block
        self._tachos = [
            (names.index(str(t.source)), t, PulseTracker(rate_hz, t.settings)) for t in tachos
        ]
        self._sent = [0] * len(self._tachos)
        self._window_end = 0
        self._last_seq: int | None = None

    def __bool__(self) -> bool:
        return bool(self._tachos)

    def edges_of(self, b: SignalBlockData, epoch_ns: int) -> EncoderBlockData:
        """The tachos' edges block ``b`` completes, as the encoder block that goes with it
        (the DAQ's rule: edges latched up to the block's last sample; here up to the last
        instant every edge is known, a pulse still rising excepted). A skipped block
        restarts the edges: the pulses in the hole are unknown.

        Args:
            b: the signal block, sequence counted from the stream's first sample.
            epoch_ns: the stream's first sample [ns since the epoch]: the counter's zero.
        """
        gap = self._last_seq is not None and b.sequence != self._last_seq + 1
        self._last_seq = b.sequence
        first = b.sequence * self.block
        shafts, settled = [], []
        for k, (row, t, tracker) in enumerate(self._tachos):
            if gap:
                tracker.restart()
                self._sent[k] = 0
            at = tracker.add(b.data[row], first)
            ticks = np.round(at / self.rate_hz * TACHO_CLOCK_HZ).astype(np.uint64)
            shafts.append(
                EncoderEdgesData(
                    shaft=t.shaft,
                    lines_per_revolution=t.settings.pulses_per_revolution,
                    edges_per_line=1,
                    direction=1,
                    first_edge_index=self._sent[k],
                    edge_ticks=ticks,
                )
            )
            self._sent[k] += ticks.size
            settled.append(tracker.settled_until)
        start = self._window_end
        end = math.floor(min(settled) / self.rate_hz * TACHO_CLOCK_HZ)
        self._window_end = max(start, end)
        return EncoderBlockData(
            stamp_ns=b.stamp_ns,
            sequence=b.sequence,
            counter_clock_hz=TACHO_CLOCK_HZ,
            counter_epoch_ns=epoch_ns,
            window_start_ticks=start,
            window_end_ticks=self._window_end,
            shafts=shafts,
        )
