"""Speed and load profiles: what the rig's drive and dynamometer are told to do over a run.

A rig is run up and down through its speed range and its load is stepped, not only held at
one operating point. A :class:`Profile` is a table of knots (time, set speed, load torque),
linear between knots and held after the last: a constant run is one knot, a run-up or
coast-down two, load or speed steps a knot pair per step (a drive's speed loop and a
dynamometer change over a finite ramp, ``ramp_s``, not at an instant).

The model follows the set speed through its speed loop (config ``drive``): the nominal
motion of every member runs on the nominal-time clock tau(t) of
:func:`planetary_ros.gears.dynamics.profile_clock`, tau' being the set speed over the
profile's first speed (the model's operating point), so mesh stiffness phases, planet
angles, transmission errors and the encoders' nominal angles all follow it, and each
rotation carries the pseudo-force of the acceleration (J Omega tau''), which the drive's
spring supplies as the real one would. The load torque and the static input torque scale
with load(t) / load(0).

Files (``--profile FILE``): YAML with ``constant``, ``ramp``, ``steps`` or ``table`` (see
docs/config.md, "Profiles"), or a CSV table of ``time_s,speed_rpm,load_nm``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from planetary_ros.errors import not_text
from planetary_ros.gears.config import GearConfig
from planetary_ros.gears.errors import ModelError
from planetary_ros.gears.validation import MAX_LOAD_TORQUE_NM, check_input_speed
from planetary_ros.yaml_files import load_yaml

#: A step's ramp by default [s]: a speed loop's settling, a dynamometer's torque rise.
DEFAULT_RAMP_S = 0.5
#: Knots a profile may hold (a table from a file: a minute at 100 Hz is 6000).
MAX_KNOTS = 100_000
#: Longest profile [s] (a day, as simulate's longest run).
MAX_PROFILE_S = 86_400.0


@dataclass(frozen=True)
class Profile:
    """Set speed and load against time, linear between knots, held after the last.

    Attributes:
        time_s: knot times from 0, increasing [s].
        speed_rpm: the drive's set input speed at each knot [rpm].
        load_nm: the dynamometer's load torque at each knot [N m].
        name: where it came from (a file, "ramp 1000-2500 rpm"), for messages and bags.
        path: the file it was read from (None: made in code); the live graph hands the
            profile to its simulator node by this path.
    """

    time_s: tuple[float, ...]
    speed_rpm: tuple[float, ...]
    load_nm: tuple[float, ...]
    name: str = "profile"
    path: str | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        check(self)

    @property
    def duration_s(self) -> float:
        return self.time_s[-1]

    @property
    def constant(self) -> bool:
        return len(set(self.speed_rpm)) == 1 and len(set(self.load_nm)) == 1

    def at(self, t_s: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Set speed [rpm] and load [N m] at ``t_s`` (held before 0 and after the end)."""
        t = np.asarray(t_s, dtype=np.float64)
        return (
            np.interp(t, self.time_s, self.speed_rpm),
            np.interp(t, self.time_s, self.load_nm),
        )

    def operating_config(self, cfg: GearConfig) -> GearConfig:
        """``cfg`` at the profile's first operating point: the model's nominal motion."""
        op = replace(
            cfg.operating, input_speed_rpm=self.speed_rpm[0], load_torque_nm=self.load_nm[0]
        )
        return replace(cfg, operating=op)

    def clock_table(self, origin_s: float) -> np.ndarray:
        """The knots as :func:`planetary_ros.gears.dynamics.profile_clock` reads them, in
        model time (profile time 0 at model time ``origin_s``): rows (t, s, tau, l) with s
        the speed over the first speed, tau the clock at the knot (tau(origin) = origin),
        l the load over the first load."""
        t = np.asarray(self.time_s, dtype=np.float64) + origin_s
        s = np.asarray(self.speed_rpm, dtype=np.float64) / self.speed_rpm[0]
        first_load = self.load_nm[0]
        load = (
            np.asarray(self.load_nm, dtype=np.float64) / first_load
            if first_load > 0
            else np.ones(len(self.load_nm))
        )
        tau = np.empty_like(t)
        tau[0] = origin_s + 0.0  # s = 1 up to the first knot: tau = t
        if t.size > 1:
            tau[1:] = tau[0] + np.cumsum(0.5 * (s[1:] + s[:-1]) * np.diff(t))
        return np.column_stack([t, s, tau, load])


def check(p: Profile) -> None:
    """Raises ModelError naming the knot and value where a profile cannot be run."""
    n = len(p.time_s)
    if not n or n != len(p.speed_rpm) or n != len(p.load_nm):
        raise ModelError(f"{p.name}: needs as many times, speeds and loads, at least one")
    if n > MAX_KNOTS:
        raise ModelError.at(f"{p.name}: knots", n, f"at most {MAX_KNOTS}")
    t = np.asarray(p.time_s, dtype=np.float64)
    values = np.concatenate([t, p.speed_rpm, p.load_nm])
    if not np.all(np.isfinite(values)):
        raise ModelError(f"{p.name}: times, speeds and loads must be finite numbers")
    if t[0] != 0.0:
        raise ModelError.at(f"{p.name}: time_s", float(t[0]), "the first knot is at 0 s")
    bad = np.flatnonzero(np.diff(t) <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        raise ModelError.at(f"{p.name}: knot {i} time_s", float(t[i]), "times must increase")
    if t[-1] > MAX_PROFILE_S:
        raise ModelError.at(f"{p.name}: time_s", float(t[-1]), f"at most {MAX_PROFILE_S:g} s")
    for i, (v, w) in enumerate(zip(p.speed_rpm, p.load_nm, strict=True)):
        check_input_speed(v, f"{p.name}: knot {i} speed_rpm")
        if not 0 <= w <= MAX_LOAD_TORQUE_NM:
            raise ModelError.at(
                f"{p.name}: knot {i} load_nm", w, f"must be in [0, {MAX_LOAD_TORQUE_NM:g}]"
            )
    if p.load_nm[0] == 0 and any(w > 0 for w in p.load_nm):
        raise ModelError.at(
            f"{p.name}: knot 0 load_nm",
            p.load_nm[0],
            "a profile that loads the rig starts loaded (the model's static state is taken "
            "at the first load)",
        )


def constant(speed_rpm: float, load_nm: float) -> Profile:
    return Profile((0.0,), (speed_rpm,), (load_nm,), f"constant {speed_rpm:g} rpm")


def ramp(
    start_rpm: float,
    end_rpm: float,
    duration_s: float,
    load_nm: float,
    hold_s: float = 0.0,
    end_load_nm: float | None = None,
) -> Profile:
    """Hold ``start_rpm`` for ``hold_s``, then a linear run-up (or coast-down) to
    ``end_rpm`` over ``duration_s``, the load going linearly to ``end_load_nm``."""
    end_load = load_nm if end_load_nm is None else end_load_nm
    if not duration_s > 0:
        raise ModelError.at("ramp duration_s", duration_s, "must be > 0")
    times, speeds, loads = [0.0], [start_rpm], [load_nm]
    if hold_s > 0:
        times.append(hold_s)
        speeds.append(start_rpm)
        loads.append(load_nm)
    times.append(hold_s + duration_s)
    speeds.append(end_rpm)
    loads.append(end_load)
    return Profile(tuple(times), tuple(speeds), tuple(loads), f"ramp {start_rpm:g}-{end_rpm:g} rpm")


def steps(points: list[tuple[float, float, float]], ramp_s: float = DEFAULT_RAMP_S) -> Profile:
    """Speed and load steps: ``points`` (at_s, speed_rpm, load_nm), the first at 0; each
    change is a ramp of ``ramp_s`` from its time (shortened to end at the next step)."""
    if not points:
        raise ModelError("steps: at least one step")
    if not ramp_s > 0:
        raise ModelError.at("steps ramp_s", ramp_s, "must be > 0")
    times, speeds, loads = [points[0][0]], [points[0][1]], [points[0][2]]
    for k, (at, v, w) in enumerate(points[1:], start=1):
        if at <= times[-1]:
            raise ModelError.at(f"steps: step {k} at_s", at, f"must come after {times[-1]:g} s")
        # A ramp ends by half the way to the next step.
        end = (
            at + ramp_s if k + 1 == len(points) else min(at + ramp_s, 0.5 * (at + points[k + 1][0]))
        )
        times += [at, end]
        speeds += [speeds[-1], v]
        loads += [loads[-1], w]
    return Profile(tuple(times), tuple(speeds), tuple(loads), "steps")


def _number(data: dict[str, Any], key: str, where: str, default: float | None = None) -> float:
    if key not in data:
        if default is None:
            raise ModelError(f"{where}: {key}: missing")
        return default
    value = data[key]
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ModelError.at(f"{where}: {key}", value, "must be a number")
    return float(value)


def from_mapping(data: Any, where: str, cfg: GearConfig) -> Profile:
    """A profile from its YAML mapping; speeds and loads left out are the config's.

    Raises:
        ModelError: an unknown kind or key, or a value that cannot be run, named.
    """
    if not isinstance(data, dict) or len(data) != 1:
        raise ModelError(f"{where}: one of constant, ramp, steps, table (a mapping)")
    ((kind, body),) = data.items()
    at = f"{where}: {kind}"
    op = cfg.operating
    known = {
        "constant": {"speed_rpm", "load_nm"},
        "ramp": {"start_rpm", "end_rpm", "duration_s", "hold_s", "load_nm", "end_load_nm"},
        "steps": {"ramp_s", "points"},
        "table": {"time_s", "speed_rpm", "load_nm"},
    }
    if kind not in known:
        raise ModelError.at(where, kind, "not a profile kind (constant, ramp, steps, table)")
    if not isinstance(body, dict):
        raise ModelError(f"{at}: must be a mapping of keys")
    unknown = sorted(set(body) - known[kind])
    if unknown:
        raise ModelError(
            f"{at}: {unknown[0]!r}: unknown key (known: {', '.join(sorted(known[kind]))})"
        )
    if kind == "constant":
        p = constant(
            _number(body, "speed_rpm", at, op.input_speed_rpm),
            _number(body, "load_nm", at, op.load_torque_nm),
        )
    elif kind == "ramp":
        load = _number(body, "load_nm", at, op.load_torque_nm)
        p = ramp(
            _number(body, "start_rpm", at),
            _number(body, "end_rpm", at),
            _number(body, "duration_s", at),
            load,
            _number(body, "hold_s", at, 0.0),
            _number(body, "end_load_nm", at, load),
        )
    elif kind == "steps":
        points = body.get("points")
        if not isinstance(points, list) or not points:
            raise ModelError(f"{at}: points: a list of {{at_s, speed_rpm, load_nm}}")
        rows: list[tuple[float, float, float]] = []
        for i, pt in enumerate(points):
            w = f"{at}: points[{i}]"
            if not isinstance(pt, dict):
                raise ModelError(f"{w}: must be a mapping (at_s, speed_rpm, load_nm)")
            prev = rows[-1] if rows else (0.0, op.input_speed_rpm, op.load_torque_nm)
            rows.append(
                (
                    _number(pt, "at_s", w),
                    _number(pt, "speed_rpm", w, prev[1]),
                    _number(pt, "load_nm", w, prev[2]),
                )
            )
        p = steps(rows, _number(body, "ramp_s", at, DEFAULT_RAMP_S))
    else:
        cols = {}
        for key in ("time_s", "speed_rpm", "load_nm"):
            values = body.get(key)
            if not isinstance(values, list) or not all(
                isinstance(v, int | float) and not isinstance(v, bool) for v in values
            ):
                raise ModelError(f"{at}: {key}: a list of numbers")
            cols[key] = tuple(float(v) for v in values)
        p = Profile(cols["time_s"], cols["speed_rpm"], cols["load_nm"], where)
    return replace(p, name=f"{where} ({p.name})" if kind != "table" else where)


def _text(raw: bytes, path: Path) -> str:
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ModelError(not_text(path, exc)) from None


def read_csv(path: Path, raw: bytes) -> Profile:
    """A profile table from CSV: a header naming time_s, speed_rpm, load_nm, then rows."""
    text = _text(raw, path)
    # (line number in the file, text): a message names the line a user's editor shows.
    lines = [
        (n, ln)
        for n, ln in enumerate(text.splitlines(), start=1)
        if ln.strip() and not ln.lstrip().startswith("#")
    ]
    if not lines:
        raise ModelError(f"{path}: empty: a header time_s,speed_rpm,load_nm and rows")
    header = [h.strip() for h in lines[0][1].split(",")]
    need = ("time_s", "speed_rpm", "load_nm")
    missing = [n for n in need if n not in header]
    if missing:
        raise ModelError.at(
            f"{path}: header", lines[0][1], f"no column {missing[0]!r} ({', '.join(need)})"
        )
    idx = [header.index(n) for n in need]
    cols: list[list[float]] = [[], [], []]
    for row_no, line in lines[1:]:
        cells = [c.strip() for c in line.split(",")]
        if len(cells) != len(header):
            raise ModelError(
                f"{path}: row {row_no}: {len(cells)} cells, the header has {len(header)}"
            )
        for col, i in zip(cols, idx, strict=True):
            try:
                col.append(float(cells[i]))
            except ValueError:
                raise ModelError.at(
                    f"{path}: row {row_no} {header[i]}", cells[i], "not a number"
                ) from None
    return Profile(tuple(cols[0]), tuple(cols[1]), tuple(cols[2]), str(path))


def load_profile(path: str | Path, cfg: GearConfig) -> Profile:
    """A profile file: CSV (by its suffix) or YAML.

    Raises:
        ModelError: unreadable, or a key or value that cannot be run, named with the file.
    """
    p = Path(path)
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise ModelError(f"{p}: cannot be read: {exc.strerror or exc}") from None
    if p.suffix.lower() == ".csv":
        profile = read_csv(p, raw)
    else:
        profile = from_mapping(load_yaml(_text(raw, p), str(p)), str(p), cfg)
    return replace(profile, path=str(p))
