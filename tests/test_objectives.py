"""Objectives: declared in the mission, checked by the loader, judged from the facts of a run."""
import json

import pytest

from executive.errors import SourceErrors
from executive.mission import load_mission
from executive.objectives import Facts, Objective, home_point, judge, unmet_reason, with_defaults
from executive.ports import Ref
from fakes import fake_registry

REG = fake_registry()


def load(tmp_path, text):
    p = tmp_path / "m.yaml"
    p.write_text(text)
    return load_mission(str(p), REG)


def errors(tmp_path, text):
    with pytest.raises(SourceErrors) as e:
        load(tmp_path, text)
    return [str(x) for x in e.value.errors]


def test_a_mission_declares_objectives_and_a_time_limit(tmp_path):
    m = load(tmp_path, "blackboard: {balls: 3}\n"
                       "objectives:\n  hits: {at_least: \"${balls}\"}\n  back_home: {within_cm: 10}\n"
                       "time_limit_s: 60\non_timeout: {stop: {}}\nroot: success\n")
    assert [(o.name, o.bound) for o in m.objectives] == [("hits", Ref("balls")), ("back_home", 10.0),
                                                         ("time", 60.0)]
    assert m.time_limit_s == 60.0 and m.on_timeout.type == "stop"


def test_a_mission_without_objectives_has_none(tmp_path):
    m = load(tmp_path, "root: success\n")
    assert m.objectives == [] and m.time_limit_s is None and m.on_timeout is None


def test_objective_mistakes_are_file_line_col(tmp_path):
    errs = errors(tmp_path, "blackboard: {balls: 3}\nobjectives:\n  hit: {at_least: 1}\n"
                            "  back_home: {within: 3}\n  time: {within_s: -1}\n"
                            "  collisions: {at_most: \"${ball}\"}\n  pose_error: 5\n"
                            "on_timeout: {stop: {}}\nroot: success\n")
    text = "\n".join(errs)
    assert "m.yaml:3:3: unknown objective 'hit' (did you mean 'hits'?)" in text
    assert "m.yaml:4:15: objective 'back_home': unknown parameter 'within' (did you mean 'within_cm'?)" in text
    assert "m.yaml:5:20: objective 'time': 'within_s' must be ≥ 0" in text
    assert "m.yaml:6:25: 'at_most' refers to blackboard key 'ball', which is never set (did you mean 'balls'?)" \
        in text
    assert "m.yaml:7:15: objective 'pose_error' takes a mapping" in text
    assert "m.yaml:8:1: 'on_timeout' needs 'time_limit_s'" in text


def test_time_limit_mistakes(tmp_path):
    text = "\n".join(errors(tmp_path, "time_limit_s: fast\nroot: success\n"))
    assert "m.yaml:1:15: 'time_limit_s' must be a number, got 'fast'" in text
    text = "\n".join(errors(tmp_path, "time_limit_s: 0\nroot: success\n"))
    assert "m.yaml:1:15: 'time_limit_s' must be more than 0 s" in text
    text = "\n".join(errors(tmp_path, "time_limit_s: 5\non_timeout: {wiat: {}}\nroot: success\n"))
    assert "m.yaml:2:14: unknown node type 'wiat' (did you mean 'wait'?)" in text


def facts(**kw):
    base = dict(truth=True, end_s=100.0, stats={"shots": 5, "hits": 5, "collisions": 0},
                pose_true={"x_cm": 30.0, "y_cm": 31.0, "theta_deg": 0.0},
                pose_est={"x_cm": 30.0, "y_cm": 30.0, "theta_deg": 0.0}, home=(30.48, 30.48),
                blackboard={"balls": 5})
    base.update(kw)
    return Facts(**base)


COMPETITION = [Objective("hits", Ref("balls")), Objective("back_home", 10.0), Objective("collisions", 0),
               Objective("pose_error", 5.0), Objective("time", 300.0)]


def test_a_good_run_meets_every_objective():
    results = judge(COMPETITION, facts())
    assert [r["met"] for r in results] == [True] * 5
    assert results[0] == {"name": "hits", "required": 5, "op": "≥", "unit": "", "value": 5, "met": True,
                          "text": "hits: 5 hit(s) of 5 shot(s), required at least 5"}
    assert unmet_reason(results) == ""


def test_the_systematic_error_run_fails_its_objectives():
    results = judge(COMPETITION, facts(stats={"shots": 5, "hits": 0, "collisions": 0},
                                       pose_true={"x_cm": 38.25, "y_cm": 13.67, "theta_deg": 171.9},
                                       pose_est={"x_cm": 30.48, "y_cm": 30.72, "theta_deg": 179.9}))
    assert [r["name"] for r in results if r["met"] is False] == ["hits", "back_home", "pose_error"]
    assert unmet_reason(results).startswith("objectives not met: hits: 0 hit(s) of 5 shot(s), required at "
                                            "least 5; back_home: ended 18.5 cm from the start corner's crossing")


def test_without_ground_truth_truth_objectives_are_unknown_never_met():
    results = judge(COMPETITION, facts(truth=False, pose_true=None))
    assert [r["met"] for r in results] == [None, None, None, None, True]
    assert all("unknown" in r["text"] for r in results[:4])
    assert unmet_reason(results) == ""


def test_a_hit_time_limit_never_meets_the_time_objective():
    limit = {"limit_s": 60.0, "hit": True, "at_s": 60.0}
    r = judge([Objective("time", 60.0)], facts(end_s=75.0, limit=limit))[0]
    # the value is when the tree ended (its on_timeout ran on), so the line never reads "60 s (at most 60 s) NOT MET"
    assert r["met"] is False and r["value"] == 75.0
    assert r["text"] == "time: the time limit of 60 s ran out at 60.0 s, the tree ended at 75.0 s, required at most 60 s"
    r = judge([Objective("time", 60.0)], facts(end_s=59.0, limit={"limit_s": 60.0, "hit": False}))[0]
    assert r["met"] is True


def test_a_reference_not_set_at_the_end_is_unknown():
    r = judge([Objective("hits", Ref("balls"))], facts(blackboard={}))[0]
    assert r["met"] is None and "'balls' is not set" in r["text"]


def test_home_is_the_start_corners_crossing():
    assert home_point(0, [12, 12]) == (30.48, 30.48)
    assert home_point(2, [12, 12]) == pytest.approx((335.28, 335.28))
    assert home_point(None, [12, 12]) is None


def test_sweep_options_become_objectives():
    mission = [Objective("hits", 3)]
    got = with_defaults(mission, default_pose_error_cm=5.0)
    assert [(o.name, o.bound) for o in got] == [("hits", 3), ("pose_error", 5.0)]
    got = with_defaults(mission + [Objective("pose_error", 8.0)], default_pose_error_cm=5.0, min_hits=1)
    assert [(o.name, o.bound) for o in got] == [("pose_error", 8.0), ("hits", 1)]
    got = with_defaults(mission, pose_error_cm=2.0)
    assert [(o.name, o.bound) for o in got] == [("hits", 3), ("pose_error", 2.0)]


def test_a_reference_reads_the_value_the_run_started_with(tmp_path):
    # `fire` counts `balls` down as it fires: "hits of the balls fired" is the starting value
    from executive.config import robot_config_from_dict
    from executive.runtime import Runner

    cfg = robot_config_from_dict({"robot": "fake", "modules": {"driver": {"use": "kinematic"}}}, REG)
    m = load(tmp_path, "blackboard: {balls: 2}\nobjectives: {hits: {at_least: \"${balls}\"}}\n"
                       "root: {set: {key: balls, value: 0}}\n")
    result = Runner(m, cfg).run()
    assert result.objectives[0]["required"] == 2 and result.objectives[0]["met"] is False
    assert result.status == "SUCCESS" and not result.success
    assert result.reason == ("mission complete, but objectives not met: hits: 0 hit(s) of 0 shot(s), "
                             "required at least 2")
    assert result.tree_reason == "mission complete"


def test_on_a_real_robot_truth_objectives_are_unknown_and_do_not_pass_for_met(tmp_path):
    from executive.config import robot_config_from_dict
    from executive.runtime import Runner
    from fakes import Hardware as Robot

    class Hardware(Robot):   # no simulator behind it: no ground truth
        NAME = "hardware-fake"

        def stats(self):
            return {"shots": 3, "hits": 3, "collisions": 0}   # what a robot cannot know: never trusted

    reg = fake_registry()
    reg.add_module(Hardware)
    cfg = robot_config_from_dict({"robot": "real", "modules": {"driver": {"use": "hardware-fake"}}}, reg)
    p = tmp_path / "m.yaml"
    p.write_text("objectives: {hits: {at_least: 1}, back_home: {within_cm: 5}, time: {within_s: 10}}\n"
                 "root: success\n")
    result = Runner(load_mission(str(p), reg), cfg).run()
    assert [o["met"] for o in result.objectives] == [None, None, True]
    assert all(o["value"] is None for o in result.objectives[:2])
    assert result.success and result.reason == "mission complete"


def test_the_verdict_of_a_run():
    from executive.objectives import verdict

    met = [{"name": "hits", "met": True, "text": "hits: fine"}, {"name": "time", "met": None, "text": "?"}]
    missed = met + [{"name": "back_home", "met": False, "text": "back_home: 12 cm"}]
    assert verdict(True, "mission complete", met) == (True, "mission complete")
    assert verdict(True, "mission complete", missed) == (
        False, "mission complete, but objectives not met: back_home: 12 cm")
    assert verdict(False, "'fire' failed", missed) == (False, "'fire' failed")


def test_a_run_stopped_with_the_tree_running_does_not_meet_or_miss_the_time_objective():
    r = judge([Objective("time", 300.0)], facts(end_s=2.36, tree_ended=False))[0]
    assert r["met"] is None and r["value"] is None
    assert r["text"] == "time: unknown (the run was stopped at 2.4 s, before the tree ended)"


def test_a_hard_stop_leaves_the_time_objective_unknown_in_the_summary(tmp_path, capsys):
    from executive.cli import main

    mission = tmp_path / "m.yaml"
    mission.write_text("mission: m\nobjectives: {time: {within_s: 300}}\nroot: {wait: {seconds: 100}}\n")
    assert main(["sim", str(mission), "--max-time", "2", "--out", str(tmp_path / "o")]) == 1
    assert "objective time                 ?  (at most 300 s)   unknown" in capsys.readouterr().out
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert [(o["name"], o["met"]) for o in summary["objectives"]] == [("time", None)]


def test_a_distance_is_compared_unrounded_and_recorded_rounded():
    # 0.2012 cm used to be rounded to 0.2 first, and met a bound of 0.2
    est = {"x_cm": 30.0, "y_cm": 30.2012, "theta_deg": 0.0}
    r = judge([Objective("pose_error", 0.2)], facts(pose_true={"x_cm": 30.0, "y_cm": 30.0, "theta_deg": 0.0},
                                                     pose_est=est))[0]
    assert r["met"] is False and r["value"] == 0.2
