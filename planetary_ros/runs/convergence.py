"""The integrators' convergence study: how far a run's law lines sit from the converged run.

Every run of a study starts from one state (a simulator's at output time 0, after the
static equilibrium and the settle), so what differs is the integration alone, and its
lines are tone fits over the same span. The converged run is ``rk4-switch`` at 16 steps a
sample: its steps end on every stiffness switch, so it converges at RK4's fourth order
(docs/model.md, "Integrators"), and its state after 10 ms agrees with scipy's RK45 at
rtol 1e-10 to 5.8e-10 of the largest coordinate (bench/peer_solve_ivp.py's
reference_check).

Lines: for both suns, l = 1..5 of each stage, translation on the sun's x (both sidebands
l f_m +- f_c, of which the law's TE harmonic puts its force on one) and rotation on the
sun's theta (l f_m). Excited: the TE sideband and the RE lines; suppressed: the rest.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np
import yaml

from planetary_ros.dsp.harmonics import tone_amplitudes
from planetary_ros.gears.config import GearConfig, from_dict, load_config
from planetary_ros.gears.imperfections import Imperfections
from planetary_ros.gears.phasing import law, translational_lines_hz
from planetary_ros.gears.profile import constant
from planetary_ros.gears.sensors import SensorConfig
from planetary_ros.gears.simulator import Simulator

#: The converged run's integrator and steps a sample.
CONVERGED = ("rk4-switch", 16)
#: Harmonics of each stage's mesh frequency in the study.
HARMONICS = 5


@dataclass(frozen=True)
class Line:
    """One law line: where it is, what the law predicts, which channel it is fitted on."""

    member: str
    direction: str  # "T" or "R"
    stage: int
    harmonic: int
    frequency_hz: float
    excited: bool
    channel: str


@dataclass(frozen=True)
class Comparison:
    """One run against the converged one.

    Attributes:
        integrator, substeps: the run's.
        worst_excited_pct: largest |a / a_converged - 1| over the excited lines [%].
        suppressed_max_db, suppressed_median_db: |20 log10(a / a_converged)| over the
            suppressed lines [dB].
        contact_losses: the run's count over its span (all meshes).
        wall_s: its wall time [s].
    """

    integrator: str
    substeps: int
    worst_excited_pct: float
    suppressed_max_db: float
    suppressed_median_db: float
    contact_losses: int
    wall_s: float


def three_and_five_planets() -> GearConfig:
    """The rig with 3 planets in stage 1 (27/75/24 teeth) and 5 in stage 2 (25/75/25):
    the study's set whose stages differ in planet count from the bundled ones."""
    raw = yaml.safe_load(load_config("rig").to_yaml())
    counts = [(3, 27, 75, 24), (5, 25, 75, 25)]
    for stage, (n, zs, zr, zp) in zip(raw["stages"], counts, strict=True):
        stage["planets"] = n
        stage["sun"]["teeth"], stage["ring"]["teeth"], stage["planet"]["teeth"] = zs, zr, zp
    return from_dict(raw, "rig with 3 and 5 planets")


def at_load(cfg: GearConfig, load_nm: float) -> GearConfig:
    """``cfg`` at another load torque [N m] (a light one opens the meshes): its operating
    point as a constant profile sets it."""
    return constant(cfg.operating.input_speed_rpm, load_nm).operating_config(cfg)


def law_lines(sim: Simulator) -> list[Line]:
    """The study's lines for ``sim``'s gear set (module docstring)."""
    kin, cfg = sim.model.kin, sim.cfg
    suns = [f"sun{i + 1}" for i in range(len(cfg.stages))]
    lines = []
    for e in law(cfg, HARMONICS):
        sk = kin.stages[e.stage - 1]
        f_line = e.harmonic * sk.mesh_hz
        te = translational_lines_hz(
            e.harmonic, sk.mesh_hz, sk.carrier_hz, e.k, cfg.stages[e.stage - 1].planets
        )
        for member in suns:
            for side in (f_line - sk.carrier_hz, f_line + sk.carrier_hz):
                excited = any(abs(side - f) < 1e-9 for f in te)
                lines.append(Line(member, "T", e.stage, e.harmonic, side, excited, f"{member}_x"))
            lines.append(
                Line(
                    member,
                    "R",
                    e.stage,
                    e.harmonic,
                    f_line,
                    e.rotational == "RE",
                    f"{member}_theta",
                )
            )
    return lines


def amplitudes(data: np.ndarray, channels: list[str], fs: float, lines: list[Line]) -> np.ndarray:
    """Each line's amplitude, one joint tone fit per channel."""
    out = np.zeros(len(lines))
    for channel in {line.channel for line in lines}:
        rows = [i for i, line in enumerate(lines) if line.channel == channel]
        fit = tone_amplitudes(
            data[channels.index(channel)], fs, [lines[i].frequency_hz for i in rows]
        )
        out[rows] = fit.amplitude
    return out


def from_state(
    start: Simulator, sensors: SensorConfig, imperfections: Imperfections | None = None
) -> Simulator:
    """A simulator of ``start``'s gear set with ``sensors``, at ``start``'s state and
    contacts at output time 0 (the same model time at any step): a run differing from
    another by its integration alone."""
    sim = Simulator(start.cfg, sensors, imperfections=imperfections)
    sim.q[:] = start.q
    sim.v[:] = start.v
    sim.in_contact[:] = start.in_contact
    return sim


def run_from(
    start: Simulator,
    sensors: SensorConfig,
    seconds: float,
    lines: list[Line],
    imperfections: Imperfections | None = None,
) -> tuple[np.ndarray, int, float]:
    """The lines' amplitudes, the contact losses and the wall time of ``seconds`` with
    ``sensors`` from ``start``'s state at output time 0 (the same model time at any step)."""
    sim = from_state(start, sensors, imperfections)
    fs = sensors.sample_rate_hz
    wall = time.perf_counter()
    block = sim.next_block(round(seconds * fs))
    wall = time.perf_counter() - wall
    names = [c.name for c in block.channels]
    return amplitudes(block.data, names, fs, lines), int(block.contact_losses.sum()), wall


def study(
    cfg: GearConfig,
    runs: list[tuple[str, int]],
    seconds: float = 1.0,
    imperfections: Imperfections | None = None,
) -> tuple[list[Comparison], int]:
    """Each (integrator, substeps) of ``runs`` against the converged run (and its contact
    losses), all from the state of a default simulator of ``cfg`` at output time 0."""
    sensors = SensorConfig()
    start = Simulator(cfg, sensors, imperfections=imperfections)
    lines = law_lines(start)
    integrator, substeps = CONVERGED
    converged, converged_losses, _ = run_from(
        start,
        replace(sensors, integrator=integrator, substeps=substeps),
        seconds,
        lines,
        imperfections,
    )
    excited = np.array([line.excited for line in lines])
    out = []
    for integrator, substeps in runs:
        amps, losses, wall = run_from(
            start,
            replace(sensors, integrator=integrator, substeps=substeps),
            seconds,
            lines,
            imperfections,
        )
        ratio = amps / converged
        db = np.abs(20 * np.log10(ratio[~excited]))
        out.append(
            Comparison(
                integrator,
                substeps,
                float(100 * np.max(np.abs(ratio[excited] - 1))),
                float(db.max()),
                float(np.median(db)),
                losses,
                wall,
            )
        )
    return out, converged_losses
