"""``planetary-rig sweep``: operating points, seeds and designs, simulated and analysed on
Dask (runs.sweep), written as one table and figures."""

from __future__ import annotations

import argparse
import json
import sys

from planetary_ros.cli.common import (
    CONFIG_HELP,
    add_harmonics_argument,
    add_window_argument,
    finite_float,
)
from planetary_ros.errors import InputError

NAME = "sweep"
HELP = "many runs (speeds, loads, seeds, designs) simulated and analysed on Dask"


#: The sweep settings' fields as the options that set them (errors name the option).
OPTIONS = {
    "duration_s": "--duration",
    "sample_rate_hz": "--sample-rate",
    "window_s": "--window",
    "integrator": "--integrator",
    "harmonics": "--harmonics",
    "seed": "--seeds",
    "accuracy_grade": "--accuracy-grade",
    "scheduler": "--scheduler",
}


def add_arguments(p: argparse.ArgumentParser) -> None:
    from planetary_ros.cli.simulate import add_error_arguments, add_integrator_argument
    from planetary_ros.runs.sweep_settings import SweepSettings

    p.add_argument("config", help=CONFIG_HELP)
    p.add_argument(
        "--designs",
        nargs="+",
        metavar="CONFIG",
        default=[],
        help="further gear sets, each swept alike",
    )
    p.add_argument(
        "--speeds",
        metavar="A:B:STEP",
        help="input speeds [rpm] (A:B:STEP or A,B,C; default: each config's)",
    )
    p.add_argument(
        "--loads", metavar="A:B:STEP", help="load torques [N m] (default: each config's)"
    )
    p.add_argument("--seeds", metavar="A:B:STEP", default="0", help="noise and error seeds (0)")
    add_error_arguments(p)
    d = SweepSettings
    p.add_argument(
        "--duration",
        type=finite_float,
        default=d.duration_s,
        help=f"simulated seconds a point ({d.duration_s:g})",
    )
    p.add_argument(
        "--sample-rate",
        type=finite_float,
        default=d.sample_rate_hz,
        help=f"DAQ rate [Hz] ({d.sample_rate_hz:g})",
    )
    add_window_argument(p, d.window_s)
    add_harmonics_argument(p)
    add_integrator_argument(
        p,
        d.integrator,
        f"{d.integrator} (default here: at the sweep's {d.sample_rate_hz / 1e3:g} kHz both "
        "are about 1 %% off, and rk4 is 1.34x faster) or rk4-switch (docs/sweep.md)",
    )
    p.add_argument("--out", required=True, help="folder of the results (made; a rerun resumes)")
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="a running Dask scheduler (tcp://host:8786); default: an embedded local cluster",
    )
    where.add_argument("--serial", action="store_true", help="in this process, no Dask")
    p.add_argument(
        "--workers", type=int, help="local cluster's worker processes (default: one per core)"
    )
    p.add_argument("--json", action="store_true", help="print a JSON summary")


def _seeds(text: str) -> list[int]:
    from planetary_ros.runs.sweep import parse_range

    values = parse_range(text, "--seeds")
    if any(v != int(v) or v < 0 for v in values):
        raise InputError.at("--seeds", text, "whole numbers >= 0")
    return [int(v) for v in values]


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from planetary_ros.runs.sweep import parse_range, run_sweep, sweep_points
    from planetary_ros.runs.sweep_settings import SweepSettings

    if args.workers is not None and not 1 <= args.workers <= 256:
        raise InputError.at("--workers", args.workers, "must be in 1..256")
    settings = SweepSettings(
        args.duration, args.sample_rate, args.window, args.integrator, args.harmonics
    )
    points = sweep_points(
        [args.config, *args.designs],
        parse_range(args.speeds, "--speeds") if args.speeds else None,
        parse_range(args.loads, "--loads") if args.loads else None,
        _seeds(args.seeds),
        settings,
        args.measured_like,
        args.accuracy_grade or 0,
    )
    out = Path(args.out)
    where = "in this process" if args.serial else args.scheduler or "an embedded local cluster"
    print(f"sweep: {len(points)} points on {where}; results in {out}", file=sys.stderr)
    result = run_sweep(
        points,
        out,
        scheduler=args.scheduler,
        workers=args.workers,
        serial=args.serial,
        progress=_progress(),
    )
    from planetary_ros.report.sweep_plots import sweep_figures, write_sweep_figures

    figures = write_sweep_figures(sweep_figures(result.table), out / "figures")
    summary = {
        "points": result.points,
        "computed": result.computed,
        "already_done": result.already_done,
        "failed": result.failed,
        "table": str(out / "sweep.parquet"),
        "csv": str(out / "sweep.csv"),
        "figures": [str(f) for f in figures],
    }
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(
            f"{result.points} points: {result.computed} computed, {result.already_done} "
            f"already done, {result.failed} failed; table {summary['table']} (and .csv), "
            f"figures in {out / 'figures'}"
        )
    # Status 1 where a point failed (its row says why; a rerun tries it again).
    return 1 if result.failed else 0


def _progress():
    """A bar on a terminal, a line per point otherwise (logs)."""
    width = 30

    def show(done: int, total: int, point, error: str) -> None:
        what = f"{point.design} {point.speed_rpm:g} rpm {point.load_nm:g} N m seed {point.seed}"
        if sys.stderr.isatty():
            bar = "#" * round(width * done / total)
            end = "\n" if done == total or error else ""
            print(
                f"\r[{bar:<{width}}] {done}/{total} {what}" + (f": {error}" if error else ""),
                end=end,
                file=sys.stderr,
                flush=True,
            )
        else:
            status = f"FAILED: {error}" if error else "done"
            print(f"sweep: {done}/{total} {what} {status}", file=sys.stderr, flush=True)

    return show
