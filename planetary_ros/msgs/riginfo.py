"""The ``RigInfo`` message: what a subscriber or a bag needs to analyse the signals without
the config file (docs/interfaces.md), built from the one source of each fact (kinematics,
mesh phasing and the law of :mod:`planetary_ros.gears`), and read back into what the
analyser takes (:class:`RigDescription`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from planetary_ros.dsp.lines import RigLines, StageLines, judged_harmonics
from planetary_ros.dsp.settings import DEFAULT
from planetary_ros.errors import InputError
from planetary_ros.gears.config import GearConfig, from_dict
from planetary_ros.gears.kinematics import Kinematics, kinematics
from planetary_ros.gears.phasing import law, predicted, stage_phasing
from planetary_ros.msgs.blocks import stamp_message
from planetary_ros.msgs.definitions import installed
from planetary_ros.msgs.errors import MessageError
from planetary_ros.msgs.topics import RIG_INFO
from planetary_ros.tuning_class import PredictedLaw, Prediction, TuningClass
from planetary_ros.yaml_files import load_yaml

RIG_INFO_TYPE = RIG_INFO.msgtype


@dataclass(frozen=True)
class RigDescription:
    """The gear set a stream or a bag comes from, as the analyser takes it.

    Attributes:
        config_name: the gear set's name ("rig", a path, ...).
        lines: nominal mesh and carrier frequencies and the input speed.
        law: the predicted law, to compare the analysis against.
        config: the gear set itself where the source carries it (for its natural modes in
            reports), None where not.
    """

    config_name: str
    lines: RigLines
    law: PredictedLaw
    # Carried along, not part of what the description is (two sources of one gear set
    # describe it alike).
    config: GearConfig | None = field(default=None, compare=False, repr=False)


#: The harmonics a law covers where the caller names no cap (0): every harmonic a band of
#: up to 40 kHz holds for mesh frequencies down to 625 Hz, and more for the lower ones the
#: analyser judges as measured and leaves uncompared.
LAW_HARMONICS = 64


def rig_info_message(
    cfg: GearConfig,
    stamp_ns: int,
    harmonics: int = DEFAULT.harmonics,
    sample_rate_hz: float | None = None,
) -> Any:
    """The RigInfo message (a rosbags object) of ``cfg`` at its operating point, its law
    over harmonics 1..``harmonics``; 0: every harmonic the analyser judges at
    ``sample_rate_hz`` (:func:`planetary_ros.dsp.lines.judged_harmonics`), or
    :data:`LAW_HARMONICS` without a rate."""
    types = installed().typestore(RIG_INFO_TYPE).types
    kin = kinematics(cfg)
    stages = []
    for i, (stage, sk) in enumerate(zip(cfg.stages, kin.stages, strict=True), start=1):
        ph = stage_phasing(stage)
        stages.append(
            types["planetary_rig_msgs/msg/StageInfo"](
                stage=i,
                sun_teeth=stage.zs,
                ring_teeth=stage.zr,
                planet_teeth=stage.zp,
                planets=stage.planets,
                sun_speed_rpm=sk.sun_hz * 60,
                carrier_speed_rpm=sk.carrier_hz * 60,
                ring_speed_rpm=sk.ring_hz * 60,
                planet_speed_rpm=sk.planet_hz * 60,
                mesh_frequency_hz=sk.mesh_hz,
                carrier_frequency_hz=abs(sk.carrier_hz),
                planet_angles_rad=np.array(ph.planet_angles_rad),
                sun_planet_phases=np.array(ph.sun_planet),
                ring_planet_phases=np.array(ph.ring_planet),
                sun_ring_phase=ph.sun_ring,
            )
        )
    entries = [
        types["planetary_rig_msgs/msg/TuningLawEntry"](
            stage=e.stage,
            harmonic=e.harmonic,
            k=e.k,
            translational=str(e.translational),
            rotational=str(e.rotational),
        )
        for e in law(cfg, harmonics or _in_band(cfg, sample_rate_hz))
    ]
    return types[RIG_INFO_TYPE](
        header=types["std_msgs/msg/Header"](stamp=stamp_message(types, stamp_ns), frame_id=""),
        config_name=cfg.name,
        config_yaml=cfg.to_yaml(),
        stages=stages,
        input_speed_rpm=kin.input_hz * 60,
        output_speed_rpm=kin.output_hz * 60,
        input_torque_nm=kin.input_torque_nm,
        load_torque_nm=kin.output_torque_nm,
        ratio=kin.ratio,
        law=entries,
    )


def _in_band(cfg: GearConfig, sample_rate_hz: float | None) -> int:
    """The most harmonics of a stage the analyser judges at ``sample_rate_hz``."""
    if sample_rate_hz is None:
        return LAW_HARMONICS
    return max(judged_harmonics(_lines(kinematics(cfg)), sample_rate_hz))


def rig_from_info(info: Any) -> RigDescription:
    """The description a RigInfo message (rosbags or rclpy object) carries.

    An entry with empty classes predicts nothing (the harmonic is judged, not compared).

    Raises:
        MessageError: a law entry whose class is not one the law gives in its direction.
    """
    lines = RigLines(
        tuple(StageLines(s.mesh_frequency_hz, s.carrier_frequency_hz) for s in info.stages),
        info.input_speed_rpm / 60.0,
    )
    planets = {int(s.stage): int(s.planets) for s in info.stages}
    law_ = {
        (int(e.stage), int(e.harmonic)): Prediction(
            _law_class(e, "translational", _TRANSLATIONAL),
            _law_class(e, "rotational", _ROTATIONAL),
            int(e.k),
            planets.get(int(e.stage), 0),
        )
        for e in info.law
        if e.translational
    }
    return RigDescription(info.config_name, lines, law_, _stored_config(info))


def _stored_config(info: Any) -> GearConfig | None:
    """The gear set of a RigInfo's ``config_yaml``; None where it has none that loads (the
    description stands on the message's own fields)."""
    text = getattr(info, "config_yaml", "")
    if not text:
        return None
    try:
        data = load_yaml(text, "RigInfo config_yaml")
        return from_dict(data, "RigInfo config_yaml") if isinstance(data, dict) else None
    except InputError:
        return None


_TRANSLATIONAL = (TuningClass.TE, TuningClass.TS)
_ROTATIONAL = (TuningClass.RE, TuningClass.RS)


def _law_class(entry: Any, field: str, allowed: tuple[TuningClass, ...]) -> TuningClass:
    value = getattr(entry, field)
    if value not in allowed:
        raise MessageError.at(
            f"RigInfo law stage {entry.stage} harmonic {entry.harmonic} {field}",
            value,
            f"expected {' or '.join(allowed)}",
        )
    return TuningClass(value)


def rig_from_config(
    name: str, text: str, source: str, harmonics: int = DEFAULT.harmonics
) -> RigDescription:
    """The description of a config's YAML text (a bag's config record, a config file).

    Raises:
        InputError: the text is not a valid config; the message names ``source``.
    """
    data = load_yaml(text, f"{source}: the stored config")
    if not isinstance(data, dict):
        raise MessageError(f"{source}: the stored config is not a mapping of keys")
    cfg = from_dict(data, source)
    return rig_description(cfg, harmonics, name or cfg.name)


def rig_description(
    cfg: GearConfig, harmonics: int = DEFAULT.harmonics, name: str | None = None
) -> RigDescription:
    """The description of a loaded gear set (named ``name``, default its own name)."""
    law = predicted(cfg, harmonics or LAW_HARMONICS)
    return RigDescription(name or cfg.name, _lines(kinematics(cfg)), law, cfg)


def _lines(kin: Kinematics) -> RigLines:
    """What the analyser needs of a gear set's kinematics: its lines and input speed."""
    return RigLines(tuple(StageLines(s.mesh_hz, s.carrier_hz) for s in kin.stages), kin.input_hz)
