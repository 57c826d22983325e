"""The ``planetary-rig`` command (also ``python -m planetary_ros``).

Each subcommand is a thin front over a library call. Bad input (an ``InputError``, or a
bad argument) is reported as one line naming the file, key or value, with exit status 2,
and no traceback.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import NoReturn

from planetary_ros.errors import InputError
from planetary_ros.process_setup import keep_window_arrays_in_heap, one_blas_thread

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


def _new_bag_path(path: str) -> Path:
    bag = Path(path)
    if bag.exists():
        raise InputError(f"{bag}: already exists; refusing to overwrite a bag")
    if not bag.parent.is_dir():
        bag.parent.mkdir(parents=True, exist_ok=True)
    return bag


def _up(args: argparse.Namespace) -> int:
    from planetary_ros.gears.config import load_config
    from planetary_ros.nodes.up import print_summary, run_up

    cfg = load_config(args.config)
    if args.duration < 0:
        raise InputError(f"--duration {args.duration}: must be >= 0 s (0: until Ctrl-C)")
    bag = _new_bag_path(args.record) if args.record else None
    print(
        f"rig {cfg.name!r} live on ROS 2 (localhost, domain "
        f"{os.environ.get('ROS_DOMAIN_ID', '0')})"
        + (f" for {args.duration:g} s" if args.duration else " until Ctrl-C")
        + (f", recording to {bag}" if bag else ""),
        flush=True,
    )
    result = run_up(
        args.config,
        args.duration,
        bag,
        sample_rate_hz=args.sample_rate,
        measured_like=args.measured_like,
        seed=args.seed,
    )
    if result.failed_node:
        print(f"planetary-rig: error: node {result.failed_node} failed:", file=sys.stderr)
        print(result.failure, file=sys.stderr)
    print_summary(result)
    return result.exit_code


def _node_main(name: str, params: dict) -> int:
    """Run one node in this process (play, record), parameters from the command line."""
    import importlib

    from planetary_ros.nodes.supervisor import NodeSpec

    module = importlib.import_module(f"planetary_ros.nodes.{name}")
    argv = NodeSpec(name, params).command()[3:]  # from --ros-args on
    return int(module.main(["planetary-rig", *argv]))


def _play(args: argparse.Namespace) -> int:
    from planetary_ros.bag import BagReader

    BagReader(args.bag)  # a bad path fails here, as one line
    params = {
        "bag": args.bag,
        "rate": float(args.rate),
        "loop": args.loop,
        "publish_clock": args.clock,
        "start_offset_s": float(args.start_offset),
        "wait_for_subscribers": args.wait_for_subscribers,
    }
    if args.topics:
        params["topics"] = args.topics
    if args.remap:
        params["remap"] = args.remap
    return _node_main("bag_player", params)


def _record(args: argparse.Namespace) -> int:
    bag = _new_bag_path(args.out)
    params: dict = {"out": str(bag)}
    if args.topics:
        params["topics"] = args.topics
    if args.config:
        from planetary_ros.gears.config import load_config

        load_config(args.config)
        params["config"] = args.config
    if args.split_size_mb:
        params["split_size_mb"] = float(args.split_size_mb)
    if args.split_duration:
        params["split_duration_s"] = float(args.split_duration)
    return _node_main("bag_recorder", params)


def _recover(args: argparse.Namespace) -> int:
    from planetary_ros.bag.recover import recover_bag

    result = recover_bag(args.bag, args.out)
    for w in result.warnings:
        print(f"warning: {w}", file=sys.stderr)
    for topic, n in result.topics.items():
        print(f"  {topic:<28} {n:>8}")
    print(f"recovered {result.messages} messages into {result.out}")
    return 0


def _compare(args: argparse.Namespace) -> int:
    from planetary_ros.bag.compare_bags import compare_bags

    cmp = compare_bags(args.a, args.b, args.window)
    out = cmp.to_json()
    if args.plots:
        from planetary_ros.bag.plots import overlay_figure, write_figures

        fig = overlay_figure(cmp.a, cmp.b, f"A: {cmp.a.config_name}", f"B: {cmp.b.config_name}")
        for path in write_figures([fig], args.plots):
            print(f"plot: {path}", file=sys.stderr)
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    for side in ("a", "b"):
        r = out[side]
        print(
            f"{side.upper()}: {r['bag']} ({r['config']}, {r['measured_input_speed_rpm']:.1f} rpm): "
            f"{r['disagreements']} disagreements with its law, {r['indeterminate']} indeterminate"
        )
    print(f"{'family':>6} {'l':>2} {'member':<6} {'A':>6} {'B':>6}  {'dT dB':>7} {'dR dB':>7}  law")

    def db(x: float | None) -> str:
        return f"{x:>7.1f}" if x is not None else "      -"

    for e in out["entries"]:
        law = "same" if e["predicted_equal"] else "differs"
        print(
            f"{e['stage']:>6} {e['harmonic']:>2} {e['member']:<6} "
            f"{e['a_translational']} {e['a_rotational']} {e['b_translational']} {e['b_rotational']}"
            f"  {db(e['translational_db_difference'])} {db(e['rotational_db_difference'])}  {law}"
        )
    s = out["summary"]
    print(
        f"{s['classes_differ']} of {s['entries']} entries differ in class, the laws differ in "
        f"{s['predicted_differ']}; differences as predicted: {s['differences_as_predicted']}"
    )
    return 0


def _import(args: argparse.Namespace) -> int:
    from planetary_ros.bag.daq_import import import_file, load_map
    from planetary_ros.gears.config import load_config

    cfg = load_config(args.config)
    result = import_file(args.file, cfg, load_map(args.map), _new_bag_path(args.out))
    print(
        f"imported {result.samples} samples of {len(result.channels)} channels at "
        f"{result.sample_rate_hz:g} Hz ({', '.join(result.channels)})"
        + (f" and the {', '.join(result.encoders)} encoder(s)" if result.encoders else "")
        + f" into {result.blocks} blocks: {result.out}"
    )
    return 0


def tuning_summary(config: str, harmonics: int) -> dict:
    """Kinematics, mesh phases and the predicted law of a config, as ``tuning --json``."""
    from planetary_ros.gears.config import load_config
    from planetary_ros.gears.kinematics import kinematics
    from planetary_ros.gears.phasing import law, stage_phasing

    if harmonics < 1:
        raise InputError(f"--harmonics {harmonics}: must be >= 1")
    cfg = load_config(config)
    kin = kinematics(cfg)
    stages = []
    for i, (stage, k) in enumerate(zip(cfg.stages, kin.stages, strict=True), start=1):
        ph = stage_phasing(stage)
        stages.append(
            {
                "stage": i,
                "sun_teeth": stage.zs,
                "ring_teeth": stage.zr,
                "planet_teeth": stage.zp,
                "planets": stage.planets,
                "mesh_frequency_hz": k.mesh_hz,
                "carrier_frequency_hz": k.carrier_hz,
                "sun_speed_rpm": k.sun_hz * 60,
                "carrier_speed_rpm": k.carrier_hz * 60,
                "ring_speed_rpm": k.ring_hz * 60,
                "planet_speed_rpm": k.planet_hz * 60,
                "sun_torque_nm": k.sun_torque_nm,
                "ring_torque_nm": k.ring_torque_nm,
                "carrier_torque_nm": k.carrier_torque_nm,
                "planet_angles_deg": [
                    round(a * 180 / 3.141592653589793, 9) for a in ph.planet_angles_rad
                ],
                "sun_planet_phases": list(ph.sun_planet),
                "ring_planet_phases": list(ph.ring_planet),
                "sun_ring_phase": ph.sun_ring,
            }
        )
    return {
        "config": cfg.name,
        "source": cfg.source,
        "input_speed_rpm": kin.input_hz * 60,
        "output_speed_rpm": kin.output_hz * 60,
        "ratio": kin.ratio,
        "input_torque_nm": kin.input_torque_nm,
        "load_torque_nm": kin.output_torque_nm,
        "stages": stages,
        "law": [e.to_dict() for e in law(cfg, harmonics)],
    }


def _tuning(args: argparse.Namespace) -> int:
    summary = tuning_summary(args.config, args.harmonics)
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


def _modes(args: argparse.Namespace) -> int:
    from planetary_ros.gears.config import load_config
    from planetary_ros.gears.modes import natural_modes

    cfg = load_config(args.config)
    modes = natural_modes(cfg)
    if args.json:
        print(json.dumps({"config": cfg.name, "modes": [m.to_dict() for m in modes]}, indent=2))
        return 0
    print(f"{cfg.name}: {len(modes)} modes at mean mesh stiffness, zero speed")
    print("  frequency_hz  type           stage  multiplicity")
    for m in modes:
        stage = str(m.stage) if m.stage else "drive"
        print(f"  {m.frequency_hz:12.1f}  {m.type:<13}  {stage:<5}  {m.multiplicity}")
    return 0


def _simulate(args: argparse.Namespace) -> int:
    from planetary_ros.bag.sim_bag import measured_like, simulate_to_bag
    from planetary_ros.gears.config import load_config

    if not args.duration > 0:
        raise InputError(f"--duration {args.duration}: must be > 0 s")
    cfg = load_config(args.config)
    sensors, imperfections = None, None
    if args.measured_like:
        sensors, imperfections = measured_like(args.seed)
    result = simulate_to_bag(
        cfg, args.duration, Path(args.out), sensors=sensors, imperfections=imperfections
    )
    print(
        f"{cfg.name}: {result.duration_s:g} s simulated in {result.wall_s:.1f} s "
        f"({result.duration_s / result.wall_s:.1f}x real time), {result.blocks} blocks, "
        f"{result.contact_losses} mesh contact losses"
    )
    print(f"bag: {result.bag}")
    return 0


def _analyse_all(args: argparse.Namespace) -> int:
    from planetary_ros.bag.analyse_run import analyse_whole_bag

    run = analyse_whole_bag(args.bag, window_s=args.window, config=args.config)
    for w in run.warnings:
        print(f"warning: {w}", file=sys.stderr)
    if args.json:
        print(json.dumps(run.to_json(), indent=2))
        return 0
    print(
        f"{run.config_name}: {run.windows} windows of {run.window_s:g} s, "
        f"{run.windows_all_agree} agree with the law throughout, {run.gaps} gaps"
    )
    for t in run.tallies.values():
        tr = " ".join(f"{k}:{v}" for k, v in sorted(t.translational.items()))
        ro = " ".join(f"{k}:{v}" for k, v in sorted(t.rotational.items()))
        print(
            f"  stage {t.stage} l={t.harmonic} {t.member}: predicted {t.predicted_translational} "
            f"{t.predicted_rotational}; measured {tr} | {ro}; agree in {t.agree}"
        )
    return 0


def _analyse(args: argparse.Namespace) -> int:
    from planetary_ros.bag.analyse_bag import analyse_bag

    if args.all:
        return _analyse_all(args)
    analysis = analyse_bag(args.bag, window_s=args.window, config=args.config)
    for w in analysis.warnings:
        print(f"warning: {w}", file=sys.stderr)
    if args.plots or args.report:
        from planetary_ros.bag.html_report import write_report
        from planetary_ros.bag.plots import figures, write_figures

        figs = figures(analysis)
        try:
            if args.plots:
                for path in write_figures(figs, args.plots):
                    print(f"plot: {path}", file=sys.stderr)
            if args.report:
                report = write_report(analysis, figs, args.bag, args.report)
                print(f"report: {report}", file=sys.stderr)
        except OSError as exc:
            raise InputError(f"{exc.filename}: cannot write ({exc.strerror})") from exc
    if args.json:
        print(json.dumps(analysis.to_json(), indent=2))
        return 0
    r = analysis.result
    print(
        f"{analysis.config_name}: {analysis.window_s:g} s window at "
        f"{analysis.sample_rate_hz:g} Hz, input {r.measured_input_hz * 60:.1f} rpm "
        + ("(encoder)" if analysis.encoders else "(nominal: no encoder)")
    )
    print("stage  l  member  measured  predicted  agree  T amp [m/s^2]  T SNR  R SNR  channels")
    for e in r.entries:
        agree = "yes" if e.agree else "NO"
        print(
            f"{e.stage:>5} {e.harmonic:>2}  {e.member:<6}  {e.translational} {e.rotational}     "
            f"{e.predicted_translational} {e.predicted_rotational}      {agree:<5}"
            f"  {e.translational_line.amplitude:13.3e}  {e.translational_line.snr_db:5.1f}"
            f"  {e.rotational_line.snr_db:5.1f}  {e.translational_channel}, {e.rotational_channel}"
        )
    print(
        f"all agree: {r.all_agree} ({r.disagreements} disagreements, "
        f"{r.indeterminate} indeterminate classes)"
    )
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="planetary-rig", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("tuning", help="kinematics, mesh phases and the predicted tuning law")
    p.add_argument("config", help="bundled config (model1, model2, model3, rig) or a YAML path")
    p.add_argument("--harmonics", type=int, default=5, help="harmonics 1..L (5)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=_tuning)

    p = sub.add_parser("modes", help="natural frequencies and mode types at mean stiffness")
    p.add_argument("config", help="bundled config (model1, model2, model3, rig) or a YAML path")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=_modes)

    p = sub.add_parser("simulate", help="run the rig offline and write the run as a bag")
    p.add_argument("config", help="bundled config (model1, model2, model3, rig) or a YAML path")
    p.add_argument("--duration", type=float, required=True, help="simulated seconds")
    p.add_argument("--out", required=True, help="bag directory to create (must not exist)")
    p.add_argument("--seed", type=int, default=0, help="seed of sensor noise and gear errors (0)")
    p.add_argument(
        "--measured-like",
        action="store_true",
        help="switch on small gear errors, drive speed ripple and sensor noise (seeded)",
    )
    p.set_defaults(func=_simulate)

    p = sub.add_parser("analyse", help="which mesh harmonics excite which motion, against the law")
    p.add_argument("bag", help="bag directory or .mcap file (e.g. from simulate)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--window", type=float, default=2.0, help="analysis window [s] (2)")
    p.add_argument(
        "--all", action="store_true", help="every window of the run (a tally), in constant memory"
    )
    p.add_argument("--plots", metavar="DIR", help="write spectra and time views (PNG) here")
    p.add_argument("--report", metavar="FILE", help="write a self-contained HTML report")
    p.add_argument("--config", help="gear set, where the bag has no rig info (or to override)")
    p.set_defaults(func=_analyse)

    p = sub.add_parser("info", help="summarise a bag (topics, types, counts, QoS)")
    p.add_argument("bag", help="bag directory or .mcap file")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=_info)

    p = sub.add_parser(
        "up", help="the live ROS 2 graph: rig simulator, spectrum analyser, recorder, live view"
    )
    p.add_argument("config", nargs="?", default="rig", help="gear set (default: rig)")
    p.add_argument("--duration", type=float, default=20.0, help="seconds (20; 0: until Ctrl-C)")
    p.add_argument("--record", metavar="BAG", help="record the run to this bag directory")
    p.add_argument("--sample-rate", type=float, default=25600.0, help="DAQ rate [Hz] (25600)")
    p.add_argument("--measured-like", action="store_true", help="gear errors, ripple, noise")
    p.add_argument("--seed", type=int, default=0, help="seed of noise and errors (0)")
    p.set_defaults(func=_up)

    p = sub.add_parser("play", help="publish a bag's messages with their recorded timing")
    p.add_argument("bag", help="bag directory or .mcap file")
    p.add_argument("--rate", type=float, default=1.0, help="speed factor (1)")
    p.add_argument("--loop", action="store_true", help="start over at the end")
    p.add_argument("--clock", action="store_true", help="publish /clock from the bag's times")
    p.add_argument("--start-offset", type=float, default=0.0, help="skip the first seconds")
    p.add_argument("--topics", nargs="+", help="only these topics")
    p.add_argument("--remap", nargs="+", metavar="FROM:=TO", help="rename topics")
    p.add_argument(
        "--wait-for-subscribers",
        type=int,
        default=0,
        metavar="N",
        help="hold playback until every topic has N subscribers (at most 30 s)",
    )
    p.set_defaults(func=_play)

    p = sub.add_parser("import", help="measured data (CSV, WAV, NPZ) into a bag with rig info")
    p.add_argument("file", help="a .csv, .wav or .npz file")
    p.add_argument("--config", required=True, help="the gear set the data were measured on")
    p.add_argument("--map", required=True, help="mapping file (config/maps/example_daq.yaml)")
    p.add_argument("--out", required=True, help="bag directory to create (must not exist)")
    p.set_defaults(func=_import)

    p = sub.add_parser("compare", help="two runs side by side: classes and levels per harmonic")
    p.add_argument("a", help="bag A")
    p.add_argument("b", help="bag B")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--window", type=float, default=2.0, help="analysis window [s] (2)")
    p.add_argument("--plots", metavar="DIR", help="write the spectral overlay (PNG) here")
    p.set_defaults(func=_compare)

    p = sub.add_parser("recover", help="rewrite what is readable of a damaged bag as a whole bag")
    p.add_argument("bag", help="damaged or unfinished bag directory or .mcap file")
    p.add_argument("--out", required=True, help="bag directory to create (must not exist)")
    p.set_defaults(func=_recover)

    p = sub.add_parser("record", help="record topics to a bag until Ctrl-C")
    p.add_argument("--out", required=True, help="bag directory to create (must not exist)")
    p.add_argument("topics", nargs="*", help="topics (default: the rig's and /diagnostics)")
    p.add_argument("--config", help="gear set to store in the bag")
    p.add_argument("--split-size-mb", type=float, default=0.0, help="new file at this size")
    p.add_argument("--split-duration", type=float, default=0.0, help="new file after S s")
    p.set_defaults(func=_record)
    return parser


def main(argv: list[str] | None = None) -> int:
    one_blas_thread()  # before numpy: the commands' matrices are small (process_setup)
    keep_window_arrays_in_heap()  # window-sized arrays: no page faults every window
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args))
    except InputError as exc:
        print(f"planetary-rig: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("planetary-rig: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `planetary-rig ... | head`: the reader has what it wanted
        sys.stdout = None  # no flush of the dead pipe at exit
        return 0
