"""The ``RigInfo`` message of a gear set: what a subscriber or a bag needs to analyse the
signals without the config file (DESIGN.md, topics). Built from the one source of each
fact: kinematics, mesh phasing and the law of :mod:`planetary_ros.gears`."""

from __future__ import annotations

from typing import Any

import numpy as np

from planetary_ros.bag.blocks import stamp_message
from planetary_ros.bag.msgdefs import installed
from planetary_ros.gears.config import GearConfig
from planetary_ros.gears.kinematics import kinematics
from planetary_ros.gears.phasing import law, stage_phasing

RIG_INFO = "planetary_rig_msgs/msg/RigInfo"


def rig_info_message(cfg: GearConfig, stamp_ns: int, harmonics: int = 5) -> Any:
    """The RigInfo message (a rosbags object) of ``cfg`` at its operating point."""
    types = installed().typestore(RIG_INFO).types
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
            translational=e.translational,
            rotational=e.rotational,
        )
        for e in law(cfg, harmonics)
    ]
    return types[RIG_INFO](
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
