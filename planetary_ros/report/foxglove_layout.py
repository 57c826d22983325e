"""The Foxglove layout of a live run: what a viewer opens beside ``up --foxglove``.

The layout is Foxglove's JSON (``configById``, ``layout``, ``globalVariables``,
``userNodes``, ``playbackConfig``) built from the topics (:mod:`planetary_ros.msgs.topics`)
and the gear set's law (:mod:`planetary_ros.gears.phasing`), so that it names the harmonics the
law predicts excited for that gear set. Panels:

- four spectra (Plot, x from each message's ``frequencies_hz``): each sun's translation and
  rotation in dB, the judged lines as coloured caps from the mark arrays;
- the excited harmonics' levels over time (Plot against time), per direction;
- the tuning report's entries and verdicts (Table) and the verdicts over time
  (State Transitions);
- the diagnostics (Diagnostic summary).

Message paths follow Foxglove's syntax (``/topic.array[:]{field==value}.field``; filters take
integers, quoted strings and booleans). Each spectrum is read from its own topic: a Plot
against an array reads the latest message of its topic, whatever a filter on the message
says. docs/foxglove.md lists every panel and its paths.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

from planetary_ros.dsp.analysis import judged_harmonics
from planetary_ros.dsp.channels import SHAFT_OF, translational_channel
from planetary_ros.dsp.settings import AnalysisSettings
from planetary_ros.gears.config import GearConfig
from planetary_ros.gears.phasing import predicted
from planetary_ros.gears.sensors import SensorConfig
from planetary_ros.msgs.riginfo import rig_description
from planetary_ros.msgs.topics import DIAGNOSTICS, TUNING_REPORT, spectrum_topic
from planetary_ros.report.mark_style import MARK_COLOUR, MARK_STYLE, SPECTRUM_COLOUR
from planetary_ros.report.palette import stage_shade
from planetary_ros.tuning_class import Direction

#: dB re 1 unit: the units of each direction's spectrum.
DB_UNIT = {Direction.TRANSLATIONAL: "dB re 1 m/s²", Direction.ROTATIONAL: "dB re 1 rad/s²"}
#: The error-excited trend points: the cause colour, as on the spectra's caps.
ERROR_COLOUR = MARK_COLOUR["error"]
#: A panel's title: Foxglove reads the first key, Lichtblick (the open-source Foxglove
#: Studio carried on) the second.
TITLE_KEYS = ("foxglovePanelTitle", "lichtblickPanelTitle")


@dataclass(frozen=True)
class LayoutPaths:
    """Every message path of a layout, by panel id, for checking against real messages."""

    x_axis: dict[str, str]
    series: dict[str, list[str]]
    tables: dict[str, str]
    states: dict[str, list[str]]


def _title(title: str) -> dict[str, str]:
    return dict.fromkeys(TITLE_KEYS, title)


def _spectrum_topic(member: str, direction: Direction) -> str:
    return spectrum_topic(member, direction).name


def _plot(
    title: str, paths: list[dict[str, Any]], x_path: str | None = None, **extra: Any
) -> dict[str, Any]:
    config: dict[str, Any] = {
        **_title(title),
        "paths": paths,
        "showLegend": True,
        "legendDisplay": "floating",
        "showPlotValuesInLegend": False,
        "showXAxisLabels": True,
        "showYAxisLabels": True,
        "isSynced": x_path is None,
        "xAxisVal": "timestamp" if x_path is None else "currentCustom",
        "sidebarDimension": 240,
    }
    if x_path is not None:
        config["xAxisPath"] = {"value": x_path, "enabled": True}
    config.update(extra)
    return config


def _series(value: str, label: str, colour: str, line_size: float) -> dict[str, Any]:
    return {
        "value": value,
        "enabled": True,
        "timestampMethod": "receiveTime",
        "label": label,
        "color": colour,
        "lineSize": line_size,
        "showLine": True,
    }


def _spectrum_panel(member: str, direction: Direction) -> dict[str, Any]:
    topic = _spectrum_topic(member, direction)
    paths = [_series(f"{topic}.amplitudes_db[:]", "spectrum", SPECTRUM_COLOUR, 1.0)]
    paths += [
        _series(f"{topic}.{mark}_db[:]", label, colour, 4.0) for mark, colour, label in MARK_STYLE
    ]
    if direction is Direction.TRANSLATIONAL:
        what = f"its housing accelerometer {translational_channel(member)}"
    else:  # members on one shaft show one encoder's spectrum: said, so no one compares them
        shaft = SHAFT_OF[member]
        others = [m for m, s in SHAFT_OF.items() if s == shaft and m != member]
        shared = f", the same spectrum as {' and '.join(others)}'s" if others else ""
        what = f"the {shaft} encoder{shared}"
    title = f"{member} {direction} [{DB_UNIT[direction]}] against frequency [Hz]: {what}"
    return _plot(title, paths, f"{topic}.frequencies_hz[:]")


def _trend_panel(
    cfg: GearConfig, harmonics: tuple[int, ...], direction: Direction
) -> dict[str, Any]:
    """The law's excited harmonics of each stage in its own sun, level against time
    (``harmonics``: how many each stage's analyser judges)."""
    law = {
        key: p
        for key, p in predicted(cfg, max(harmonics)).items()
        if key[1] <= harmonics[key[0] - 1]
    }
    paths = []
    excited = {
        key: (p.translational if direction is Direction.TRANSLATIONAL else p.rotational).excited
        for key, p in law.items()
    }
    for stage in sorted({s for s, _ in law}):
        mine = sorted(h for (s, h), e in excited.items() if s == stage and e)
        for rank, harmonic in enumerate(mine):
            member = f"sun{stage}"
            value = (
                f"{_spectrum_topic(member, direction)}.lines[:]"
                f"{{stage=={stage}}}{{harmonic=={harmonic}}}.amplitude_db"
            )
            # Stage shades, dark to light by harmonic: never a cause colour.
            colour = stage_shade(stage, 0.6 * rank / max(len(mine) - 1, 1))
            paths.append(_series(value, f"{member} {harmonic}f_m{stage}", colour, 1.5))
    # A line the law suppresses shows only while gear errors excite it: its level, in the
    # error colour, in the windows whose cause is "error" (no point otherwise).
    for (stage, harmonic), e in sorted(excited.items()):
        if e:
            continue
        member = f"sun{stage}"
        value = (
            f"{_spectrum_topic(member, direction)}.lines[:]"
            f'{{stage=={stage}}}{{harmonic=={harmonic}}}{{cause=="error"}}.amplitude_db'
        )
        series = _series(value, f"{member} {harmonic}f_m{stage} error-excited", ERROR_COLOUR, 3.0)
        paths.append(series | {"showLine": False})
    title = (
        f"Harmonic levels, {direction} [{DB_UNIT[direction]}] against time: the law's excited "
        "ones, and any it suppresses while gear errors excite it (dots)"
    )
    return _plot(title, paths)


def _verdict_states(stages: int) -> dict[str, Any]:
    paths = [
        {"value": f"{TUNING_REPORT.name}.verdict", "label": "run", "timestampMethod": "receiveTime"}
    ]
    for stage in range(1, stages + 1):
        for direction in Direction:
            paths.append(
                {
                    "value": (
                        f"{TUNING_REPORT.name}.verdicts[:]"
                        f'{{stage=={stage}}}{{direction=="{direction}"}}.verdict'
                    ),
                    "label": f"stage {stage} {direction}",
                    "timestampMethod": "receiveTime",
                }
            )
    return {**_title("Verdict on the law over time"), "paths": paths, "isSynced": True}


def _split(first: Any, second: Any, direction: str, percent: float) -> dict[str, Any]:
    return {"first": first, "second": second, "direction": direction, "splitPercentage": percent}


def foxglove_layout(
    cfg: GearConfig, harmonics: int, sample_rate_hz: float = SensorConfig.sample_rate_hz
) -> dict[str, Any]:
    """The layout of a live run of ``cfg`` judging harmonics 1..``harmonics`` (0: every
    one in band at ``sample_rate_hz``, as the analyser judges them)."""
    judged = judged_harmonics(
        rig_description(cfg).lines, sample_rate_hz, AnalysisSettings(harmonics=harmonics)
    )
    panels: dict[str, dict[str, Any]] = {}
    for member in ("sun1", "sun2"):
        for direction in Direction:
            panels[f"Plot!{member}-{direction}"] = _spectrum_panel(member, direction)
    for direction in Direction:
        panels[f"Plot!trend-{direction}"] = _trend_panel(cfg, judged, direction)
    panels["Table!entries"] = {
        **_title("Tuning report"),
        "topicPath": f"{TUNING_REPORT.name}.entries",
    }
    panels["Table!verdicts"] = {
        **_title("Verdict per stage and direction"),
        "topicPath": f"{TUNING_REPORT.name}.verdicts",
    }
    panels["StateTransitions!verdicts"] = _verdict_states(len(cfg.stages))
    panels["DiagnosticSummary!rig"] = {
        **_title("Diagnostics: each node's status (blocks, real-time factor, gaps, drops)"),
        "minLevel": 0,
        "pinnedIds": [],
        "hardwareIdFilter": "",
        "topicToRender": DIAGNOSTICS.name,
        "sortByLevel": True,
    }
    t, r = Direction.TRANSLATIONAL, Direction.ROTATIONAL
    spectra = _split(
        _split(f"Plot!sun1-{t}", f"Plot!sun2-{t}", "row", 50),
        _split(f"Plot!sun1-{r}", f"Plot!sun2-{r}", "row", 50),
        "column",
        50,
    )
    left = _split(spectra, _split(f"Plot!trend-{t}", f"Plot!trend-{r}", "row", 50), "column", 70)
    right = _split(
        "Table!entries",
        _split(
            "StateTransitions!verdicts",
            _split("Table!verdicts", "DiagnosticSummary!rig", "column", 50),
            "column",
            35,
        ),
        "column",
        45,
    )
    return {
        "configById": panels,
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": {"speed": 1.0},
        "layout": _split(left, right, "row", 62),
    }


def layout_paths(layout: dict[str, Any]) -> LayoutPaths:
    """Every message path the layout's panels read."""
    out = LayoutPaths({}, {}, {}, {})
    for pid, config in layout["configById"].items():
        kind = pid.split("!", 1)[0]
        if kind == "Plot":
            out.series[pid] = [p["value"] for p in config["paths"]]
            if "xAxisPath" in config:
                out.x_axis[pid] = config["xAxisPath"]["value"]
        elif kind == "Table":
            out.tables[pid] = config["topicPath"]
        elif kind == "StateTransitions":
            out.states[pid] = [p["value"] for p in config["paths"]]
    return out


def layout_json(
    cfg: GearConfig, harmonics: int, sample_rate_hz: float = SensorConfig.sample_rate_hz
) -> str:
    """The layout as the file Foxglove imports (Layouts > Import from file)."""
    return json.dumps(foxglove_layout(cfg, harmonics, sample_rate_hz), indent=2) + "\n"
