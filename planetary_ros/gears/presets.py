"""Named run settings: the sensors and gear errors a run is simulated with.

One place for every run (the run request, :mod:`planetary_ros.runs.request`, picks one), so
the offline and the live run of a seed are the same run:

- :func:`perfect`: perfect gears, clean sensors;
- :func:`measured_like` (``--measured-like``): small errors chosen to keep contact;
- :func:`accuracy_grade` (``--accuracy-grade Q``, or a config's ``errors`` section): every
  gear drawn within ISO 1328-1:2013 flank tolerance class Q (:mod:`.accuracy`), with the
  same sensor noise.
"""

from __future__ import annotations

from typing import NamedTuple

from planetary_ros.gears.accuracy import check_class
from planetary_ros.gears.imperfections import Imperfections
from planetary_ros.gears.sensors import SensorConfig


class RunSettings(NamedTuple):
    """What a run is simulated with besides the gear set: its sensors and its errors."""

    sensors: SensorConfig
    imperfections: Imperfections


def perfect() -> RunSettings:
    """Perfect gears and clean sensors: the model's own lines alone."""
    return RunSettings(SensorConfig(), Imperfections())


def measured_sensors(seed: int) -> SensorConfig:
    """The sensors of a measured-looking run: accelerometer and torque noise, encoder
    jitter, seeded."""
    return SensorConfig(
        accel_noise_m_s2=0.02, torque_noise_nm=0.2, encoder_jitter_s=2e-9, noise_seed=seed
    )


def measured_like(seed: int) -> RunSettings:
    """Settings that make a simulated run look measured: small gear errors (sub-micron
    eccentricities, a 0.2 um profile error spread 30 % between pairs), a 0.5 % drive
    speed ripple at 1.7 Hz, sensor noise and encoder jitter, all from one seed. The errors
    stay below the ~1 um working mesh deflection, so the meshes keep contact. As a grade:
    finer than ISO 1328-1 class 1, the standard's finest (the rig's class-1 tolerances are
    f_pT 1.6 um, F_rT 4.2-5.2 um, F_alphaT 2.0-2.4 um; these are 0.6-1.0 um of runout, a
    0.4 um profile deviation and perfect carrier pins: about four sqrt(2) steps finer)."""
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
    return RunSettings(measured_sensors(seed), imp)


def accuracy_grade(q: int, seed: int, pin_position_error_m: float | None = None) -> RunSettings:
    """Every gear of ISO 1328-1:2013 flank tolerance class ``q`` (drawn per gear and per
    tooth from ``seed``), the carrier pins within the class's pin tolerance (or
    ``pin_position_error_m``), and the sensor noise of :func:`measured_like`. No drive
    ripple: the grade names the gears, and a ripple would smear their lines.

    Raises:
        ModelError: ``q`` outside 1..11.
    """
    check_class(q, "accuracy_grade")
    imp = Imperfections(seed=seed, accuracy_grade=q, pin_position_error_m=pin_position_error_m)
    return RunSettings(measured_sensors(seed), imp)
