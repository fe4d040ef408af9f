"""The control loop: rates, clean stops, the trace, blackboard isolation."""
import json
import os
import signal
import threading

import pytest
from py_trees.blackboard import Blackboard

from executive.config import robot_config_from_dict
from executive.mission import load_mission
from executive.runtime import Runner
from fakes import Spin, fake_registry

REG = fake_registry()


def config(**control):
    return robot_config_from_dict({"robot": "fake", "control": {"period_s": 0.02, "tick_hz": 25, **control},
                                   "modules": {"driver": {"use": "kinematic"}, "odometer": {"use": "midpoint"},
                                               "odometry_corrector": {"use": "counter"}}}, REG)


def mission(tmp_path, text, name="m.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return load_mission(str(p), REG)


def run(tmp_path, text, **kw):
    trace = str(tmp_path / "trace.jsonl")
    cfg = kw.pop("cfg", None) or config()
    runner = Runner(mission(tmp_path, text), cfg, trace_path=trace, **kw)
    result = runner.run()
    with open(trace) as fh:
        lines = [json.loads(l) for l in fh]
    return result, lines, runner


def test_wait_uses_the_executive_clock(tmp_path):
    result, lines, _ = run(tmp_path, "root:\n  wait: {seconds: 2.0}\n")
    assert result.status == "SUCCESS"
    assert 2.0 <= result.sim_time_s <= 2.0 + 0.04 + 1e-9
    assert result.wall_time_s < 1.0  # simulated: far faster than the wall


def test_timeout_fails_on_the_executive_clock(tmp_path):
    result, lines, _ = run(tmp_path, "root:\n  timeout: {seconds: 1.5, child: running}\n")
    assert result.status == "FAILURE"
    assert 1.5 <= result.sim_time_s <= 1.6
    assert "timed out after 1.5 s" in result.reason


def test_tree_ticks_at_its_rate_services_every_cycle(tmp_path):
    result, lines, runner = run(tmp_path, "root:\n  wait: {seconds: 1.0}\n", cfg=config(tick_hz=10))
    # 0.02 s cycle, 10 Hz tree: a tick every 5 cycles
    assert result.ticks == 11
    assert runner.robot.module("odometry_corrector").calls == result.cycles + 1


def test_drive_moves_robot_and_trace_has_poses(tmp_path):
    result, lines, _ = run(tmp_path, "root:\n  drive: {distance_cm: 30}\n")
    assert result.status == "SUCCESS"
    assert abs(result.pose_true["y_cm"] - 30.0) < 0.5
    assert abs(result.pose_est["y_cm"] - 30.0) < 0.5
    ticks = [l for l in lines if l["type"] == "tick"]
    assert ticks[0]["tick"] == 1 and "est" in ticks[-1] and "true" in ticks[-1]
    assert lines[0]["type"] == "start" and lines[-1]["type"] == "end"
    assert lines[-1]["status"] == "SUCCESS"


def test_exception_in_behaviour_stops_motors_and_closes_trace(tmp_path):
    result, lines, runner = run(tmp_path, "root:\n  explode: {after: 3}\n")
    assert result.status == "FAILURE"
    assert "RuntimeError in 'explode': boom" in result.reason
    drv = runner.robot.driver
    assert drv.stop_calls >= 1 and all(v == 0.0 for v in drv.speeds.values())
    assert lines[-1]["type"] == "end" and lines[-1]["status"] == "FAILURE"


def test_preempted_behaviour_terminates_and_motors_stop(tmp_path):
    Spin.terminated.clear()
    result, lines, runner = run(tmp_path, "root:\n  timeout: {seconds: 0.5, child: spin}\n")
    assert result.status == "FAILURE"
    assert Spin.terminated, "terminate() not called on preemption"
    assert all(v == 0.0 for v in runner.robot.driver.speeds.values())


def test_sigterm_stops_cleanly(tmp_path):
    # a wall-clock run of a forever mission; SIGTERM arrives mid-run
    cfg = config()
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGTERM))
    timer.start()
    result, lines, runner = run(tmp_path, "root:\n  spin\n", cfg=cfg, realtime=True)
    timer.cancel()
    assert result.status == "FAILURE" and "SIGTERM" in result.reason
    assert all(v == 0.0 for v in runner.robot.driver.speeds.values())
    assert lines[-1]["type"] == "end"


def test_time_limit(tmp_path):
    result, _, _ = run(tmp_path, "root: running\n", max_time_s=1.0)
    assert result.status == "FAILURE" and "time limit" in result.reason


def test_trace_records_node_and_blackboard_changes(tmp_path):
    text = ("blackboard: {n: 1}\nroot:\n  sequence:\n    children:\n"
            "      - set: {key: n, value: 2}\n      - wait: {seconds: 0.1}\n      - set: {key: m, value: '${n}'}\n")
    result, lines, _ = run(tmp_path, text)
    assert result.status == "SUCCESS"
    ticks = [l for l in lines if l["type"] == "tick"]
    assert ticks[0]["nodes"]["set"] == "SUCCESS" and ticks[0]["nodes"]["wait"] == "RUNNING"
    assert ticks[0]["bb"]["n"] == 2
    assert ticks[-1]["bb"] == {"m": 2}
    changed = [l for l in ticks if "nodes" in l]
    assert len(changed) < len(ticks)  # only changes are written


def test_trace_survives_a_crash(tmp_path):
    # each line is flushed as written: the file is readable while the run goes on
    text = "root:\n  explode: {after: 5}\n"
    _, lines, _ = run(tmp_path, text)
    assert sum(1 for l in lines if l["type"] == "tick") == 4


def test_blackboard_does_not_leak_between_runs(tmp_path):
    run(tmp_path, "root:\n  set: {key: leaked, value: 1}\n")
    # the set after the check is what makes 'leaked' a key the mission writes
    result, lines, _ = run(tmp_path, "blackboard: {x: 0}\nroot:\n  sequence:\n    children:\n"
                           "      - check: {key: leaked, op: exists}\n      - set: {key: leaked, value: 2}\n")
    assert result.status == "FAILURE"
    assert "/leaked" not in Blackboard.storage


@pytest.mark.parametrize("memory,expected_ticks", [(True, None), (False, None)])
def test_sequence_memory_vs_reactive(tmp_path, memory, expected_ticks):
    # reactive sequence: a guard-like check before a running child is re-evaluated every tick
    text = ("blackboard: {go: true}\nroot:\n  sequence:\n    memory: %s\n    children:\n"
            "      - check: {key: go, op: '==', value: true}\n      - sequence: {children: [wait: {seconds: 0.2}, "
            "set: {key: go, value: false}, wait: {seconds: 0.2}]}\n" % ("true" if memory else "false"))
    result, lines, _ = run(tmp_path, text)
    # with memory the check is not re-run: the mission succeeds; reactive, it fails once go is false
    assert result.status == ("SUCCESS" if memory else "FAILURE")


def test_guard_stops_child_when_condition_changes(tmp_path):
    Spin.terminated.clear()
    text = ("blackboard: {ok: true}\nroot:\n  parallel:\n    policy: one\n    children:\n"
            "      - guard: {key: ok, op: '==', value: true, child: spin}\n"
            "      - sequence: {children: [wait: {seconds: 0.3}, set: {key: ok, value: false}, running]}\n")
    result, _, runner = run(tmp_path, text, max_time_s=2.0)
    assert result.status == "FAILURE"
    assert Spin.terminated
    assert 0.3 <= result.sim_time_s < 0.5


def test_retry_and_repeat(tmp_path):
    result, lines, _ = run(tmp_path, "root:\n  retry: {count: 3, child: failure}\n")
    assert result.status == "FAILURE"
    result, lines, _ = run(tmp_path, "root:\n  repeat: {count: 3, child: {wait: {seconds: 0.1}}}\n")
    # each repetition is quantised to the 25 Hz tick
    assert result.status == "SUCCESS" and 0.3 <= result.sim_time_s <= 0.3 + 3 * 2 * 0.04


def test_one_shot_invert_force(tmp_path):
    assert run(tmp_path, "root:\n  invert: {child: failure}\n")[0].status == "SUCCESS"
    assert run(tmp_path, "root:\n  force_success: {child: failure}\n")[0].status == "SUCCESS"
    assert run(tmp_path, "root:\n  force_failure: {child: success}\n")[0].status == "FAILURE"
    text = ("blackboard: {n: 0}\nroot:\n  sequence:\n    children:\n"
            "      - repeat:\n          count: 3\n          child:\n            one_shot:\n              child:\n"
            "                set: {key: n, value: 7}\n      - check: {key: n, op: '==', value: 7}\n")
    assert run(tmp_path, text)[0].status == "SUCCESS"


def test_parallel_policies(tmp_path):
    assert run(tmp_path, "root:\n  parallel: {policy: one, children: [running, success]}\n")[0].status == "SUCCESS"
    assert run(tmp_path, "root:\n  parallel: {policy: all, children: [{wait: {seconds: 0.2}}, success]}\n"
               )[0].status == "SUCCESS"
    r = run(tmp_path, "root:\n  parallel: {policy: selected, children: [{wait: {seconds: 0.2}}, running]}\n")[0]
    assert r.status == "SUCCESS" and r.sim_time_s < 0.3


def test_subtrees_and_includes(tmp_path):
    (tmp_path / "lib.yaml").write_text("blackboard: {pause: 0.2}\nsubtrees:\n  nap:\n    wait: {seconds: '${pause}'}\n"
                                      "root: success\n")
    text = "include: [lib.yaml]\nroot:\n  sequence:\n    children:\n      - subtree: nap\n      - include: lib.yaml\n"
    result, lines, _ = run(tmp_path, text)
    assert result.status == "SUCCESS" and 0.2 <= result.sim_time_s <= 0.3
    names = [n[0] for n in lines[0]["nodes"]]
    assert "nap" in names and "lib" in names


def test_emergency_stop_halts_within_one_cycle(tmp_path):
    from fakes import Counter

    class EStopAt(Counter):
        NAME = "estop_at"

        def update(self, frame, now):
            if now >= 0.5:
                self.robot.emergency_stop("test")

    REG.add_module(EStopAt)
    cfg = robot_config_from_dict({"modules": {"driver": {"use": "kinematic"}, "odometer": {"use": "midpoint"},
                                              "odometry_corrector": {"use": "estop_at"}}}, REG)
    result, lines, runner = run(tmp_path, "root:\n  drive: {distance_cm: 500}\n", cfg=cfg)
    assert result.status == "FAILURE" and result.reason == "emergency stop: test"
    log = runner.robot.driver.log
    # no cycle after 0.5 s applied a non-zero speed
    assert all(s["left"] == 0 and s["right"] == 0 for t, s in log if t >= 0.5 - 1e-9)
    assert any(s["left"] > 0 for t, s in log if t < 0.5)
    assert any(l.get("kind") == "estop" for l in lines)


def test_pause_holds_still_and_resume_continues(tmp_path):
    from fakes import Counter

    class PauseWindow(Counter):
        NAME = "pause_window"

        def update(self, frame, now):
            if 0.2 <= now < 0.6:
                self.robot.pause()
            else:
                self.robot.resume()

    REG.add_module(PauseWindow)
    cfg = robot_config_from_dict({"modules": {"driver": {"use": "kinematic"}, "odometer": {"use": "midpoint"},
                                              "odometry_corrector": {"use": "pause_window"}}}, REG)
    result, lines, runner = run(tmp_path, "root:\n  drive: {distance_cm: 20}\n", cfg=cfg)
    assert result.status == "SUCCESS" and abs(result.pose_true["y_cm"] - 20) < 0.5
    log = runner.robot.driver.log
    assert all(s["left"] == 0 for t, s in log if 0.2 + 1e-9 < t < 0.6 - 1e-9)


def test_a_module_made_from_python_gets_its_setting_defaults():
    from executive import Module, Setting

    class Tuned(Module):
        ROLE, NAME = "pilot", "tuned"
        SETTINGS = (Setting("gain", "float", 2.0), Setting("name", "str"))

    m = Tuned(name="x")
    assert m.settings == {"gain": 2.0, "name": "x"}
    assert Tuned(gain=3.0).settings["gain"] == 3.0


def test_ctrl_c_stops_cleanly(tmp_path):
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    result, lines, runner = run(tmp_path, "root:\n  spin\n", realtime=True)
    timer.cancel()
    assert result.status == "FAILURE" and result.reason == "interrupted (Ctrl-C)"
    assert all(v == 0.0 for v in runner.robot.driver.speeds.values())
    assert runner.robot.driver.stop_calls >= 1
    assert lines[-1]["type"] == "end" and lines[-1]["reason"] == "interrupted (Ctrl-C)"


def test_a_stop_request_on_the_robot_ends_the_run_at_the_next_cycle(tmp_path):
    from fakes import Counter

    class StopAt(Counter):
        NAME = "stop_at"

        def update(self, frame, now):
            if now >= 0.3:
                self.robot.stop("the ground station said stop")

    REG.add_module(StopAt)
    cfg = robot_config_from_dict({"modules": {"driver": {"use": "kinematic"}, "odometer": {"use": "midpoint"},
                                              "odometry_corrector": {"use": "stop_at"}}}, REG)
    result, lines, runner = run(tmp_path, "root:\n  drive: {distance_cm: 500}\n", cfg=cfg)
    assert result.status == "FAILURE" and result.reason == "the ground station said stop"
    assert abs(result.sim_time_s - 0.3) < 1e-9          # the same cycle the request came in
    assert lines[-1]["type"] == "end" and lines[-1]["reason"] == "the ground station said stop"
    assert all(v == 0.0 for v in runner.robot.driver.speeds.values())


def test_a_robot_that_cannot_be_made_leaves_an_earlier_trace_alone(tmp_path):
    from fakes import Counter

    from executive import DriverError

    class Unmakeable(Counter):
        NAME = "unmakeable"

        def __init__(self, **settings):
            raise DriverError("port 14550 is in use")

    REG.add_module(Unmakeable)
    trace = tmp_path / "trace.jsonl"
    trace.write_text('{"type":"start"}\n{"type":"end"}\n')
    cfg = robot_config_from_dict({"modules": {"driver": {"use": "kinematic"}, "odometer": {"use": "midpoint"},
                                              "odometry_corrector": {"use": "unmakeable"}}}, REG)
    m = mission(tmp_path, "root:\n  drive: {distance_cm: 20}\n")
    with pytest.raises(DriverError, match="in use"):
        Runner(m, cfg, trace_path=str(trace)).run()
    assert trace.read_text() == '{"type":"start"}\n{"type":"end"}\n'
