"""Monte Carlo calibration of the law verdict (planetary_ros.dsp.verdict), on the sweep engine.

Every case is a gear set and an error model: the bundled sets (rig, model1-3, the example
rig_3_5_planets) and two sets the verdict was never tuned on (bench/gear_sets/: 6 and 3
planets, 5 and 6 planets) x {measured-like, ISO 1328 classes 5, 6, 7, 8}. Each seed is one
run of ``DURATION_S`` at the simulate command's rate and integrator: a sweep point
(:func:`planetary_ros.runs.sweep.sweep_points`, so its run request is checked as a sweep's
is) simulated on the sweep's Dask cluster (:func:`planetary_ros.runs.sweep.local_cluster`)
into a bag of the judged channels, kept under $CAL_CACHE/bags/ by the point's key.

Each bag is then analysed as ``planetary-rig analyse`` does (its first window; a verdict
that combines the windows of ``analyse --all`` is not calibrated here), also on the
cluster, and every stage and direction is judged twice over:

- against the run's own law (right law): ``contradicted`` must not occur, and the rate of
  ``confirmed`` is reported;
- against every other law a user can mean for that stage (wrong law: each other residue of
  the stage's planet count whose classes differ in the judged direction): ``confirmed``
  must stay <= 1 %.

The thresholds are chosen on the even seeds and reported on the odd ones (held out).

    .venv/bin/python bench/verdict_calibration.py simulate      # bags (resumable)
    .venv/bin/python bench/verdict_calibration.py analyse       # evidence per bag
    .venv/bin/python bench/verdict_calibration.py report        # the confusion tables
    .venv/bin/python bench/verdict_calibration.py contrast      # what separates the laws
    CAL_SEEDS=4 CAL_DESIGNS=rig CAL_GRADES=5 .venv/bin/python bench/verdict_calibration.py all

Environment: CAL_SEEDS (200), CAL_FIRST_SEED (0), CAL_DESIGNS, CAL_GRADES (comma lists),
CAL_WORKERS (one per core), CAL_CACHE (/tmp/planetary_verdict_cal). The last line is a
JSON object: per case, the confusion counts on the held-out seeds.
"""

from __future__ import annotations

import json
import math
import os
import pickle
import sys
import time
from pathlib import Path

from planetary_ros.process_setup import one_blas_thread

one_blas_thread()

REPO = Path(__file__).resolve().parents[1]
DESIGNS = {
    "rig": "rig",
    "model1": "model1",
    "model2": "model2",
    "model3": "model3",
    "rig_3_5": str(REPO / "config/examples/rig_3_5_planets.yaml"),
    "held_out_6_3": str(REPO / "bench/gear_sets/held_out_6_3.yaml"),
    "held_out_5_6": str(REPO / "bench/gear_sets/held_out_5_6.yaml"),
}
#: measured-like, then ISO 1328 classes.
GRADES = ("measured_like", "5", "6", "7", "8")
#: Simulated seconds a run: the first 2 s window after the start, and --all's windows.
DURATION_S = 3.0


def _env_list(name: str, default: tuple[str, ...]) -> list[str]:
    text = os.environ.get(name, "")
    return text.split(",") if text else list(default)


def points() -> list[tuple[str, str, object]]:
    """(design, grade, sweep point) for every case and seed, seed-major, so a partial run
    covers every case alike."""
    from planetary_ros.runs.sweep import sweep_points
    from planetary_ros.runs.sweep_settings import SweepSettings

    seeds = int(os.environ.get("CAL_SEEDS", "200"))
    first = int(os.environ.get("CAL_FIRST_SEED", "0"))
    settings = SweepSettings(
        duration_s=DURATION_S, sample_rate_hz=25_600.0, integrator="rk4-switch"
    )
    designs = _env_list("CAL_DESIGNS", tuple(DESIGNS))
    grades = _env_list("CAL_GRADES", GRADES)
    by_case = {}
    for design in designs:
        for grade in grades:
            ml = grade == "measured_like"
            by_case[design, grade] = sweep_points(
                [DESIGNS[design]],
                None,
                None,
                list(range(first, first + seeds)),
                settings,
                measured_like=ml,
                accuracy_grade=0 if ml else int(grade),
            )
    out = []
    for i in range(seeds):
        for (design, grade), pts in by_case.items():
            out.append((design, grade, pts[i]))
    return out


def _cache() -> Path:
    return Path(os.environ.get("CAL_CACHE", "/tmp/planetary_verdict_cal"))


def run_key(design: str, grade: str, point) -> str:
    """The name of a run's bag: the case and seed, and a hash of what makes the run (the gear
    set's YAML, duration, rate, integrator), so a changed config is a new run."""
    import hashlib

    r = point.request
    what = json.dumps([r.config.to_yaml(), r.duration_s, r.sample_rate_hz, r.integrator])
    return f"{design}-{grade}-{point.seed}-{hashlib.sha256(what.encode()).hexdigest()[:10]}"


def bag_of(job) -> Path:
    design, grade, point = job[:3]
    return _cache() / "bags" / run_key(design, grade, point)


def simulate(job) -> float:
    """Simulate one run (design, grade, sweep point) into its bag of the judged channels
    (skipped when there); its seconds of work."""
    from planetary_ros.dsp.analysis import judged_channels
    from planetary_ros.dsp.settings import DEFAULT
    from planetary_ros.runs.simulate import simulate_to_bag

    point = job[2]
    bag = bag_of(job)
    if (bag / "done").exists():
        return 0.0
    t0 = time.process_time()
    tmp = bag.with_name(bag.name + ".part")
    if tmp.exists():
        import shutil

        shutil.rmtree(tmp)
    tmp.mkdir(parents=True)
    simulate_to_bag(
        point.request, tmp / "bag", start_ns=0, channels=list(judged_channels(DEFAULT.members))
    )
    (tmp / "done").write_text("")
    tmp.rename(bag)
    return time.process_time() - t0


def _on_cluster(fn, items: list, what: str) -> list:
    """``fn`` over ``items`` on the sweep's local Dask cluster, in order."""
    from distributed import Client, as_completed

    from planetary_ros.runs.sweep import local_cluster

    workers = int(os.environ.get("CAL_WORKERS", len(os.sched_getaffinity(0))))
    results = [None] * len(items)
    t0 = time.monotonic()
    with local_cluster(workers) as cluster, Client(cluster) as client:
        futures = {client.submit(fn, it, pure=False): i for i, it in enumerate(items)}
        for n, fut in enumerate(as_completed(futures), start=1):
            results[futures[fut]] = fut.result()
            if n % 100 == 0 or n == len(items):
                print(
                    f"{what}: {n}/{len(items)} in {time.monotonic() - t0:.0f} s",
                    file=sys.stderr,
                    flush=True,
                )
    return results


def _analyser_tag() -> str:
    """A hash of the analysis code that makes the evidence (every dsp module but the
    verdict's, which only weighs it): evidence cached under it is remade after a change."""
    import hashlib

    h = hashlib.sha256()
    for f in sorted((REPO / "planetary_ros" / "dsp").glob("*.py")):
        if f.name != "verdict.py":
            h.update(f.read_bytes())
    return h.hexdigest()[:12]


def analyse(job: tuple[str, str, object, str]) -> dict:
    """The evidence of one bag's first window (cached under the analyser's tag)."""
    design, grade, point, tag = job
    path = _cache() / "evidence" / tag / f"{run_key(design, grade, point)}.pkl"
    if path.exists():
        return pickle.loads(path.read_bytes())
    from planetary_ros.runs.analyse import analyse_bag

    analysis = analyse_bag(bag_of(job) / "bag")
    out = {
        "design": design,
        "grade": grade,
        "seed": point.seed,
        "observations": analysis.result.observations(),
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(pickle.dumps(out))
    return out


def assessments(run: dict, configs: dict) -> list[tuple[bool, object]]:
    """(right law?, assessment) of every stage and direction of one run: against its own
    law, and against every other residue of each stage's planet count whose lines differ
    from the true ones in the judged direction (the other stage keeps its true law)."""
    from planetary_ros.dsp import verdict
    from planetary_ros.tuning_class import pattern

    cfg = configs[run["design"]]
    obs = run["observations"]
    top = max(o.harmonic for o in obs)
    truth, true_r = {}, {}
    for i, st in enumerate(cfg.stages, start=1):
        true_r[i] = st.zs % st.planets
        truth.update({(i, h + 1): p for h, p in enumerate(pattern(st.planets, true_r[i], top))})
    vs = verdict.VerdictSettings(**json.loads(os.environ.get("CAL_SETTINGS", "{}")))
    out = [(True, a) for a in verdict.assess(obs, truth, vs)]
    for i, st in enumerate(cfg.stages, start=1):
        for r in range(st.planets):
            if r == true_r[i]:
                continue
            law = {(i, h + 1): p for h, p in enumerate(pattern(st.planets, r, top))}
            for a in verdict.assess(obs, truth | law, vs):
                if a.stage == i and not _same_lines(law, truth, i, top, a.direction):
                    out.append((False, a))
    return out


def _same_lines(law: dict, truth: dict, stage: int, top: int, direction) -> bool:
    """The claimed law's lines in ``direction`` are the true ones (nothing to judge)."""
    for h in range(1, top + 1):
        a, b = law[stage, h], truth[stage, h]
        if str(direction) == "rotational":
            if a.rotational != b.rotational:
                return False
        elif a.translational != b.translational or a.sidebands != b.sidebands:
            return False
    return True


#: The thresholds tried: every combination (VerdictSettings' names).
GRID = {
    "confirm_margin": (0.1, 0.2, 0.3, 0.4, 0.5, 0.6),
    "confirm_score": (0.5, 0.6, 0.7),
    "contradict_margin": (0.2, 0.3, 0.4, 0.5, 0.6),
    "contradict_score": (0.8, 0.85, 0.9),
    "rival_separation": (0.55, 0.6, 0.65),
}
#: The most a choice may confirm of other laws on the seeds it is chosen on.
MAX_OTHER_CONFIRMED = 0.005


def choose(rows: list[tuple[str, str, int, bool, object]]):
    """The thresholds that confirm the right law most often with no right law contradicted
    and at most :data:`MAX_OTHER_CONFIRMED` of other laws confirmed, on ``rows``."""
    import itertools
    from dataclasses import replace

    from planetary_ros.dsp.verdict import Verdict, VerdictSettings

    best = None
    for values in itertools.product(*GRID.values()):
        st = replace(VerdictSettings(), **dict(zip(GRID, values, strict=True)))
        right = other = right_conf = other_conf = right_contra = 0
        for _, _, _, is_right, a in rows:
            v = a.verdict(st)
            if is_right:
                right += 1
                right_conf += v == Verdict.CONFIRMED
                right_contra += v == Verdict.CONTRADICTED
            else:
                other += 1
                other_conf += v == Verdict.CONFIRMED
        if right_contra or other_conf > MAX_OTHER_CONFIRMED * other:
            continue
        key = (right_conf / max(right, 1), -other_conf)
        if best is None or key > best[0]:
            best = (key, st)
    return None if best is None else best[1]


def confusion(rows, st) -> dict:
    """Per case (design:grade) and law (right, other): verdict counts, and per stage and
    direction the right law's confirmed count."""
    from collections import Counter

    out: dict = {}
    for design, grade, _, is_right, a in rows:
        case = out.setdefault(f"{design}:{grade}", {})
        v = str(a.verdict(st))
        case.setdefault("right" if is_right else "other", Counter())[v] += 1
        if is_right:
            key = f"stage {a.stage} {a.direction}"
            case.setdefault("right_confirmed_by_direction", Counter())[key] += v == "confirmed"
    return {case: {k: dict(c) for k, c in parts.items()} for case, parts in sorted(out.items())}


def _level_db(line) -> float:
    return 20 * math.log10(max(line.amplitude, 1e-300))


def _law_contrast(
    lines: list[tuple[int, int, float]], law: list, direction
) -> tuple[tuple[bool, ...], float]:
    """``law``'s excited flags over ``lines`` ((harmonic, side, level dB); a translational
    line by its sideband) and the median level of the lines it calls excited over the
    median of the rest [dB]."""
    import numpy as np

    def excited(h: int, side: int) -> bool:
        p = law[h - 1]
        if str(direction) == "rotational":
            return p.rotational.excited
        return p.translational.excited if side == 0 else side in p.sidebands

    flags = [excited(h, s) for h, s, _ in lines]
    e = [v for (_, _, v), f in zip(lines, flags, strict=True) if f]
    s = [v for (_, _, v), f in zip(lines, flags, strict=True) if not f]
    return tuple(flags), (float(np.median(e) - np.median(s)) if e and s else math.nan)


def contrast(run: dict, configs: dict) -> list[tuple[int, str, str, float, float, float]]:
    """What the levels of one run can tell, per stage, direction and channel, before any
    statistic: (stage, direction, channel, the true law's contrast, the highest contrast of
    another residue whose lines there differ, harmonic 1 over the median of the rest) [dB].
    A law's contrast is the median level of the lines it calls excited over the median of
    those it calls suppressed (nan where it calls all alike, as an in-phase rotation does).
    Where another residue's contrast comes near the true law's, the levels follow a wrong
    law about as well as the right one, and no ordering of lines tells them apart."""
    import numpy as np

    from planetary_ros.tuning_class import Direction, pattern

    cfg = configs[run["design"]]
    obs = run["observations"]
    top = max(o.harmonic for o in obs)
    out = []
    for i, st in enumerate(cfg.stages, start=1):
        laws = {r: pattern(st.planets, r, top) for r in range(st.planets)}
        true_r = st.zs % st.planets
        for d in (Direction.TRANSLATIONAL, Direction.ROTATIONAL):
            mine = [o for o in obs if o.stage == i and o.direction == d and o.channel]
            for ch in sorted({o.channel for o in mine}):
                lines = [(o.harmonic, o.side, _level_db(o.line)) for o in mine if o.channel == ch]

                rest = [v for h, _, v in lines if h > 1]
                first = [v for h, _, v in lines if h == 1]
                right, right_db = _law_contrast(lines, laws[true_r], d)
                # Residues with the right law's lines in this direction are not rivals here.
                others = [_law_contrast(lines, laws[r], d) for r in laws if r != true_r]
                others = [db for flags, db in others if flags != right]
                out.append(
                    (
                        i,
                        str(d),
                        ch,
                        right_db,
                        max((c for c in others if c == c), default=math.nan),
                        max(first) - float(np.median(rest)) if first and rest else math.nan,
                    )
                )
    return out


def contrast_report(runs: list[dict], configs: dict) -> dict:
    """Per case (design:grade), stage, direction and channel: the medians and the 10th and
    90th percentiles over the runs of :func:`contrast`'s figures [dB]."""
    import numpy as np

    got: dict = {}
    for r in runs:
        for stage, d, ch, right, other, first in contrast(r, configs):
            key = f"{r['design']}:{r['grade']} stage {stage} {d} {ch}"
            got.setdefault(key, []).append((right, other, first))

    def pct(xs: list[float]) -> list[float] | None:
        xs = [x for x in xs if x == x]
        return [round(float(np.percentile(xs, q)), 1) for q in (10, 50, 90)] if xs else None

    return {
        key: {
            "right_law_contrast_db": pct([x[0] for x in v]),
            "best_other_residue_contrast_db": pct([x[1] for x in v]),
            "harmonic_1_over_rest_db": pct([x[2] for x in v]),
        }
        for key, v in sorted(got.items())
    }


def main() -> None:
    stage = sys.argv[1] if len(sys.argv) > 1 else "all"
    pts = points()
    if stage in ("simulate", "all"):
        cpu = _on_cluster(simulate, pts, "simulate")
        print(f"simulate: {len(pts)} runs, {sum(cpu) / 3600:.2f} CPU-hours", file=sys.stderr)
    if stage in ("analyse", "report", "contrast", "all"):
        tag = _analyser_tag()
        have = [(d, g, p, tag) for d, g, p in pts if (bag_of((d, g, p)) / "done").exists()]
        runs = _on_cluster(analyse, have, "analyse")
    if stage == "contrast":
        from planetary_ros.gears.config import load_config

        configs = {d: load_config(DESIGNS[d]) for d in {r["design"] for r in runs}}
        print(json.dumps(contrast_report(runs, configs)))
    if stage in ("report", "all"):
        from planetary_ros.dsp.verdict import VerdictSettings
        from planetary_ros.gears.config import load_config

        configs = {d: load_config(DESIGNS[d]) for d in {r["design"] for r in runs}}
        rows = [
            (r["design"], r["grade"], r["seed"], right, a)
            for r in runs
            for right, a in assessments(r, configs)
        ]
        train = [x for x in rows if x[2] % 2 == 0]
        held_out = [x for x in rows if x[2] % 2 == 1]
        chosen = choose(train)
        shipped = VerdictSettings()
        report = {
            "runs": len(runs),
            "held_out_runs": len(
                {(r["design"], r["grade"], r["seed"]) for r in runs if r["seed"] % 2}
            ),
            "chosen_on_even_seeds": None
            if chosen is None
            else {k: getattr(chosen, k) for k in GRID},
            "shipped": {k: getattr(shipped, k) for k in GRID},
            "held_out_at_shipped": confusion(held_out, shipped),
        }
        if chosen is not None:
            report["held_out_at_chosen"] = confusion(held_out, chosen)
        for case, c in report["held_out_at_shipped"].items():
            print(case, c, file=sys.stderr)
        print(json.dumps(report))


if __name__ == "__main__":
    main()
