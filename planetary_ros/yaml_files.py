"""Reading the YAML a user writes (gear sets, import maps): one loader, one error line.

PyYAML reads YAML 1.1, where ``1.0e8`` (no exponent sign) is a string and a repeated key
silently replaces the first; engineers write stiffnesses exactly like that, and a repeated
key is a mistake worth naming. :func:`load_yaml` reads YAML 1.2 floats, refuses a repeated
key with both lines, and turns any YAML error (PyYAML's are several lines with a caret) into
one line: where, the line and column, what is wrong.
"""

from __future__ import annotations

import re
from typing import Any

import yaml

from planetary_ros.errors import InputError


class _Loader(yaml.SafeLoader):
    """SafeLoader with YAML 1.2 floats and no repeated keys."""

    def construct_mapping(self, node: yaml.MappingNode, deep: bool = False) -> dict:
        seen: dict[object, int] = {}
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":  # `<<: *base`: not a key of its own
                continue
            key = self.construct_object(key_node, deep=True)
            line = key_node.start_mark.line + 1
            if isinstance(key, (str, int, float, bool)) and key in seen:
                raise yaml.constructor.ConstructorError(
                    None,
                    None,
                    f"key {key!r} appears twice (lines {seen[key]} and {line})",
                    key_node.start_mark,
                )
            if isinstance(key, (str, int, float, bool)):
                seen[key] = line
        return super().construct_mapping(node, deep)


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(
        r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
        |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
        |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
        |[-+]?\.(?:inf|Inf|INF)
        |\.(?:nan|NaN|NAN))$""",
        re.X,
    ),
    list("-+0123456789."),
)


def yaml_error(where: object, exc: yaml.YAMLError) -> str:
    """One line for a YAML error: ``where: not valid YAML: line L, column C: problem``."""
    mark = getattr(exc, "problem_mark", None)
    problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
    at = f"line {mark.line + 1}, column {mark.column + 1}: " if mark is not None else ""
    return f"{where}: not valid YAML: {at}{problem}"


def load_yaml(text: str, where: object) -> Any:
    """The YAML document in ``text``.

    Raises:
        InputError: one line naming ``where``, the line and the problem.
    """
    try:
        return yaml.load(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        raise InputError(yaml_error(where, exc)) from exc
