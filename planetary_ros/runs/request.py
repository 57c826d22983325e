"""One simulation run as asked for: the request that ``simulate``, ``up``, the simulator node
and ``sweep`` fill in and hand on, as ros2bag's ``record`` fills ``RecordOptions`` and hands
it to the library.

A :class:`RunRequest` holds what a run is made of, besides where its output goes: the gear
set, the speed and load profile, the gear errors and sensor noise (measured-like, or gears
of an ISO 1328-1 accuracy class, else the config's own ``errors`` section), the seed, the
DAQ's sample rate, the integrator, the duration, and the harmonics the run must carry. Its
defaults are its field defaults. It is frozen and checks itself when made, every rule of a
run in this one place, each refusal naming the field (``sample_rate_hz: 4000: must exceed
...``): the command line reports it as the option that set it, the node as its parameter
(:func:`planetary_ros.errors.named_as`). A value's own range is its owner's
(:func:`planetary_ros.gears.sensors.check_sample_rate`, the integrator's names, an accuracy
class); the request adds what only the whole run tells: whether the rate carries every
analysed line at the profile's fastest speed, and that two kinds of gear errors were not
asked at once.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from planetary_ros.dsp.settings import DEFAULT
from planetary_ros.gears.sensors import SensorConfig, check_integrator, check_sample_rate
from planetary_ros.runs.errors import RunError

# The rest of the physics is imported where it is used: every command line reads the
# request's defaults when it starts, and needs neither the configs' YAML nor the model.
if TYPE_CHECKING:
    from planetary_ros.gears.config import GearConfig
    from planetary_ros.gears.presets import RunSettings
    from planetary_ros.gears.profile import Profile
    from planetary_ros.gears.simulator import Simulator

#: The longest run one request asks for [s]: a day at 25.6 kHz is about 0.4 TB of bag (a
#: live run without a duration goes on until stopped).
MAX_DURATION_S = 86_400.0


@dataclass(frozen=True)
class RunRequest:
    """A simulation run, checked whole when made.

    Attributes:
        config: the gear set (its operating point is the run's unless ``profile`` sets one).
        duration_s: simulated seconds [s], in (0, :data:`MAX_DURATION_S`]; None: until
            stopped (a live run only: an offline one needs a duration).
        profile: set speed and load over the run (None: the config's operating point).
        measured_like: small seeded gear errors, drive speed ripple and sensor noise.
        accuracy_grade: gears of ISO 1328-1:2013 flank tolerance class 1..11 with sensor
            noise (0: none; not with ``measured_like``). With neither, the config's own
            ``errors`` section applies, if it has one.
        seed: seed of the gear errors and sensor noise (>= 0).
        sample_rate_hz: the DAQ's output rate [Hz]: above twice the highest analysed line
            at the fastest speed of the run.
        integrator: ``rk4-switch`` or ``rk4`` (docs/model.md, "Integrators").
        harmonics: the harmonics 1..L of each mesh frequency the run must carry below the
            Nyquist frequency; 0 (the analyser's default) judges every harmonic the band
            holds, so only the first must fit.

    Raises:
        RunError: the first field that cannot be run, by name, with its value and why (or
            the error of the value's own range: ``integrator``, ``sample_rate_hz``).
    """

    config: GearConfig
    duration_s: float | None = None
    profile: Profile | None = None
    measured_like: bool = False
    accuracy_grade: int = 0
    seed: int = 0
    sample_rate_hz: float = SensorConfig.sample_rate_hz
    integrator: str = SensorConfig.integrator
    harmonics: int = DEFAULT.harmonics

    def __post_init__(self) -> None:
        from planetary_ros.gears.accuracy import check_class

        if self.duration_s is not None and not 0 < self.duration_s <= MAX_DURATION_S:
            raise RunError.at(
                "duration_s",
                self.duration_s,
                f"must be in (0, {MAX_DURATION_S:g}] s (a day; longer runs: several bags)",
            )
        if self.accuracy_grade:
            check_class(self.accuracy_grade, "accuracy_grade")
            if self.measured_like:
                raise RunError.at(
                    "accuracy_grade", self.accuracy_grade, "cannot be combined with measured_like"
                )
        if self.seed < 0:
            raise RunError.at("seed", self.seed, "must be >= 0")
        check_integrator(self.integrator)
        check_sample_rate(self.sample_rate_hz)
        if self.harmonics < 0:
            raise RunError.at("harmonics", self.harmonics, "must be >= 1 (0: every one in band)")
        top = self.highest_line_hz
        if not self.sample_rate_hz > 2 * top:
            at = f", at {self.fastest_rpm:g} rpm" if self.profile is not None else ""
            raise RunError.at(
                "sample_rate_hz",
                self.sample_rate_hz,
                f"must exceed twice the highest analysed line, {top:.1f} Hz (harmonic "
                f"{max(self.harmonics, 1)} of the mesh frequency + carrier{at})",
            )

    @property
    def operating_config(self) -> GearConfig:
        """The gear set at the run's first operating point (the profile's, if given)."""
        return self.config if self.profile is None else self.profile.operating_config(self.config)

    @property
    def fastest_rpm(self) -> float:
        """The fastest input speed of the run [rpm]."""
        if self.profile is None:
            return self.config.operating.input_speed_rpm
        return max(self.profile.speed_rpm)

    @property
    def highest_line_hz(self) -> float:
        """The highest analysed line at the run's fastest speed [Hz]: lines scale with speed."""
        from planetary_ros.gears.kinematics import highest_analysed_line_hz, kinematics

        nominal = self.config.operating.input_speed_rpm
        top = highest_analysed_line_hz(kinematics(self.config), max(self.harmonics, 1))
        return top * self.fastest_rpm / nominal

    def settings(self) -> RunSettings:
        """The sensors and gear errors the run is simulated with: measured-like, an accuracy
        class, else the config's ``errors`` section, else perfect gears and clean sensors;
        at the request's sample rate and integrator."""
        from planetary_ros.gears import presets

        errors = self.config.errors
        if self.measured_like:
            base = presets.measured_like(self.seed)
        elif self.accuracy_grade:
            base = presets.accuracy_grade(self.accuracy_grade, self.seed)
        elif errors is not None and errors.accuracy_grade:
            base = presets.accuracy_grade(
                errors.accuracy_grade, errors.seed, errors.pin_position_error_m
            )
        else:
            base = presets.perfect()
        sensors = replace(
            base.sensors, sample_rate_hz=self.sample_rate_hz, integrator=self.integrator
        )
        return presets.RunSettings(sensors, base.imperfections)

    def simulator(self) -> Simulator:
        """The run's simulator, at time 0 of the run."""
        from planetary_ros.gears.simulator import Simulator

        sensors, imperfections = self.settings()
        return Simulator(self.config, sensors, imperfections=imperfections, profile=self.profile)
