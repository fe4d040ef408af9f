"""Commands from a ground station to a simulated robot: start, pause/continue, fire now,
emergency stop (within one control cycle), stop."""
import time

import pytest

from plugins.mavlink.gcs_client import CommandError
from plugins.mavlink.wire import mavlink

from .runrig import SimRun, drive, wait_for


def until_state(gcs, name, timeout=20.0):
    wait_for(lambda: gcs.telemetry()["state"] == name, timeout, gcs=gcs)


ITEMS = [{"waypoint": [3, 4]}, {"waypoint": [4, 8]}]     # a few seconds of wall time


def test_held_until_start_then_pause_continue_and_fire_now(tmp_path):
    run = SimRun(tmp_path)
    gcs = run.gcs()
    try:
        gcs.connect()
        gcs.upload_mission(ITEMS)
        robot = run.runner.robot
        before = robot.driver.true_pose()
        time.sleep(0.3)
        assert robot.driver.true_pose() == before and robot.paused      # held: waiting for start
        with pytest.raises(CommandError) as refused:
            gcs.fire(1)                                                 # not before the start
        assert refused.value.result == mavlink.MAV_RESULT_DENIED
        gcs.start()
        gcs.pause()
        until_state(gcs, "paused")
        held = robot.driver.true_pose()
        t_paused = time.monotonic()
        wait_for(lambda: time.monotonic() - t_paused > 0.5, gcs=gcs)
        assert robot.driver.true_pose() == held                          # holding still
        gcs.resume()
        until_state(gcs, "running")
        gcs.fire(1)
        balls = drive(gcs, lambda m: m.get_type() == "PARAM_VALUE" and m.param_id == "BALLS")
        assert balls.param_value == 4                                   # 5 in the magazine, one fired
        until_state(gcs, "done", timeout=30)
    finally:
        gcs.close()
    result = run.wait()
    assert result.status == "SUCCESS", result.reason
    assert result.stats["shots"] == 1
    fired = run.events("fired")
    assert len(fired) == 1 and fired[0]["source"] == "ground station"
    kinds = [e["kind"] for e in run.events() if e["kind"] in ("link_start", "paused", "resumed")]
    assert kinds == ["paused", "link_start", "resumed", "paused", "resumed"]
    # a held free-running simulation keeps to the wall clock: the pause lasted >= 0.5 s of run time
    pauses = [e["t"] for e in run.events() if e["kind"] in ("paused", "resumed")]
    assert pauses[3] - pauses[2] >= 0.45


@pytest.mark.parametrize("via", ["terminate", "disarm"])
def test_emergency_stop_halts_within_the_cycle(tmp_path, via):
    run = SimRun(tmp_path)
    gcs = run.gcs()
    try:
        gcs.connect()
        gcs.upload_mission(ITEMS)
        gcs.start()
        robot = run.runner.robot
        start = robot.driver.true_pose()
        wait_for(lambda: robot.driver.true_pose() != start, gcs=gcs)   # localizing: the wheels turn
        gcs.estop(via=via)
    finally:
        gcs.close()
    result = run.wait()
    assert result.status == "FAILURE"
    source = "DO_FLIGHTTERMINATION" if via == "terminate" else "COMPONENT_ARM_DISARM"
    assert result.reason == f"emergency stop: ground station ({source})"
    estop = run.events("estop")
    end = run.lines()[-1]
    assert len(estop) == 1 and end["type"] == "end"
    assert end["t"] == estop[0]["t"]            # the loop halted in the cycle the command came in
    ticks = [line for line in run.lines() if line["type"] == "tick"]
    assert ticks[-1]["t"] < estop[0]["t"]       # and the tree was not ticked again
    assert all(v == 0.0 for v in robot.commands.values())


def test_stop_ends_the_run_and_the_ground_station_hears_how(tmp_path):
    run = SimRun(tmp_path)
    gcs = run.gcs()
    try:
        gcs.connect()
        gcs.start()
        until_state(gcs, "running")
        gcs.stop()
        result = run.wait()
        until_state(gcs, "failed", timeout=3)          # the last HEARTBEAT tells the end
        assert (3, "mission failed: stopped by the ground station") in gcs.statustexts
    finally:
        gcs.close()
    assert result.status == "FAILURE" and result.reason == "stopped by the ground station"


def test_nan_disarm_and_nan_terminate_are_denied_and_the_run_goes_on(tmp_path):
    # paced: unpaced, the simulator (~200x real time) can finish the mission before the real stop
    run = SimRun(tmp_path, realtime=True)
    gcs = run.gcs()
    nan = float("nan")
    try:
        gcs.connect()
        gcs.start()
        until_state(gcs, "running")
        # (param2 NaN is "unused": MAVSDK's plain disarm; an infinite one is refused)
        for params in ((nan,), (0, float("inf")), (0, -float("inf"))):
            assert gcs.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, *params) == mavlink.MAV_RESULT_DENIED
        assert gcs.command(mavlink.MAV_CMD_DO_FLIGHTTERMINATION, nan) == mavlink.MAV_RESULT_DENIED
        time.sleep(0.2)
        assert run.thread.is_alive() and run.runner.robot.estop_reason is None
        gcs.stop()                                   # a real stop still works
    finally:
        gcs.close()
    result = run.wait()
    assert result.reason == "stopped by the ground station"
    assert run.events("estop") == [] and len(run.events("link_stop")) == 1
