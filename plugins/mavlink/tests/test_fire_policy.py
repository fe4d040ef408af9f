"""Fire over an unsigned link is refused on a real robot (`istallion run`, a hardware
driver) unless allowed explicitly; a simulation (realtime or not) or a signed link may fire.
Where fire is refused, the ground station is told why in a STATUSTEXT."""
import logging

import pytest

from plugins.mavlink.gcs_client import CommandError
from plugins.mavlink.fire_now import UNSIGNED_FIRE, fire_refusal
from plugins.mavlink.wire import mavlink

from .runrig import BenchDriver, SimRun


@pytest.mark.parametrize("signed, allow, simulated, refused", [
    (False, False, False, True),      # istallion run, no key, no flag
    (False, True, False, False),      # --allow-unsigned-fire
    (True, False, False, False),      # a signed link
    (False, False, True, False),      # a simulation: no real crossbow
])
def test_fire_refusal_rule(signed, allow, simulated, refused):
    assert (fire_refusal(signed, allow, simulated) == UNSIGNED_FIRE) is refused


def idle_run(tmp_path, allow=False, **kw):
    mission = tmp_path / "idle.yaml"
    mission.write_text("root:\n  wait: {seconds: 30}\n")
    return SimRun(tmp_path, mission=str(mission), max_time_s=20,
                  link={"hold_until_start": False, "allow_unsigned_fire": allow}, **kw)


def texts(gcs):
    return [text for _, text in gcs.statustexts]


def test_real_run_refuses_unsigned_fire_and_says_why(tmp_path, caplog):
    caplog.set_level(logging.WARNING, logger="istallion.mavlink")
    run = idle_run(tmp_path, driver=BenchDriver)
    gcs = run.gcs()
    try:
        gcs.connect()
        # told as soon as it is heard, before it tries
        gcs.until(lambda m: True if any(t.startswith("fire commands refused: the link is not signed")
                                        for t in texts(gcs)) else None, 5)
        with pytest.raises(CommandError) as refused:
            gcs.fire(1)
        assert refused.value.result == mavlink.MAV_RESULT_DENIED
        assert "the link is not signed" in str(refused.value)       # the reason, with the ACK
        assert any(text.startswith("fire refused: the link is not signed") for text in texts(gcs))
        with pytest.raises(Exception) as upload:
            gcs.upload_mission([{"waypoint": [2, 2]}, {"fire": 1}])
        assert "DENIED" in str(upload.value)
        gcs.estop()
    finally:
        gcs.close()
    run.wait()
    assert run.runner.robot.simulator is None
    assert run.events("link_fire_disabled")[0]["reason"] == UNSIGNED_FIRE
    assert "--allow-unsigned-fire" in caplog.text
    assert run.link.vehicle.mission_items() == []


def test_real_run_fires_when_allowed(tmp_path):
    run = idle_run(tmp_path, allow=True, driver=BenchDriver)
    gcs = run.gcs()
    try:
        gcs.connect()
        gcs.fire(1)
        gcs.estop()
    finally:
        gcs.close()
    run.wait()
    assert run.events("link_fire")[0]["count"] == 1
    assert not run.events("link_fire_disabled")


def test_a_realtime_simulation_fires_unsigned(tmp_path):
    """A simulation on the wall clock (`istallion sim --realtime`) is still a simulation."""
    run = idle_run(tmp_path, realtime=True)
    gcs = run.gcs()
    try:
        gcs.connect()
        gcs.fire(1)
        gcs.until(lambda m: True if m.get_type() == "STATUSTEXT" and m.text.startswith("fired") else None, 10)
        gcs.estop()
    finally:
        gcs.close()
    run.wait()
    assert run.events("fired")[0]["source"] == "ground station"
    assert not run.events("link_fire_disabled")
    assert not any(text.startswith("fire commands refused") for text in texts(gcs))
