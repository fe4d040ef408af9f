"""The test kit's do-nothing drivers: a robot with no devices, for a behaviour's or a module's unit test."""
import json

from executive import Registry, SensorFrame
from executive.clock import SimClock, WallClock
from executive.config import robot_config_from_dict
from executive.leaves import register as register_core
from executive.mission import load_mission
from executive.runtime import Runner


def _run(tmp_path, driver_cls, text, **kw):
    reg = Registry()
    register_core(reg)
    reg.add_module(driver_cls)
    cfg = robot_config_from_dict({"control": {"period_s": 0.01, "tick_hz": 100},
                                  "modules": {"driver": {"use": driver_cls.NAME}}}, reg)
    p = tmp_path / "m.yaml"
    p.write_text(text)
    trace = tmp_path / "trace.jsonl"
    runner = Runner(load_mission(str(p), reg), cfg, trace_path=str(trace), **kw)
    result = runner.run()
    return result, [json.loads(line) for line in trace.read_text().splitlines()], runner


def test_the_null_driver_is_a_robot_with_no_devices(tmp_path):
    from executive.testkit import NullDriver

    driver = NullDriver()
    assert driver.read() == SensorFrame()   # nothing to read: no tachometers, no sensors
    driver.command({"left": 100.0})   # ignored
    driver.stop_all()
    result, lines, runner = _run(tmp_path, NullDriver, "root: success\n")
    assert result.status == "SUCCESS" and isinstance(runner.clock, WallClock)   # not a simulator: the wall clock
    assert lines[0]["simulated"] is False


def test_the_null_simulated_driver_runs_on_simulated_time_with_no_truth(tmp_path):
    from executive.testkit import NullSimulatedDriver

    result, lines, runner = _run(tmp_path, NullSimulatedDriver, "root: running\n", max_time_s=0.49)
    assert isinstance(runner.clock, SimClock) and lines[0]["simulated"] is True
    assert result.ticks == 50
    ticks = [line for line in lines if line.get("type") == "tick"]
    assert len(ticks) == 50 and not any("true" in t for t in ticks)   # no world, so no ground truth
