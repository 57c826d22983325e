"""``planetary-rig simulate CONFIG --duration S --out BAG``: the rig offline, as a bag."""

from __future__ import annotations

import argparse
from pathlib import Path

from planetary_ros.cli.common import CONFIG_HELP, finite_float
from planetary_ros.errors import InputError

NAME = "simulate"
#: The longest simulated run one bag holds [s]: a day at 25.6 kHz is about 0.4 TB.
MAX_DURATION_S = 86400.0
HELP = "run the rig offline and write the run as a bag"


def accuracy_grade(text: str) -> int:
    """``--accuracy-grade``'s type: an ISO 1328-1 flank tolerance class 1..11."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"{text!r}: must be an ISO 1328-1 flank tolerance class 1..11"
        ) from None
    if not 1 <= value <= 11:
        raise argparse.ArgumentTypeError(
            f"{value}: must be an ISO 1328-1 flank tolerance class 1..11"
        )
    return value


def add_error_arguments(p: argparse.ArgumentParser) -> None:
    """``--measured-like`` or ``--accuracy-grade Q`` (one of them; ``simulate`` and ``up``
    alike: :func:`planetary_ros.gears.presets.run_settings` turns them into settings)."""
    group = p.add_mutually_exclusive_group()
    group.add_argument(
        "--measured-like",
        action="store_true",
        help="switch on small gear errors, drive speed ripple and sensor noise (seeded)",
    )
    group.add_argument(
        "--accuracy-grade",
        type=accuracy_grade,
        metavar="Q",
        help="gears of ISO 1328-1:2013 flank tolerance class Q (1..11) and sensor noise (seeded)",
    )


def add_integrator_argument(p: argparse.ArgumentParser) -> None:
    from planetary_ros.gears.sensors import INTEGRATORS, SensorConfig

    default = SensorConfig.integrator
    p.add_argument(
        "--integrator",
        choices=INTEGRATORS,
        default=default,
        help=f"{default} (default: every step ends on each mesh-stiffness switch) or rk4 "
        "(fixed steps: about 20 %% faster, lines 0.3-0.8 %% off; docs/model.md, Integrators)",
    )


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("config", help=CONFIG_HELP)
    p.add_argument("--duration", type=finite_float, required=True, help="simulated seconds")
    p.add_argument("--out", required=True, help="bag directory to create (must not exist)")
    p.add_argument("--seed", type=int, default=0, help="seed of sensor noise and gear errors (0)")
    add_error_arguments(p)
    add_profile_argument(p)
    add_integrator_argument(p)


def add_profile_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--profile",
        metavar="FILE",
        help="set speed and load over the run: YAML (constant, ramp, steps, table) or CSV "
        "time_s,speed_rpm,load_nm (docs/config.md); default: the config's operating point",
    )


def run(args: argparse.Namespace) -> int:
    from dataclasses import replace

    from planetary_ros.gears.config import load_config
    from planetary_ros.gears.presets import run_settings
    from planetary_ros.gears.profile import load_profile
    from planetary_ros.gears.sensors import SensorConfig
    from planetary_ros.runs.simulate import simulate_to_bag

    if not 0 < args.duration <= MAX_DURATION_S:
        raise InputError(
            f"--duration {args.duration:g}: must be in (0, {MAX_DURATION_S:g}] s (a day; "
            "longer runs: several bags)"
        )
    cfg = load_config(args.config)
    settings = run_settings(
        cfg, measured=args.measured_like, grade=args.accuracy_grade or 0, seed=args.seed
    )
    sensors, imperfections = settings if settings else (SensorConfig(), None)
    sensors = replace(sensors, integrator=args.integrator)
    profile = load_profile(args.profile, cfg) if args.profile else None
    result = simulate_to_bag(
        cfg,
        args.duration,
        Path(args.out),
        sensors=sensors,
        imperfections=imperfections,
        profile=profile,
    )
    print(
        f"{cfg.name}: {result.duration_s:g} s simulated in {result.wall_s:.1f} s "
        f"({result.duration_s / result.wall_s:.1f}x real time), {result.blocks} blocks, "
        f"{result.contact_losses} mesh contact losses"
    )
    print(f"bag: {result.bag}")
    return 0
