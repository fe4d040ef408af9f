"""Sweeps: randomized trials in parallel, sweep.json, reproducible per trial, Dask."""
import json
import os
import shlex

import pytest

from executive.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MISSION = os.path.join(ROOT, "missions", "square.yaml")
ROBOT = os.path.join(ROOT, "tests", "robots", "sim-minimal.yaml")


def sweep(tmp_path, *extra):
    # the square mission never localizes: on random layouts its trials fail the truth check,
    # so these tests, about other things, let any success rate pass
    out = tmp_path / "sw"
    code = main(["sweep", MISSION, "-n", "4", "--seed", "10", "--robot", ROBOT, "--out", str(out), "-q",
                 "--min-success", "0", *extra])
    assert code == 0
    return json.loads((out / "sweep.json").read_text()), out


def test_sweep_json_and_picture(tmp_path, capsys):
    s, out = sweep(tmp_path, "--jobs", "2")
    assert s["mission"] == "square" and s["trials"] == 4
    assert s["successes"] == sum(r["success"] for r in s["records"])
    assert s["success_rate"] == pytest.approx(s["successes"] / 4)
    assert [r["seed"] for r in s["records"]] == [10, 11, 12, 13]
    # each trial drew its own layout (randomize) and start
    assert len({json.dumps(r["world"]) for r in s["records"]}) > 1
    assert set(s["errors"]["pos_error_cm"]) >= {"p50", "p95", "max"}
    assert (out / "sweep.png").stat().st_size > 10000
    assert "succeeded" in capsys.readouterr().out


def test_trials_are_reproducible_alone(tmp_path):
    s1, _ = sweep(tmp_path, "--jobs", "1")
    s2, _ = sweep(tmp_path, "--jobs", "2")
    strip = lambda r: {k: v for k, v in r.items() if k != "wall_time_s"}  # noqa: E731
    assert [strip(r) for r in s1["records"]] == [strip(r) for r in s2["records"]]
    # the recorded command reruns one trial and gives the same end pose
    rec = s1["records"][2]
    out = tmp_path / "one"
    cmd = shlex.split(s1["command"])[2:] + ["--seed", str(rec["seed"]), "--out", str(out)]
    main(["sim", *cmd])
    one = json.loads((out / "summary.json").read_text())
    assert one["pose_true"] == rec["pose_true"]


def test_sweep_on_a_local_dask_cluster(tmp_path):
    distributed = pytest.importorskip("dask.distributed", reason="dask is an optional extra")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        s, _ = sweep(tmp_path, "--scheduler", cluster.scheduler_address)
    local, _ = sweep(tmp_path, "--jobs", "1")
    assert [r["pose_true"] for r in s["records"]] == [r["pose_true"] for r in local["records"]]


def test_bad_scheduler_is_one_line(tmp_path, capsys):
    code = main(["sweep", MISSION, "-n", "1", "--robot", ROBOT, "--out", str(tmp_path), "-q",
                 "--scheduler", "tcp://127.0.0.1:9"])
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cannot connect" in err[0]


def test_a_lost_robot_is_not_a_success(tmp_path):
    # the square mission starts its odometer at 0, 0 while the robot stands in a corner:
    # the tree succeeds, the truth check fails the trial
    s, _ = sweep(tmp_path, "--jobs", "1", "--max-error-cm", "5")
    assert all(r["tree_success"] for r in s["records"])
    assert s["successes"] == 0
    assert all(r["reason"].startswith("mission complete, but objectives not met: pose_error: the estimate ended")
               for r in s["records"])
    s, _ = sweep(tmp_path, "--jobs", "1", "--max-error-cm", "10000", "--min-hits", "1")
    assert s["successes"] == 0 and "hits: 0 hit(s) of 0 shot(s), required at least 1" in s["records"][0]["reason"]


def test_an_interrupted_sweep_keeps_the_finished_trials(tmp_path, monkeypatch, capsys):
    import executive.sweep as sweep_mod

    real = sweep_mod.run_trial
    calls = []

    def trial_then_ctrl_c(spec):
        if len(calls) == 2:
            raise KeyboardInterrupt
        calls.append(spec.seed)
        return real(spec)

    monkeypatch.setattr(sweep_mod, "run_trial", trial_then_ctrl_c)
    out = tmp_path / "sw"
    code = main(["sweep", MISSION, "-n", "5", "--jobs", "1", "--robot", ROBOT, "--out", str(out), "-q"])
    assert code == 1
    s = json.loads((out / "sweep.json").read_text())
    assert s["interrupted"] is True and s["trials"] == 2 and [r["seed"] for r in s["records"]] == [1, 2]
    assert "interrupted after 2 of 5 trials" in capsys.readouterr().err


@pytest.mark.parametrize("where", ["afile", "afile/sub"])
def test_an_out_folder_that_cannot_be_used_is_one_line_and_exit_2_before_any_trial(tmp_path, capsys, where):
    (tmp_path / "afile").write_text("x")
    out = tmp_path / where
    assert main(["sweep", MISSION, "-n", "2", "--robot", ROBOT, "--out", str(out), "-q"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"istallion: --out {out}: ") and err.count("\n") == 1, err
    assert "internal error" not in err and "interrupted" not in err
    assert (tmp_path / "afile").read_text() == "x"
