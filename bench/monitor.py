"""Benchmark: ``monitor``'s sources on a heavy rig, in real time.

``ros``: a driver process (this script with ``--driver``) publishes 26 channels at 51.2 kHz
as ``std_msgs/Float32MultiArray`` blocks of 50 ms (26 x 2560 float32, 266 kB a message; the
rig's two judged accelerometers carry its first mesh line, the rest noise), paced to the
wall clock, over DDS on localhost; the source node is ``ros_source`` (the map's one block
topic). ``opendaq``: an openDAQ server process (this script with ``--server``: the SDK's
reference device, 8 channels set to 25600 Hz, which its 1 us clock makes 1e6/39 Hz, served
over native streaming on 127.0.0.1) and ``opendaq_source``. The rest of the graph is
``monitor``'s: the spectrum analyser (no encoders: each window at the config's speed) and
the bag recorder, each its own process.

    .venv/bin/python bench/monitor.py            # both; --source ros or --source opendaq
                                                 # MONITOR_BENCH_S=20 for shorter runs

Figures: ``lost_blocks`` (sequence numbers missing from the recorded bag) and the source's
own count of lost samples, the report latency (a report's arrival here minus its window's
end, both wall clock: a header-less block is timed by its sending), and CPU per node (from
/proc, per PID): seconds in all, start-up included, and percent of one core while
streaming (from the first report on). The last line is a JSON object.
"""

from __future__ import annotations

import array
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from planetary_ros.process_setup import one_blas_thread

os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
os.environ.setdefault("ROS_DOMAIN_ID", str(101 + os.getpid() % 100))
one_blas_thread()

import numpy as np
import rclpy
import yaml
from diagnostic_msgs.msg import DiagnosticArray
from graph_load import watch  # bench/, beside this script
from planetary_rig_msgs.msg import TuningReport
from rclpy.signals import SignalHandlerOptions

from planetary_ros.bag import BagReader
from planetary_ros.gears.config import load_config
from planetary_ros.gears.kinematics import kinematics
from planetary_ros.msgs.topics import DIAGNOSTICS, SIGNALS, TUNING_REPORT
from planetary_ros.nodes.qos import RELIABLE
from planetary_ros.nodes.supervisor import Graph, NodeSpec

RATE_HZ = 51200.0
CHANNELS = 26
BLOCK_S = 0.05
TOPIC = "/daq/block"
#: The openDAQ reference device: 8 channels set to 25600 Hz (1e6/39 Hz on its clock).
DAQ_CHANNELS = 8
DAQ_SET_HZ = 25600.0
DAQ_PORT = 7431


def server() -> None:
    """The DAQ: the reference device served until stopped; the judged accelerometers at the
    rig's first mesh line, the others at lines of their own, all with noise."""
    import signal
    import threading

    import opendaq as daq

    builder = daq.InstanceBuilder()
    builder.global_log_level = daq.LogLevel.Error
    inst = builder.build()
    inst.set_root_device("daqref://device0")
    dev = inst.root_device
    dev.set_property_value("NumberOfChannels", DAQ_CHANNELS)  # before the rate: see tests
    dev.set_property_value("GlobalSampleRate", DAQ_SET_HZ)
    f_m1 = kinematics(load_config("rig")).stages[0].mesh_hz
    for i, ch in enumerate(dev.channels_recursive):
        ch.set_property_value("Frequency", f_m1 if i < 2 else 100.0 * (i + 1))
        ch.set_property_value("Amplitude", 1.0)
        ch.set_property_value("NoiseAmplitude", 0.01)
    kind = daq.IServerType.cast_from(inst.available_server_types["OpenDAQNativeStreaming"])
    cfg = kind.create_default_config()
    cfg.set_property_value("NativeStreamingPort", DAQ_PORT)
    inst.add_server("OpenDAQNativeStreaming", cfg)
    done = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: done.set())
    print("ready", flush=True)
    done.wait()


def driver(seconds: float) -> None:
    """The vendor's driver: real-time blocks until ``seconds`` of data are out."""
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    from std_msgs.msg import Float32MultiArray, MultiArrayDimension

    rclpy.init()
    node = rclpy.create_node("bench_daq_driver")
    qos = QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=400, reliability=ReliabilityPolicy.RELIABLE
    )
    pub = node.create_publisher(Float32MultiArray, TOPIC, qos)
    while pub.get_subscription_count() < 1:
        rclpy.spin_once(node, timeout_sec=0.05)
    time.sleep(0.5)
    n = round(BLOCK_S * RATE_HZ)
    f_m1 = kinematics(load_config("rig")).stages[0].mesh_hz
    rng = np.random.default_rng(0)
    t0 = time.time_ns()
    for k in range(round(seconds / BLOCK_S)):
        due = t0 + round((k + 1) * BLOCK_S * 1e9)
        while time.time_ns() < due:
            time.sleep(0.0005)
        t = (k * n + np.arange(n)) / RATE_HZ
        data = 0.01 * rng.standard_normal((CHANNELS, n)).astype(np.float32)
        data[:2] += np.float32(1.0) * np.sin(2 * np.pi * f_m1 * t).astype(np.float32)
        msg = Float32MultiArray()
        msg.layout.dim = [
            MultiArrayDimension(label="channels", size=CHANNELS, stride=CHANNELS * n),
            MultiArrayDimension(label="samples", size=n, stride=n),
        ]
        msg.data = array.array("f", data.tobytes())
        pub.publish(msg)
    pub.wait_for_all_acked(rclpy.duration.Duration(seconds=10))
    node.destroy_node()
    rclpy.shutdown()


def _names(n: int) -> list[str]:
    return ["sun1_acc_x", "sun2_acc_x"] + [f"ch{i}" for i in range(2, n)]


def write_map(path: Path, source: str) -> None:
    if source == "ros":
        rows = [
            {"row": i, "name": name, "unit": "m/s^2", "quantity": "acceleration"}
            for i, name in enumerate(_names(CHANNELS))
        ]
        m = {"topics": [{"topic": TOPIC, "sample_rate_hz": RATE_HZ, "rows": rows}]}
    else:
        chans = [
            {"channel": f"RefCh{i}", "name": name, "unit": "m/s^2", "quantity": "acceleration"}
            for i, name in enumerate(_names(DAQ_CHANNELS))
        ]
        m = {"device": {"channels": chans}}
    path.write_text(yaml.safe_dump(m))


def _start_feed(source: str) -> subprocess.Popen:
    """The rig's side: the ROS driver, or the openDAQ server once it serves."""
    if source == "ros":
        return subprocess.Popen([sys.executable, __file__, "--driver"])
    proc = subprocess.Popen([sys.executable, __file__, "--server"], stdout=subprocess.PIPE)
    if proc.stdout.readline().strip() != b"ready":
        raise SystemExit("bench/monitor.py: the openDAQ server did not start")
    return proc


def main() -> None:
    seconds = float(os.environ.get("MONITOR_BENCH_S", "60"))
    if "--driver" in sys.argv:
        driver(seconds)
        return
    if "--server" in sys.argv:
        server()
        return
    kinds = ["ros", "opendaq"]
    if "--source" in sys.argv:
        kinds = [sys.argv[sys.argv.index("--source") + 1]]
    for kind in kinds:
        bench(kind, seconds)


def bench(source: str, seconds: float) -> None:
    work = Path(tempfile.mkdtemp(prefix="monitor-bench-"))
    out = work / "bag"
    write_map(work / "map.yaml", source)
    node_name = "ros_source" if source == "ros" else "opendaq_source"
    context = rclpy.Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node("monitor_bench", context=context)
    latencies: list[float] = []
    source_diag: dict[str, str] = {}

    def on_report(msg: TuningReport) -> None:
        end = msg.window_end.sec * 1_000_000_000 + msg.window_end.nanosec
        latencies.append((time.time_ns() - end) / 1e6)

    def on_diag(msg: DiagnosticArray) -> None:
        for s in msg.status:
            if s.name.endswith(node_name):
                source_diag.update({kv.key: kv.value for kv in s.values})

    node.create_subscription(TuningReport, TUNING_REPORT.name, on_report, RELIABLE)
    node.create_subscription(DiagnosticArray, DIAGNOSTICS.name, on_diag, RELIABLE)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    cpu: dict[str, float] = {}
    drv = _start_feed(source)
    params = {"connection": f"daq.nd://127.0.0.1:{DAQ_PORT}"} if source == "opendaq" else {}
    try:
        with Graph(work / "logs") as graph:
            graph.start(NodeSpec("spectrum_analyser", {"encoders": False}))
            graph.start(NodeSpec("bag_recorder", {"out": str(out)}))
            src = graph.start(
                NodeSpec(
                    node_name,
                    params
                    | {
                        "config": "rig",
                        "map": str(work / "map.yaml"),
                        "duration_s": seconds,
                        "wait_for_subscribers": 2,
                    },
                )
            )
            feed = {"driver" if source == "ros" else "server": drv}
            steady_pct = watch(executor, graph, src, lambda: bool(latencies), cpu, feed)
            end = time.monotonic() + 2.0
            while time.monotonic() < end:
                executor.spin_once(timeout_sec=0.1)
    finally:
        if drv.poll() is None:
            drv.terminate()
        drv.wait(10)
    executor.shutdown()
    node.destroy_node()
    rclpy.try_shutdown(context=context)
    reader = BagReader(out)
    seqs = sorted(reader.decode(m).sequence for m in reader.messages([SIGNALS.name]))
    rate = RATE_HZ if source == "ros" else float(source_diag.get("sample_rate_hz", "nan"))
    # The source's blocks: 0.1 s, whole samples.
    blocks = math.ceil(seconds / (round(0.1 * rate) / rate) - 1e-9)
    lat = np.array(latencies)
    result = {
        "source": source,
        "sample_rate_hz": rate,
        "channels": CHANNELS if source == "ros" else DAQ_CHANNELS,
        "driver_block_s": BLOCK_S if source == "ros" else None,
        "seconds": seconds,
        "blocks_expected": blocks,
        "blocks_recorded": len(set(seqs)),
        "lost_blocks": blocks - len(set(seqs)),
        "source_lost_samples": int(source_diag.get("lost_samples", "-1")),
        "reports": int(lat.size),
        "report_latency_p50_ms": round(float(np.percentile(lat, 50)), 1) if lat.size else None,
        "report_latency_p95_ms": round(float(np.percentile(lat, 95)), 1) if lat.size else None,
        "cpu_s": {k: round(v, 2) for k, v in cpu.items()},
        "cpu_percent_streaming": steady_pct,
    }
    print(
        f"{source}: {seconds:g} s of {result['channels']} channels at {rate:.6g} Hz: lost "
        f"{result['lost_blocks']} "
        f"blocks, source {result['source_lost_samples']} samples, report latency p95 "
        f"{result['report_latency_p95_ms']} ms"
    )
    print(json.dumps(result))


if __name__ == "__main__":
    main()
