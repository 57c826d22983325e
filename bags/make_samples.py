"""Regenerate the committed sample bags (at most 2 MB in all):

    .venv/bin/python bags/make_samples.py

- ``bags/rig_clean``: the simulated ``rig`` gear set, 2.05 s, noise and gear errors off;
- ``bags/rig_measured_like``: the same rig SYNTHETIC "measured-like" run: seeded gear
  errors (eccentricities, profile error), a 0.5 % drive speed ripple and sensor noise
  (``planetary_ros.gears.presets.measured_like``, seed 7). It is simulated, not measured.

Both at 12.8 kHz (4 fixed RK4 steps a sample: the model's internal rate is the default's;
fixed RK4 rather than the default ``rk4-switch`` keeps a regenerated bag's signals equal to
the committed ones', whose run record has no integrator key) with the DAQ's six
channels (housing accelerometers x, y of both suns, input and output torque) and
256-line encoders on both shafts, to stay small; the analyser's default 2 s window fits.
"""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

from planetary_ros.gears.config import load_config
from planetary_ros.gears.presets import measured_like
from planetary_ros.gears.sensors import SensorConfig
from planetary_ros.gears.simulator import Simulator
from planetary_ros.runs.simulate import write_run

HERE = Path(__file__).resolve().parent
CHANNELS = ["sun1_acc_x", "sun1_acc_y", "sun2_acc_x", "sun2_acc_y", "input_torque", "output_torque"]
SMALL = {"sample_rate_hz": 12800.0, "substeps": 4, "encoder_lines": 256, "integrator": "rk4"}
SECONDS = 2.05
T0_NS = 1_800_000_000_000_000_000  # fixed stamps: regenerating gives the same bags


def main() -> None:
    cfg = load_config("rig")
    noisy_sensors, imperfections = measured_like(7)
    runs = {
        "rig_clean": (SensorConfig(**SMALL), None),
        "rig_measured_like": (dataclasses.replace(noisy_sensors, **SMALL), imperfections),
    }
    for name, (sensors, imp) in runs.items():
        out = HERE / name
        shutil.rmtree(out, ignore_errors=True)
        # Sensors of their own (4 substeps, 256 lines): a simulator built by hand, not a run
        # request's.
        sim = Simulator(cfg, sensors, imperfections=imp)
        write_run(sim, SECONDS, out, channels=CHANNELS, start_ns=T0_NS)
        size = sum(p.stat().st_size for p in out.iterdir())
        print(f"{out}: {size / 1e6:.2f} MB")


if __name__ == "__main__":
    main()
