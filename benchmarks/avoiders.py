"""The three obstacle avoiders side by side on the same randomized layouts.

Each layout is a 12 x 12 field with a known start pose, a target at least
four tiles away and one to three obstacles, the first of them on the
axis-by-axis path from the start to the target (so there is something to
avoid); the others anywhere clear of the start, the target, the walls and
each other. Every avoider runs the same `go_to` on every layout with the
default robot (missions/robots/sim.yaml: segmented path, the watchful pilot,
the default simulator noise); only the obstacle_avoider differs.

A run succeeds when go_to succeeds without touching anything and the robot
truly ends within 5 cm of the target. Prints a table, then one JSON object
on the last line.

    .venv/bin/python benchmarks/avoiders.py [--layouts 200] [--jobs 2] [--seed 1]
"""
from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import os
import random
import statistics
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, REPO)

AVOIDERS = ("swap_axes", "astar", "wall_follow")
T = 30.48
N = 12
MAX_TIME_S = 240.0
SUCCESS_CM = 5.0


# --- layouts ---------------------------------------------------------------------

def _clear(x, y, r, others, start, target, min_gap):
    if not (r + 2.0 <= x <= N * T - r - 2.0 and r + 2.0 <= y <= N * T - r - 2.0):
        return False
    for px, py in (start, target):
        if math.hypot(x - px, y - py) < r + 25.0:
            return False
    return all(math.hypot(x - ox, y - oy) >= r + orad + min_gap for ox, oy, orad in others)


def make_layout(rng: random.Random) -> dict:
    """One layout: start [x, y, theta] (tiles, deg), target [x, y] (tiles), obstacles (field syntax)."""
    while True:
        si, sj, ti, tj = (rng.randrange(1, N - 1) for _ in range(4))
        if abs(ti - si) + abs(tj - sj) >= 4:
            break
    start = ((si + 0.5) * T + rng.uniform(-5, 5), (sj + 0.5) * T + rng.uniform(-5, 5))
    target = ((ti + 0.5) * T + rng.uniform(-5, 5), (tj + 0.5) * T + rng.uniform(-5, 5))
    theta = rng.uniform(0.0, 360.0)
    obstacles, placed = [], []
    count = rng.randint(1, 3)
    tries = 0
    while len(obstacles) < count and tries < 2000:
        tries += 1
        box = rng.random() < 0.5
        r = rng.uniform(8.0, 12.5) if box else rng.uniform(5.0, 10.0)   # half size / radius
        if not obstacles:  # the first one on the xy axis path: along x, then along y
            s = rng.uniform(0.3, 0.7)
            if rng.random() < 0.5 and abs(target[0] - start[0]) > 3 * r:
                x, y = start[0] + s * (target[0] - start[0]), start[1] + rng.gauss(0.0, 4.0)
            else:
                x, y = target[0] + rng.gauss(0.0, 4.0), start[1] + s * (target[1] - start[1])
        else:
            x, y = rng.uniform(0.0, N * T), rng.uniform(0.0, N * T)
        reach = r * math.sqrt(2.0) if box else r
        if not _clear(x, y, reach, placed, start, target, min_gap=25.0):
            continue
        placed.append((x, y, reach))
        if box:
            obstacles.append({"box": {"center": [round(x / T, 4), round(y / T, 4)],
                                      "size_cm": [round(2 * r, 2), round(2 * r, 2)],
                                      "angle_deg": round(rng.uniform(0.0, 90.0), 1)}})
        else:
            obstacles.append({"cylinder": {"center": [round(x / T, 4), round(y / T, 4)],
                                           "radius_cm": round(r, 2)}})
    return {"start": [round(start[0] / T, 4), round(start[1] / T, 4), round(theta, 2)],
            "target": [round(target[0] / T, 4), round(target[1] / T, 4)], "obstacles": obstacles}


def field_yaml(layout: dict) -> str:
    s = layout["start"]
    lines = ["field:", f"  size_tiles: [{N}, {N}]", f"  start: {{pose: [{s[0]}, {s[1]}, {s[2]}], error_cm: 0}}",
             "  obstacles:"]
    lines += [f"    - {json.dumps(ob)}" for ob in layout["obstacles"]]
    lines += ["  targets: []"]
    return "\n".join(lines) + "\n"


# --- one run -----------------------------------------------------------------------

def run_one(job: tuple) -> dict:
    index, layout, avoider, seed, workdir = job
    from py_trees.blackboard import Blackboard

    from executive import load_file
    from executive.config import robot_config_from_dict
    from executive.mission import load_mission
    from executive.registry import default_registry
    from executive.runtime import Runner
    from executive.yamlsrc import plain

    registry = default_registry()
    field = os.path.join(workdir, f"field_{index}.yaml")
    if not os.path.exists(field):
        with open(field + ".tmp", "w") as fh:
            fh.write(field_yaml(layout))
        os.replace(field + ".tmp", field)
    mission_path = os.path.join(workdir, f"go_{index}.yaml")
    if not os.path.exists(mission_path):
        tx, ty = layout["target"]
        with open(mission_path + ".tmp", "w") as fh:
            fh.write(f"mission: avoid_{index}\nroot:\n  go_to: {{target: [{tx}, {ty}]}}\n")
        os.replace(mission_path + ".tmp", mission_path)
    data = plain(load_file(os.path.join(REPO, "missions", "robots", "sim.yaml")))
    sx, sy, theta = layout["start"]
    data["modules"]["odometer"] = {"use": "midpoint", "start_pose": [sx * T, sy * T, theta]}
    data["modules"]["obstacle_avoider"] = {"use": avoider}
    config = robot_config_from_dict(data, registry)
    mission = load_mission(mission_path, registry)
    Blackboard.clear()
    runner = Runner(mission, config, seed=seed, max_time_s=MAX_TIME_S,
                    overrides={"driver": {"field": field, "seed": seed}})
    result = runner.run()
    truth = result.pose_true
    miss = math.hypot(truth["x_cm"] - layout["target"][0] * T, truth["y_cm"] - layout["target"][1] * T)
    collisions = result.stats.get("collisions", 0)
    ok = result.status == "SUCCESS" and collisions == 0 and miss < SUCCESS_CM
    return {"layout": index, "avoider": avoider, "success": ok, "status": result.status,
            "sim_time_s": result.sim_time_s, "collisions": collisions, "miss_cm": round(miss, 2),
            "wall_s": round(result.wall_time_s, 3)}


# --- the table ------------------------------------------------------------------------

def summarise(records: list[dict], layouts: int) -> dict:
    out = {}
    for av in AVOIDERS:
        mine = [r for r in records if r["avoider"] == av]
        good = [r for r in mine if r["success"]]
        reached = [r for r in mine if r["status"] == "SUCCESS"]
        out[av] = {
            "runs": len(mine),
            "success_rate": round(len(good) / len(mine), 4) if mine else 0.0,
            "mean_time_s": round(statistics.mean(r["sim_time_s"] for r in good), 2) if good else None,
            "reported_success_rate": round(len(reached) / len(mine), 4) if mine else 0.0,
            "runs_with_collisions": sum(1 for r in mine if r["collisions"]),
            "failed_cleanly": sum(1 for r in mine if r["status"] == "FAILURE" and not r["collisions"]),
        }
    solved_by_all = sum(1 for i in range(layouts)
                        if all(any(r["layout"] == i and r["avoider"] == av and r["success"] for r in records)
                               for av in AVOIDERS))
    both = [i for i in range(layouts)
            if all(any(r["layout"] == i and r["avoider"] == av and r["success"] for r in records)
                   for av in AVOIDERS)]
    for av in AVOIDERS:  # like for like: the layouts every avoider solved
        times = [r["sim_time_s"] for r in records if r["avoider"] == av and r["layout"] in both]
        out[av]["mean_time_common_s"] = round(statistics.mean(times), 2) if times else None
    out["_layouts_solved_by_all"] = solved_by_all
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--layouts", type=int, default=200)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    rng = random.Random(args.seed)
    layouts = [make_layout(rng) for _ in range(args.layouts)]
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="avoiders-") as workdir:
        jobs = [(i, layout, av, args.seed * 1000 + i, workdir)
                for i, layout in enumerate(layouts) for av in AVOIDERS]
        with multiprocessing.get_context("spawn").Pool(args.jobs) as pool:
            records = pool.map(run_one, jobs, chunksize=4)
    wall = time.perf_counter() - t0
    table = summarise(records, len(layouts))
    print(f"{len(layouts)} layouts x {len(AVOIDERS)} avoiders, {args.jobs} workers, {wall:.1f} s wall")
    print(f"success: go_to succeeds, no collision, true stop within {SUCCESS_CM:g} cm of the target")
    print()
    print(f"{'avoider':<12} {'success':>8} {'mean time':>10} {'time (common)':>14} {'said ok':>8} "
          f"{'collided':>9} {'failed clean':>13}")
    for av in AVOIDERS:
        row = table[av]
        mean = f"{row['mean_time_s']:.1f} s" if row["mean_time_s"] is not None else "-"
        common = f"{row['mean_time_common_s']:.1f} s" if row["mean_time_common_s"] is not None else "-"
        print(f"{av:<12} {row['success_rate']:>8.1%} {mean:>10} {common:>14} {row['reported_success_rate']:>8.1%} "
              f"{row['runs_with_collisions']:>9} {row['failed_cleanly']:>13}")
    print(f"\nlayouts every avoider solved: {table['_layouts_solved_by_all']} (their mean times: 'time (common)')")
    result = {"layouts": len(layouts), "seed": args.seed, "jobs": args.jobs, "wall_s": round(wall, 1)}
    result.update({av: {k: table[av][k] for k in ("success_rate", "mean_time_s", "mean_time_common_s",
                                                  "runs_with_collisions")} for av in AVOIDERS})
    print(json.dumps(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
