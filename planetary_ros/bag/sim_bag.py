"""A simulated rig run written as a bag: exactly the messages the live simulator node
publishes (signal blocks, encoder blocks, rig info), on the same topics and QoS.

The conversion from a :class:`planetary_ros.gears.simulator.SimBlock` to messages lives
here once, for ``planetary-rig simulate`` and for the rig simulator node.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path

import yaml

from planetary_ros.bag.blocks import (
    ENCODER_BLOCK,
    SIGNAL_BLOCK,
    EncoderBlockData,
    EncoderEdgesData,
    SignalBlockData,
)
from planetary_ros.bag.qos import LATCHED, SENSOR_DATA
from planetary_ros.bag.riginfo import RIG_INFO, rig_info_message
from planetary_ros.bag.writer import BagWriter
from planetary_ros.errors import InputError
from planetary_ros.gears.config import GearConfig
from planetary_ros.gears.imperfections import Imperfections
from planetary_ros.gears.sensors import SensorConfig
from planetary_ros.gears.simulator import SimBlock, Simulator

#: MCAP metadata record with the run's sensor and imperfection settings.
RUN_RECORD = "planetary_rig_run"


def measured_like(seed: int) -> tuple[SensorConfig, Imperfections]:
    """Settings that make a simulated run look measured: small gear errors (sub-micron
    eccentricities, a 0.2 um profile error spread 30 % between pairs), a 0.5 % drive
    speed ripple at 1.7 Hz, sensor noise and encoder jitter, all from one seed. The errors
    stay below the ~1 um working mesh deflection, so the meshes keep contact."""
    sensors = SensorConfig(
        accel_noise_m_s2=0.02, torque_noise_nm=0.2, encoder_jitter_s=2e-9, noise_seed=seed
    )
    imp = Imperfections(
        sun_eccentricity_m=0.3e-6,
        planet_eccentricity_m=0.3e-6,
        ring_eccentricity_m=0.5e-6,
        profile_error_m=0.2e-6,
        profile_spread=0.3,
        speed_ripple=0.005,
        speed_ripple_hz=1.7,
        seed=seed,
    )
    return sensors, imp


NAMESPACE = "/rig"
SIGNALS = f"{NAMESPACE}/signals"
ENCODERS = f"{NAMESPACE}/encoders"
RIGINFO = f"{NAMESPACE}/rig_info"
_NS = 1_000_000_000


def signal_block(block: SimBlock, sequence: int, t0_ns: int) -> SignalBlockData:
    """The SignalBlock of a simulated block; ``t0_ns`` is the absolute time of output 0."""
    return SignalBlockData(
        stamp_ns=t0_ns + round(block.start_s * _NS),
        sequence=sequence,
        sample_rate_hz=block.sample_rate_hz,
        channel_names=[c.name for c in block.channels],
        units=[c.unit for c in block.channels],
        quantities=[c.quantity for c in block.channels],
        data=block.data,
    )


def encoder_block(block: SimBlock, sequence: int, t0_ns: int, sim: Simulator) -> EncoderBlockData:
    """The EncoderBlock of a simulated block's edges, in the counter's own time base."""
    s = sim.sensors
    first = block.encoders[0]
    return EncoderBlockData(
        stamp_ns=t0_ns + round(block.start_s * _NS),
        sequence=sequence,
        counter_clock_hz=s.counter_clock_hz,
        counter_epoch_ns=t0_ns + round(sim.counter_epoch_s * _NS),
        window_start_ticks=first.window_start_ticks,
        window_end_ticks=first.window_end_ticks,
        shafts=[
            EncoderEdgesData(
                shaft=e.shaft,
                lines_per_revolution=s.encoder_lines,
                edges_per_line=s.edges_per_line,
                direction=1,
                first_edge_index=e.first_edge_index,
                edge_ticks=e.ticks,
            )
            for e in block.encoders
        ],
    )


@dataclass
class SimulationResult:
    """What ``simulate`` wrote."""

    bag: Path
    blocks: int
    duration_s: float
    wall_s: float
    contact_losses: int


def simulate_to_bag(
    cfg: GearConfig,
    duration_s: float,
    out: Path,
    *,
    block_s: float = 0.1,
    sensors: SensorConfig | None = None,
    imperfections: Imperfections | None = None,
    start_ns: int | None = None,
    channels: list[str] | None = None,
) -> SimulationResult:
    """Run the rig offline and write the run as a bag (with the sensor and imperfection
    settings as a metadata record, so the run can be repeated). ``channels`` keeps only
    those (default: every simulated channel).

    Raises:
        InputError: a non-positive duration or block length, or an existing ``out``.
    """
    if not duration_s > 0:
        raise InputError(f"--duration {duration_s}: must be > 0 s")
    if not 0 < block_s <= 1:
        raise InputError(f"block duration {block_s} s: must be in (0, 1]")
    started = time.monotonic()
    t0_ns = time.time_ns() if start_ns is None else start_ns
    with BagWriter(out, config_yaml=cfg.to_yaml(), config_name=cfg.name) as bag:
        sim = Simulator(cfg, sensors, imperfections=imperfections)
        bag.add_metadata(
            RUN_RECORD,
            {
                "sensors": yaml.safe_dump(dataclasses.asdict(sim.sensors), sort_keys=False),
                "imperfections": yaml.safe_dump(
                    dataclasses.asdict(sim.imperfections), sort_keys=False
                ),
            },
        )
        bag.add_topic(RIGINFO, RIG_INFO, LATCHED)
        bag.add_topic(SIGNALS, SIGNAL_BLOCK, SENSOR_DATA)
        bag.add_topic(ENCODERS, ENCODER_BLOCK, SENSOR_DATA)
        bag.write(RIGINFO, rig_info_message(cfg, t0_ns), t0_ns)
        names = [c.name for c in sim.channels]
        unknown = sorted(set(channels or []) - set(names))
        if unknown:
            raise InputError(f"channels {unknown}: not simulated (these are: {', '.join(names)})")
        rows = [names.index(c) for c in channels] if channels else None
        samples = max(1, round(block_s * sim.sensors.sample_rate_hz))
        total = round(duration_s * sim.sensors.sample_rate_hz)
        seq = 0
        done = 0
        block = None
        while done < total:
            n = min(samples, total - done)
            block = sim.next_block(n)
            if rows is not None:
                block = dataclasses.replace(
                    block, channels=[block.channels[i] for i in rows], data=block.data[rows]
                )
            stamp = t0_ns + round((block.start_s + n / block.sample_rate_hz) * _NS)
            bag.write(SIGNALS, signal_block(block, seq, t0_ns).to_cdr(), stamp)
            bag.write(ENCODERS, encoder_block(block, seq, t0_ns, sim).to_cdr(), stamp)
            seq += 1
            done += n
    losses = int(block.contact_losses.sum()) if block is not None else 0
    return SimulationResult(out, seq, duration_s, time.monotonic() - started, losses)
