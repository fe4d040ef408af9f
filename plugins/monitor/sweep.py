"""A sweep folder as the monitor lists it: the trials of `sweep.json`, each with
the trace the sweep kept for it (SWEEP_DIR/trials/<seed>/trace.jsonl), if any."""
from __future__ import annotations

import json
import os

TRIAL_FIELDS = ("seed", "success", "status", "reason", "pos_error_cm", "head_error_deg", "shots", "hits",
                "collisions", "sim_time_s")


class SweepError(Exception):
    """A folder that cannot be read as a sweep: one line that says where and what."""


def trial_trace(folder: str, seed) -> str:
    """Where a sweep keeps the trace of trial `seed` (it may not be there)."""
    return os.path.join(folder, "trials", str(seed), "trace.jsonl")


def load_sweep(folder: str) -> dict:
    """{mission, trials, successes, command, trials: [{seed, success, reason, …, trace}]}; `trace`
    is the trial's page (relative URL) when its trace is there, else None."""
    path = os.path.join(folder, "sweep.json")
    try:
        with open(path, encoding="utf-8") as fh:
            s = json.load(fh)
    except FileNotFoundError:
        raise SweepError(f"{folder}: no sweep.json: not a sweep folder") from None
    except json.JSONDecodeError as exc:
        raise SweepError(f"{path}:{exc.lineno}:{exc.colno}: not JSON ({exc.msg})") from None
    except OSError as exc:
        raise SweepError(f"{path}: cannot read: {exc.strerror or exc}") from None
    records = s.get("records") if isinstance(s, dict) else None
    if not isinstance(records, list) or not all(isinstance(r, dict) and "seed" in r for r in records):
        raise SweepError(f"{path}: no \"records\" list: not a sweep summary")
    trials = []
    for r in sorted(records, key=lambda r: str(r["seed"]).zfill(12)):
        trial = {k: r.get(k) for k in TRIAL_FIELDS}
        trial["trace"] = f"trial/{r['seed']}/" if os.path.isfile(trial_trace(folder, r["seed"])) else None
        trials.append(trial)
    return {"mission": s.get("mission"), "successes": s.get("successes"), "success_rate": s.get("success_rate"),
            "command": s.get("command"), "folder": folder, "trials": trials}
