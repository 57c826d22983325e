"""``planetary-rig import FILE --config CONFIG --map MAP --out BAG``: measured data (CSV,
WAV, NPZ, foreign topics of a bag) into a bag with rig info."""

from __future__ import annotations

import argparse

from planetary_ros.cli.common import new_bag_path

NAME = "import"
HELP = "measured data (CSV, WAV, NPZ) into a bag with rig info"
#: The library's fields as the options that set them (errors name the option).
OPTIONS = {"config": "--config"}


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("file", help="a .csv, .wav or .npz file")
    p.add_argument("--config", required=True, help="the gear set the data were measured on")
    p.add_argument("--map", required=True, help="mapping file (config/maps/example_daq.yaml)")
    p.add_argument("--out", required=True, help="bag directory to create (must not exist)")


def run(args: argparse.Namespace) -> int:
    from planetary_ros.gears.config import load_config
    from planetary_ros.runs.daq_import import import_file
    from planetary_ros.runs.import_map import load_map

    cfg = load_config(args.config)
    result = import_file(args.file, cfg, load_map(args.map), new_bag_path(args.out))
    print(
        f"imported {result.samples} samples of {len(result.channels)} channels at "
        f"{result.sample_rate_hz:g} Hz ({', '.join(result.channels)})"
        + (f" and the {', '.join(result.encoders)} encoder(s)" if result.encoders else "")
        + f" into {result.blocks} blocks: {result.out}"
    )
    return 0
