"""Sweeps judge each trial by the mission's objectives (the sweep's 5 cm rule and --min-hits as
defaults for them) and count each objective's failures in sweep.json."""
import json
import os

from executive.cli import main

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ROBOT = os.path.join(ROOT, "tests", "robots", "sim-minimal.yaml")
OPEN = os.path.join(ROOT, "missions", "fields", "open.yaml")   # a fixed start: the estimate is right


def sweep(tmp_path, mission_text, *extra):
    mission = tmp_path / "m.yaml"
    mission.write_text(mission_text)
    out = tmp_path / "sw"
    rc = main(["sweep", str(mission), "-n", "2", "--jobs", "1", "--robot", ROBOT, "--field", OPEN,
               "--out", str(out), "-q", "--min-success", "0", *extra])
    assert rc == 0
    return json.loads((out / "sweep.json").read_text())


def test_the_missions_objectives_judge_every_trial(tmp_path):
    s = sweep(tmp_path, "objectives: {hits: {at_least: 1}, time: {within_s: 60}}\n"
                        "root: {drive: {distance_cm: 10}}\n")
    assert s["successes"] == 0
    rec = s["records"][0]
    assert rec["tree_success"] is True and rec["success"] is False
    # the mission's two, and the sweep's 5 cm rule as the pose_error the mission does not have
    assert [o["name"] for o in rec["objectives"]] == ["hits", "time", "pose_error"]
    assert [o["met"] for o in rec["objectives"]] == [False, True, True]
    assert "hits: 0 hit(s) of 0 shot(s), required at least 1" in rec["reason"]
    assert s["objective_failures"] == {"hits": 2, "time": 0, "pose_error": 0}


def test_sweep_options_override_the_missions_bounds(tmp_path):
    s = sweep(tmp_path, "objectives: {hits: {at_least: 1}}\nroot: {drive: {distance_cm: 10}}\n",
              "--min-hits", "0", "--max-error-cm", "0.000001")
    rec = s["records"][0]
    assert {o["name"]: o["required"] for o in rec["objectives"]} == {"hits": 0, "pose_error": 0.000001}
    assert s["objective_failures"] == {"hits": 0, "pose_error": 2}
