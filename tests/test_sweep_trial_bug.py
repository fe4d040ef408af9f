"""A trial that fails with an internal error (a bug) stops the sweep, but what finished
is still written: sweep.json with the finished trials, the sweep marked interrupted by
the error; the command's one line for an internal error, exit 3, no traceback."""
import json
import os

import pytest

import executive.sweep as sweep
from executive.cli import main
from executive.errors import EXIT_INTERNAL

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MISSION = os.path.join(ROOT, "missions", "square.yaml")
ROBOT = os.path.join(ROOT, "tests", "robots", "sim-minimal.yaml")
BAD_SEED = 3


@pytest.mark.parametrize("jobs", [1, 2])
def test_a_trial_with_a_bug_keeps_the_finished_trials(tmp_path, monkeypatch, capsys, jobs):
    real = sweep.run_trial

    def run_trial(spec):  # forked workers inherit the patched module
        if spec.seed == BAD_SEED:
            raise ZeroDivisionError("a bug in trial 3")
        return real(spec)

    monkeypatch.setattr(sweep, "run_trial", run_trial)
    out = tmp_path / "sw"
    code = main(["sweep", MISSION, "--robot", ROBOT, "-n", "6", "--seed", "1", "--jobs", str(jobs),
                 "--out", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == EXIT_INTERNAL, err
    assert "Traceback" not in err and "internal error: ZeroDivisionError: a bug in trial 3" in err
    s = json.loads((out / "sweep.json").read_text())
    done = {r["seed"] for r in s["records"]}
    assert done and BAD_SEED not in done  # with 2 jobs the other worker's trial may be stopped part-way
    assert s["interrupted"] is True and s["interrupted_by"].startswith("internal error: ZeroDivisionError")
    assert BAD_SEED in s["interrupted_seeds"]
    assert sorted(done | set(s["interrupted_seeds"]) | set(s["not_run_seeds"])) == list(range(1, 7))
