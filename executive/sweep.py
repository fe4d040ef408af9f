"""Monte Carlo sweeps: N randomized simulated trials in parallel processes.

Trial i runs with seed S+i. The driver declares what a randomized trial
changes (`SWEEP_SETTINGS`, e.g. the simulator's `randomize: true`: start
corner, pose error, obstacle layout, launch point and target, noise), so the
engine stays ignorant of worlds. Every trial is reproducible on its own with
the command recorded for it.
"""
from __future__ import annotations

import json
import math
import os
import sys
import time
from dataclasses import dataclass

from .errors import IStallionError


@dataclass(frozen=True)
class TrialSpec:
    mission: str
    robot: str
    seed: int
    overrides: dict
    field: str | None = None
    trace_dir: str | None = None
    # ground-truth checks: a tree that succeeds while the robot is lost, or
    # hits nothing, is not a successful trial
    max_error_cm: float | None = 5.0
    min_hits: int = 0


def run_trial(spec: TrialSpec) -> dict:
    """One simulated run; returns its record (runs in a worker process)."""
    from .config import load_robot_config
    from .geometry import pose_error
    from .mission import load_mission
    from .registry import default_registry
    from .runtime import Runner

    registry = default_registry()
    mission = load_mission(spec.mission, registry)
    config = load_robot_config(spec.robot, registry)
    overrides = {role: dict(v) for role, v in spec.overrides.items()}
    overrides.setdefault("driver", {})["seed"] = spec.seed
    if spec.field:
        overrides["driver"]["field"] = spec.field
    trace = os.path.join(spec.trace_dir, f"trial_{spec.seed}.jsonl") if spec.trace_dir else None
    t0 = time.perf_counter()
    result = Runner(mission, config, trace_path=trace, overrides=overrides, seed=spec.seed).run()
    rec = {"seed": spec.seed, "success": result.success, "status": result.status, "reason": result.reason,
           "sim_time_s": result.sim_time_s, "wall_time_s": round(time.perf_counter() - t0, 3),
           "pose_true": result.pose_true, "pose_est": result.pose_est,
           "shots": result.stats.get("shots", 0), "hits": result.stats.get("hits", 0),
           "collisions": result.stats.get("collisions", 0), "world": result.stats.get("world")}
    err = pose_error(result.pose_true, result.pose_est)
    if err:
        rec["pos_error_cm"], rec["head_error_deg"] = err
    rec["tree_success"] = result.success
    if result.success:
        problems = []
        if spec.max_error_cm is not None and rec.get("pos_error_cm") is not None \
                and rec["pos_error_cm"] > spec.max_error_cm:
            problems.append(f"the estimate ended {rec['pos_error_cm']:.1f} cm from the truth "
                            f"(> {spec.max_error_cm:g} cm; collisions: {rec['collisions']})")
        if rec["hits"] < spec.min_hits:
            problems.append(f"{rec['hits']} hit(s) of {rec['shots']} shot(s) (< {spec.min_hits})")
        if problems:
            rec["success"] = False
            rec["reason"] = "tree succeeded but " + "; ".join(problems)
    loc = result.localization or {}
    err = pose_error(loc.get("pose_true"), loc.get("pose_est"))
    if err:
        rec["loc_pos_error_cm"], rec["loc_head_error_deg"] = err
    return rec


def percentiles(values: list[float]) -> dict:
    if not values:
        return {"p50": None, "p95": None, "max": None, "n": 0}
    import numpy as np

    a = np.asarray(values, dtype=float)
    return {"p50": round(float(np.percentile(a, 50)), 4), "p95": round(float(np.percentile(a, 95)), 4),
            "max": round(float(a.max()), 4), "mean": round(float(a.mean()), 4), "n": int(a.size)}


def summarize(mission_name: str, records: list[dict], wall_s: float, jobs: int, command: str) -> dict:
    records = sorted(records, key=lambda r: r["seed"])
    ok = [r for r in records if r["success"]]
    out = {"mission": mission_name, "trials": len(records), "successes": len(ok),
           "success_rate": round(len(ok) / len(records), 4) if records else 0.0,
           "jobs": jobs, "wall_time_s": round(wall_s, 2),
           "errors": {}, "failures": [], "records": records}
    for key in ("pos_error_cm", "head_error_deg", "loc_pos_error_cm", "loc_head_error_deg"):
        vals = [r[key] for r in records if r.get(key) is not None]
        if vals:
            out["errors"][key] = percentiles(vals)
    reasons: dict[str, int] = {}
    for r in records:
        if not r["success"]:
            reasons[r["reason"]] = reasons.get(r["reason"], 0) + 1
            out["failures"].append({"seed": r["seed"], "reason": r["reason"],
                                    "reproduce": f"{command} --seed {r['seed']}"})
    out["failure_reasons"] = dict(sorted(reasons.items(), key=lambda kv: -kv[1]))
    return out


def run_sweep(specs: list[TrialSpec], jobs: int, scheduler: str | None = None, progress: bool = True,
              records: list | None = None):
    """Run every trial; returns the records (order of completion). Pass `records` to
    keep what finished when the sweep is interrupted."""
    records = [] if records is None else records
    bar = _progress(len(specs), progress)
    if scheduler:
        try:
            from dask.distributed import Client, as_completed
        except ImportError:
            raise IStallionError("--scheduler needs the dask extra: pip install 'istallion[dask]'") from None
        try:
            client = Client(scheduler, timeout=5)
        except Exception as exc:
            raise IStallionError(f"--scheduler {scheduler}: cannot connect: {exc}") from None
        try:
            futures = client.map(run_trial, specs, pure=False)
            for fut in as_completed(futures):
                records.append(fut.result())
                bar.update(1)
        finally:
            client.close()
    elif jobs <= 1:
        for spec in specs:
            records.append(run_trial(spec))
            bar.update(1)
    else:
        import multiprocessing as mp

        from .registry import default_registry

        default_registry()  # load the plugins once: forked workers inherit them, ready to run
        ctx = mp.get_context("fork" if sys.platform.startswith("linux") else "spawn")
        with ctx.Pool(jobs) as pool:
            for rec in pool.imap_unordered(run_trial, specs, chunksize=1):
                records.append(rec)
                bar.update(1)
    bar.close()
    return records


def _progress(total: int, enabled: bool):
    try:
        from tqdm import tqdm

        return tqdm(total=total, disable=not enabled, unit="trial", file=sys.stderr, dynamic_ncols=True)
    except ImportError:  # pragma: no cover
        class _Null:
            def update(self, n):
                pass

            def close(self):
                pass

        return _Null()


def print_table(s: dict) -> None:
    print(f"{s['mission']}: {s['successes']}/{s['trials']} succeeded "
          f"({100 * s['success_rate']:.1f} %) in {s['wall_time_s']:.1f} s with {s['jobs']} job(s)")
    names = {"pos_error_cm": "final position error (cm)", "head_error_deg": "final heading error (°)",
             "loc_pos_error_cm": "localization position error (cm)",
             "loc_head_error_deg": "localization heading error (°)"}
    if s["errors"]:
        print(f"  {'':<36}{'p50':>9}{'p95':>9}{'max':>9}")
        for key, p in s["errors"].items():
            print(f"  {names[key]:<36}{p['p50']:>9.3f}{p['p95']:>9.3f}{p['max']:>9.3f}")
    for reason, n in s["failure_reasons"].items():
        print(f"  failed ×{n}: {reason}")


def plot_sweep(s: dict, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    recs = s["records"]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8))
    for ax, key, label in ((axes[0], "pos_error_cm", "final position error (cm)"),
                           (axes[1], "head_error_deg", "final heading error (°)")):
        ok = [r[key] for r in recs if r.get(key) is not None and r["success"]]
        bad = [r[key] for r in recs if r.get(key) is not None and not r["success"]]
        # the range of the successful trials: one lost robot must not squash the rest
        # into a single bar; values beyond it are piled in the last bin and named
        top = max(ok) * 1.25 if ok and max(ok) > 0 else max(bad or [1.0])
        beyond = [v for v in ok + bad if v > top]
        clip = lambda vs: [min(v, top) for v in vs]  # noqa: E731
        ax.hist([clip(ok), clip(bad)], bins=30, range=(0, top), stacked=True,
                color=["tab:blue", "tab:red"], label=["success", "failure"])
        p = s["errors"].get(key)
        if p:
            ax.axvline(p["p95"], color="k", ls="--", lw=1, label=f"p95 {p['p95']:.2f}")
        if beyond:
            ax.text(0.98, 0.6, f"{len(beyond)} beyond {top:.2f}\n(max {max(beyond):.1f}) in the last bin",
                    transform=ax.transAxes, ha="right", color="tab:red", fontsize=9)
        ax.set_xlabel(label)
        ax.set_ylabel("trials")
        ax.legend()
    ax = axes[2]
    ok = [r for r in recs if r["success"] and r.get("pose_true")]
    bad = [r for r in recs if not r["success"] and r.get("pose_true")]
    ax.scatter([r["pose_true"]["x_cm"] for r in ok], [r["pose_true"]["y_cm"] for r in ok], s=8,
               color="tab:blue", alpha=0.4, label="success: end pose")
    for r in bad:
        x, y, th = r["pose_true"]["x_cm"], r["pose_true"]["y_cm"], math.radians(r["pose_true"]["theta_deg"])
        ax.annotate("", xy=(x + 12 * math.sin(th), y + 12 * math.cos(th)), xytext=(x, y),
                    arrowprops={"arrowstyle": "->", "color": "tab:red"})
        ax.text(x, y, str(r["seed"]), fontsize=7, color="tab:red")
    ax.scatter([r["pose_true"]["x_cm"] for r in bad], [r["pose_true"]["y_cm"] for r in bad], s=20,
               color="tab:red", marker="x", label=f"failure ({len(bad)}): end pose, seed")
    ax.set_aspect("equal")
    ax.set_xlabel("x (cm)")
    ax.set_ylabel("y (cm)")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title("end poses (true)")
    fig.suptitle(f"{s['mission']}: {s['successes']}/{s['trials']} succeeded")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def write_sweep(s: dict, out: str) -> list[str]:
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, "sweep.json")
    with open(path, "w", encoding="utf-8") as fh:
        json.dump(s, fh, indent=1, sort_keys=True)
        fh.write("\n")
    png = os.path.join(out, "sweep.png")
    plot_sweep(s, png)
    return [path, png]
