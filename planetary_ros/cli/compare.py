"""``planetary-rig compare A B``: two runs side by side per (family, harmonic, member)."""

from __future__ import annotations

import argparse
import json
import sys
import textwrap

from planetary_ros.cli.common import add_harmonics_argument, add_window_argument, warn
from planetary_ros.dsp.settings import AnalysisSettings

NAME = "compare"
HELP = "two runs side by side: classes and levels per harmonic"
#: The library's fields as the options that set them (errors name the option).
OPTIONS = {"window_s": "--window", "plots": "--plots"}


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("a", help="bag A")
    p.add_argument("b", help="bag B")
    p.add_argument("--json", action="store_true", help="print JSON")
    add_window_argument(p)
    add_harmonics_argument(p)
    p.add_argument("--plots", metavar="DIR", help="write both runs' spectra (compare.png) here")
    p.add_argument(
        "--db", action="store_true", help="plot spectra in dB re 1 unit (default: linear)"
    )
    p.add_argument("--force", action="store_true", help="let --plots replace an existing file")


def _db(x: float | None, floor: bool = False) -> str:
    """A difference in 7 columns; in brackets where it compares a floor with a floor."""
    if x is None:
        return "      -"
    return f"({x:.1f})".rjust(7) if floor else f"{x:>7.1f}"


def run(args: argparse.Namespace) -> int:
    from planetary_ros.runs.compare import compare_bags
    from planetary_ros.runs.window_pool import available_cores

    settings = AnalysisSettings(window_s=args.window, harmonics=args.harmonics)
    cmp = compare_bags(args.a, args.b, settings, workers=min(2, available_cores()))
    warn([f"{side}: {w}" for side, r in (("A", cmp.a), ("B", cmp.b)) for w in r.warnings])
    out = cmp.to_json()
    if args.plots:
        from planetary_ros.report.plots import compare_figure, write_figures

        fig = compare_figure(
            cmp.a,
            cmp.b,
            f"{cmp.a_path} ({cmp.a.config_name})",
            f"{cmp.b_path} ({cmp.b.config_name})",
            db=args.db,
        )
        for path in write_figures([fig], args.plots, args.force):
            print(f"plot: {path}", file=sys.stderr)
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    for side in ("a", "b"):
        r = out[side]
        print(
            f"{side.upper()}: {r['bag']} ({r['config']}, {r['measured_input_speed_rpm']:.1f} rpm): "
            f"{r['disagreements']} disagreements with its law ({r['causes']['error']} "
            f"error-excited, {r['causes']['missing']} missing), {r['indeterminate']} indeterminate"
        )
        verdicts = ", ".join(
            f"stage {v['stage']} {v['direction'][0].upper()} {v['verdict']}" for v in r["verdict"]
        )
        print(f"   verdict {r['run_verdict'] or '-'}: {verdicts}")
    print(f"{'st':>2} {'l':>2} {'member':<6} {'A':<5} {'B':<5}  {'dT dB':>7} {'dR dB':>7}  law")
    for e in out["entries"]:
        law = "same" if e["predicted_equal"] else "differs"
        print(
            f"{e['stage']:>2} {e['harmonic']:>2} {e['member']:<6} "
            f"{e['a_translational']} {e['a_rotational']} {e['b_translational']} {e['b_rotational']}"
            f"  {_db(e['translational_db_difference'], e['translational_floor_against_floor'])}"
            f" {_db(e['rotational_db_difference'], e['rotational_floor_against_floor'])}  {law}"
        )
    print(
        textwrap.fill(
            "A, B: measured classes (TE/TS translation, RE/RS rotation excited/suppressed). "
            "dT dB, dR dB: level of B minus A at each run's own line frequency, translation "
            "and rotation (same channel only); > 0: louder in B; (in brackets): suppressed "
            "in both runs, a floor against a floor, which says little. law: whether the two "
            "laws predict the same.",
            100,
        )
    )
    s = out["summary"]
    print(
        f"{s['classes_differ']} of {s['entries']} entries differ in class, the laws differ in "
        f"{s['predicted_differ']}; differences as predicted: {s['differences_as_predicted']}"
    )
    return 0
