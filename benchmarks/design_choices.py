"""What each of the seed design's choices costs the competition (missions/robots/sim-design.yaml).

Each row is a sweep of missions/competition.yaml with a robot config: sim.yaml (iStallion's
choices), sim.yaml with ONE of sim-design.yaml's modules swapped in (the end-of-step
odometer, the batch filters, the y-first path, the swap-axes avoider), and sim-design.yaml
itself (all four). Each config runs N randomized trials (`--set driver.randomize=true`:
random layouts, as sweep_scaling.py) and M on the shipped default field. A trial succeeds
as `istallion sweep` judges it (the tree, and every objective of the mission). Prints a
table, then one JSON object on the last line.

    .venv/bin/python benchmarks/design_choices.py [-n 100] [-m 50] [--jobs 2]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, REPO)
MISSION = os.path.join(REPO, "missions", "competition.yaml")
ROBOTS = os.path.join(REPO, "missions", "robots")
FIELD = os.path.join(REPO, "missions", "fields", "default.yaml")

from _sweep import sweep_json  # noqa: E402
# choice: the modules of sim-design.yaml it swaps in
CHOICES = {"end-of-step odometer": ("odometer",), "batch filters": ("ultrasonic_filter", "colour_filter"),
           "y-first path": ("pathfinder",), "swap-axes avoider": ("obstacle_avoider",)}


def configs(tmp: str) -> dict[str, str]:
    """Row name: robot config path (the single-choice ones written to `tmp`)."""
    from executive.yamlsrc import load_file, plain

    design = plain(load_file(os.path.join(ROBOTS, "sim-design.yaml")))["modules"]
    out = {"none (sim.yaml)": os.path.join(ROBOTS, "sim.yaml")}
    for name, roles in CHOICES.items():
        path = os.path.join(tmp, name.replace(" ", "_") + ".yaml")
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(f"include: {os.path.join(ROBOTS, 'sim.yaml')}\nmodules:\n")
            for role in roles:
                fh.write(f"  {role}: {json.dumps(design[role])}\n")
        out[name] = path
    out["all four (sim-design.yaml)"] = os.path.join(ROBOTS, "sim-design.yaml")
    return out


def sweep(robot: str, n: int, jobs: int, out: str, randomized: bool) -> dict:
    return sweep_json([MISSION, "-n", str(n), "--jobs", str(jobs), "--robot", robot]
                      + (["--set", "driver.randomize=true"] if randomized else ["--field", FIELD]), out)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("-n", type=int, default=100, help="randomized trials per config (default 100)")
    p.add_argument("-m", type=int, default=50, help="trials on the shipped field per config (default 50)")
    p.add_argument("--jobs", type=int, default=2)
    a = p.parse_args()
    rows = []
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        for name, robot in configs(tmp).items():
            r = sweep(robot, a.n, a.jobs, os.path.join(tmp, "r"), True)
            f = sweep(robot, a.m, a.jobs, os.path.join(tmp, "f"), False)
            err = r["errors"].get("pos_error_cm", {})
            rows.append({"choice": name, "randomized": r["success_rate"], "field": f["success_rate"],
                         "pos_p50": err.get("p50"), "pos_p95": err.get("p95"), "pos_max": err.get("max"),
                         "top_failure": next(iter(r["failure_reasons"]), "") or next(iter(f["failure_reasons"]), "")})
            print(f"  {name}: {r['successes']}/{r['trials']}, {f['successes']}/{f['trials']}", file=sys.stderr)
    print(f"{'choice':<28}{'random':>8}{'field':>8}   final error p50/p95/max (cm)  commonest failure")
    for r in rows:
        print(f"{r['choice']:<28}{100 * r['randomized']:>7.0f}%{100 * r['field']:>7.0f}%   "
              f"{r['pos_p50']} / {r['pos_p95']} / {r['pos_max']}   {r['top_failure'][:70]}")
    print(json.dumps({"randomized_trials": a.n, "field_trials": a.m, "wall_s": round(time.perf_counter() - t0, 1),
                      "rows": rows}))


if __name__ == "__main__":
    main()
