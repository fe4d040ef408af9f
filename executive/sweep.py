"""Monte Carlo sweeps: N simulated trials in parallel processes.

Trial i runs with seed S+i. A randomized sweep (`--randomize`, the default
without `--field`) applies what the driver declares a randomized trial
changes (`SWEEP_SETTINGS`, e.g. the simulator's `randomize: true`: start
corner, pose error, obstacle layout, launch point and target), under the
user's `--set`, so the engine stays ignorant of worlds; on a given field the
seed varies only what the field leaves random. Every trial is reproducible
on its own with the command recorded for it. The picture is drawn from plain
data only: each record carries the driver's `layout()`.
"""
from __future__ import annotations

import json
import math
import os
import shutil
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
    # the sweep's folder: trial traces go to SWEEP_DIR/trials/<seed>/trace.jsonl (None: no trace)
    trace_dir: str | None = None
    keep_traces: bool = False  # keep every trial's trace, not only the failed trials' ones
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
    trace = os.path.join(spec.trace_dir, trial_trace(spec.seed)) if spec.trace_dir else None
    if trace:
        os.makedirs(os.path.dirname(trace), exist_ok=True)
    t0 = time.perf_counter()
    runner = Runner(mission, config, trace_path=trace, overrides=overrides, seed=spec.seed)
    result = runner.run()
    simulator = runner.robot.simulator if runner.robot is not None else None
    rec = {"seed": spec.seed, "success": result.success, "status": result.status, "reason": result.reason,
           "sim_time_s": result.sim_time_s, "wall_time_s": round(time.perf_counter() - t0, 3),
           "pose_true": result.pose_true, "pose_est": result.pose_est,
           "shots": result.stats.get("shots", 0), "hits": result.stats.get("hits", 0),
           "collisions": result.stats.get("collisions", 0), "world": result.stats.get("world"),
           # the field as plain data, for the end-pose picture
           "layout": simulator.layout() if simulator is not None else {}}
    err = pose_error(result.pose_true, result.pose_est)
    if err:
        rec["pos_error_cm"], rec["head_error_deg"] = err
    # what `istallion sim` says of the same run; success and reason add the sweep's truth checks
    rec["tree_success"], rec["tree_reason"] = result.success, result.reason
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
    _keep_or_drop_trace(spec, rec, trace)
    return rec


def trial_trace(seed: int) -> str:
    """Where a sweep keeps a trial's trace, relative to its folder (what `istallion monitor
    SWEEP_DIR` reads)."""
    return f"trials/{int(seed)}/trace.jsonl"


def _keep_or_drop_trace(spec: TrialSpec, rec: dict, trace: str | None) -> None:
    """A failed trial's trace stays (every trial's with keep_traces); the record says which."""
    keep = trace is not None and (spec.keep_traces or not rec["success"])
    rec["trace_kept"] = keep
    rec["trace"] = trial_trace(spec.seed) if keep else None
    if trace is not None and not keep:
        shutil.rmtree(os.path.dirname(trace), ignore_errors=True)


def prune_traces(folder: str, records: list[dict]) -> None:
    """Remove SWEEP_DIR/trials/* that no record kept: an older sweep's, or an interrupted trial's."""
    trials = os.path.join(folder, "trials")
    if not os.path.isdir(trials):
        return
    kept = {str(r["seed"]) for r in records if r.get("trace_kept")}
    for name in os.listdir(trials):
        if name not in kept:
            shutil.rmtree(os.path.join(trials, name), ignore_errors=True)
    if not kept:
        shutil.rmtree(trials, ignore_errors=True)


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
                                    "reproduce": f"{command} --seed {int(r['seed'])}"})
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

    fig = sweep_figure(s)
    fig.savefig(path, dpi=90)
    plt.close(fig)


def sweep_figure(s: dict):
    """The sweep's picture: the position and heading error distributions, and the true
    end poses on the field (drawn from each record's plain `layout`)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    recs = s["records"]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8), gridspec_kw={"width_ratios": [1, 1, 1.05]})
    for ax, key, label in ((axes[0], "pos_error_cm", "final position error (cm)"),
                           (axes[1], "head_error_deg", "final heading error (°)")):
        _error_histogram(ax, recs, key, label, s["errors"].get(key))
    _end_poses(axes[2], recs)
    fig.suptitle(f"{s['mission']}: {s['successes']}/{s['trials']} succeeded")
    fig.tight_layout()
    return fig


def _bins(n: int) -> int:
    """As many bins as the data can fill: 5 for 10 trials, 15 for 200, 32 for 1,000."""
    return int(min(40, max(5, math.ceil(math.sqrt(n)))))


def _error_histogram(ax, recs: list, key: str, label: str, p: dict | None) -> None:
    """Successes and failures stacked, counted in whole trials, on the successes' range:
    one lost robot must not squash the rest into a single bar; values beyond the range
    are piled in the last bin and named."""
    from matplotlib.ticker import MaxNLocator

    ok = [r[key] for r in recs if r.get(key) is not None and r["success"]]
    bad = [r[key] for r in recs if r.get(key) is not None and not r["success"]]
    ax.set_xlabel(label)
    ax.set_ylabel("trials")
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    if not ok and not bad:
        ax.text(0.5, 0.5, "no estimate to compare with the truth", transform=ax.transAxes, ha="center")
        return
    lo, top = min(ok + bad), max(ok or bad)  # failures beyond the successes' range are piled
    if top - lo < 1e-9:  # every trial the same: a small range around it
        lo, top = lo - max(0.5, 0.1 * abs(lo)), top + max(0.5, 0.1 * abs(top))
    else:
        top += 0.05 * (top - lo)
        lo = 0.0 if lo < 0.3 * top else lo - 0.05 * (top - lo)
    lo = max(lo, 0.0) if min(ok + bad) >= 0 else lo
    beyond = [v for v in ok + bad if v > top]
    clip = lambda vs: [min(max(v, lo), top) for v in vs]  # noqa: E731
    data = [(clip(vs), colour, f"{name} ({len(vs)})") for vs, colour, name in
            ((ok, "tab:blue", "success"), (bad, "tab:red", "failure")) if vs]
    counts, _, _ = ax.hist([d[0] for d in data], bins=_bins(len(ok) + len(bad)), range=(lo, top),
                           stacked=True, color=[d[1] for d in data], label=[d[2] for d in data])
    ax.set_ylim(0, max(1.0, float(counts.max())) * 1.45)  # headroom: the legend sits above the bars
    if p and lo <= p["p95"] <= top:
        ax.axvline(p["p95"], color="k", ls="--", lw=1, label=f"p95 {p['p95']:.2f}")
    elif p:
        ax.plot([], [], " ", label=f"p95 {p['p95']:.2f} (off the range)")
    if beyond:  # said in the legend, which finds a place clear of the bars
        ax.plot([], [], " ", label=f"{len(beyond)} beyond {top:.2f} (max {max(beyond):.1f}): in the last bin")
    ax.legend(fontsize=8, loc="best")


# at most this many failed trials get their seed written and their obstacles drawn
_LABELLED_FAILURES = 30


def _end_poses(ax, recs: list) -> None:
    """The true end poses on the field: successes as dots, failures as crosses (with their
    heading and seed while there are few enough to read)."""
    ok = [r for r in recs if r["success"] and r.get("pose_true")]
    bad = [r for r in recs if not r["success"] and r.get("pose_true")]
    title = _draw_layouts(ax, recs, bad)
    dot = 30 if len(recs) <= 50 else 10
    if ok:
        ax.scatter([r["pose_true"]["x_cm"] for r in ok], [r["pose_true"]["y_cm"] for r in ok], s=dot,
                   color="tab:blue", alpha=0.6 if len(ok) <= 50 else 0.3, zorder=3,
                   label=f"success ({len(ok)}): end pose")
    labelled = len(bad) <= _LABELLED_FAILURES
    for r in bad if labelled else []:  # the heading and the seed, while they stay readable
        x, y, th = r["pose_true"]["x_cm"], r["pose_true"]["y_cm"], math.radians(r["pose_true"]["theta_deg"])
        ax.annotate("", xy=(x + 15 * math.sin(th), y + 15 * math.cos(th)), xytext=(x, y), zorder=4,
                    arrowprops={"arrowstyle": "->", "color": "tab:red"})
        ax.text(x + 4, y + 4, str(r["seed"]), fontsize=7, color="tab:red", zorder=4)
    if bad:
        ax.scatter([r["pose_true"]["x_cm"] for r in bad], [r["pose_true"]["y_cm"] for r in bad], s=24,
                   color="tab:red", marker="x", zorder=4,
                   label=f"failure ({len(bad)}): end pose" + (", heading, seed" if labelled else ""))
    ax.set_aspect("equal")
    ax.set_xlabel("x (cm)")
    ax.set_ylabel("y (cm)")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2, fontsize=8, frameon=False)
    ax.set_title(title, fontsize=10)


def _draw_layouts(ax, recs: list, bad: list) -> str:
    """The field outline and gridlines; a fixed field's obstacles and targets, or with random
    layouts each failed trial's obstacles, faintly. Returns the panel's title."""
    from matplotlib.patches import Circle, Polygon, Rectangle

    layouts = [r.get("layout") or {} for r in recs]
    known = [lay for lay in layouts if lay.get("size_cm")]
    if not known:
        return "end poses (true)"
    w, h = known[0]["size_cm"]
    ax.add_patch(Rectangle((0, 0), w, h, fill=False, color="k", lw=1.5, gid="field"))
    tile = known[0].get("tile_cm")
    if tile:
        ax.vlines([k * tile for k in range(1, int(w / tile + 1e-6))], 0, h, color="0.88", lw=0.6, zorder=0)
        ax.hlines([k * tile for k in range(1, int(h / tile + 1e-6))], 0, w, color="0.88", lw=0.6, zorder=0)
    margin = 0.03 * max(w, h)
    ax.set_xlim(-margin, w + margin)
    ax.set_ylim(-margin, h + margin)
    fixed = len(known) == len(layouts) and all(lay == known[0] for lay in known)
    shown = [known[0]] if fixed else [r["layout"] for r in bad[:_LABELLED_FAILURES] if r.get("layout")]
    style = {"color": "0.45", "alpha": 0.9} if fixed else {"color": "tab:red", "alpha": 0.18}
    for lay in shown:
        for ob in lay.get("obstacles", []):
            shape = (Circle(ob["circle"][:2], ob["circle"][2]) if "circle" in ob
                     else Polygon(ob["polygon"], closed=True))
            shape.set(gid="obstacle", lw=0, zorder=1, **style)
            ax.add_patch(shape)
        if fixed:
            for x, y, r in lay.get("targets", []):
                ax.add_patch(Circle((x, y), r, fill=False, color="tab:green", lw=1.5, gid="target", zorder=1))
    if fixed:
        return "end poses (true) on the field: obstacles grey, target green"
    if shown:
        return "end poses (true), random layouts: failed trials' obstacles faint red"
    return "end poses (true), random layouts"


def write_sweep(s: dict, out: str) -> list[str]:
    os.makedirs(out, exist_ok=True)
    path = os.path.join(out, "sweep.json")
    with open(path, "w", encoding="utf-8") as fh:
        json.dump(s, fh, indent=1, sort_keys=True)
        fh.write("\n")
    png = os.path.join(out, "sweep.png")
    plot_sweep(s, png)
    return [path, png]
