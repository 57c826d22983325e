"""An openDAQ server for the tests: the SDK's reference device, its channels set to sines,
served over openDAQ's native streaming protocol on 127.0.0.1 (the OPC UA server is not
started: nothing is served beyond what the test reads).

    python -m tests.helpers.opendaq_server --port 7420 --rate 25600 \\
        --sine 1998:2.0 --sine 3996:0.5

Prints ``ready`` once served, then serves until SIGTERM or SIGINT.
"""

from __future__ import annotations

import argparse
import signal
import threading

import opendaq as daq


def main() -> int:
    p = argparse.ArgumentParser()
    p.add_argument("--port", type=int, required=True)
    p.add_argument("--rate", type=float, default=25600.0, help="GlobalSampleRate [Hz]")
    p.add_argument(
        "--sine", action="append", required=True, help="FREQ_HZ:AMPLITUDE, one a channel"
    )
    args = p.parse_args()
    builder = daq.InstanceBuilder()
    builder.global_log_level = daq.LogLevel.Error
    inst = builder.build()
    inst.set_root_device("daqref://device0")
    dev = inst.root_device
    # The channels first: one made after the rate is set runs its sine on the rate set,
    # not on the device's clock (1 Hz off at 666 Hz, measured).
    dev.set_property_value("NumberOfChannels", len(args.sine))
    dev.set_property_value("GlobalSampleRate", args.rate)
    for ch, spec in zip(dev.channels_recursive, args.sine, strict=True):
        freq, amp = (float(x) for x in spec.split(":"))
        ch.set_property_value("Frequency", freq)
        ch.set_property_value("Amplitude", amp)
        ch.set_property_value("DC", 0.0)
        ch.set_property_value("NoiseAmplitude", 0.0)
    kind = daq.IServerType.cast_from(inst.available_server_types["OpenDAQNativeStreaming"])
    cfg = kind.create_default_config()
    cfg.set_property_value("NativeStreamingPort", args.port)
    inst.add_server("OpenDAQNativeStreaming", cfg)
    done = threading.Event()
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, lambda *_: done.set())
    print("ready", flush=True)
    done.wait()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
