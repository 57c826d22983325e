"""Message definitions: the installed ``.msg`` files, ``ros2msg`` schemas and type hashes.

Everything the bag layer knows about a message type comes from the ``.msg`` files that the
ROS install put under ``<prefix>/share/<pkg>/msg/`` (the venv for the wheels, each entry of
``AMENT_PREFIX_PATH`` for a sourced install), the same files rosbag2 reads to write its
schemas. From them this module builds

- the MCAP ``ros2msg`` schema text as rosbag2 writes it (rosbag2_cpp
  ``LocalMessageDefinitionSource``): the type's own text, then each dependency once behind a
  line of 80 ``=`` and ``MSG: pkg/Type``, the type as a field names it (``std_msgs/Header``,
  and ``planetary_rig_msgs/StageInfo`` for a field that names ``StageInfo`` alone), not the
  ``pkg/msg/Type`` of rosbag2's documentation: Foxglove's parser matches the name a field
  uses and fails on the other form. Dependencies come depth first in field order. Reading
  accepts both forms (bags written before, and by other tools);
- a rosbags typestore holding these types, used to (de)serialise CDR without rclpy and with
  numpy arrays in and out;
- the RIHS01 type hash, read from the ``.json`` type description that rosidl installed beside
  each ``.msg`` (what rclpy advertises), or computed by rosbags where there is none.
"""

from __future__ import annotations

import functools
import json
import os
import re
import sys
from collections.abc import Iterable
from pathlib import Path

from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from planetary_ros.msgs.errors import MessageError

SCHEMA_SEPARATOR = "=" * 80

_PRIMITIVES = frozenset(
    {
        *("bool", "byte", "char", "float32", "float64", "string", "wstring"),
        *("int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64"),
    }
)
# A field line: TYPE NAME [DEFAULT]; a constant line has '=' right after the name.
_FIELD = re.compile(r"^\s*([A-Za-z][\w/]*)(?:<=\d+)?(?:\[[^\]]*\])?\s+[A-Za-z]\w*\s*(=)?")


def normalize_type(msgtype: str) -> str:
    """``pkg/Type`` or ``pkg/msg/Type`` -> ``pkg/msg/Type``.

    Raises:
        MessageError: the name has neither form.
    """
    parts = msgtype.split("/")
    if len(parts) == 2 and all(parts):
        return f"{parts[0]}/msg/{parts[1]}"
    if len(parts) == 3 and parts[1] == "msg" and parts[0] and parts[2]:
        return msgtype
    raise MessageError.at("message type", msgtype, "expected 'pkg/msg/Type'")


def search_prefixes() -> list[Path]:
    """Install prefixes searched for ``share/<pkg>/msg/*.msg``, most specific first."""
    prefixes = [Path(p) for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    prefixes.append(Path(sys.prefix))
    seen: list[Path] = []
    for p in prefixes:
        if p not in seen:
            seen.append(p)
    return seen


def dependencies_of(text: str, package: str) -> list[str]:
    """Non-primitive field types of a ``.msg`` text, in order, as ``pkg/msg/Type``."""
    deps: list[str] = []
    for line in text.splitlines():
        line = line.split("#", 1)[0]
        m = _FIELD.match(line)
        if not m or m.group(2):  # not a field, or a constant
            continue
        base = m.group(1)
        if base in _PRIMITIVES:
            continue
        dep = normalize_type(base if "/" in base else f"{package}/{base}")
        if dep not in deps:
            deps.append(dep)
    return deps


class MessageDefinitions:
    """Installed message definitions and what is derived from them.

    Args:
        prefixes: install prefixes to search (default: :func:`search_prefixes`).
    """

    def __init__(self, prefixes: Iterable[Path] | None = None) -> None:
        self._prefixes = list(prefixes) if prefixes is not None else search_prefixes()
        self._texts: dict[str, str] = {}
        self._store: Typestore = get_typestore(Stores.EMPTY)
        self._complete: set[str] = set()  # types whose whole closure is registered

    def _file(self, msgtype: str, suffix: str) -> Path | None:
        pkg, _, name = normalize_type(msgtype).split("/")
        for prefix in self._prefixes:
            path = prefix / "share" / pkg / "msg" / f"{name}{suffix}"
            if path.is_file():
                return path
        return None

    def text(self, msgtype: str) -> str:
        """The type's own ``.msg`` text, as installed.

        Raises:
            MessageError: no ``.msg`` file for the type under any prefix.
        """
        msgtype = normalize_type(msgtype)
        if msgtype not in self._texts:
            path = self._file(msgtype, ".msg")
            if path is None:
                where = ", ".join(str(p / "share") for p in self._prefixes)
                raise MessageError.at(
                    "message type", msgtype, f"unknown: no .msg file under {where}"
                )
            self._texts[msgtype] = path.read_text(encoding="utf-8")
        return self._texts[msgtype]

    def closure(self, msgtype: str) -> list[str]:
        """The type and all its dependencies, depth first, each once, the type first."""
        order: list[str] = []

        def visit(t: str) -> None:
            if t in order:
                return
            order.append(t)
            for dep in dependencies_of(self.text(t), t.split("/")[0]):
                visit(dep)

        visit(normalize_type(msgtype))
        return order

    def schema(self, msgtype: str) -> str:
        """The full ``ros2msg`` schema text of a type, as rosbag2 writes it."""
        types = self.closure(msgtype)
        parts = [_with_newline(self.text(types[0]))]
        for dep in types[1:]:
            parts.append(
                f"{SCHEMA_SEPARATOR}\nMSG: {field_type_name(dep)}\n{_with_newline(self.text(dep))}"
            )
        return "".join(parts)

    def type_hash(self, msgtype: str) -> str:
        """The RIHS01 type hash rclpy advertises for the type."""
        msgtype = normalize_type(msgtype)
        path = self._file(msgtype, ".json")
        if path is not None:
            for entry in json.loads(path.read_text(encoding="utf-8")).get("type_hashes", []):
                if entry.get("type_name") == msgtype:
                    return str(entry["hash_string"])
        return self.typestore(msgtype).hash_rihs01(msgtype)

    def typestore(self, *msgtypes: str) -> Typestore:
        """A rosbags typestore holding at least the given types and their dependencies."""
        if all(t in self._complete for t in msgtypes):  # every block decode asks: be quick
            return self._store
        missing: dict = {}
        for msgtype in msgtypes:
            for t in self.closure(msgtype):
                if t not in self._store.fielddefs and t not in missing:
                    missing.update(get_types_from_msg(self.text(t), t))
        if missing:
            self._store.register(missing)
        self._complete.update(msgtypes)
        return self._store


def field_type_name(msgtype: str) -> str:
    """``pkg/msg/Type`` -> ``pkg/Type``: a type as a ``.msg`` field names it."""
    pkg, _, name = normalize_type(msgtype).split("/")
    return f"{pkg}/{name}"


_DELIMITER = re.compile(r"^MSG: ([^/\s]+)/msg/([^/\s]+)[ \t]*$", re.MULTILINE)


def rosbag2_schema(schema: str) -> str:
    """A ``ros2msg`` schema with its dependency delimiters as rosbag2 writes them
    (``MSG: pkg/msg/Type`` -> ``MSG: pkg/Type``; everything else unchanged): what a bag
    this project writes carries, whatever schema it was handed (a recovered bag's own)."""
    return _DELIMITER.sub(r"MSG: \1/\2", schema)


def _with_newline(text: str) -> str:
    return text if text.endswith("\n") else text + "\n"


@functools.cache
def installed() -> MessageDefinitions:
    """The process-wide definitions of the installed types (searched once)."""
    return MessageDefinitions()


def types_from_schema(msgtype: str, schema: str) -> dict:
    """rosbags type definitions from a ``ros2msg`` schema text (the bag's own schemas).

    Raises:
        MessageError: the schema does not parse.
    """
    sections = re.split(rf"^{SCHEMA_SEPARATOR}\s*$\n?", schema, flags=re.MULTILINE)
    types: dict = {}
    try:
        types.update(get_types_from_msg(sections[0], normalize_type(msgtype)))
        for section in sections[1:]:
            header, _, body = section.partition("\n")
            if not header.startswith("MSG: "):
                continue
            types.update(get_types_from_msg(body, normalize_type(header[5:].strip())))
    except Exception as exc:  # rosbags raises its own parser errors
        raise MessageError(f"schema of {msgtype!r} does not parse: {exc}") from exc
    return types
