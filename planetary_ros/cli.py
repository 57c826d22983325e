"""The ``planetary-rig`` command (also ``python -m planetary_ros``).

Each subcommand is a thin front over a library call. Bad input (an ``InputError``, or a
bad argument) is reported as one line naming the file, key or value, with exit status 2,
and no traceback.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import NoReturn

from planetary_ros.errors import InputError

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    """argparse that reports a usage error as one line (argparse prints usage + error)."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def _info(args: argparse.Namespace) -> int:
    from planetary_ros.bag import BagReader

    reader = BagReader(args.bag)
    meta = reader.metadata
    summary = {
        "path": str(reader.path),
        "damaged": reader.damaged,
        "message_count": reader.message_count,
        "config_name": reader.config[0] if reader.config else None,
        "starting_time_ns": meta.starting_time_ns if meta else None,
        "duration_s": meta.duration_ns / 1e9 if meta else None,
        "topics": [
            {
                "name": t.name,
                "type": t.msgtype,
                "message_count": t.message_count,
                "qos": [p.to_dict() for p in t.offered_qos_profiles],
                "type_hash": t.type_hash,
            }
            for t in reader.topics.values()
        ],
        "warnings": reader.warnings,
    }
    for w in reader.warnings:
        print(f"warning: {w}", file=sys.stderr)
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    print(f"bag:       {summary['path']}")
    if meta:
        print(f"duration:  {summary['duration_s']:.3f} s")
    print(f"messages:  {summary['message_count']}")
    print(f"config:    {summary['config_name'] or '-'}")
    for t in summary["topics"]:
        rel = t["qos"][0]["reliability"] if t["qos"] else "?"
        print(f"  {t['name']:<28} {t['type']:<40} {t['message_count']:>8}  {rel}")
    return 0


def _run(args: argparse.Namespace) -> int:
    from planetary_ros.nodes.loopback import LoopbackConfig, run_loopback

    cfg = LoopbackConfig(duration_s=args.duration, sample_rate_hz=args.rate, channels=args.channels)
    out_dir = Path(args.out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    bag = out_dir / time.strftime("loopback-%Y%m%d-%H%M%S")
    print(
        f"streaming {cfg.channels} channels at {cfg.sample_rate_hz:g} Hz in "
        f"{cfg.block_s * 1000:g} ms blocks over DDS (localhost) for {cfg.duration_s:g} s, "
        f"recording to {bag} ..."
    )
    result = run_loopback(cfg, bag)
    print(
        f"published {result.published} blocks, recorded {result.recorded}, "
        f"missing {len(result.missing)}, mismatched {len(result.mismatched)} "
        f"({result.bag_bytes / 1e6:.1f} MB in {result.wall_s:.1f} s)"
    )
    print(f"bag: {result.bag}")
    return 0 if result.ok else 1


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="planetary-rig", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("info", help="summarise a bag (topics, types, counts, QoS)")
    p.add_argument("bag", help="bag directory or .mcap file")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=_info)

    p = sub.add_parser(
        "run",
        help="the foundation's end-to-end job: blocks over DDS into a bag, verified",
    )
    p.add_argument("--duration", type=float, default=20.0, help="seconds to stream (20)")
    p.add_argument("--rate", type=float, default=25600.0, help="sample rate [Hz] (25600)")
    p.add_argument("--channels", type=int, default=8, help="channels (8)")
    p.add_argument("--out-dir", default="bags/runs", help="directory for the bag (bags/runs)")
    p.set_defaults(func=_run)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except InputError as exc:
        print(f"planetary-rig: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("planetary-rig: interrupted", file=sys.stderr)
        return 130
