"""``planetary-rig tuning CONFIG``: kinematics, mesh phases and the predicted law."""

from __future__ import annotations

import argparse
import json

from planetary_ros.cli.common import CONFIG_HELP
from planetary_ros.errors import InputError

NAME = "tuning"
HELP = "kinematics, mesh phases and the predicted tuning law"
#: The harmonics the law is listed to by default: the paper's tables run to l = 5.
TABLE_HARMONICS = 5


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("config", help=CONFIG_HELP)
    p.add_argument(
        "--harmonics",
        type=int,
        default=TABLE_HARMONICS,
        help=f"harmonics 1..L ({TABLE_HARMONICS})",
    )
    p.add_argument("--json", action="store_true", help="print JSON")


def run(args: argparse.Namespace) -> int:
    from planetary_ros.gears.config import load_config
    from planetary_ros.gears.summary import tuning_summary

    if args.harmonics < 1:
        raise InputError.at("--harmonics", args.harmonics, "must be >= 1")
    summary = tuning_summary(load_config(args.config), args.harmonics)
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    print(
        f"{summary['config']}: input {summary['input_speed_rpm']:.1f} rpm, output "
        f"{summary['output_speed_rpm']:.2f} rpm (ratio {summary['ratio']:.4f}), input torque "
        f"{summary['input_torque_nm']:.1f} N m, load {summary['load_torque_nm']:.1f} N m"
    )
    for st in summary["stages"]:
        print(
            f"stage {st['stage']}: Zs {st['sun_teeth']}, Zr {st['ring_teeth']}, Zp "
            f"{st['planet_teeth']}, N {st['planets']}; mesh {st['mesh_frequency_hz']:.2f} Hz, "
            f"carrier {st['carrier_frequency_hz']:.3f} Hz"
        )
        print("  gamma_sp " + " ".join(f"{g:.3g}" for g in st["sun_planet_phases"]))
        print("  gamma_rp " + " ".join(f"{g:.3g}" for g in st["ring_planet_phases"]))
        print(f"  gamma_rs {st['sun_ring_phase']:.4f}")
    print("stage  l  k  translational  rotational")
    for e in summary["law"]:
        cls = f"{e['translational']:<13}  {e['rotational']}"
        print(f"{e['stage']:>5} {e['harmonic']:>2} {e['k']:>2}  {cls}")
    return 0
