"""Which channel carries which member's motion, and in what unit: the housing accelerometer
of each member's translation, the shaft (encoder, torque sensor) of its rotation. Plain
names and strings, no numpy, so the live view, the harmonic table and the layouts take them
without the analysis' imports."""

from __future__ import annotations

#: Units of the judged quantities' amplitudes.
UNIT = {"acceleration": "m/s^2", "angular_acceleration": "rad/s^2", "torque": "N m"}
#: Which encoder carries each central member's rotation.
SHAFT_OF = {"sun1": "input", "sun2": "input"}
#: The torque sensor on each encoder's shaft: a second reading of the shaft's torsional
#: vibration (the shaft's dynamic torque at a mesh line is its twist times its stiffness),
#: whose floor does not rise with frequency as the encoder's quantisation floor does.
TORQUE_OF = {"input": "input_torque"}


def translational_channel(member: str) -> str:
    """The housing accelerometer a member's translation is read from (fixed-frame x)."""
    return f"{member}_acc_x"


def rotational_quantity(rotational_channel: str) -> str:
    """What a rotational channel measures: torque from a torque sensor, else angular
    acceleration (an encoder's torsion, differentiated twice)."""
    return "torque" if rotational_channel in TORQUE_OF.values() else "angular_acceleration"


def rotational_unit(rotational_channel: str) -> str:
    """The unit of a rotational line's amplitude."""
    return UNIT[rotational_quantity(rotational_channel)]
