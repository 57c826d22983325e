"""Node parameters declared as data: name, default, description and the range a value must
lie in, so that ``ros2 param describe`` tells a user what each one is, rclpy itself refuses
a value out of range, and a refusal is one line naming the parameter, the value and why.

Every parameter is read once at start-up and declared read-only: ``ros2 param set`` then
says so instead of appearing to change a running node. Defaults are not written here but
taken from the one home of each (:mod:`planetary_ros.dsp.settings`,
:class:`planetary_ros.gears.sensors.SensorConfig`, the node's own constants).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
from rclpy.node import Node

from planetary_ros.nodes.errors import ParameterError


@dataclass(frozen=True)
class Param:
    """One parameter of a node.

    Attributes:
        name: the parameter's name.
        default: its default; the type comes from it (``10`` for an int, ``10.0`` a float).
        description: what it is, with its unit.
        at_least, at_most: the range a number must lie in, bounds included (None: open).
        above: a lower bound the value must exceed (a rate, a period: > 0). rclpy's ranges
            include their bounds, so the descriptor says ``[above, ...]`` and
            :func:`declare` refuses the bound itself.
    """

    name: str
    default: Any
    description: str
    at_least: float | None = None
    at_most: float | None = None
    above: float | None = None

    @property
    def rule(self) -> str:
        """The range as the error line says it: ``must be >= 0``, ``must be in (0, 1]``."""
        interval = self.range[:1] in ("(", "[")
        return f"must be {'in ' if interval else ''}{self.range}"

    def descriptor(self) -> ParameterDescriptor:
        d = ParameterDescriptor(description=self.description, read_only=True)
        lowest = self.above if self.above is not None else self.at_least
        if lowest is None and self.at_most is None:
            return d
        low = -math.inf if lowest is None else lowest
        high = math.inf if self.at_most is None else self.at_most
        if isinstance(self.default, bool):
            raise TypeError(f"parameter {self.name}: a bool has no range")
        if isinstance(self.default, int):
            big = 2**63 - 1
            d.integer_range = [
                IntegerRange(from_value=int(max(low, -big)), to_value=int(min(high, big)), step=1)
            ]
        else:
            d.floating_point_range = [
                FloatingPointRange(from_value=float(low), to_value=float(high), step=0.0)
            ]
        return d

    @property
    def range(self) -> str:
        """The range in words ("" for none): ``>= 0``, ``> 0``, ``(0, 1]``."""
        if self.above is not None:
            return (
                f"> {self.above:g}"
                if self.at_most is None
                else f"({self.above:g}, {self.at_most:g}]"
            )
        if self.at_least is None:
            return "" if self.at_most is None else f"<= {self.at_most:g}"
        return (
            f">= {self.at_least:g}"
            if self.at_most is None
            else f"[{self.at_least:g}, {self.at_most:g}]"
        )


def declare(node: Node, params: tuple[Param, ...]) -> dict[str, Any]:
    """Declare every parameter and read its value.

    Raises:
        ParameterError: a value of another type than the default's, or out of its range.
    """
    values = {}
    for p in params:
        try:
            value = node.declare_parameter(p.name, p.default, p.descriptor()).value
        except InvalidParameterTypeException as exc:
            raise ParameterError(
                f"parameter {p.name}: expected a {type(p.default).__name__} like "
                f"{p.default!r} ({exc})"
            ) from exc
        except InvalidParameterValueException as exc:
            # rclpy's exception carries the value only inside its text; the override
            # that was refused is the node's own record of it.
            given = getattr(node, "_parameter_overrides", {}).get(p.name)
            value = given.value if given is not None else "?"
            raise ParameterError.at(f"parameter {p.name}", value, p.rule) from exc
        if isinstance(value, float) and not math.isfinite(value):
            # NaN passes every range comparison, and no duration, rate or size is infinite.
            raise ParameterError.at(f"parameter {p.name}", value, "must be a finite number")
        if p.above is not None and not value > p.above:
            raise ParameterError.at(f"parameter {p.name}", value, p.rule)
        values[p.name] = value
    return values
