"""How often the competition survives each shipped fault (missions/faults/*.yaml).

For each file, one sweep of the competition mission on the default robot and
field (`istallion sweep missions/competition.yaml -n N --faults FILE`), plus a
sweep without faults on the same seeds as the baseline. Every file's fault
strikes every trial once (mixed.yaml: each kind in a third of the trials, so
its row counts the trials with at least one fault). A trial succeeds as
`istallion sweep` judges it: the tree succeeded and every objective was met.
Prints a table (success rate, the commonest failure), then one JSON object
on the last line.

    .venv/bin/python benchmarks/fault_survival.py [-n 50] [--jobs 2] [--seed 1]
"""
from __future__ import annotations

import argparse
import glob
import json
import os
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, REPO)
MISSION = os.path.join(REPO, "missions", "competition.yaml")

from _sweep import sweep_json  # noqa: E402


def sweep(n: int, jobs: int, seed: int, faults: str | None, out: str) -> dict:
    """One sweep of the competition, with the faults of a file or none; its sweep.json."""
    return sweep_json([MISSION, "-n", str(n), "--jobs", str(jobs), "--seed", str(seed)]
                      + (["--faults", faults] if faults else []), out)


def row(name: str, s: dict) -> dict:
    reasons = s["failure_reasons"]
    struck = sum(1 for r in s["records"] if r.get("faults")) if "by_fault" in s else None
    return {"fault": name, "trials": s["trials"], "struck": struck, "successes": s["successes"],
            "success_rate": s["success_rate"], "top_failure": next(iter(reasons), "")}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("-n", type=int, default=50, help="trials per fault (default 50)")
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args()
    files = sorted(glob.glob(os.path.join(REPO, "missions", "faults", "*.yaml")))
    rows = []
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        rows.append(row("none (baseline)", sweep(a.n, a.jobs, a.seed, None, os.path.join(tmp, "none"))))
        for path in files:
            name = os.path.splitext(os.path.basename(path))[0]
            rows.append(row(name, sweep(a.n, a.jobs, a.seed, path, os.path.join(tmp, name))))
            print(f"  {name}: {rows[-1]['successes']}/{rows[-1]['trials']}", file=sys.stderr)
    print(f"{'fault':<22}{'struck':>8}{'success':>10}  commonest failure")
    for r in rows:
        struck = "-" if r["struck"] is None else str(r["struck"])
        print(f"{r['fault']:<22}{struck:>8}{100 * r['success_rate']:>9.0f}%  {r['top_failure'][:90]}")
    print(json.dumps({"trials_per_fault": a.n, "seed": a.seed, "wall_s": round(time.perf_counter() - t0, 1),
                      "rows": rows}))


if __name__ == "__main__":
    main()
