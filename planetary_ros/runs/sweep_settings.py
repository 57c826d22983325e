"""How every point of a sweep is run besides its design, operating point and seed: the
settings ``planetary-rig sweep`` takes its defaults from. A module of its own, so the command
line can read them without loading the sweep's table and cluster libraries."""

from __future__ import annotations

from dataclasses import dataclass

from planetary_ros.dsp.settings import DEFAULT
from planetary_ros.runs.errors import RunError


@dataclass(frozen=True)
class SweepSettings:
    """How every point is run besides its design, operating point and seed: simulated
    seconds, DAQ rate, the analysis window and the integrator (fixed RK4 by default: at
    12.8 kHz a step is 39 us, where both integrators are about 1 % off the converged lines
    and rk4-switch costs 1.34x; docs/sweep.md), and the cap on the harmonics judged (0:
    every one in band)."""

    duration_s: float = 2.2
    sample_rate_hz: float = 12_800.0
    window_s: float = DEFAULT.window_s
    integrator: str = "rk4"
    harmonics: int = DEFAULT.harmonics

    def __post_init__(self) -> None:
        if not self.window_s > 0:
            raise RunError.at("window_s", self.window_s, "must be > 0 s")
        if not self.duration_s >= self.window_s:
            raise RunError.at(
                "duration_s", self.duration_s, f"must cover the window ({self.window_s:g} s)"
            )
