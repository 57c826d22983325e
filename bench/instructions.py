"""Benchmark: the instructions one analysis window costs, counted, not timed.

This machine's speed wanders by up to 2x between hours, so a wall-time figure of the
analyser cannot show a change of a few percent; an instruction count can. The windows:
the simulated rig's 8 DAQ channels at 25.6 kHz and both encoders, 2 s windows back to
back (a bag made once, build/bench/bag12s), read as ``analyse --all`` reads them: the
blocks are decoded first, then fed to the streaming analyser, which judges each window
(order-tracked tone fit, spectra, floors, classes, the comparison with the law and the
verdict). The first window is fed outside the count (it fills the caches every later
window finds: the fit's Gram matrix and tables, the floors' bins, the verdict's pair
sets); every later block (WINDOWS windows, 5) is fed inside ``functools.reduce``, and
valgrind's callgrind counts the instructions run inside that C function only
(``--toggle-collect``), divided by the windows judged there.

    .venv/bin/python bench/instructions.py              # this tree's code
    .venv/bin/python bench/instructions.py --code DIR   # another checkout's (before/after)

Needs valgrind (skipped, saying so, without it). The last line is a JSON object with
"instructions_per_window".
"""

from __future__ import annotations

import functools
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from bag_analysis import DAQ  # bench/, beside this script: the same 8 DAQ channels

WINDOWS = 5
SECONDS = 2 * (WINDOWS + 1)  # the warm-up window and the counted ones
REPO = Path(__file__).resolve().parents[1]


def _bag() -> Path:
    from planetary_ros.gears.config import load_config
    from planetary_ros.runs.request import RunRequest
    from planetary_ros.runs.simulate import simulate_to_bag

    bag = REPO / "build" / "bench" / f"bag{SECONDS}s"
    if not (bag / "metadata.yaml").is_file():
        bag.parent.mkdir(parents=True, exist_ok=True)
        simulate_to_bag(RunRequest(load_config("rig"), duration_s=SECONDS), bag, channels=DAQ)
    return bag


def _inner(bag: str) -> None:
    """Run under callgrind: feed the decoded blocks, the counted ones inside reduce."""
    from planetary_ros.process_setup import keep_window_arrays_in_heap, one_blas_thread

    one_blas_thread()
    keep_window_arrays_in_heap()
    from dataclasses import replace

    from planetary_ros.bag.reader import BagReader
    from planetary_ros.dsp.analysis import judged_channels
    from planetary_ros.dsp.settings import DEFAULT
    from planetary_ros.dsp.streaming import StreamingAnalyser
    from planetary_ros.msgs.blocks import (
        ENCODER_BLOCK,
        SIGNAL_BLOCK,
        EncoderBlockData,
        SignalBlockData,
    )
    from planetary_ros.runs.bag_rig import bag_rig, topics_by_type

    reader = BagReader(bag)
    by_type = topics_by_type(reader)
    rig = bag_rig(reader, by_type, None, DEFAULT.harmonics)
    signals, encoders = by_type[SIGNAL_BLOCK][0], by_type[ENCODER_BLOCK][0]
    settings = replace(DEFAULT, hop_s=DEFAULT.window_s)
    analyser = StreamingAnalyser(
        rig.lines, rig.law, settings, channels=judged_channels(settings.members)
    )
    blocks = []
    for raw in reader.messages([signals, encoders], log_time_order=False):
        if raw.topic == signals:
            blocks.append(("s", SignalBlockData.from_cdr(raw.data)))
        else:
            blocks.append(("e", EncoderBlockData.from_cdr(raw.data)))

    def feed(reports: int, item: tuple[str, object]) -> int:
        kind, b = item
        if kind == "s":
            got = analyser.add_signals(
                b.sequence, b.stamp_ns, b.sample_rate_hz, b.channel_names, b.data
            )
        else:
            got = analyser.add_encoders(
                b.counter_clock_hz, b.counter_epoch_ns, b.window_end_ticks, b.shafts
            )
        return reports + len(got)

    # The warm-up window, uncounted: feed until its report is out.
    i = done = 0
    while done < 1:
        done = feed(done, blocks[i])
        i += 1
    # The counted windows: every block after it (the windows they complete, and the
    # feeding of their blocks, which is each window's too).
    counted = functools.reduce(feed, blocks[i:], 0)
    print(json.dumps({"windows": counted}))


def main() -> None:
    args = sys.argv[1:]
    if args[:1] == ["--inner"]:
        _inner(args[1])
        return
    code = Path(args[args.index("--code") + 1]).resolve() if "--code" in args else REPO
    if shutil.which("valgrind") is None:
        print("instructions.py: valgrind is not installed (apt install valgrind): skipped")
        return
    bag = _bag()
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "callgrind.out"
        env = dict(os.environ, PYTHONPATH=str(code))
        run = subprocess.run(
            [
                "valgrind",
                "--tool=callgrind",
                "--collect-atstart=no",
                "--toggle-collect=functools_reduce",
                f"--callgrind-out-file={out}",
                sys.executable,
                str(Path(__file__).resolve()),
                "--inner",
                str(bag),
            ],
            capture_output=True,
            text=True,
            env=env,
            check=True,
        )
        windows = json.loads(run.stdout.strip().splitlines()[-1])["windows"]
        totals = re.search(r"^totals:\s+(\d+)", out.read_text(), re.MULTILINE)
        assert totals is not None, "callgrind wrote no totals"
    per_window = int(totals.group(1)) / windows
    print(f"{windows} windows counted: {per_window / 1e6:.2f} M instructions a window ({code})")
    result = {"code": str(code), "windows": windows, "instructions_per_window": per_window}
    print(json.dumps(result))


if __name__ == "__main__":
    main()
