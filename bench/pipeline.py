"""Benchmark: the live pipeline (rig simulator, spectrum analyser, bag recorder) over DDS on
localhost, in real time.

Default: 25.6 kHz, the rig's 8 DAQ channels (6 housing accelerometers, 2 torques; the
model's reference channels off) and both encoders, for 60 s. ``--stress``: 51.2 kHz with
every channel (26: the reference channels on). Each node is its own process, as
``planetary-rig up`` runs them.

    .venv/bin/python bench/pipeline.py              # PIPE_BENCH_S=20 for a shorter run
    .venv/bin/python bench/pipeline.py --stress

Figures: ``lost_blocks`` (sequence numbers missing from the recorded bag), the report
latency (a report's arrival here minus its window's end, both wall clock: the simulator
stamps sample 0 with the wall time it streams it), the analyser's own time per report
(``analysis_ms_p50``: the median of its diagnostics' ``analysis_ms``), and CPU per node
(from /proc, per PID): seconds in all, start-up included, and percent of one core while
streaming (from the first report on). The last line is a JSON object.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

from planetary_ros.process_setup import one_blas_thread

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("ROS_DOMAIN_ID", str(101 + os.getpid() % 100))
# One core, as the figure claims: BLAS would otherwise add (and spin) a second thread.
one_blas_thread()

import numpy as np
import rclpy
from graph_load import sample, watch  # bench/, beside this script
from planetary_rig_msgs.msg import TuningReport
from rclpy.signals import SignalHandlerOptions

from planetary_ros.bag import BagReader
from planetary_ros.gears.sensors import SensorConfig
from planetary_ros.msgs.topics import DIAGNOSTICS, SIGNALS, TUNING_REPORT
from planetary_ros.nodes.qos import RELIABLE
from planetary_ros.nodes.supervisor import Graph, NodeSpec


def main() -> None:
    tmp = Path(tempfile.mkdtemp(prefix="pipeline-"))
    try:
        run(tmp / "bag")
    finally:
        shutil.rmtree(tmp)  # a stress run's bag is 200 MB


def run(out: Path) -> None:
    stress = "--stress" in sys.argv
    seconds = float(os.environ.get("PIPE_BENCH_S", "60"))
    rate = 51200.0 if stress else SensorConfig.sample_rate_hz
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("pipeline_bench", context=context)
    latencies: list[float] = []

    def on_report(msg: TuningReport) -> None:
        end = msg.window_end.sec * 1_000_000_000 + msg.window_end.nanosec
        latencies.append((time.time_ns() - end) / 1e6)

    node.create_subscription(TuningReport, TUNING_REPORT.name, on_report, RELIABLE)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    cpu: dict[str, float] = {}
    with Graph(out.parent / "logs") as graph:
        graph.start(NodeSpec("spectrum_analyser"))
        graph.start(NodeSpec("bag_recorder", {"out": str(out)}))
        sim = graph.start(
            NodeSpec(
                "rig_simulator",
                {
                    "duration_s": seconds,
                    "sample_rate_hz": rate,
                    "reference_channels": stress,
                    "wait_for_subscribers": 2,
                },
            )
        )
        # Streaming from the first report: start-up (imports, compile) is over.
        steady_pct = watch(executor, graph, sim, lambda: bool(latencies), cpu)
        end = time.monotonic() + 2.0
        while time.monotonic() < end:
            executor.spin_once(timeout_sec=0.1)
        sample(graph, cpu)
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=context)
    reader = BagReader(out)
    seqs = sorted(reader.decode(m).sequence for m in reader.messages([SIGNALS.name]))
    first = reader.decode(next(iter(reader.messages([SIGNALS.name]))))
    channels = len(first.channel_names)
    blocks = round(seconds * rate / first.samples_per_channel)
    lat = np.array(latencies)
    # The analyser's own time per report (its diagnostics' analysis_ms, in the bag): the
    # work in a report's latency, the rest being the wait for a core and the transport.
    work = [
        float(kv.value)
        for m in reader.messages([DIAGNOSTICS.name])
        for st in reader.decode(m).status
        if st.name.endswith("spectrum_analyser")
        for kv in st.values
        if kv.key == "analysis_ms" and kv.value != "nan"
    ]
    result = {
        "setting": "stress" if stress else "default",
        "sample_rate_hz": rate,
        "channels": channels,
        "encoders": 2,
        "seconds": seconds,
        "blocks_expected": blocks,
        "lost_blocks": blocks - len(set(seqs)),
        "reports": int(lat.size),
        "report_latency_p50_ms": round(float(np.percentile(lat, 50)), 1) if lat.size else None,
        "report_latency_p95_ms": round(float(np.percentile(lat, 95)), 1) if lat.size else None,
        "analysis_ms_p50": round(float(np.median(work)), 1) if work else None,
        "cpu_s": {k: round(v, 2) for k, v in cpu.items()},
        "cpu_percent_streaming": steady_pct,
        "bag_mb": round(sum(p.stat().st_size for p in out.iterdir()) / 1e6, 1),
    }
    print(
        f"{seconds:g} s at {rate:g} Hz, {channels} channels: lost {result['lost_blocks']} "
        f"blocks, report latency p95 {result['report_latency_p95_ms']} ms"
    )
    print(json.dumps(result))


if __name__ == "__main__":
    main()
