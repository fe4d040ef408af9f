"""`--realtime` is the same run at real speed: the simulated clock is paced
against the wall clock, so the trace and summary equal the fast run's."""
import json
import os
import time

from executive.cli import main
from executive.clock import PacedClock, SimClock, WallClock
from executive.config import robot_config_from_dict
from executive.runtime import Runner
from fakes import Hardware
from test_runtime import REG, config, mission, run

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ROBOT = os.path.join(ROOT, "tests", "robots", "sim-minimal.yaml")
SHORT = "root:\n  sequence:\n    children:\n      - drive: {distance_cm: 15}\n      - rotate: {angle_deg: 45}\n"


def test_a_paced_clock_keeps_simulated_time_and_waits_for_the_wall():
    paced, sim = PacedClock(), SimClock()
    t0 = time.monotonic()
    for _ in range(20):
        paced.advance(0.01)
        sim.advance(0.01)
        assert paced.now() == sim.now()  # the very same simulated times
    assert paced.simulated and time.monotonic() - t0 >= 0.19
    assert paced.overruns == 0


def test_a_paced_clock_counts_overruns_and_does_not_burst_to_catch_up():
    clock = PacedClock()
    clock.advance(0.01)
    time.sleep(0.05)  # a cycle far longer than its period
    clock.advance(0.01)
    assert clock.overruns == 1 and clock.worst_overrun_s >= 0.03
    t0 = time.monotonic()
    clock.advance(0.01)  # paced again from where it was late: a full period, not zero
    assert time.monotonic() - t0 >= 0.008
    assert abs(clock.now() - 0.03) < 1e-12


def test_sim_realtime_is_the_same_run(tmp_path):
    m = tmp_path / "short.yaml"
    m.write_text(SHORT)
    fast, paced = tmp_path / "fast", tmp_path / "paced"
    assert main(["sim", str(m), "--robot", ROBOT, "--seed", "7", "--out", str(fast)]) == 0
    t0 = time.perf_counter()
    assert main(["sim", str(m), "--robot", ROBOT, "--seed", "7", "--out", str(paced), "--realtime"]) == 0
    wall = time.perf_counter() - t0
    a, b = (json.loads((d / "summary.json").read_text()) for d in (fast, paced))
    assert wall >= a["sim_time_s"] >= 1.0  # it did take the simulated time on the wall
    assert (fast / "trace.jsonl").read_bytes() == (paced / "trace.jsonl").read_bytes()
    for s in (a, b):  # what the wall clock measured: how long, how many cycles were late
        s.pop("wall_time_s")
        s.pop("overruns", None)
    assert b.pop("scheduling").startswith(("SCHED_FIFO", "normal ("))  # only the paced loop has one
    assert a == b
    assert json.loads((paced / "trace.jsonl").read_text().splitlines()[0])["simulated"] is True


REG.add_module(Hardware)


def test_a_real_robot_runs_on_the_wall_clock(tmp_path):
    cfg = robot_config_from_dict({"control": {"period_s": 0.02}, "modules": {"driver": {"use": "hardware"}}}, REG)
    for realtime in (True, False):
        runner = Runner(mission(tmp_path, "root:\n  wait: {seconds: 0.1}\n"), cfg, realtime=realtime)
        assert runner.run().status == "SUCCESS"
        assert isinstance(runner.clock, WallClock)


def test_a_simulation_asked_for_realtime_is_paced(tmp_path):
    result, lines, runner = run(tmp_path, "root:\n  wait: {seconds: 0.2}\n", realtime=True)
    assert isinstance(runner.clock, PacedClock) and lines[0]["simulated"] is True
    assert result.wall_time_s >= 0.2
    fast = run(tmp_path, "root:\n  wait: {seconds: 0.2}\n", cfg=config())[0]
    assert (result.sim_time_s, result.ticks) == (fast.sim_time_s, fast.ticks)
