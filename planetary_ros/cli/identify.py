"""``planetary-rig identify BAG``: the planet count and residue each stage's signals show."""

from __future__ import annotations

import argparse
import json

from planetary_ros.cli.common import add_harmonics_argument, add_window_argument, warn
from planetary_ros.dsp.settings import AnalysisSettings
from planetary_ros.errors import InputError

NAME = "identify"
HELP = "which planet count and residue each stage's signals show (tooth counts withheld)"
#: The library's fields as the options that set them (errors name the option).
OPTIONS = {"window_s": "--window", "config": "--config"}


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("bag", help="bag directory or .mcap file")
    p.add_argument("--json", action="store_true", help="print JSON")
    add_window_argument(p)
    add_harmonics_argument(p)
    p.add_argument(
        "--config", help="gear set whose mesh frequencies to use, where the bag has no rig info"
    )
    p.add_argument(
        "--max-planets", type=int, default=8, help="largest planet count among the candidates (8)"
    )
    p.add_argument("--top", type=int, default=5, help="candidates listed per stage (5)")


def run(args: argparse.Namespace) -> int:
    from planetary_ros.runs.identify import MIRROR_NOTE, identify_bag

    if not 2 <= args.max_planets <= 32:
        raise InputError.at("--max-planets", args.max_planets, "must be in 2..32")
    if args.top < 1:
        raise InputError.at("--top", args.top, "must be >= 1")
    ident = identify_bag(
        args.bag,
        AnalysisSettings(window_s=args.window, harmonics=args.harmonics),
        args.config,
        args.max_planets,
    )
    warn(ident.warnings)
    if args.json:
        print(json.dumps(ident.to_json(args.top), indent=2))
        return 0
    print(
        f"{ident.config_name}: {ident.window_s:g} s window; from the signals and the mesh "
        "frequencies only (tooth counts not read)"
    )
    for s in ident.stages:
        best = s.best
        if best is None:
            print(f"stage {s.stage}: nothing measured")
            continue
        margin = f", {s.margin:.2f} over the next" if s.margin is not None else ""
        print(
            f"stage {s.stage} (mesh {s.mesh_frequency_hz:.2f} Hz): N={best.planets} "
            f"r={best.residue} (score {best.score:.2f}{margin})"
        )
        print("  rank  N  r  score  T score  R score  same classes as")
        for i, c in enumerate(s.candidates[: args.top], start=1):
            t = c.direction_scores.get("translational")
            r = c.direction_scores.get("rotational")
            same = ", ".join(f"N={n} r={k}" for n, k in c.equivalent) or "-"
            print(
                f"  {i:>4} {c.planets:>2} {c.residue:>2}  {c.score:5.2f}  {_f(t)}  {_f(r)}  {same}"
            )
    print(f"note: {MIRROR_NOTE}")
    return 0


def _f(x: float | None) -> str:
    return "     -" if x is None else f"{x:7.2f}"
