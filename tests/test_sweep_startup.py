"""A sweep's per-trial start-up: each trial of a sweep reuses the mission and robot
config its process already loaded (parsing and checking the files costs more than a
short trial); a file that changed is loaded again."""
from __future__ import annotations

import os
import shutil

import executive.config as config_mod
import executive.mission as mission_mod
from executive.sweep import TrialSpec, run_sweep

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ROBOT = os.path.join(ROOT, "tests", "robots", "sim-minimal.yaml")
MISSION_TEXT = "mission: startup\nroot:\n  drive: {distance_cm: %d}\n"


def _counting(monkeypatch, module, name):
    calls = []
    original = getattr(module, name)

    def counted(path, *args, **kwargs):
        calls.append(path)
        return original(path, *args, **kwargs)
    monkeypatch.setattr(module, name, counted)
    return calls


def test_trials_of_one_sweep_load_the_mission_and_robot_once(tmp_path, monkeypatch):
    mission = tmp_path / "m.yaml"
    mission.write_text(MISSION_TEXT % 5)
    robot = tmp_path / "r.yaml"
    shutil.copy(ROBOT, robot)
    missions = _counting(monkeypatch, mission_mod, "load_mission")
    robots = _counting(monkeypatch, config_mod, "load_robot_config")
    specs = [TrialSpec(str(mission), str(robot), seed, {}, max_error_cm=None) for seed in (1, 2, 3)]
    records = run_sweep(specs, 1, progress=False)
    assert [r["status"] for r in records] == ["SUCCESS"] * 3
    assert missions == [str(mission)] and robots == [str(robot)]
    # a changed file is read again (a later sweep in the same process sees the edit)
    mission.write_text(MISSION_TEXT % 10)
    os.utime(mission, ns=(1, 1))
    records = run_sweep(specs[:1], 1, progress=False)
    assert missions == [str(mission)] * 2 and records[0]["status"] == "SUCCESS"
