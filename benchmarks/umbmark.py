"""UMBmark (Borenstein & Feng 1996) in simulation: E_max,syst with and without the
odometry corrector.

Systematic errors are injected in the simulator (the software keeps the
nominal geometry): the wheel diameters differ by 1 % (left × 1.005, right
× 0.995) and the wheelbase is 2 % longer (× 1.02); random slip is on (the
simulator's default). Each run is one simulation from the known start (a
tile centre, heading north, no placement error) of missions/umbmark.yaml's
`run_cw` or `run_ccw`; its `umbmark_return` event gives ε = true − odometry.
The same seeds run with the corrector off and on.

    .venv/bin/python benchmarks/umbmark.py [--runs 5] [--seed 1] [--jobs 2]

Prints a table; the last line is one JSON object
{"emax_off_cm", "emax_on_cm", "improvement", ...}. Target: improvement ≥ 10.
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

ROBOT = os.path.join(REPO, "missions", "robots", "sim.yaml")
UMBMARK = os.path.join(REPO, "missions", "umbmark.yaml")
START_TILES = (5.5, 3.5)
SYSTEMATIC = {"left_diameter_factor": 1.005, "right_diameter_factor": 0.995, "wheelbase_factor": 1.02}

FIELD = f"""# UMBmark field: known start on a tile centre, heading north; no obstacles
description: "UMBmark: 12 x 12, known start"
field:
  size_tiles: [12, 12]
  start_corner: 0
  start: {{pose: [{START_TILES[0]}, {START_TILES[1]}, 0], error_cm: 0}}
  obstacles: []
  targets: []
"""


def one_run_mission(direction: str) -> str:
    """A mission of one UMBmark run, using missions/umbmark.yaml's subtrees."""
    return f"""mission: umbmark_{direction}
include: {UMBMARK}
root:
  sequence:
    children:
      - set_pose: {{x: {START_TILES[0]}, y: {START_TILES[1]}, theta: 0}}
      - subtree: run_{direction}
"""


def write_inputs(folder: str) -> dict:
    paths = {"field": os.path.join(folder, "umbmark_field.yaml")}
    with open(paths["field"], "w", encoding="utf-8") as fh:
        fh.write(FIELD)
    for d in ("cw", "ccw"):
        paths[d] = os.path.join(folder, f"umbmark_{d}.yaml")
        with open(paths[d], "w", encoding="utf-8") as fh:
            fh.write(one_run_mission(d))
    return paths


def umbmark_run(job) -> dict:
    """One run: (seed, direction, overrides, paths, robot) -> its return error."""
    seed, direction, overrides, paths, robot = job
    from executive import default_registry, load_mission, load_robot_config
    from executive.runtime import Runner

    registry = default_registry()
    mission = load_mission(paths[direction], registry)
    config = load_robot_config(robot, registry)
    ov = {"driver": {"seed": seed, "field": paths["field"], **SYSTEMATIC}}
    for role, settings in overrides.items():
        ov.setdefault(role, {}).update(settings)
    trace = os.path.join(os.path.dirname(paths["field"]), f"trace_{direction}_{seed}_{os.getpid()}.jsonl")
    result = Runner(mission, config, trace_path=trace, overrides=ov, seed=seed).run()
    ev, corrections = None, 0
    with open(trace, encoding="utf-8") as fh:
        for line in fh:
            e = json.loads(line)
            if e.get("type") == "event" and e.get("kind") == "umbmark_return":
                ev = e
            elif e.get("type") == "event" and e.get("kind") == "odometry_correction":
                corrections += 1
    os.remove(trace)
    if result.status != "SUCCESS" or ev is None or ev.get("error_x_cm") is None:
        return {"seed": seed, "direction": direction, "ok": False, "reason": result.reason}
    return {"seed": seed, "direction": direction, "ok": True, "ex": ev["error_x_cm"], "ey": ev["error_y_cm"],
            "corrections": corrections, "sim_time_s": result.sim_time_s}


def run_set(pool, runs: int, seed: int, overrides: dict, paths: dict, robot: str) -> list[dict]:
    jobs = [(seed + i, d, overrides, paths, robot) for d in ("cw", "ccw") for i in range(runs)]
    return pool.map(umbmark_run, jobs)


def summarise(records: list[dict]):
    from plugins.corrector.umbmark_math import centre_of_gravity, emax_syst

    cw = [(r["ex"], r["ey"]) for r in records if r["ok"] and r["direction"] == "cw"]
    ccw = [(r["ex"], r["ey"]) for r in records if r["ok"] and r["direction"] == "ccw"]
    if not cw or not ccw:
        return None, None, None
    return emax_syst(cw, ccw), centre_of_gravity(cw), centre_of_gravity(ccw)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=5, help="runs per direction (Borenstein: 5)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--robot", default=ROBOT)
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="umbmark_") as folder, Pool(args.jobs) as pool:
        paths = write_inputs(folder)
        sets = {label: run_set(pool, args.runs, args.seed, {"odometry_corrector": {"enabled": on}},
                               paths, args.robot)
                for label, on in (("off", False), ("on", True))}
    wall = time.perf_counter() - t0
    print(f"UMBmark, {args.runs} runs each way, side 4 tiles; systematic errors "
          + ", ".join(f"{k} {v}" for k, v in SYSTEMATIC.items()) + f"; slip on; {wall:.1f} s wall")
    print(f"{'corrector':>9} {'dir':>4} {'seed':>5} {'ε_x cm':>9} {'ε_y cm':>9} {'|ε| cm':>8} {'fixes':>6}")
    for label, records in sets.items():
        for r in records:
            if r["ok"]:
                print(f"{label:>9} {r['direction']:>4} {r['seed']:>5} {r['ex']:9.3f} {r['ey']:9.3f} "
                      f"{math.hypot(r['ex'], r['ey']):8.3f} {r['corrections']:>6}")
            else:
                print(f"{label:>9} {r['direction']:>4} {r['seed']:>5}   failed: {r['reason']}")
    out = {}
    for label, records in sets.items():
        emax, cg_cw, cg_ccw = summarise(records)
        out[label] = emax
        if emax is not None:
            print(f"corrector {label}: c.g. cw ({cg_cw[0]:.3f}, {cg_cw[1]:.3f}) cm, c.g. ccw "
                  f"({cg_ccw[0]:.3f}, {cg_ccw[1]:.3f}) cm, E_max,syst {emax:.3f} cm")
    improvement = out["off"] / out["on"] if out.get("off") and out.get("on") else None
    failures = sum(not r["ok"] for rs in sets.values() for r in rs)
    print(f"improvement {improvement:.1f}x (target ≥ 10)" if improvement else "improvement: n/a")
    print(json.dumps({"emax_off_cm": round(out["off"], 4) if out.get("off") is not None else None,
                      "emax_on_cm": round(out["on"], 4) if out.get("on") is not None else None,
                      "improvement": round(improvement, 2) if improvement else None,
                      "runs_per_direction": args.runs, "failures": failures}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
