"""``planetary-rig sweep``: many runs, each simulated and analysed as one task, on Dask.

A sweep is the product of designs (gear-set configs), input speeds, load torques and seeds.
Every point is simulated at its constant operating point and its first window analysed as
``analyse`` does (:func:`run_point`), in a worker process of a Dask cluster: by default an
embedded local cluster of worker processes sized to the machine, or any running cluster
(``--scheduler ADDRESS``: ``dask scheduler`` and ``dask worker`` anywhere, each worker with
planetary_ros installed). Results are written as each point finishes, one Parquet file per
point under ``DIR/points/`` named by the point's key (a hash of the design's config, the
operating point, the seed and the run settings), so a sweep that is killed resumes where it
stopped: points already written are not computed again (a failed one is tried again). A
point that fails, in its task or by killing its worker more often than Dask retries, gives
a row with its error and the rest go on. At the end the points make one table,
``DIR/sweep.parquet`` and ``DIR/sweep.csv``: one row per (point, mesh family, harmonic,
member), sorted, so the same sweep gives the same table however it was scheduled (on
machines of one CPU type and one set of libraries: numba compiles for the CPU it runs on);
timings go to ``DIR/timing.csv`` (they differ run to run). The key holds the package's
version, not its code: after changing the model, sweep into a new folder.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import resource
import tempfile
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq

from planetary_ros.dsp.analysis import rotational_unit
from planetary_ros.gears.config import GearConfig, load_config
from planetary_ros.gears.profile import constant
from planetary_ros.runs.errors import RunError
from planetary_ros.runs.request import RunRequest
from planetary_ros.runs.sweep_settings import SweepSettings

#: The table's columns, in order, with their Arrow types.
COLUMNS: tuple[tuple[str, pa.DataType], ...] = (
    ("key", pa.string()),
    ("design", pa.string()),
    ("speed_rpm", pa.float64()),
    ("load_nm", pa.float64()),
    ("seed", pa.int64()),
    ("measured_speed_rpm", pa.float64()),
    ("stage", pa.int64()),
    ("harmonic", pa.int64()),
    ("member", pa.string()),
    ("frequency_hz", pa.float64()),
    ("predicted_translational", pa.string()),
    ("predicted_rotational", pa.string()),
    ("translational", pa.string()),
    ("rotational", pa.string()),
    ("translational_cause", pa.string()),
    ("rotational_cause", pa.string()),
    ("translational_amplitude", pa.float64()),
    ("rotational_amplitude", pa.float64()),
    ("rotational_channel", pa.string()),
    ("rotational_unit", pa.string()),
    ("translational_snr_db", pa.float64()),
    ("rotational_snr_db", pa.float64()),
    ("agree", pa.bool_()),
    ("stage_translational_verdict", pa.string()),
    ("stage_rotational_verdict", pa.string()),
    ("run_verdict", pa.string()),
    ("contact_losses", pa.int64()),
    ("error", pa.string()),
)
SCHEMA = pa.schema(list(COLUMNS))
#: Rows are sorted by these, so a table does not depend on the order points finished.
SORT_KEYS = ("design", "speed_rpm", "load_nm", "seed", "stage", "harmonic", "member")
#: How long a sweep on a running cluster waits for its first worker [s].
WORKER_WAIT_S = 60.0


@dataclass(frozen=True)
class SweepPoint:
    """One run of a sweep: its design as given (a bundled name or a path), the run request
    that simulates it (the gear set, whose YAML the key hashes, so a changed file is a new
    point; the operating point as a constant profile; the seed and the run settings), and
    the analysis window."""

    design: str
    request: RunRequest = field(repr=False)
    window_s: float

    @property
    def config(self) -> GearConfig:
        return self.request.config

    @property
    def speed_rpm(self) -> float:
        return self.request.operating_config.operating.input_speed_rpm

    @property
    def load_nm(self) -> float:
        return self.request.operating_config.operating.load_torque_nm

    @property
    def seed(self) -> int:
        return self.request.seed

    @property
    def key(self) -> str:
        r = self.request
        text = json.dumps(
            [
                _package_version(),
                r.config.to_yaml(),
                self.speed_rpm,
                self.load_nm,
                r.seed,
                r.measured_like,
                r.accuracy_grade,
                r.duration_s,
                r.sample_rate_hz,
                self.window_s,
                r.integrator,
                r.harmonics,
            ],
        )
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def _package_version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("planetary_ros")
    except PackageNotFoundError:
        return "source"


def parse_range(text: str, what: str) -> list[float]:
    """``A:B:STEP`` (B included where the steps reach it), or ``A,B,C``, or ``A``.

    Raises:
        RunError: not numbers, a step <= 0, or more than 10000 values.
    """
    try:
        parts = [float(x) for x in text.split(":" if ":" in text else ",")]
    except ValueError:
        raise RunError.at(what, text, "A:B:STEP, or A,B,C (numbers)") from None
    if ":" in text:
        if len(parts) != 3:
            raise RunError.at(what, text, "A:B:STEP, or A,B,C (numbers)")
        a, b, step = parts
        if not step > 0 or b < a:
            raise RunError.at(what, text, "A:B:STEP needs STEP > 0 and B >= A")
        n = math.floor((b - a) / step + 1e-9) + 1
        if n > 10_000:
            raise RunError.at(what, text, f"{n} values: at most 10000")
        values = [a + i * step for i in range(n)]
    else:
        values = parts
    if not values or len(values) > 10_000 or not all(math.isfinite(v) for v in values):
        raise RunError.at(what, text, "1 to 10000 finite values")
    return values


def sweep_points(
    designs: list[str],
    speeds_rpm: list[float] | None,
    loads_nm: list[float] | None,
    seeds: list[int],
    settings: SweepSettings,
    measured_like: bool = False,
    accuracy_grade: int = 0,
) -> list[SweepPoint]:
    """Every combination, each point's run request made (and so checked) here: a point that
    cannot run refuses the sweep in one line before any runs. Speeds or loads left out are
    each design's own; ``measured_like`` or ``accuracy_grade`` (ISO 1328 class, 0: none)
    give every point the errors they name, each seed its own draw."""
    out = []
    for design in designs:
        cfg = load_config(design)
        for speed in speeds_rpm or [cfg.operating.input_speed_rpm]:
            for load in loads_nm or [cfg.operating.load_torque_nm]:
                profile = constant(speed, load)
                for seed in seeds:
                    request = RunRequest(
                        cfg,
                        duration_s=settings.duration_s,
                        profile=profile,
                        measured_like=measured_like,
                        accuracy_grade=accuracy_grade,
                        seed=seed,
                        sample_rate_hz=settings.sample_rate_hz,
                        integrator=settings.integrator,
                        harmonics=settings.harmonics,
                    )
                    out.append(SweepPoint(design, request, settings.window_s))
    return out


def _rows(point: SweepPoint, result: Any, contact_losses: int, error: str) -> list[dict]:
    base = {
        "key": point.key,
        "design": point.design,
        "speed_rpm": point.speed_rpm,
        "load_nm": point.load_nm,
        "seed": point.seed,
        "contact_losses": contact_losses,
        "error": error,
    }
    if result is None:
        return [base]
    r = result.result
    verdicts = {(v.stage, str(v.direction)): str(v.verdict) for v in r.verdicts}
    rows = []
    for e in r.entries:
        rows.append(
            base
            | {
                "measured_speed_rpm": r.measured_input_hz * 60.0,
                "stage": e.stage,
                "harmonic": e.harmonic,
                "member": e.member,
                "frequency_hz": e.rotational.line.frequency_hz,
                "predicted_translational": str(e.translational.predicted or ""),
                "predicted_rotational": str(e.rotational.predicted or ""),
                "translational": str(e.translational.measured),
                "rotational": str(e.rotational.measured),
                "translational_cause": str(e.translational.cause or ""),
                "rotational_cause": str(e.rotational.cause or ""),
                "translational_amplitude": e.translational.line.amplitude,
                "rotational_amplitude": e.rotational.line.amplitude,
                # An encoder's rad/s^2 or a torque sensor's N m: levels compare within one.
                "rotational_channel": e.rotational.channel,
                "rotational_unit": rotational_unit(e.rotational.channel),
                "translational_snr_db": e.translational.line.snr_db,
                "rotational_snr_db": e.rotational.line.snr_db,
                "agree": e.agree,
                "stage_translational_verdict": verdicts.get((e.stage, "translational"), ""),
                "stage_rotational_verdict": verdicts.get((e.stage, "rotational"), ""),
                "run_verdict": str(r.verdict or ""),
            }
        )
    return rows


def run_point(point: SweepPoint) -> tuple[list[dict], dict[str, float]]:
    """Simulate and analyse one point (in a worker): its rows, and its costs (wall and CPU
    seconds, peak RSS of the worker process). Any failure is its rows' ``error``."""
    from planetary_ros.dsp.settings import AnalysisSettings
    from planetary_ros.runs.analyse import analyse_bag
    from planetary_ros.runs.simulate import simulate_to_bag

    wall0, cpu0 = time.monotonic(), time.process_time()
    result, losses, error = None, 0, ""
    try:
        with tempfile.TemporaryDirectory(prefix="planetary-sweep-") as tmp:
            sim = simulate_to_bag(point.request, Path(tmp) / "run", start_ns=0)
            losses = sim.contact_losses
            settings = AnalysisSettings(window_s=point.window_s, harmonics=point.request.harmonics)
            result = analyse_bag(Path(tmp) / "run", settings)
    except Exception as exc:  # a point's failure is its result, not the sweep's
        error = f"{type(exc).__name__}: {exc}"
    costs = {
        "wall_s": time.monotonic() - wall0,
        "cpu_s": time.process_time() - cpu0,
        "peak_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
        "pid": float(os.getpid()),
    }
    return _rows(point, result, losses, error), costs


# -- storage ------------------------------------------------------------------------------


def _table(rows: list[dict]) -> pa.Table:
    cols = {name: [r.get(name) for r in rows] for name, _ in COLUMNS}
    return pa.table(cols, schema=SCHEMA)


def _write_atomic(path: Path, write: Callable[[Path], None]) -> None:
    """Write through a temporary file and rename: a killed sweep leaves whole files only."""
    tmp = path.with_name(f".{path.name}.tmp")
    write(tmp)
    os.replace(tmp, path)


def point_path(out: Path, key: str, failed: bool = False) -> Path:
    return out / "points" / (f"{key}.failed.parquet" if failed else f"{key}.parquet")


def done_keys(out: Path) -> set[str]:
    """The points already computed under ``out`` (a resumed sweep skips them; a failed
    one, kept as ``KEY.failed.parquet``, is tried again)."""
    folder = out / "points"
    if not folder.is_dir():
        return set()
    return {p.stem for p in folder.glob("*.parquet") if not p.stem.endswith(".failed")}


def save_point(out: Path, rows: list[dict], costs: dict[str, float], key: str) -> None:
    failed = bool(rows and rows[0].get("error"))
    path = point_path(out, key, failed)
    path.parent.mkdir(parents=True, exist_ok=True)
    _write_atomic(path, lambda p: pq.write_table(_table(rows), p))
    if not failed:
        point_path(out, key, failed=True).unlink(missing_ok=True)
    timing = out / "points" / f"{key}.json"
    _write_atomic(timing, lambda p: p.write_text(json.dumps(costs)))


def _read_point(path: Path) -> pa.Table:
    """A point's rows in the table's schema; a column the file lacks (a point computed
    before the column was added) is null, so a resumed sweep keeps its points."""
    t = pq.read_table(path)
    n = t.num_rows
    cols = [t[name] if name in t.column_names else pa.nulls(n, typ) for name, typ in COLUMNS]
    return pa.table(cols, schema=SCHEMA)


def combine(out: Path, keys: Iterable[str]) -> pa.Table:
    """The sweep's points as one sorted table, written as sweep.parquet and sweep.csv, and
    their costs as timing.csv."""
    keys = list(keys)
    paths = [
        point_path(out, k) if point_path(out, k).exists() else point_path(out, k, True)
        for k in keys
    ]
    tables = [_read_point(p) for p in paths if p.exists()]
    table = pa.concat_tables(tables) if tables else _table([])
    table = table.sort_by([(k, "ascending") for k in SORT_KEYS])
    _write_atomic(out / "sweep.parquet", lambda p: pq.write_table(table, p))
    _write_atomic(out / "sweep.csv", lambda p: pacsv.write_csv(table, p))
    timings = []
    for k in keys:
        t = out / "points" / f"{k}.json"
        if t.exists():
            timings.append({"key": k} | json.loads(t.read_text()))
    if timings:
        tt = pa.Table.from_pylist(timings)
        _write_atomic(out / "timing.csv", lambda p: pacsv.write_csv(tt, p))
    return table


# -- running ------------------------------------------------------------------------------


@dataclass
class SweepResult:
    """What a sweep did: its table, and how many points it computed and found done."""

    table: pa.Table
    points: int
    computed: int
    already_done: int
    failed: int
    out: Path


def run_sweep(
    points: list[SweepPoint],
    out: str | Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    progress: Callable[[int, int, SweepPoint, str], None] | None = None,
    serial: bool = False,
) -> SweepResult:
    """Run every point not yet under ``out``, on Dask (``scheduler``: an address, else an
    embedded local cluster of ``workers`` processes, default one per core), or in this
    process (``serial``); write each as it finishes; combine them.

    Raises:
        RunError: two points with one key (the same point twice), or a scheduler that
            cannot be reached.
    """
    out = Path(out)
    keys = [p.key for p in points]
    if len(set(keys)) != len(keys):
        raise RunError("sweep: the same point twice (repeated speeds, loads or seeds)")
    done = done_keys(out) & set(keys)
    todo = [p for p in points if p.key not in done]

    def finished(i: int, point: SweepPoint, rows: list[dict], costs: dict[str, float]) -> None:
        save_point(out, rows, costs, point.key)
        error = rows[0]["error"] if rows else ""
        if progress is not None:
            progress(len(done) + i, len(points), point, error)

    if serial:
        for i, point in enumerate(todo, start=1):
            finished(i, point, *run_point(point))
    elif todo:
        _run_on_dask(todo, scheduler, workers, finished)
    table = combine(out, keys)
    errors = zip(table.column("key").to_pylist(), table.column("error").to_pylist(), strict=True)
    failed = len({k for k, e in errors if e})
    return SweepResult(table, len(points), len(todo), len(done), failed, out)


def local_cluster(workers: int) -> Any:
    """The embedded Dask cluster a sweep runs on: ``workers`` worker processes of one thread
    each (the integrator holds a core; the GIL and numba's threads would only contend), on
    loopback, without a dashboard. The caller closes it."""
    from distributed import LocalCluster

    return LocalCluster(
        n_workers=workers,
        threads_per_worker=1,
        processes=True,
        dashboard_address=None,
        host="127.0.0.1",
    )


def _run_on_dask(
    todo: list[SweepPoint],
    scheduler: str | None,
    workers: int | None,
    finished: Callable[[int, SweepPoint, list[dict], dict[str, float]], None],
) -> None:
    from distributed import Client, as_completed

    cluster = None
    try:
        if scheduler is None:
            cluster = local_cluster(workers or len(os.sched_getaffinity(0)) or 1)
            client = Client(cluster)
        else:
            try:
                client = Client(scheduler, timeout="20s")
            except (OSError, TimeoutError) as exc:
                raise RunError.at("scheduler", scheduler, f"cannot connect ({exc})") from None
        with client:
            if scheduler is not None:
                try:
                    client.wait_for_workers(1, timeout=WORKER_WAIT_S)
                except TimeoutError:
                    raise RunError.at(
                        "scheduler",
                        scheduler,
                        f"no worker joined in {WORKER_WAIT_S:g} s (start some: dask worker "
                        "ADDRESS)",
                    ) from None
            # Keys name the points: Dask reruns a point whose worker died, up to its
            # allowed failures (distributed.scheduler.allowed-failures, 3), then gives up.
            futures = {
                client.submit(run_point, p, key=f"point-{p.key}", pure=False): p for p in todo
            }
            for i, future in enumerate(as_completed(futures), start=1):
                point = futures[future]
                try:
                    rows, costs = future.result()
                except Exception as exc:  # a point that kills its workers: its row says so
                    rows, costs = _rows(point, None, 0, f"{type(exc).__name__}: {exc}"), {}
                finished(i, point, rows, costs)
    finally:
        if cluster is not None:
            cluster.close()
