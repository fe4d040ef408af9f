"""The sweep's worker pool: a worker never waits for the main process between two trials
(it holds its next one while enough are left), the last trials go to whichever worker is
free, and the main process gets a call when a worker has nothing left to run (a core
free: the command line prepares the picture there). Fake trials (a sleep): no simulation."""
import os
import time

import pytest

import executive.sweep as sweep_mod
from executive.sweep import TrialSpec, run_sweep

pytestmark = pytest.mark.skipif(not hasattr(os, "fork"), reason="the workers are forked")

LONG_SEED = 6  # the trial that takes long in the tail test


def fake_trial(spec):  # forked workers inherit the patched module
    start = time.monotonic()
    time.sleep(0.8 if spec.seed == LONG_SEED and spec.mission == "tail" else 0.05)
    return {"seed": spec.seed, "pid": os.getpid(), "start": start, "end": time.monotonic()}


def specs(n, mission="m"):
    return [TrialSpec(mission, "r", seed, {}) for seed in range(1, n + 1)]


def by_worker(records):
    out: dict[int, list] = {}
    for r in sorted(records, key=lambda r: r["start"]):
        out.setdefault(r["pid"], []).append(r)
    return out


class SlowFirstUpdate:
    """A progress bar whose first update takes 0.6 s (a slow terminal, a busy main process)."""

    def __init__(self, *args):
        self.calls = 0

    def update(self, n):
        self.calls += 1
        if self.calls == 1:
            time.sleep(0.6)

    def close(self):
        pass


def test_a_worker_does_not_wait_for_the_main_process_between_trials(monkeypatch):
    monkeypatch.setattr(sweep_mod, "run_trial", fake_trial)
    monkeypatch.setattr(sweep_mod, "_progress", SlowFirstUpdate)
    records = run_sweep(specs(8), 2, progress=False)
    assert sorted(r["seed"] for r in records) == list(range(1, 9))
    for trials in by_worker(records).values():
        # its second trial was in hand when the first ended, though the main process was busy
        assert trials[1]["start"] - trials[0]["end"] < 0.3


def test_the_last_trials_go_to_the_free_worker(monkeypatch):
    monkeypatch.setattr(sweep_mod, "run_trial", fake_trial)
    records = {r["seed"]: r for r in run_sweep(specs(8, "tail"), 2, progress=False)}
    long = records[LONG_SEED]
    # nothing waited behind the long trial: the trials after it ran on the other worker, meanwhile
    later = [r for r in records.values() if r["pid"] == long["pid"] and r["start"] > long["start"]]
    assert later == []
    assert all(records[s]["end"] < long["end"] for s in (7, 8))


def test_the_main_process_is_called_when_a_worker_has_nothing_left(monkeypatch):
    monkeypatch.setattr(sweep_mod, "run_trial", fake_trial)
    calls = []
    records = run_sweep(specs(8, "tail"), 2, progress=False, on_idle=lambda: calls.append(time.monotonic()))
    assert len(calls) == 1
    # while the long trial still ran: the free core's time, not after the sweep
    assert calls[0] < max(r["end"] for r in records)
    # one job: no core is free before the end, no call
    calls.clear()
    run_sweep(specs(2), 1, progress=False, on_idle=lambda: calls.append(1))
    assert calls == []


def test_the_command_line_prepares_the_picture_while_the_last_trial_runs(tmp_path, monkeypatch):
    import json

    from executive.cli import main

    real = sweep_mod.run_trial
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

    def last_one_slow(spec):
        if spec.seed == 4:
            time.sleep(0.6)
        return {**real(spec), "test_end": time.monotonic()}

    prepared = []
    monkeypatch.setattr(sweep_mod, "run_trial", last_one_slow)
    monkeypatch.setattr(sweep_mod, "prepare_plot", lambda: prepared.append(time.monotonic()))
    mission = tmp_path / "m.yaml"
    mission.write_text("mission: short\nroot:\n  drive: {distance_cm: 5}\n")
    out = tmp_path / "sw"
    assert main(["sweep", str(mission), "-n", "4", "--jobs", "2", "--robot",
                 os.path.join(root, "tests", "robots", "sim-minimal.yaml"), "--out", str(out), "-q",
                 "--min-success", "0"]) == 0
    last = next(r for r in json.loads((out / "sweep.json").read_text())["records"] if r["seed"] == 4)
    assert len(prepared) == 1 and prepared[0] < last["test_end"]
    assert (out / "sweep.png").stat().st_size > 10000
