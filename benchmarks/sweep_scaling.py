"""Sweep throughput: the competition mission over randomized layouts.

1. N trials (default 1000) with 2 jobs: wall time (target <= 90 s on 2 cores),
   success rate (target >= 99 %; success = the tree succeeded, the final
   estimate is within 5 cm of the truth, >= 1 hit), final position error at the start corner
   (target p95 <= 2 cm), and the failures explained.
2. The first M trials (default 100) with 1 job and with 2 jobs: speed-up
   (target >= 1.9).
3. Per-trial start-up: in this process, the time from a trial's start (run_trial)
   to its first control cycle (loading the files, building the robot, the world
   and the tree), over the first K trials (default 20), and its share of a trial.
4. What keeps 2 jobs under 2x (Amdahl's serial part), from the N-trial run, in CPU time
   where it can be (so a busy machine changes it little): the main process's CPU per
   trial (receiving, progress), the bytes a trial sends back, how often a worker had
   to wait for its next trial, the start-up in the workers (their first trial, which
   imports and loads the files, and the others), and the serial part after the last
   trial (summary, sweep.json, sweep.png; the picture's imports, which `istallion sweep`
   does while the last trials run).
Prints tables, then {"trials", "wall_2jobs_s", "success_rate", "pos_p95_cm", "home_p95_cm",
"speedup_trials", "wall_1job_s", "wall_2jobs_m_s", "speedup_2_vs_1", "startup_ms", "startup_share",
"trial_ms", "main_cpu_ms_per_trial", "bytes_per_trial", "worker_waits_per_trial",
"worker_startup_ms", "worker_first_trial_startup_ms", "after_cpu_ms", "plot_import_cpu_ms"}.
"""
from __future__ import annotations

import argparse
import json
import os
import pickle
import resource
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from executive import Pose, corner_transform  # noqa: E402
import executive.runtime as runtime  # noqa: E402
import executive.sweep as sweep  # noqa: E402
from executive.registry import default_registry  # noqa: E402
from executive.sweep import (TrialSpec, percentiles, prepare_plot, print_table, run_sweep, run_trial,  # noqa: E402
                             summarize, write_sweep)

MISSION = os.path.join(ROOT, "missions", "competition.yaml")
ROBOT = os.path.join(ROOT, "missions", "robots", "sim.yaml")


def specs(n: int, seed: int = 1):
    # a competition trial succeeds when the tree does, the robot is where it believes
    # (within 5 cm at the end) and at least one ball hit the target
    return [TrialSpec(MISSION, ROBOT, seed + i, {"driver": {"randomize": True}}, max_error_cm=5.0, min_hits=1)
            for i in range(n)]


def timed(n: int, jobs: int):
    t0 = time.perf_counter()
    records = run_sweep(specs(n), jobs, progress=False)
    return records, time.perf_counter() - t0


def _cpu_s(who=resource.RUSAGE_SELF) -> float:
    r = resource.getrusage(who)
    return r.ru_utime + r.ru_stime


def probed(n: int, jobs: int):
    """timed(), with each trial measured where it runs (forked workers inherit the wrapper):
    its start-up (CPU), its record's size, its worker's voluntary context switches; and this
    process's CPU over the sweep, the plugins loaded before. Returns (records, wall s, probes,
    main CPU s)."""
    default_registry()
    real, cycle = sweep.run_trial, runtime.Runner._cycle
    first: list[float] = []

    def first_cycle(self):
        first.append(time.process_time())
        self._cycle = cycle.__get__(self)  # the other cycles are not wrapped
        return cycle(self)

    def trial(spec):
        first.clear()
        waits, t0 = resource.getrusage(resource.RUSAGE_SELF).ru_nvcsw, time.process_time()
        rec = real(spec)
        rec["_probe"] = {"pid": os.getpid(), "startup_s": first[0] - t0 if first else 0.0,
                         "bytes": len(pickle.dumps(("done", rec))), "waits_before": waits,
                         "waits_after": resource.getrusage(resource.RUSAGE_SELF).ru_nvcsw}
        return rec

    sweep.run_trial, runtime.Runner._cycle = trial, first_cycle
    try:
        cpu = _cpu_s()
        records, wall = timed(n, jobs)
        cpu = _cpu_s() - cpu
    finally:
        sweep.run_trial, runtime.Runner._cycle = real, cycle
    return records, wall, [r.pop("_probe") for r in records], cpu


def overheads(probes: list[dict], n: int, main_cpu_s: float) -> dict:
    """The per-trial figures of probed(): a worker's first trial (imports, files) apart."""
    by_worker: dict[int, list] = {}
    for p in probes:  # records come in the order they finished: each worker's in its order
        by_worker.setdefault(p["pid"], []).append(p)
    firsts = [ps[0] for ps in by_worker.values()]
    rest = [p for ps in by_worker.values() for p in ps[1:]]
    # waits between two trials of a worker: blocked reading its next one from the main process
    waits = sum(b["waits_before"] - a["waits_after"] for ps in by_worker.values() for a, b in zip(ps, ps[1:]))
    return {"main_cpu_ms_per_trial": round(main_cpu_s / n * 1e3, 3),
            "bytes_per_trial": round(sum(p["bytes"] for p in probes) / len(probes)),
            "worker_waits_per_trial": round(waits / max(1, len(rest)), 3),
            "worker_startup_ms": round(sum(p["startup_s"] for p in rest) / max(1, len(rest)) * 1e3, 2),
            "worker_first_trial_startup_ms": round(sum(p["startup_s"] for p in firsts) / len(firsts) * 1e3, 1)}


def _positive(text: str) -> int:
    if not text.isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"a whole number >= 1, got '{text}'")
    return int(text)


def startup(k: int) -> tuple[float, float]:
    """(mean ms from a trial's start to its first control cycle, mean ms of a whole trial),
    over k trials run one after the other in this process (after one to warm up)."""
    original = runtime.Runner._cycle
    first: list[float] = []

    def cycle(self):
        if len(first) < len(starts):
            first.append(time.perf_counter())
        return original(self)

    starts, ends = [], []
    run_trial(specs(1)[0])
    runtime.Runner._cycle = cycle
    try:
        for spec in specs(k, seed=1001):
            starts.append(time.perf_counter())
            run_trial(spec)
            ends.append(time.perf_counter())
    finally:
        runtime.Runner._cycle = original
    return (sum(f - s for f, s in zip(first, starts)) / k * 1e3, sum(e - s for e, s in zip(ends, starts)) / k * 1e3)


def print_overheads(o: dict, n: int) -> None:
    print(f"\nwhat keeps 2 jobs under 2x, over the {n} trials with 2 jobs:")
    print(f"  main process: {o['main_cpu_ms_per_trial']:.2f} ms CPU per trial (receiving, progress), "
          f"{o['bytes_per_trial']} bytes back per trial")
    print(f"  workers: waited for their next trial {o['worker_waits_per_trial']:.2f} times per trial; "
          f"start-up {o['worker_startup_ms']:.1f} ms CPU per trial, {o['worker_first_trial_startup_ms']:.0f} ms "
          f"in each worker's first (imports, files)")
    print(f"  after the last trial: {o['after_cpu_ms']} ms CPU (summary, sweep.json, sweep.png), "
          f"+ {o['plot_import_cpu_ms']} ms of the picture's imports (istallion sweep: during the last trials)")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("-n", type=_positive, default=1000, help="trials with 2 jobs")
    ap.add_argument("-m", type=_positive, default=100, help="trials for the speed-up measurement")
    ap.add_argument("-k", type=_positive, default=20, help="trials for the start-up measurement")
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "bench_sweep"))
    a = ap.parse_args()

    records, wall2, probes, main_cpu = probed(a.n, 2)
    cpu = [time.process_time()]
    prepare_plot()
    cpu.append(time.process_time())
    s = summarize("competition", records, wall2, 2, f"istallion sim {os.path.relpath(MISSION, ROOT)} "
                  f"--set driver.randomize=true")
    write_sweep(s, a.out)
    cpu.append(time.process_time())
    over = {**overheads(probes, a.n, main_cpu), "after_cpu_ms": round((cpu[2] - cpu[1]) * 1e3),
            "plot_import_cpu_ms": round((cpu[1] - cpu[0]) * 1e3)}
    print_table(s)
    for f in s["failures"]:
        print(f"  seed {f['seed']}: {f['reason']}")
    _, wall1m = timed(a.m, 1)
    _, wall2m = timed(a.m, 2)
    speedup = wall1m / wall2m
    startup_ms, trial_ms = startup(a.k)
    print(f"\n{'trials':>8}{'1 job (s)':>12}{'2 jobs (s)':>12}{'speed-up':>10}")
    print(f"{a.m:>8}{wall1m:>12.1f}{wall2m:>12.1f}{speedup:>10.2f}   (target >= 1.9)")
    print(f"{a.n} trials with 2 jobs: {wall2:.1f} s (target <= 90 s), {wall2 / a.n * 2e3:.0f} ms per trial per job")
    print(f"per-trial start-up (files, robot, world, tree; until the first cycle), {a.k} trials in one process: "
          f"{startup_ms:.1f} ms of a {trial_ms:.0f} ms trial ({startup_ms / trial_ms:.1%})")
    print_overheads(over, a.n)
    # where the robot really ended vs where return_to_start aims: the start corner's
    # crossing, one tile from each of its walls
    home = []
    for r in records:
        if r["success"] and r.get("pose_true") and r.get("world"):
            goal = corner_transform(r["world"]["start_corner"], (12, 12))(Pose(30.48, 30.48))
            home.append(Pose(**r["pose_true"]).distance_to(goal))
    hp = percentiles(home)
    print(f"true distance from the start crossing after the return (successful trials): "
          f"p50 {hp['p50']:.2f} cm, p95 {hp['p95']:.2f} cm, max {hp['max']:.2f} cm (target p95 <= 2 cm)")
    pos = s["errors"].get("pos_error_cm", {})
    print(json.dumps({"trials": a.n, "wall_2jobs_s": round(wall2, 1), "success_rate": s["success_rate"],
                      "pos_p95_cm": pos.get("p95"), "home_p95_cm": hp["p95"],
                      "speedup_trials": a.m, "wall_1job_s": round(wall1m, 2), "wall_2jobs_m_s": round(wall2m, 2),
                      "speedup_2_vs_1": round(speedup, 3), "startup_ms": round(startup_ms, 2),
                      "startup_share": round(startup_ms / trial_ms, 4), "trial_ms": round(trial_ms, 1), **over}))


if __name__ == "__main__":
    main()
