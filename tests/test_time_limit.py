"""The mission's time limit: the running branch is preempted on the executive clock, the motors
stop, on_timeout runs, and the summary, the trace and the objectives say so."""
import json

from executive.config import robot_config_from_dict
from executive.mission import load_mission
from executive.runtime import Runner
from fakes import Spin, fake_registry

REG = fake_registry()
CFG = robot_config_from_dict({"robot": "fake", "control": {"period_s": 0.02, "tick_hz": 25},
                              "modules": {"driver": {"use": "kinematic"}, "odometer": {"use": "midpoint"}}}, REG)


def run(tmp_path, text):
    p = tmp_path / "m.yaml"
    p.write_text(text)
    trace = tmp_path / "trace.jsonl"
    runner = Runner(load_mission(str(p), REG), CFG, trace_path=str(trace))
    result = runner.run()
    return result, [json.loads(l) for l in trace.read_text().splitlines()], runner


def test_the_limit_preempts_the_mission_and_runs_on_timeout(tmp_path):
    Spin.terminated.clear()
    result, lines, runner = run(tmp_path, "time_limit_s: 1.0\non_timeout: {wait: {seconds: 0.5, name: halt}}\n"
                                          "root: {spin: {name: spin}}\n")
    assert Spin.terminated, "the running branch was not stopped (terminate)"
    # the fallback ran and succeeded, but the mission did not finish within its time
    assert result.status == "SUCCESS" and not result.success
    assert result.time_limit == {"limit_s": 1.0, "hit": True, "at_s": 1.0, "running": "spin", "fallback": "halt"}
    assert "time limit of 1 s ran out at 1.0 s while 'spin' was running" in result.reason
    assert "on_timeout 'halt' succeeded" in result.reason
    assert [o["name"] for o in result.objectives if o["met"] is False] == ["time"]
    # the wheels stop at the limit and stay stopped
    driver = runner.robot.driver
    after = [speeds for t, speeds in driver.log if t >= 1.0 + 0.02]
    assert after and all(s["left"] == 0 and s["right"] == 0 for s in after)
    assert 1.5 <= result.sim_time_s < 1.7
    events = [l for l in lines if l["type"] == "event" and l["kind"] == "time_limit"]
    assert len(events) == 1 and events[0]["at_s"] == 1.0 and events[0]["running"] == "spin"
    end = lines[-1]
    assert end["type"] == "end" and end["success"] is False and end["time_limit"]["hit"] is True
    assert end["objectives"][0]["name"] == "time" and end["objectives"][0]["met"] is False
    assert lines[0]["version"] == 5


def test_without_on_timeout_the_limit_fails_the_run(tmp_path):
    result, _, _ = run(tmp_path, "mission: m\ntime_limit_s: 0.5\nroot: {spin: {}}\n")
    assert result.status == "FAILURE" and not result.success
    assert result.reason.startswith("'time limit' failed: the mission's time limit of 0.5 s ran out")


def test_a_mission_within_its_limit_is_untouched(tmp_path):
    result, lines, _ = run(tmp_path, "time_limit_s: 5\non_timeout: {stop: {}}\nroot: {wait: {seconds: 0.5}}\n")
    assert result.success and result.reason == "mission complete"
    assert result.time_limit == {"limit_s": 5.0, "hit": False, "at_s": None}
    assert result.objectives[0]["met"] is True and result.objectives[0]["value"] < 1.0
    assert not [l for l in lines if l.get("kind") == "time_limit"]


def test_a_failing_mission_names_its_own_culprit_not_the_limit(tmp_path):
    result, _, _ = run(tmp_path, "time_limit_s: 5\non_timeout: {stop: {}}\n"
                                 "root: {sequence: {children: [{wait: {seconds: 0.1}}, {failure: {name: nope}}]}}\n")
    assert result.status == "FAILURE" and result.reason == "'nope' failed"
    assert result.time_limit["hit"] is False


def test_a_mission_without_objectives_keeps_todays_meaning(tmp_path):
    result, lines, _ = run(tmp_path, "root: {wait: {seconds: 0.1}}\n")
    assert result.success and result.objectives == [] and result.time_limit is None
    assert lines[-1]["objectives"] == [] and lines[-1]["success"] is True
