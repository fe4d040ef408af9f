"""Link loss (continue / hold until the ground station is back) and signing (key from the
environment; unsigned, wrongly signed and replayed messages refused, counted, traced)."""
import hashlib

import pytest

from plugins.mavlink.gcs_client import GCSTimeout
from plugins.mavlink.wire import mavlink

from .helpers import record_writes, send_raw
from .runrig import SimRun, wait_for

ITEMS = [{"waypoint": [3, 4]}, {"waypoint": [4, 8]}, {"waypoint": [8, 9]}]
PASSPHRASE = "istallion-test-passphrase"
KEY = hashlib.sha256(PASSPHRASE.encode()).digest()


def _state(gcs, name, timeout=20.0):
    wait_for(lambda: gcs.telemetry()["state"] == name, timeout, gcs=gcs)


def _sim_wait(run, seconds):
    clock = run.runner.clock
    until = clock.now() + seconds
    wait_for(lambda: clock.now() >= until, timeout=10 + 20 * seconds)


def test_link_loss_hold_until_the_ground_station_is_back(tmp_path):
    run = SimRun(tmp_path, link={"link_loss": "hold", "link_timeout_s": 0.4})
    gcs = run.gcs()
    gcs.connect()
    gcs.upload_mission(ITEMS)
    gcs.start()
    gcs.close()                                         # the ground station falls silent
    robot = run.runner.robot
    wait_for(lambda: robot.paused, timeout=10)
    # waits in the run's own (paced) time: a loaded machine may run the loop late
    _sim_wait(run, 0.2)                                 # the wheels spin down (motor deceleration)
    held = robot.driver.true_pose()
    _sim_wait(run, 0.3)
    assert robot.paused and robot.driver.true_pose() == held
    back = run.gcs()                                   # a ground station again: the robot carries on
    try:
        back.connect()
        _state(back, "done", timeout=30)
    finally:
        back.close()
    result = run.wait()
    assert result.status == "SUCCESS", result.reason
    kinds = [e["kind"] for e in run.events() if e["kind"].startswith("link_") or e["kind"] in ("paused", "resumed")]
    after_start = kinds[kinds.index("link_start"):]
    assert after_start[:6] == ["link_start", "resumed", "link_lost", "link_hold", "paused", "link_regained"]
    assert after_start[6] == "resumed"
    assert run.events("link_lost")[0]["policy"] == "hold"


def test_link_loss_continue_is_the_default(tmp_path):
    run = SimRun(tmp_path, link={"link_timeout_s": 0.2})
    gcs = run.gcs()
    gcs.connect()
    gcs.upload_mission(ITEMS[:1])
    gcs.start()
    gcs.close()
    result = run.wait()
    assert result.status == "SUCCESS", result.reason
    lost = run.events("link_lost")
    assert lost and lost[0]["policy"] == "continue"
    assert not [e for e in run.events("link_hold") if e["t"] > 0]     # never held after the start


def test_signing_rejects_unsigned_wrong_and_replayed(tmp_path, monkeypatch):
    monkeypatch.setenv("ISTALLION_TEST_KEY", PASSPHRASE)
    run = SimRun(tmp_path, link={"key_env": "ISTALLION_TEST_KEY"})
    try:
        for key in (None, bytes(32)):                  # unsigned, then a wrong key
            intruder = run.gcs(signing_key=key, retry_s=0.2)
            try:
                intruder.poll()
                with pytest.raises(GCSTimeout):
                    intruder.command(mavlink.MAV_CMD_MISSION_START, 0, 0, timeout=0.6)
                with pytest.raises(GCSTimeout):
                    intruder.set_param("BALLS", 1, timeout=0.6)
            finally:
                intruder.close()
        assert not run.link.started()
        gcs = run.gcs(signing_key=KEY)
        try:
            hb = gcs.connect()
            assert hb.get_signed()
            gcs.upload_mission(ITEMS[:1])
            gcs.start()
            frames = record_writes(gcs.conn)
            gcs.fire(1)
            fire_frame = next(f for f in frames if f[7:10] == b"\x4c\x00\x00")   # COMMAND_LONG (76)
            del gcs.conn.write
            send_raw(run.port, fire_frame)              # the same signed frame again: a replay
            wait_for(lambda: run.link.vehicle.stats()["signing_replayed"] >= 1, gcs=gcs)
            _state(gcs, "done", timeout=30)
        finally:
            gcs.close()
        result = run.wait()
    finally:
        if run.thread.is_alive():
            run.runner.request_stop("test failed")
    assert result.status == "SUCCESS", result.reason
    s = run.link.vehicle.stats()
    assert s["signing_unsigned_rejected"] >= 3 and s["signing_bad_signature"] >= 3
    assert s["signing_replayed"] == 1
    assert len(run.events("fired")) == 1               # the replayed fire did not fire again
    rejected = run.events("link_rejected")
    assert rejected and rejected[-1]["replayed"] == 1 and rejected[-1]["unsigned"] >= 3
    assert run.events("link_open")[0]["signed"] is True
    # the key is nowhere in the trace nor in the parameters
    trace = open(run.trace_path, encoding="utf-8").read()
    for secret in (PASSPHRASE, KEY.hex(), KEY.hex().upper()):
        assert secret not in trace
    assert not any(PASSPHRASE.upper() in name for name in run.link.vehicle.params.names())
