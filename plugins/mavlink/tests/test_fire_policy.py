"""Fire over an unsigned link is refused in a wall-clock run (`istallion run`) unless allowed
explicitly; a simulation or a signed link may fire."""
import logging

import pytest

from plugins.mavlink.gcs_client import CommandError
from plugins.mavlink.fire_now import UNSIGNED_FIRE, fire_refusal
from plugins.mavlink.wire import mavlink

from .runrig import SimRun


@pytest.mark.parametrize("signed, allow, simulated, refused", [
    (False, False, False, True),      # istallion run, no key, no flag
    (False, True, False, False),      # --allow-unsigned-fire
    (True, False, False, False),      # a signed link
    (False, False, True, False),      # a simulation runs free: no real crossbow
])
def test_fire_refusal_rule(signed, allow, simulated, refused):
    assert (fire_refusal(signed, allow, simulated) == UNSIGNED_FIRE) is refused


def wall_clock_run(tmp_path, allow):
    mission = tmp_path / "idle.yaml"
    mission.write_text("root:\n  wait: {seconds: 30}\n")
    return SimRun(tmp_path, mission=str(mission), realtime=True, max_time_s=20,
                  link={"hold_until_start": False, "allow_unsigned_fire": allow})


def test_wall_clock_run_refuses_unsigned_fire(tmp_path, caplog):
    caplog.set_level(logging.WARNING, logger="istallion.mavlink")
    run = wall_clock_run(tmp_path, allow=False)
    gcs = run.gcs()
    try:
        gcs.connect()
        with pytest.raises(CommandError) as refused:
            gcs.fire(1)
        assert refused.value.result == mavlink.MAV_RESULT_DENIED
        assert any(text.startswith("fire refused: the link is not signed") for _, text in gcs.statustexts)
        with pytest.raises(Exception) as upload:
            gcs.upload_mission([{"waypoint": [2, 2]}, {"fire": 1}])
        assert "DENIED" in str(upload.value)
        gcs.estop()
    finally:
        gcs.close()
    run.wait()
    assert run.events("link_fire_disabled")[0]["reason"] == UNSIGNED_FIRE
    assert "--allow-unsigned-fire" in caplog.text
    assert run.link.vehicle.mission_items() == []


def test_wall_clock_run_fires_when_allowed(tmp_path):
    run = wall_clock_run(tmp_path, allow=True)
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
