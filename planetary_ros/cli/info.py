"""``planetary-rig info BAG``: topics, types, counts, QoS and config of a bag."""

from __future__ import annotations

import argparse
import json

from planetary_ros.cli.common import warn

NAME = "info"
HELP = "summarise a bag (topics, types, counts, QoS)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("bag", help="bag directory or .mcap file")
    p.add_argument("--json", action="store_true", help="print JSON")


def run(args: argparse.Namespace) -> int:
    from planetary_ros.bag import BagReader

    reader = BagReader(args.bag)
    reader.verify()  # every chunk checked: a corrupt one is damage, summary or not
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
        "lost_messages": [loss.to_dict() for loss in reader.losses if loss.lost],
        "warnings": reader.warnings,
    }
    warn(reader.warnings)
    warn([f"the recording lost messages: {loss.describe()}" for loss in reader.losses if loss.lost])
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    print(f"bag:       {summary['path']}")
    if meta:
        print(f"duration:  {summary['duration_s']:.3f} s")
    print(f"messages:  {summary['message_count']}")
    if reader.damaged:
        why = (
            f"{len(reader.skipped_chunks)} corrupt chunk(s)"
            if reader.skipped_chunks
            else "a file ends before its summary"
        )
        print(f"damaged:   yes ({why}; see the warnings)")
    print(f"config:    {summary['config_name'] or '-'}")
    for t in summary["topics"]:
        rel = t["qos"][0]["reliability"] if t["qos"] else "?"
        print(f"  {t['name']:<28} {t['type']:<40} {t['message_count']:>8}  {rel}")
    for loss in reader.losses:
        if loss.lost:
            print(f"lost:      {loss.describe()}")
    return 0
