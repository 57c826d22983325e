"""Benchmark: the integrators' convergence table (docs/model.md, "Integrators").

For the rig, model 1 and the rig with 3 and 5 planets, each run starts from one state and
covers 1 s; its law lines (l = 1..5, both suns, translation on x and rotation on theta) are
held against the converged run, ``rk4-switch`` at 16 steps a sample
(planetary_ros.runs.convergence). Two kinds of run: the measured-like gear errors without
the drive ripple (physical suppressed lines; the excited lines as in a perfect run), and
the rig at a light load (10 N m), where meshes open thousands of times a second.

    .venv/bin/python bench/convergence.py

Prints the table as markdown, the last line a JSON object with every row.
"""

from __future__ import annotations

from planetary_ros.process_setup import one_blas_thread

one_blas_thread()

import dataclasses
import json

from planetary_ros.gears.config import load_config
from planetary_ros.gears.presets import measured_like
from planetary_ros.runs.convergence import at_load, study, three_and_five_planets

RUNS = [(i, s) for i in ("rk4", "rk4-switch") for s in (1, 2, 4, 8)]
ERRORS = dataclasses.replace(measured_like(0).imperfections, speed_ripple=0.0)


def main() -> None:
    sets = [
        ("rig", load_config("rig")),
        ("model1", load_config("model1")),
        ("rig, 3 and 5 planets", three_and_five_planets()),
        ("rig at 10 N m", at_load(load_config("rig"), 10.0)),
    ]
    rows = []
    print(
        "| set | integrator | steps a sample | worst excited line | suppressed lines, "
        "max / median | contact losses (converged) | wall [s] |"
    )
    print("|---|---|---|---|---|---|---|")
    for name, cfg in sets:
        comparisons, converged = study(cfg, RUNS, 1.0, ERRORS)
        for c in comparisons:
            row = {"set": name, **dataclasses.asdict(c), "converged_losses": converged}
            rows.append(row)
            print(
                f"| {name} | {c.integrator} | {c.substeps} | {c.worst_excited_pct:.3f} % | "
                f"{c.suppressed_max_db:.2f} / {c.suppressed_median_db:.2f} dB | "
                f"{c.contact_losses} ({converged}) | {c.wall_s:.2f} |"
            )
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
