"""Monte Carlo sweeps: N simulated trials in parallel processes.

Trial i runs with seed S+i. A randomized sweep (`--randomize`, the default
without `--field`) applies what the driver declares a randomized trial
changes (`SWEEP_SETTINGS`, e.g. the simulator's `randomize: true`: start
corner, pose error, obstacle layout, launch point and target), under the
user's `--set`, so the engine stays ignorant of worlds; on a given field the
seed varies only what the field leaves random. Every trial is reproducible
on its own with the command recorded for it. The picture is drawn from plain
data only: each record carries the driver's `layout()`. One Ctrl-C or SIGTERM
stops a sweep within seconds (SweepStop): the finished trials are kept and
written, the others listed as stopped part-way or not run.
"""
from __future__ import annotations

import _thread
import json
import math
import os
import pickle
import shutil
import signal
import sys
import threading
import time
from dataclasses import dataclass

from .coverage import merge as merge_coverage, summarize as coverage_summary
from .errors import IStallionError, Stopped
from .yamlsrc import file_identity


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
    substitute: str | None = None  # substitution rules applied to the mission (executive/substitute.py)
    substitute_as: str | None = None  # that file as the command line gave it: the trace names it so
    faults: str | None = None  # a faults file: each trial draws its faults (executive/faults.py)
    # a trial is judged by the mission's objectives (executive/objectives.py): max_error_cm
    # the pose_error bound (None: the mission's, else DEFAULT_MAX_ERROR_CM), min_hits the
    # hits bound (None: the mission's, if it has one)
    max_error_cm: float | None = None
    min_hits: int | None = None
    # a file that exists while the sweep runs (sweep_running_flag): a trial that finds it gone
    # writes nothing (a cluster's worker can start or end a trial after an interrupted sweep left)
    running_flag: str | None = None


def sweep_running_flag(folder: str) -> str:
    """The file in a sweep's folder that says it still runs."""
    return os.path.join(folder, ".sweep-running")


def _sweep_gone(spec: TrialSpec) -> bool:
    return spec.running_flag is not None and not os.path.exists(spec.running_flag)


def _trial_folder(spec: TrialSpec, trace: str | None) -> bool:
    """Make the folder of the trial's trace, unless its sweep has ended: False then. Checked again
    once the folder is made, as the sweep may have removed what trials left in between."""
    if _sweep_gone(spec):
        return False
    if trace:
        os.makedirs(os.path.dirname(trace), exist_ok=True)
        if _sweep_gone(spec):
            shutil.rmtree(os.path.dirname(trace), ignore_errors=True)
            return False
    return True


# a trial whose estimate ends further than this from the truth fails, unless the mission says otherwise
DEFAULT_MAX_ERROR_CM = 5.0


def run_trial(spec: TrialSpec) -> dict:
    """One simulated run; returns its record (runs in a worker process)."""
    from .geometry import pose_error
    from .objectives import judge, verdict, with_defaults
    from .runtime import Runner

    trace = os.path.join(spec.trace_dir, trial_trace(spec.seed)) if spec.trace_dir else None
    if not _trial_folder(spec, trace):   # before any file is read: the sweep it belonged to is gone
        return {"seed": spec.seed, "success": False, "reason": "the sweep had ended", "not_run": True}
    mission, config, faults = _loaded(spec)
    objectives = with_defaults(mission.objectives, pose_error_cm=spec.max_error_cm,
                               default_pose_error_cm=DEFAULT_MAX_ERROR_CM, min_hits=spec.min_hits)
    overrides = {role: dict(v) for role, v in spec.overrides.items()}
    overrides.setdefault("driver", {})["seed"] = spec.seed
    if spec.field:
        overrides["driver"]["field"] = spec.field
    t0 = time.perf_counter()
    runner = Runner(mission, config, trace_path=trace, overrides=overrides, seed=spec.seed, faults=faults)
    result = runner.run()
    simulator = runner.robot.simulator if runner.robot is not None else None
    rec = {"seed": spec.seed, "success": result.success, "status": result.status, "reason": result.reason,
           "sim_time_s": result.sim_time_s, "wall_time_s": round(time.perf_counter() - t0, 3),
           "pose_true": result.pose_true, "pose_est": result.pose_est,
           "shots": result.stats.get("shots", 0), "hits": result.stats.get("hits", 0),
           "collisions": result.stats.get("collisions", 0), "world": result.stats.get("world"),
           # the field as plain data, for the end-pose picture
           "layout": simulator.layout() if simulator is not None else {}, "coverage": result.coverage}
    err = pose_error(result.pose_true, result.pose_est)
    if err:
        rec["pos_error_cm"], rec["head_error_deg"] = err
    # the tree's own verdict; success and reason add the objectives, judged as `istallion sim` judges
    # the mission's (the trace is the one sim writes), with the sweep's bounds over them
    rec["tree_success"], rec["tree_reason"] = result.status == "SUCCESS", result.tree_reason
    judged = judge(objectives, result.facts) if result.facts is not None else result.objectives
    rec["objectives"] = [{k: o[k] for k in ("name", "required", "value", "met")} for o in judged]
    rec["success"], rec["reason"] = verdict(rec["tree_success"], result.tree_reason, judged)
    rec["time_limit"] = result.time_limit
    if result.faults is not None:
        rec["faults"] = sorted({f["name"] for f in result.faults})  # the ones that struck this trial
    loc = result.localization or {}
    err = pose_error(loc.get("pose_true"), loc.get("pose_est"))
    if err:
        rec["loc_pos_error_cm"], rec["loc_head_error_deg"] = err
    _keep_or_drop_trace(spec, rec, trace)
    return rec


# (mission path, identity, robot path, identity) -> (Mission, RobotConfig): what this process
# loaded for the sweep under way (run_sweep empties it), so a trial does not parse and check
# the files again (that was most of a trial's start-up)
_LOADED: dict[tuple, tuple] = {}


def _loaded(spec: TrialSpec):
    """The trial's mission and robot config, loaded once per process and sweep; each trial
    gets its own copy of the mission's initial blackboard values."""
    import copy
    import dataclasses

    from . import config as config_mod, mission as mission_mod
    from .registry import default_registry
    from .faults import load_faults
    from .substitute import substitutions_file

    key = (spec.mission, file_identity(spec.mission), spec.robot, file_identity(spec.robot),
           spec.substitute or "", spec.substitute_as or "",
           file_identity(spec.substitute) if spec.substitute else 0, spec.faults or "",
           file_identity(spec.faults) if spec.faults else 0)
    loaded = _LOADED.get(key) if None not in key else None
    if loaded is None:
        registry = default_registry()
        mission = substitutions_file(spec.substitute, mission_mod.load_mission(spec.mission, registry), registry,
                                     spec.substitute_as)
        loaded = (mission, config_mod.load_robot_config(spec.robot, registry),
                  load_faults(spec.faults) if spec.faults else None)
        if None not in key:
            _LOADED[key] = loaded
    mission, config, faults = loaded
    return dataclasses.replace(mission, blackboard=copy.deepcopy(mission.blackboard)), config, faults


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
    covered = [r["coverage"] for r in records if r.get("coverage")]  # summed below, not kept per trial
    records = sorted(({k: v for k, v in r.items() if k != "coverage"} for r in records), key=lambda r: r["seed"])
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
    out["objective_failures"] = objective_failures(records)
    out["coverage"] = coverage_summary(merge_coverage(covered), len(covered))
    if any("faults" in r for r in records):
        out["by_fault"] = fault_breakdown(records)
    return out


def fault_breakdown(records: list[dict]) -> dict:
    """Per fault (and `none`: the trials no fault struck): the trials it struck, how many
    of them succeeded, and why the others failed."""
    out: dict[str, dict] = {}
    for r in records:
        for name in r.get("faults") or ["none"]:
            b = out.setdefault(name, {"trials": 0, "successes": 0, "failure_reasons": {}})
            b["trials"] += 1
            if r["success"]:
                b["successes"] += 1
            else:
                b["failure_reasons"][r["reason"]] = b["failure_reasons"].get(r["reason"], 0) + 1
    for b in out.values():
        b["success_rate"] = round(b["successes"] / b["trials"], 4)
    return dict(sorted(out.items()))


def objective_failures(records: list[dict]) -> dict:
    """Each objective's name: how many trials did not meet it (met false), in first-seen order."""
    out: dict[str, int] = {}
    for r in records:
        for o in r.get("objectives") or []:
            out[o["name"]] = out.get(o["name"], 0) + (o["met"] is False)
    return out


# seconds a trial gets to end after the sweep told its worker to stop (SIGTERM), before the worker is killed
_GRACE_S = 3.0
_POLL_S = 0.1  # how often the main process looks at a Dask cluster's trials


class SweepStop:
    """Ctrl-C and SIGTERM while a sweep runs (a context manager, in the main thread; elsewhere
    it does nothing). The first signal asks the sweep to stop: the trials under way end (their
    workers get a SIGTERM), the finished ones are kept, no new one starts. A second stops it
    at once (the workers are killed). None of them raises while the results are written. Every
    signal is seen, whichever handler takes it (a trial's Runner too): Python writes each one's
    number to the wakeup pipe this reads. A signal's exception that a finalizer dropped (the
    signal came while the garbage collector ran one) is raised again after it (_on_unraisable)."""

    def __init__(self):
        self.signals: list[str] = []  # what stopped the sweep, in order (signal names)
        self.interrupted_seeds: list[int] = []  # trials started and stopped before their end
        self.raising = False  # a trial runs in this process: the first signal raises KeyboardInterrupt in it
        self._read = self._write = None
        self._old: dict = {}
        self._old_fd = -1
        self._old_hook = None
        self._raised: BaseException | None = None  # the KeyboardInterrupt the first signal raised
        self._echoes = {signal.SIGINT: 0, signal.SIGTERM: 0}  # signals given again, not counted again

    def __enter__(self):
        try:
            self._read, self._write = os.pipe()
            for fd in (self._read, self._write):
                os.set_blocking(fd, False)
            self._old_fd = signal.set_wakeup_fd(self._write, warn_on_full_buffer=False)
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._old[sig] = signal.signal(sig, self._on_signal)
            self._old_hook, sys.unraisablehook = sys.unraisablehook, self._on_unraisable
        except ValueError:  # not the main thread: the caller handles its own signals
            self._close_pipe()
        return self

    def __exit__(self, *exc) -> bool:
        for sig, old in self._old.items():
            if old is not None:  # None: a handler not set from Python, which cannot be put back
                signal.signal(sig, old)
        if self._write is not None:
            signal.set_wakeup_fd(self._old_fd)
        if self._old_hook is not None:
            sys.unraisablehook = self._old_hook
        self._close_pipe()
        return False

    def _close_pipe(self) -> None:
        for fd in (self._read, self._write):
            if fd is not None:
                os.close(fd)
        self._read = self._write = None

    def _on_signal(self, signum, frame):
        if not self.raising:  # the signal's byte stays in the pipe: a wait on fileno() wakes
            return
        self.poll()
        if len(self.signals) <= 1:
            self.raising = False
            self._raised = KeyboardInterrupt()
            raise self._raised

    def _on_unraisable(self, unraisable) -> None:
        """An exception a finalizer or a callback could not raise. A signal's that a trial in this
        process should have taken (this one's KeyboardInterrupt, or a Runner's Stopped) is given
        again, to come once the finalizer has returned, and not printed; others go on as usual."""
        exc = unraisable.exc_value
        if exc is not None and exc is self._raised:
            self._give_again(signal.SIGINT)
        elif isinstance(exc, Stopped) and self.raising:
            self._give_again(signal.SIGTERM)
        else:
            self._old_hook(unraisable)

    def _give_again(self, sig: int) -> None:
        self._echoes[sig] += 1  # its byte in the wakeup pipe is not a new signal
        self.raising = self.raising or sig == signal.SIGINT
        _signal_again(sig, self._give_again)

    def poll(self) -> None:
        """Take the signals the wakeup pipe holds."""
        while self._read is not None:
            try:
                data = os.read(self._read, 64)
            except BlockingIOError:
                return
            if not data:
                return
            for b in data:
                if b in self._echoes and self._echoes[b]:
                    self._echoes[b] -= 1
                elif b in self._echoes:
                    self.signals.append(signal.Signals(b).name)

    def note(self, what: str) -> None:
        """Stop for another reason (a KeyboardInterrupt no signal brought, a worker that died)."""
        self.signals.append(what)

    @property
    def stop(self) -> bool:
        self.poll()
        return bool(self.signals)

    @property
    def force(self) -> bool:
        self.poll()
        return len(self.signals) >= 2

    def fileno(self) -> int | None:
        return self._read

    def summary(self, specs: list[TrialSpec], records: list[dict]) -> dict:
        """What sweep.json says of it: whether and by what the sweep was interrupted, and the
        trials that did not finish."""
        done = {r["seed"] for r in records}
        stopped = set(self.interrupted_seeds) - done
        return {"interrupted": self.stop, "interrupted_by": self.signals[0] if self.signals else None,
                "trials_planned": len(specs), "interrupted_seeds": sorted(stopped),
                "not_run_seeds": sorted(s.seed for s in specs if s.seed not in done | stopped)}


def _signal_again(sig: int, retry=None) -> None:
    """The signal once more, from another thread 5 ms later, as if it came then: its handler
    runs in the main thread, and must not run in the unraisable hook that calls this (it would
    be dropped again). `retry(sig)`: what to call when it comes in the hook all the same."""
    try:
        threading.Thread(target=_signal_soon, args=(sig,), daemon=True).start()
    except KeyboardInterrupt:
        (retry or _signal_again)(sig)


def _signal_soon(sig: int) -> None:
    time.sleep(0.005)
    _thread.interrupt_main(sig)


def run_sweep(specs: list[TrialSpec], jobs: int, scheduler: str | None = None, progress: bool = True,
              records: list | None = None, stop: SweepStop | None = None, on_idle=None):
    """Run every trial; returns the records (order of completion). Pass `records` to keep
    what finished when the sweep is interrupted, and `stop` (entered) to have it stop on
    Ctrl-C or SIGTERM and say which trials did not finish; without it, a signal ends the
    sweep with a KeyboardInterrupt once its workers are gone. `on_idle` (with jobs > 1) is
    called once, here, when a worker has no trial left while others still run."""
    records = [] if records is None else records
    _LOADED.clear()  # files loaded for an earlier sweep are read again (they may have changed)
    if stop is None:
        with SweepStop() as stop:
            run_sweep(specs, jobs, scheduler, progress, records, stop, on_idle)
        if stop.stop:
            raise KeyboardInterrupt
        return records
    if stop.stop:  # a signal while the sweep was being set up: no trial starts
        return records
    bar = _progress(len(specs), progress)
    try:
        if scheduler:
            _run_on_dask(specs, scheduler, records, stop, bar)
        elif jobs <= 1:
            _run_here(specs, records, stop, bar)
        else:
            _run_in_workers(specs, jobs, records, stop, bar, on_idle)
    finally:
        bar.close()
    return records


def internal_error(exc: BaseException) -> str:
    """What stopped a sweep whose trial hit a bug (sweep.json's `interrupted_by`)."""
    return f"internal error: {type(exc).__name__}: {exc}"


def _run_here(specs: list[TrialSpec], records: list, stop: SweepStop, bar) -> None:
    """One trial after the other in this process; a signal ends the trial under way (its Runner
    stops), and the sweep."""
    for spec in specs:
        if stop.stop:
            return
        stop.raising = True
        try:
            rec = run_trial(spec)
        except KeyboardInterrupt:
            if not stop.stop:
                stop.note("SIGINT")
        except Exception:  # a bug: this trial did not finish, the sweep stops (the caller says why)
            stop.interrupted_seeds.append(spec.seed)
            raise
        finally:
            stop.raising = False
        if stop.stop:
            stop.interrupted_seeds.append(spec.seed)
            return
        records.append(rec)
        bar.update(1)


def _run_on_dask(specs: list[TrialSpec], scheduler: str, records: list, stop: SweepStop, bar) -> None:
    try:
        from dask.distributed import Client
    except ImportError:
        raise IStallionError("--scheduler needs the dask extra: pip install 'istallion[dask]'") from None
    try:
        client = Client(scheduler, timeout=5)
    except Exception as exc:
        raise IStallionError(f"--scheduler {scheduler}: cannot connect: {exc}") from None
    pending: dict = {}
    try:
        pending = dict(zip(client.map(run_trial, specs, pure=False), specs))
        while pending and not stop.stop:
            done = [f for f in pending if f.done()]
            for fut in done:
                pending.pop(fut)
                records.append(fut.result())
                bar.update(1)
            if not done:
                time.sleep(_POLL_S)
    finally:
        if pending:
            _leave_the_cluster(client, pending, records, stop, bar)
        client.close()


def _leave_the_cluster(client, pending: dict, records: list, stop: SweepStop, bar) -> None:
    """An interrupted sweep's trials on a cluster: those a worker finished are kept (their
    result may not have reached this process yet), the others are cancelled; a trial a worker
    runs ends there, unread."""
    def finished_and_running(dask_scheduler):  # runs on the scheduler (sent by value)
        tasks = dask_scheduler.tasks.items()
        return [k for k, ts in tasks if ts.state == "memory"], [k for k, ts in tasks if ts.state == "processing"]

    try:
        finished, running = (set(keys) for keys in client.run_on_scheduler(finished_and_running))
    except Exception:  # a cluster gone: nothing is left to read or cancel
        finished, running = set(), set()
    for fut in [f for f in pending if f.key in finished]:
        try:
            records.append(fut.result(timeout=2))
        except Exception:  # not fetched in time: counted as stopped part-way
            continue
        pending.pop(fut)
        bar.update(1)
    stop.interrupted_seeds += [spec.seed for fut, spec in pending.items() if fut.key in running | finished]
    try:
        client.cancel(list(pending))
    except Exception:
        pass


def _run_in_workers(specs: list[TrialSpec], jobs: int, records: list, stop: SweepStop, bar, on_idle=None) -> None:
    """The trials in `jobs` worker processes (a pipe each); see _Pool."""
    import multiprocessing as mp

    from .registry import default_registry

    default_registry()  # load the plugins once: forked workers inherit them, ready to run
    ctx = mp.get_context("fork" if sys.platform.startswith("linux") else "spawn")
    pool = _Pool(specs, records, stop, bar, on_idle)
    try:
        for _ in range(min(jobs, len(specs))):  # the first trials in order, one each, then one to hold
            pool.workers.append(_Worker(ctx))
            pool.workers[-1].give(pool.todo, len(specs) + 1)
        for w in pool.workers:
            pool.top_up(w)
        while any(w.specs for w in pool.workers) and not stop.stop:
            pool.collect(_GRACE_S)
    except Exception as exc:  # a trial's bug: said before the workers' ends are
        if not stop.stop and not isinstance(exc, IStallionError):
            stop.note(internal_error(exc))
        raise
    finally:
        pool.close()


# a worker holds its next trial while it runs one, so it never waits for this process between two;
# only while at least this many trials per worker are left, so that at the end no trial waits
# behind a long one while another worker is free
_IN_HAND = 2


class _Worker:
    """A worker process and the trials it was given: the first it runs (or is about to),
    then those it holds, in order (none: idle, or told to leave)."""

    def __init__(self, ctx):
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_worker_main, args=(child,), daemon=True, name="istallion-sweep")
        self.proc.start()
        child.close()
        self.specs: list[TrialSpec] = []
        self.left = False

    def give(self, todo: list, ahead: int) -> None:
        """Its next trial when it has none; one to hold while `ahead` or more wait; with none
        to give, and none in hand, it is told to leave (None)."""
        while todo and (not self.specs or (len(self.specs) < _IN_HAND and len(todo) >= ahead)):
            self.specs.append(todo.pop())
            self._send(self.specs[-1])
        if not self.specs and not self.left:
            self.left = True
            self._send(None)

    def _send(self, spec: TrialSpec | None) -> None:
        try:
            self.conn.send(spec)
        except OSError:  # it died: its trial is seen as lost when it is collected
            pass


class _Pool:
    """The workers of one sweep and what is left to give them. `on_idle` is called once, in
    this process, when a worker has no trial left while another still runs: a core is free
    until the end (the command line prepares the picture there)."""

    def __init__(self, specs: list[TrialSpec], records: list, stop: SweepStop, bar, on_idle=None):
        self.todo = list(reversed(specs))
        self.records, self.stop, self.bar, self.on_idle = records, stop, bar, on_idle
        self.workers: list[_Worker] = []

    def top_up(self, w: _Worker) -> None:
        if self.stop.stop:
            w.give([], 0)
            return
        w.give(self.todo, _IN_HAND * len(self.workers))
        if not w.specs and self.on_idle is not None and any(o.specs for o in self.workers):
            on_idle, self.on_idle = self.on_idle, None
            on_idle()

    def collect(self, timeout: float, reraise: bool = True) -> None:
        """Wait for a result (or a signal, or a worker's end) and take what came."""
        from multiprocessing.connection import wait

        busy = [w for w in self.workers if w.specs]
        fileno = self.stop.fileno()
        ready = set(wait([w.conn for w in busy] + [w.proc.sentinel for w in busy]
                         + ([fileno] if fileno is not None else []), timeout))
        for w in busy:
            if w.conn in ready or w.proc.sentinel in ready:
                error = self._receive(w)
                if error is not None and reraise:
                    raise error
                if w.proc.is_alive():
                    self.top_up(w)

    def _receive(self, w: _Worker) -> BaseException | None:
        """A worker's message on its first trial: finished, stopped by a signal, or a bug in it
        (returned). A worker gone without one lost that trial; the trials it held never started."""
        seed = w.specs.pop(0).seed
        try:
            kind, value = w.conn.recv() if w.conn.poll() else ("lost", None)
        except (EOFError, OSError, pickle.UnpicklingError):
            kind, value = "lost", None
        if kind == "done":
            self.records.append(value)
            self.bar.update(1)
            return None
        self.stop.interrupted_seeds.append(seed)
        if kind == "error":  # a bug in this trial: the sweep stops
            return value
        if kind == "lost" and not self.stop.stop:
            w.proc.join(1)
            self.stop.note(f"a worker process ended (exit code {w.proc.exitcode}) in trial {seed}")
        w.specs.clear()  # a stopped worker leaves
        return None

    def close(self) -> None:
        """Every worker gone: the busy ones get a SIGTERM (their Runner ends the trial), a few
        seconds to answer (none after a second signal), then a SIGKILL."""
        self.todo.clear()  # no trial starts now
        for w in self.workers:
            if w.specs and w.proc.is_alive():
                os.kill(w.proc.pid, signal.SIGTERM)
        deadline = time.monotonic() + _GRACE_S
        while any(w.specs for w in self.workers) and not self.stop.force and time.monotonic() < deadline:
            self.collect(max(0.0, deadline - time.monotonic()), reraise=False)
        for w in self.workers:
            if w.specs:  # the first was started; those it held never were
                self.stop.interrupted_seeds.append(w.specs[0].seed)
                w.specs.clear()
            w.proc.join(0.5)
            if w.proc.is_alive():
                w.proc.kill()
                w.proc.join(1)
            w.conn.close()


def _worker_main(conn) -> None:
    """A worker process: trials from the pipe until None or its end. Ctrl-C is the sweep's
    (the main process tells the worker, with a SIGTERM); a SIGTERM ends the trial under way
    (its Runner stops) and the worker, which says the trial was stopped."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    sys.unraisablehook = _worker_unraisable
    read, write = os.pipe()  # signals the Runner takes are written here: how a stopped trial is told
    for fd in (read, write):
        os.set_blocking(fd, False)
    signal.set_wakeup_fd(write, warn_on_full_buffer=False)
    while True:
        try:
            spec = conn.recv()
        except (EOFError, OSError, KeyboardInterrupt):
            return
        if spec is None:
            return
        try:
            rec = run_trial(spec)
        except KeyboardInterrupt:
            conn.send(("stopped", None))
            return
        except Exception as exc:
            conn.send(("error", _picklable(exc)))
            continue
        try:
            stopped = any(b in (signal.SIGINT, signal.SIGTERM) for b in os.read(read, 64))
        except BlockingIOError:
            stopped = False
        conn.send(("stopped", None) if stopped else ("done", rec))
        if stopped:
            return


def _worker_unraisable(unraisable) -> None:
    """A worker's unraisable hook: the sweep's SIGTERM that a finalizer dropped (the trial's
    Runner raised Stopped in it) is given again; anything else is printed as usual."""
    if isinstance(unraisable.exc_value, Stopped):
        _signal_again(signal.SIGTERM)
    else:
        sys.__unraisablehook__(unraisable)


def _picklable(exc: Exception) -> Exception:
    try:
        pickle.loads(pickle.dumps(exc))
        return exc
    except Exception:
        return RuntimeError(f"{type(exc).__name__}: {exc}")


def _progress(total: int, enabled: bool):
    try:
        from tqdm import tqdm

        # on a terminal only, as sim's progress line: a pipe or a log file gets no bar redrawn in it
        return tqdm(total=total, disable=not (enabled and sys.stderr.isatty()), unit="trial", file=sys.stderr,
                    dynamic_ncols=True)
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
    missed = {k: n for k, n in s.get("objective_failures", {}).items() if n}
    if missed:
        print("  objectives not met: " + ", ".join(f"{k} ×{n}" for k, n in missed.items()))
    for reason, n in s["failure_reasons"].items():
        print(f"  failed ×{n}: {reason}")
    cov = s.get("coverage")
    if cov and cov["total"]:
        never = f"; never ticked: {', '.join(cov['never_ticked'])}" if cov["never_ticked"] else ""
        print(f"  nodes ticked: {cov['ticked']} of {cov['total']} (istallion coverage DIR){never}")
    for name, b in (s.get("by_fault") or {}).items():
        print(f"  fault {name}: struck {b['trials']} trial(s), {b['successes']} succeeded "
              f"({100 * b['success_rate']:.0f} %)")


def prepare_plot() -> None:
    """Import what the picture is drawn with (about a second of CPU), so that writing it after
    the sweep costs only the drawing: the command line calls this while the last trials run, on
    the core a worker with nothing left to run has freed."""
    _pyplot()


def _pyplot():
    """matplotlib's pyplot on the Agg backend (no screen needed), with the ticker the picture uses."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker  # noqa: F401  (imported once for the whole process)

    return plt


def plot_sweep(s: dict, path: str) -> None:
    fig = sweep_figure(s)
    fig.savefig(path, dpi=90)
    _pyplot().close(fig)


def sweep_figure(s: dict):
    """The sweep's picture: the position and heading error distributions, and the true
    end poses on the field (drawn from each record's plain `layout`)."""
    plt = _pyplot()

    recs = s["records"]
    by_fault = s.get("by_fault")
    ratios = [1, 1, 1.05] + ([0.9] if by_fault else [])
    fig, axes = plt.subplots(1, len(ratios), figsize=(5 * len(ratios), 4.8), gridspec_kw={"width_ratios": ratios})
    for ax, key, label in ((axes[0], "pos_error_cm", "final position error (cm)"),
                           (axes[1], "head_error_deg", "final heading error (°)")):
        _error_histogram(ax, recs, key, label, s["errors"].get(key))
    _end_poses(axes[2], recs)
    if by_fault:
        _fault_bars(axes[3], by_fault)
    fig.suptitle(f"{s['mission']}: {s['successes']}/{s['trials']} succeeded")
    fig.tight_layout()
    return fig


def _fault_bars(ax, by_fault: dict) -> None:
    """Success rate of the trials each fault struck (and of those none struck)."""
    names = list(by_fault)
    rates = [100 * by_fault[n]["success_rate"] for n in names]
    bars = ax.barh(names, rates, color=["#4c72b0" if n != "none" else "#999999" for n in names])
    for bar, n in zip(bars, names):
        ax.text(min(bar.get_width() + 1, 90), bar.get_y() + bar.get_height() / 2,
                f"{by_fault[n]['successes']}/{by_fault[n]['trials']}", va="center", fontsize=8)
    ax.set_xlim(0, 105)
    ax.set_xlabel("success rate of the trials it struck (%)")
    ax.set_title("by fault")
    ax.invert_yaxis()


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
    if ok or bad:  # an interrupted sweep may have no trial to show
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
    with open(path + ".part", "w", encoding="utf-8") as fh:  # whole or not at all, even if killed
        json.dump(s, fh, indent=1, sort_keys=True)
        fh.write("\n")
    os.replace(path + ".part", path)
    png = os.path.join(out, "sweep.png")
    plot_sweep(s, png)
    return [path, png]
