"""``planetary-rig simulate CONFIG --duration S --out BAG``: the rig offline, as a bag."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from planetary_ros.cli.common import CONFIG_HELP, add_harmonics_argument, finite_float, new_bag_path

if TYPE_CHECKING:
    from planetary_ros.runs.request import RunRequest

NAME = "simulate"
HELP = "run the rig offline and write the run as a bag"


def accuracy_grade(text: str) -> int:
    """``--accuracy-grade``'s type: an ISO 1328-1 flank tolerance class, by the rule of
    :func:`planetary_ros.gears.accuracy.check_class` (here, not in the run request, where 0
    means no class: given, the option must name one).

    Raises:
        argparse.ArgumentTypeError: not an integer in 1..11.
    """
    from planetary_ros.gears.accuracy import check_class
    from planetary_ros.gears.errors import ModelError

    try:
        return check_class(int(text))
    except (ValueError, ModelError):
        raise argparse.ArgumentTypeError(
            f"{text!r}: must be an ISO 1328-1 flank tolerance class 1..11"
        ) from None


def add_error_arguments(p: argparse.ArgumentParser) -> None:
    """``--measured-like`` or ``--accuracy-grade Q`` (one of them; ``simulate`` and ``up``
    alike: the run request, :class:`planetary_ros.runs.request.RunRequest`, takes them)."""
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


def add_integrator_argument(
    p: argparse.ArgumentParser, default: str | None = None, help: str | None = None
) -> None:
    """``--integrator``, defaulting to the run request's (or ``default``, said by ``help``)."""
    from planetary_ros.gears.sensors import INTEGRATORS
    from planetary_ros.runs.request import RunRequest

    default = default or RunRequest.integrator
    p.add_argument(
        "--integrator",
        choices=INTEGRATORS,
        default=default,
        help=help
        or f"{default} (default: every step ends on each mesh-stiffness switch) or rk4 "
        "(fixed steps: about 20 %% faster, lines 0.3-0.8 %% off; docs/model.md, Integrators)",
    )


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("config", help=CONFIG_HELP)
    p.add_argument("--duration", type=finite_float, required=True, help="simulated seconds")
    p.add_argument("--out", required=True, help="bag directory to create (must not exist)")
    add_run_arguments(p)


def add_run_arguments(p: argparse.ArgumentParser) -> None:
    """The run request's options beside the config and the duration, ``simulate`` and
    ``up`` alike; their defaults are the request's own."""
    from planetary_ros.runs.request import RunRequest

    rate, seed = RunRequest.sample_rate_hz, RunRequest.seed
    p.add_argument(
        "--sample-rate", type=finite_float, default=rate, help=f"DAQ rate [Hz] ({rate:g})"
    )
    p.add_argument(
        "--seed", type=int, default=seed, help=f"seed of sensor noise and gear errors ({seed})"
    )
    add_error_arguments(p)
    add_profile_argument(p)
    add_integrator_argument(p)
    add_harmonics_argument(p)


def add_profile_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--profile",
        metavar="FILE",
        help="set speed and load over the run: YAML (constant, ramp, steps, table) or CSV "
        "time_s,speed_rpm,load_nm (docs/config.md); default: the config's operating point",
    )


#: The run request's fields as the options that set them (errors name the option).
OPTIONS = {
    "duration_s": "--duration",
    "profile": "--profile",
    "measured_like": "--measured-like",
    "accuracy_grade": "--accuracy-grade",
    "seed": "--seed",
    "sample_rate_hz": "--sample-rate",
    "integrator": "--integrator",
    "harmonics": "--harmonics",
}


def request_of(args: argparse.Namespace, duration_s: float | None) -> RunRequest:
    """The run request of the options ``simulate`` and ``up`` share, their own checks
    refusing what cannot run (the config and the profile are read here)."""
    from planetary_ros.gears.config import load_config
    from planetary_ros.gears.profile import load_profile
    from planetary_ros.runs.request import RunRequest

    cfg = load_config(args.config)
    return RunRequest(
        cfg,
        duration_s=duration_s,
        profile=load_profile(args.profile, cfg) if args.profile else None,
        measured_like=args.measured_like,
        accuracy_grade=args.accuracy_grade or 0,
        seed=args.seed,
        sample_rate_hz=args.sample_rate,
        integrator=args.integrator,
        harmonics=args.harmonics,
    )


def run(args: argparse.Namespace) -> int:
    from planetary_ros.runs.simulate import simulate_to_bag

    request = request_of(args, args.duration)
    out = new_bag_path(args.out)  # refused before the simulator is built
    result = simulate_to_bag(request, out)
    cfg = request.operating_config
    print(
        f"{cfg.name}: {result.duration_s:g} s simulated in {result.wall_s:.1f} s "
        f"({result.duration_s / result.wall_s:.1f}x real time), {result.blocks} blocks, "
        f"{result.contact_losses} mesh contact losses"
    )
    print(f"bag: {result.bag}")
    return 0
