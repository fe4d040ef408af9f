"""Localization accuracy: simulated trials of missions/localize.yaml over the four corners.

Each trial starts on the corner tile's diagonal at a random fraction of the
tile, ±2 cm placement error, random heading (the field files' `start:
{random: true, error_cm: 2}`), default noise (slip, ultrasonic, colour). The
error is the pose estimate against the truth right after localization (the
summary's `localization` block).

    .venv/bin/python benchmarks/localization_accuracy.py [-n 200] [--jobs 2] [--seed 1]

Prints a table; the last line is one JSON object
{"pos_p95_cm", "head_p95_deg", "pos_max_cm", "head_max_deg", ...}.
Targets: p95 ≤ 1.0 cm and ≤ 1.5°, max ≤ 2 cm and ≤ 3°.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time
from multiprocessing import Pool

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, REPO)

MISSION = os.path.join(REPO, "missions", "localize.yaml")
ROBOT = os.path.join(REPO, "missions", "robots", "sim.yaml")
FIELDS = [os.path.join(REPO, "missions", "fields", name)
          for name in ("default.yaml", "corner1.yaml", "corner2.yaml", "corner3.yaml")]
TARGETS = {"pos_p95_cm": 1.0, "head_p95_deg": 1.5, "pos_max_cm": 2.0, "head_max_deg": 3.0}


def percentile(values, q: float) -> float:
    """Linear-interpolation percentile (as numpy's default), q in [0, 100]."""
    v = sorted(values)
    if not v:
        return float("nan")
    pos = (len(v) - 1) * q / 100.0
    lo = math.floor(pos)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (v[hi] - v[lo]) * (pos - lo)


def trial(args) -> dict:
    seed, corner, overrides = args
    from executive import Pose, default_registry, load_mission, load_robot_config
    from executive.runtime import Runner

    registry = default_registry()
    mission = load_mission(MISSION, registry)
    config = load_robot_config(ROBOT, registry)
    ov = {"driver": {"seed": seed, "field": FIELDS[corner]}}
    for role, settings in (overrides or {}).items():
        ov.setdefault(role, {}).update(settings)
    with tempfile.TemporaryDirectory(prefix="locacc_") as folder:
        trace = os.path.join(folder, "trace.jsonl")
        result = Runner(mission, config, trace_path=trace, overrides=ov, seed=seed).run()
        with open(trace, encoding="utf-8") as fh:
            events = [e for e in map(json.loads, fh) if e.get("type") == "event"]
    failed = [e["reason"] for e in events if e.get("kind") == "localization_failed"]
    rec = {"seed": seed, "corner": corner, "status": result.status,
           "reason": failed[-1] if failed else result.reason,
           "retries": sum(1 for e in events if e.get("step") == "retry"),
           "sim_time_s": result.sim_time_s, "wall_time_s": round(result.wall_time_s, 3)}
    loc = result.localization
    if loc and loc.get("pose_true"):
        est, true = Pose(**loc["pose_est"]), Pose(**loc["pose_true"])
        rec["pos_err_cm"] = est.distance_to(true)
        rec["head_err_deg"] = abs(est.heading_error_to(true))
    return rec


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-n", type=int, default=200, help="trials (spread over the four corners)")
    ap.add_argument("--jobs", type=int, default=2, help="worker processes")
    ap.add_argument("--seed", type=int, default=1, help="seed of the first trial")
    ap.add_argument("--set", action="append", default=[], metavar="ROLE.KEY=VALUE",
                    help="a module setting for every trial (value is JSON), e.g. light_localizer.turn_rate_dps=30")
    args = ap.parse_args(argv)
    overrides: dict = {}
    for item in args.set:
        lhs, raw = item.split("=", 1)
        role, key = lhs.split(".", 1)
        overrides.setdefault(role, {})[key] = json.loads(raw)
    jobs = [(args.seed + i, i % 4, overrides) for i in range(args.n)]
    t0 = time.perf_counter()
    with Pool(args.jobs) as pool:
        records = pool.map(trial, jobs, chunksize=4)
    wall = time.perf_counter() - t0

    ok = [r for r in records if r["status"] == "SUCCESS" and "pos_err_cm" in r]
    failed = [r for r in records if r not in ok]
    print(f"{len(records)} trials, {len(ok)} localized, {len(failed)} failed; {wall:.1f} s wall "
          f"({args.jobs} workers)")
    print(f"{'corner':>6} {'n':>4} {'pos p50':>8} {'pos p95':>8} {'pos max':>8} "
          f"{'head p50':>9} {'head p95':>9} {'head max':>9}")
    groups = [(str(c), [r for r in ok if r["corner"] == c]) for c in range(4)] + [("all", ok)]
    for label, rs in groups:
        p = [r["pos_err_cm"] for r in rs]
        h = [r["head_err_deg"] for r in rs]
        if not rs:
            print(f"{label:>6} {0:>4}")
            continue
        print(f"{label:>6} {len(rs):>4} {percentile(p, 50):8.3f} {percentile(p, 95):8.3f} {max(p):8.3f} "
              f"{percentile(h, 50):9.3f} {percentile(h, 95):9.3f} {max(h):9.3f}")
    for r in failed[:10]:
        print(f"  failed: seed {r['seed']} corner {r['corner']}: {r['status']} {r['reason']}")
    retries = sum(r["retries"] for r in records)
    if retries:
        print(f"  ultrasonic arcs measured again: {retries} times in {sum(1 for r in records if r['retries'])} trials")
    pos = [r["pos_err_cm"] for r in ok]
    head = [r["head_err_deg"] for r in ok]
    summary = {"pos_p95_cm": round(percentile(pos, 95), 4), "head_p95_deg": round(percentile(head, 95), 4),
               "pos_max_cm": round(max(pos), 4) if pos else None,
               "head_max_deg": round(max(head), 4) if head else None,
               "pos_p50_cm": round(percentile(pos, 50), 4), "head_p50_deg": round(percentile(head, 50), 4),
               "trials": len(records), "failures": len(failed), "ultrasonic_retries": retries,
               "mean_sim_time_s": round(sum(r["sim_time_s"] for r in records) / len(records), 2)}
    met = all(summary[k] is not None and summary[k] <= v for k, v in TARGETS.items()) and not failed
    print("targets " + ("met" if met else "NOT met") + ": " +
          ", ".join(f"{k} ≤ {v}" for k, v in TARGETS.items()))
    print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
