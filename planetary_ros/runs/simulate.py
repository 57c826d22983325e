"""``planetary-rig simulate``: a simulated rig run written as a bag, exactly the messages
the live simulator node publishes (signal blocks, encoder blocks, rig info), on the same
topics (:mod:`planetary_ros.msgs.sim_blocks` converts both).
"""

from __future__ import annotations

import dataclasses
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from planetary_ros.bag.writer import BagWriter
from planetary_ros.gears.simulator import SimBlock, Simulator
from planetary_ros.msgs.qos import BLOCKS, LATCHED
from planetary_ros.msgs.riginfo import rig_info_message
from planetary_ros.msgs.sim_blocks import encoder_block, signal_block
from planetary_ros.msgs.topics import ENCODERS, RIG_INFO, SIGNALS
from planetary_ros.runs.errors import RunError
from planetary_ros.runs.request import RunRequest

#: MCAP metadata record with the run's sensor and imperfection settings.
RUN_RECORD = "planetary_rig_run"
#: MCAP metadata record with what the run did: its mesh contact losses (gear errors
#: beyond the ~1 um working deflection open meshes: physics of a lightly loaded rig).
RUN_RESULT = "planetary_rig_run_result"
_NS = 1_000_000_000


@dataclass
class SimulationResult:
    """What ``simulate`` wrote."""

    bag: Path
    blocks: int
    duration_s: float
    wall_s: float
    contact_losses: int


def simulate_to_bag(
    request: RunRequest,
    out: Path,
    *,
    block_s: float = 0.1,
    start_ns: int | None = None,
    channels: list[str] | None = None,
) -> SimulationResult:
    """Run the requested simulation offline and write it as a bag (:func:`write_run`).

    Raises:
        RunError: a request without a duration, or :func:`write_run`'s errors.
    """
    if request.duration_s is None:
        raise RunError.of("duration_s", "an offline run needs one")
    return write_run(
        request.simulator(),
        request.duration_s,
        out,
        block_s=block_s,
        start_ns=start_ns,
        channels=channels,
        harmonics=request.harmonics,
    )


def write_run(
    sim: Simulator,
    duration_s: float,
    out: Path,
    *,
    block_s: float = 0.1,
    start_ns: int | None = None,
    channels: list[str] | None = None,
    harmonics: int = 0,
) -> SimulationResult:
    """Run ``sim`` for ``duration_s`` and write the run as a bag (with the sensor and
    imperfection settings and the profile as a metadata record, so the run can be repeated,
    and its contact losses as another, :data:`RUN_RESULT`). ``channels`` keeps only those
    (default: every simulated channel). The bag's config and rig info are the simulator's:
    with a profile, its first operating point; the rig info's law covers harmonics
    1..``harmonics``, 0 every one the analyser judges at the run's rate. A simulator built
    by hand (other sensors than a run request makes) is written the same way.

    Raises:
        RunError: a non-positive duration or block length, or a channel not simulated.
        BagError: an existing ``out``.
    """
    if not duration_s > 0:
        raise RunError.at("duration_s", duration_s, "must be > 0 s")
    if not 0 < block_s <= 1:
        raise RunError.at("block_s", block_s, "must be in (0, 1] s")
    started = time.monotonic()
    t0_ns = time.time_ns() if start_ns is None else start_ns
    cfg = sim.cfg
    rows = _kept_rows(sim, channels)
    # The writer refuses an existing path: what it creates is this call's own, and a run
    # that fails (a full disk, Ctrl-C) leaves no bag that looks whole.
    bag = BagWriter(out, config_yaml=cfg.to_yaml(), config_name=cfg.name)
    try:
        with bag:
            bag.add_metadata(RUN_RECORD, _run_record(sim))
            bag.add_topic(RIG_INFO.name, RIG_INFO.msgtype, LATCHED)
            # Offered as the live simulator offers them: a replay is the live stream again.
            bag.add_topic(SIGNALS.name, SIGNALS.msgtype, BLOCKS)
            bag.add_topic(ENCODERS.name, ENCODERS.msgtype, BLOCKS)
            info = rig_info_message(cfg, t0_ns, harmonics, sim.sensors.sample_rate_hz)
            bag.write(RIG_INFO.name, info, t0_ns)
            samples = max(1, round(block_s * sim.sensors.sample_rate_hz))
            total = round(duration_s * sim.sensors.sample_rate_hz)
            seq = 0
            done = 0
            block = None
            while done < total:
                n = min(samples, total - done)
                block = _keep(sim.next_block(n), rows)
                stamp = t0_ns + round((block.start_s + n / block.sample_rate_hz) * _NS)
                bag.write(SIGNALS.name, signal_block(block, seq, t0_ns).to_cdr(), stamp)
                bag.write(ENCODERS.name, encoder_block(block, seq, t0_ns, sim).to_cdr(), stamp)
                seq += 1
                done += n
            per_mesh = block.contact_losses if block is not None else sim.contact_losses
            bag.add_metadata(RUN_RESULT, _run_result(per_mesh, done / sim.sensors.sample_rate_hz))
    except BaseException:
        shutil.rmtree(bag.path, ignore_errors=True)
        raise
    losses = int(per_mesh.sum())
    return SimulationResult(out, seq, duration_s, time.monotonic() - started, losses)


def _run_record(sim: Simulator) -> dict[str, str]:
    """The settings a run repeats from: sensors and imperfections, as YAML."""
    out = {
        "sensors": yaml.safe_dump(dataclasses.asdict(sim.sensors), sort_keys=False),
        "imperfections": yaml.safe_dump(dataclasses.asdict(sim.imperfections), sort_keys=False),
    }
    if sim.profile is not None:
        p = sim.profile
        table = {
            "time_s": list(p.time_s),
            "speed_rpm": list(p.speed_rpm),
            "load_nm": list(p.load_nm),
        }
        out["profile"] = yaml.safe_dump({"table": table}, sort_keys=False)
    return out


def _run_result(contact_losses: np.ndarray, simulated_s: float) -> dict[str, str]:
    """The run's facts known only at its end: mesh contact losses, total and per mesh
    (the model's mesh order: per stage, per planet, sun mesh then ring mesh)."""
    return {
        "simulated_s": f"{simulated_s:g}",
        "contact_losses": str(int(contact_losses.sum())),
        "contact_losses_per_mesh": " ".join(str(int(n)) for n in contact_losses),
    }


def _kept_rows(sim: Simulator, channels: list[str] | None) -> list[int] | None:
    """Rows of the simulated channels to keep (None: all).

    Raises:
        RunError: a channel the simulator does not have.
    """
    names = [c.name for c in sim.channels]
    unknown = sorted(set(channels or []) - set(names))
    if unknown:
        raise RunError.at("channels", unknown, f"not simulated (these are: {', '.join(names)})")
    return [names.index(c) for c in channels] if channels else None


def _keep(block: SimBlock, rows: list[int] | None) -> SimBlock:
    if rows is None:
        return block
    return dataclasses.replace(
        block, channels=[block.channels[i] for i in rows], data=block.data[rows]
    )
