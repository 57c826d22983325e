"""The simulator node's run as parameters, and back: :func:`simulator_parameters` is what
``up`` hands the node (checked before any node starts), :func:`request_of` what the node
makes of them.

A module of its own, light to import: the supervisor needs the first and none of the
simulator, its messages or the analysis behind the rig info (0.8 s of imports before the
first node could start).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Any

from planetary_ros.errors import InputError, named_as
from planetary_ros.gears.config import load_config
from planetary_ros.gears.profile import load_profile
from planetary_ros.runs.request import RunRequest

#: The run request's fields that are parameters of the same name and value: all but the
#: config and the profile, which the node reads from their files. A field's error names its
#: parameter.
_REQUEST_PARAMETERS = tuple(
    f.name for f in dataclasses.fields(RunRequest) if f.name not in ("config", "profile")
)
_AS_PARAMETERS = {f.name: f"parameter {f.name}" for f in dataclasses.fields(RunRequest)}


def request_of(p: dict[str, Any]) -> RunRequest:
    """The run request of the node's parameters (the inverse of :func:`simulator_parameters`).

    Raises:
        InputError: the config, the profile or the run they make, naming the parameter.
    """
    with named_as(_AS_PARAMETERS):
        cfg = load_config(p["config"])
        profile = load_profile(p["profile"], cfg) if p["profile"] else None
        fields = {f: p[f] for f in _REQUEST_PARAMETERS}
        return RunRequest(cfg, profile=profile, **fields | {"duration_s": p["duration_s"] or None})


def simulator_parameters(request: RunRequest) -> dict[str, Any]:
    """The node's parameters that run ``request`` (``up`` hands a request on with them).

    Raises:
        InputError: a config or a profile made in code, which the node cannot be handed (it
            reads files; a relative path is made absolute, so the node need not share the
            caller's working directory).
    """
    config = Path(request.config.source)
    if not config.is_file():
        raise InputError.at(
            "config", request.config.name, "made in code: the node reads it from a file"
        )
    profile = ""
    if request.profile is not None:
        if request.profile.path is None:
            raise InputError.at(
                "profile", request.profile.name, "made in code: the node reads it from a file"
            )
        profile = str(Path(request.profile.path).resolve())
    fields = {f: getattr(request, f) for f in _REQUEST_PARAMETERS}
    return fields | {
        "config": str(config.resolve()),
        "profile": profile,
        "duration_s": float(request.duration_s or 0.0),
        "sample_rate_hz": float(request.sample_rate_hz),
    }
