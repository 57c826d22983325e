"""Monte Carlo calibration of the law verdict (planetary_ros.dsp.verdict).

Simulates runs of gear sets with and without gear errors over seeds, analyses each as
``planetary-rig analyse`` does (a bag, its first 2 s window), and judges every stage and
direction twice over:

- against the run's own law (right data): the rate of ``confirmed`` must be >= 95 % where
  the errors leave a margin, and ``contradicted`` must not occur;
- against every other law a stage could have had (data of a different law: each distinct
  pattern of k = mod(l r, N') for N' = 2..8, r = 0..N'-1 whose classes differ from the
  truth in the judged direction): the rate of ``confirmed`` must be <= 1 %.

    .venv/bin/python bench/verdict_calibration.py                 # the figures in docs
    CAL_SEEDS=3 CAL_CASES=rig:clean,rig:measured_like .venv/bin/python bench/verdict_calibration.py

The runs are cached under $CAL_CACHE (default /tmp/planetary_verdict_cal), keyed by case and
seed, so the statistic's constants can be re-tuned without simulating again. The last line
is a JSON object: per case, the confusion counts (right law / other law x confirmed /
contradicted / inconclusive).
"""

from __future__ import annotations

import json
import os
import pickle
import sys
import tempfile
from collections import Counter
from dataclasses import replace
from multiprocessing import Pool
from pathlib import Path

from planetary_ros.process_setup import one_blas_thread

one_blas_thread()

from planetary_ros.dsp import verdict
from planetary_ros.tuning_class import Prediction, pattern

REPO = Path(__file__).resolve().parents[1]
CONFIGS = {
    "rig": "rig",
    "model1": "model1",
    "model2": "model2",
    "model3": "model3",
    "rig_3_5": str(REPO / "config/examples/rig_3_5_planets.yaml"),
}
DURATION_S = 2.5


def _request(cfg, kind: str, seed: int):
    """The run of a case: clean, measured-like or gears of an accuracy class (``grade6``)."""
    from planetary_ros.runs.request import RunRequest

    if kind == "clean":
        return RunRequest(cfg, duration_s=DURATION_S, seed=seed)
    if kind == "measured_like":
        return RunRequest(cfg, duration_s=DURATION_S, measured_like=True, seed=seed)
    if kind.startswith("grade"):
        return RunRequest(cfg, duration_s=DURATION_S, accuracy_grade=int(kind[5:]), seed=seed)
    raise SystemExit(f"unknown case kind {kind!r}")


def run_case(job: tuple[str, str, int, str]):
    """Simulate and analyse one run; the analysis's entries and its law (cached)."""
    config, kind, seed, cache = job
    path = Path(cache) / f"{config}-{kind}-{seed}.pkl"
    if path.exists():
        return pickle.loads(path.read_bytes())
    from planetary_ros.gears.config import load_config
    from planetary_ros.runs.analyse import analyse_bag
    from planetary_ros.runs.simulate import simulate_to_bag

    cfg = load_config(CONFIGS[config])
    with tempfile.TemporaryDirectory() as tmp:
        res = simulate_to_bag(_request(cfg, kind, seed), Path(tmp) / "bag")
        analysis = analyse_bag(Path(tmp) / "bag")
    observations = analysis.result.observations()
    planets = {i + 1: s.planets for i, s in enumerate(cfg.stages)}
    residues = {i + 1: s.zs % s.planets for i, s in enumerate(cfg.stages)}
    out = {
        "observations": observations,
        "entries": analysis.result.entries,
        "planets": planets,
        "residues": residues,
        "contact_losses": res.contact_losses,
    }
    path.write_bytes(pickle.dumps(out))
    return out


def _law(planets: dict[int, int], residues: dict[int, int], harmonics: int):
    return {
        (s, h + 1): p
        for s in planets
        for h, p in enumerate(pattern(planets[s], residues[s], harmonics))
    }


def evaluate(runs: list[dict], settings: verdict.VerdictSettings) -> dict[str, Counter]:
    """Confusion counts over ``runs``: 'right' and 'other' law x verdict."""
    right: Counter = Counter()
    other: Counter = Counter()
    for run in runs:
        obs = run["observations"]
        harmonics = max(o.harmonic for o in obs)
        truth = _law(run["planets"], run["residues"], harmonics)
        for v in verdict.judge(obs, truth, settings, run["planets"]):
            right[str(v.verdict)] += 1
        # Every other law, one stage at a time (the other stage keeps its true law).
        for stage in run["planets"]:
            true_pat = [truth[stage, h] for h in range(1, harmonics + 1)]
            seen = set()
            for n in range(2, settings.max_planets + 1):
                for r in range(n):
                    pat = pattern(n, r, harmonics)
                    key = tuple(pat)
                    if key in seen or list(pat) == true_pat:
                        continue
                    seen.add(key)
                    claimed = dict(truth)
                    claimed.update({(stage, h + 1): Prediction(*p) for h, p in enumerate(pat)})
                    for v in verdict.judge(obs, claimed, settings, run["planets"]):
                        if v.stage != stage:
                            continue
                        d = 0 if v.direction == "translational" else 1
                        if [p[d] for p in pat] == [p[d] for p in true_pat]:
                            continue  # this direction's claimed classes are the true ones
                        other[str(v.verdict)] += 1
    return {"right": right, "other": other}


def main() -> None:
    seeds = int(os.environ.get("CAL_SEEDS", "10"))
    first = int(os.environ.get("CAL_FIRST_SEED", "0"))  # another range: a held-out check
    cases = os.environ.get(
        "CAL_CASES",
        "rig:clean,model1:clean,model2:clean,model3:clean,rig_3_5:clean,"
        "rig:measured_like,model1:measured_like,model2:measured_like,model3:measured_like,"
        "rig_3_5:measured_like,rig:grade5,rig:grade6,rig:grade7,rig:grade8,model1:grade6,"
        "model3:grade6,rig_3_5:grade6",
    ).split(",")
    cache = os.environ.get("CAL_CACHE", "/tmp/planetary_verdict_cal")
    Path(cache).mkdir(parents=True, exist_ok=True)
    jobs = []
    for case in cases:
        config, kind = case.split(":")
        for seed in range(first, first + (1 if kind == "clean" else seeds)):
            jobs.append((config, kind, seed, cache))
    with Pool(int(os.environ.get("CAL_PROCS", os.cpu_count() or 1))) as pool:
        results = pool.map(run_case, jobs)
    settings = verdict.VerdictSettings()
    overrides = json.loads(os.environ.get("CAL_SETTINGS", "{}"))
    settings = replace(settings, **overrides)
    by_case: dict[str, list] = {}
    for job, res in zip(jobs, results, strict=True):
        by_case.setdefault(f"{job[0]}:{job[1]}", []).append(res)
    report = {}
    total = {"right": Counter(), "other": Counter()}
    for case, runs in by_case.items():
        counts = evaluate(runs, settings)
        report[case] = {k: dict(v) for k, v in counts.items()}
        for k in total:
            total[k] += counts[k]
        print(case, report[case], file=sys.stderr)
    report["total"] = {k: dict(v) for k, v in total.items()}
    for k in ("right", "other"):
        n = sum(total[k].values())
        report["total"][f"{k}_confirmed_rate"] = total[k]["confirmed"] / n if n else None
    report["settings"] = settings.__dict__
    print(json.dumps(report))


if __name__ == "__main__":
    main()
