"""The streaming simulator: the model, its state and its sensors, one block at a time.

``Simulator(cfg).next_block(n)`` returns the next ``n`` DAQ samples of every channel and
the encoder edges in the same time span, forever, in constant memory: the integrator state,
the filter states and the encoder counters persist between calls. Time 0 is the end of a
short settle after the static equilibrium (:mod:`.equilibrium`), which is run silently.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from planetary_ros.gears.config import GearConfig
from planetary_ros.gears.dynamics import (
    M_BACKLASH,
    Contact,
    ProbeTable,
    clock_at,
    integrate_block,
)
from planetary_ros.gears.equilibrium import static_equilibrium
from planetary_ros.gears.imperfections import Imperfections, apply
from planetary_ros.gears.model import MEMBERS, Model, assemble
from planetary_ros.gears.profile import Profile
from planetary_ros.gears.sensors import (
    Channel,
    EncoderEdges,
    EncoderModel,
    SensorConfig,
    StreamFilter,
    anti_alias_sos,
    housing_sos,
)

DEFAULT_SETTLE_S = 0.3


@dataclass
class SimBlock:
    """One block of simulated rig data.

    Attributes:
        start_s: output time of the first sample [s] (sample i at start_s + i / rate); output
            time 0 is the stream's first sample.
        sample_rate_hz: DAQ rate [Hz].
        channels: what each row of ``data`` is.
        data: samples, shape (channels, samples), in each channel's SI unit.
        encoders: edges of each shaft encoder in (previous block's end, this block's end].
        contact_losses: cumulative count of contact losses per mesh since output time 0
            (a mesh leaving contact: errors beyond the mesh deflection make it physics,
            the rig being lightly loaded).
    """

    start_s: float
    sample_rate_hz: float
    channels: list[Channel]
    data: np.ndarray
    encoders: list[EncoderEdges] = field(default_factory=list)
    contact_losses: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))

    def channel(self, name: str) -> np.ndarray:
        return self.data[[c.name for c in self.channels].index(name)]


class _Probes:
    """Linear combinations of (q, v) that the compiled loop records after every step."""

    def __init__(self) -> None:
        self.idx: list[int] = []
        self.dof: list[int] = []
        self.cq: list[float] = []
        self.cv: list[float] = []
        self.const: list[float] = []

    def add(self, terms: list[tuple[int, float, float]], const: float = 0.0) -> int:
        k = len(self.const)
        self.const.append(const)
        for dof, cq, cv in terms:
            self.idx.append(k)
            self.dof.append(dof)
            self.cq.append(cq)
            self.cv.append(cv)
        return k

    def table(self) -> ProbeTable:
        return ProbeTable(
            np.array(self.idx, dtype=np.int64),
            np.array(self.dof, dtype=np.int64),
            np.array(self.cq, dtype=np.float64),
            np.array(self.cv, dtype=np.float64),
            np.array(self.const, dtype=np.float64),
        )


def _ground_spring(model: Model, dof: int) -> tuple[float, float]:
    """k and c of the spring from ``dof`` to ground (its bearing, or the drive)."""
    rows = model.springs[(model.springs[:, 0] == dof) & (model.springs[:, 1] < 0)]
    return float(rows[0, 2]), float(rows[0, 3])


class Simulator:
    """Stream a gear set's virtual rig signals.

    Args:
        cfg: the gear set.
        sensors: DAQ and sensor settings.
        settle_s: silent run after the static equilibrium before time 0 [s].
        imperfections: gear errors and drive ripple (default: none).
        profile: set speed and load over the run (gears.profile; default: the config's
            operating point throughout). The model is assembled at the profile's first
            operating point, which ``cfg`` then reports.
    """

    def __init__(
        self,
        cfg: GearConfig,
        sensors: SensorConfig | None = None,
        settle_s: float = DEFAULT_SETTLE_S,
        imperfections: Imperfections | None = None,
        profile: Profile | None = None,
    ) -> None:
        if profile is not None:
            cfg = profile.operating_config(cfg)
        self.cfg = cfg
        self.profile = profile
        self.sensors = sensors or SensorConfig()
        self.imperfections = imperfections or Imperfections()
        self.model = assemble(cfg)
        apply(self.model, self.imperfections)
        settle_samples = round(settle_s * self.sensors.sample_rate_hz)
        if profile is not None and not profile.constant:
            # Profile time 0 is output time 0, the end of the settle. (A constant profile
            # is the operating point itself: the model's own constant clock.)
            origin_s = settle_samples * self.sensors.substeps / self.sensors.internal_rate_hz
            self.model.profile = profile.clock_table(origin_s)
        eq = static_equilibrium(self.model)
        self.q = eq.q.copy()
        self.v = eq.v.copy()
        self.h = 1.0 / self.sensors.internal_rate_hz
        self._step = 0  # steps taken since model time 0
        # Meshes the static state leaves open (gear errors beyond the deflection) start
        # open: a loss is a mesh leaving contact, not one that never had it.
        self.in_contact = np.abs(eq.mesh_deflection_m) > self.model.meshes[:, M_BACKLASH]
        self.contact_losses = np.zeros(self.model.meshes.shape[0], dtype=np.int64)
        self._contact = Contact(self.in_contact, self.contact_losses)
        self._system = self.model.system()
        self.channels, probes, self._accel_rows, self._angle_rows = self._build_probes()
        self._probe_table = probes.table()
        n_filtered = len(self.channels)
        self._aa = StreamFilter(anti_alias_sos(self.sensors), n_filtered)
        self._housing = StreamFilter(housing_sos(self.sensors), len(self._accel_rows))
        kin = self.model.kin
        # One noise stream per channel and per encoder: independent of the block sizes.
        streams = np.random.SeedSequence(self.sensors.noise_seed).spawn(len(self.channels) + 2)
        self._noise_rng = [np.random.default_rng(s) for s in streams[: len(self.channels)]]
        self._noise_rms = np.array(
            [
                self.sensors.accel_noise_m_s2
                if c.quantity == "acceleration"
                else self.sensors.torque_noise_nm
                if c.quantity == "torque"
                else 0.0
                for c in self.channels
            ]
        )
        self._encoders = [
            EncoderModel("input", kin.input_hz, self.sensors, np.random.default_rng(streams[-2])),
            EncoderModel("output", kin.output_hz, self.sensors, np.random.default_rng(streams[-1])),
        ]
        self._encoder_dofs = (self.model.input_dof, self.model.output_dof)
        # The settle runs through the sensors too (output discarded), so the filters and the
        # encoder counters are warm at time 0: no start-up transient in the first block.
        self._origin_step = 0
        if settle_samples:
            self._measure(settle_samples)
        self._origin_step = self._step  # output time 0
        self.contact_losses[:] = 0  # counted from output time 0: the settle is not the run

    # -- channel layout -----------------------------------------------------------------

    def _build_probes(self) -> tuple[list[Channel], _Probes, list[int], list[int]]:
        m = self.model
        d = m.dofs
        probes = _Probes()
        channels: list[Channel] = []
        accel_rows: list[int] = []
        last = len(self.cfg.stages) - 1
        seats = [(0, "sun")] + ([(1, "sun")] if last == 1 else []) + [(last, "carrier")]
        for stage, member in seats:
            base = d.member(stage, member)
            for axis, offset in (("x", 0), ("y", 1)):
                k, c = _ground_spring(m, base + offset)
                accel_rows.append(probes.add([(base + offset, k, c)]))
                channels.append(Channel(f"{member}{stage + 1}_acc_{axis}", "m/s^2", "acceleration"))
        kd, cd = _ground_spring(m, m.input_dof)
        probes.add([(m.input_dof, -kd, -cd)], const=float(m.kin.input_torque_nm))
        channels.append(Channel("input_torque", "N*m", "torque"))
        load = self.cfg.load
        probes.add(
            [
                (m.output_dof, load.shaft_stiffness_nm_per_rad, load.shaft_damping_nms_per_rad),
                (d.load, -load.shaft_stiffness_nm_per_rad, -load.shaft_damping_nms_per_rad),
            ]
        )
        channels.append(Channel("output_torque", "N*m", "torque"))
        for stage in range(len(self.cfg.stages)):
            for member in MEMBERS:
                base = d.member(stage, member)
                for axis, offset, unit, quantity in (
                    ("x", 0, "m", "displacement"),
                    ("y", 1, "m", "displacement"),
                    ("theta", 2, "rad", "angle"),
                ):
                    probes.add([(base + offset, 1.0, 0.0)])
                    channels.append(Channel(f"{member}{stage + 1}_{axis}", unit, quantity))
        angle_rows = [
            probes.add([(m.input_dof, 1.0, 0.0)]),
            probes.add([(m.output_dof, 1.0, 0.0)]),
        ]
        return channels, probes, accel_rows, angle_rows

    # -- stepping -----------------------------------------------------------------------

    def _advance(self, steps: int) -> np.ndarray:
        """Run ``steps`` steps; return the probes, shape (probes, steps)."""
        probes = np.empty((self._probe_table.const.size, steps))
        if steps == 0:
            return probes
        integrate_block(
            self._step,
            self.h,
            steps,
            self.q,
            self.v,
            self._system,
            self._probe_table,
            probes,
            self._contact,
            self.sensors.integrator == "rk4-switch",
        )
        self._step += steps
        return probes

    def next_block(self, samples: int) -> SimBlock:
        """The next ``samples`` DAQ samples of every channel, and the encoder edges."""
        return self._measure(samples)

    def _measure(self, samples: int) -> SimBlock:
        sub = self.sensors.substeps
        start_step = self._step
        probes = self._advance(samples * sub)
        n_ch = len(self.channels)
        filtered = probes[:n_ch].copy()
        filtered[self._accel_rows] = self._housing(filtered[self._accel_rows])
        filtered = self._aa(filtered)[:, sub - 1 :: sub]
        for c in np.flatnonzero(self._noise_rms):
            filtered[c] += self._noise_rms[c] * self._noise_rng[c].standard_normal(samples)
        # Step s ends at model time (start_step + s + 1) h.
        t_model = (start_step + 1 + np.arange(samples * sub)) * self.h
        eps, w = self.model.ripple
        varying = eps or (self.profile is not None and not self.profile.constant)
        tau = clock_at(t_model, self.model.profile, eps, w) if varying else None
        encoders = [
            enc.edges(t_model, probes[row], tau)
            for enc, row in zip(self._encoders, self._angle_rows, strict=True)
        ]
        block = SimBlock(
            start_s=(start_step - self._origin_step) * self.h,
            sample_rate_hz=self.sensors.sample_rate_hz,
            channels=list(self.channels),
            data=filtered,
            encoders=encoders,
            contact_losses=self.contact_losses.copy(),
        )
        return block

    @property
    def counter_epoch_s(self) -> float:
        """Output time at which the encoder counters read 0 [s] (negative: the counters
        started with the model, before the settle). Output time 0 is the first sample."""
        return -(self._origin_step + self.sensors.substeps) * self.h
