"""HEARTBEAT, SYS_STATUS, LOCAL_POSITION_NED, ATTITUDE, MISSION_CURRENT, STATUSTEXT, link loss."""
import math

import pytest

from executive.geometry import advance
from plugins.mavlink.statustext import SEVERITIES, event_severity, statustext_chunks
from plugins.mavlink.modes import mode_of_state
from plugins.mavlink.vehicle import VehicleOptions

from .helpers import Rig, mavlink, of_type


def test_heartbeat_identifies_a_generic_ground_rover(rig):
    hb = of_type(rig.run(1.1), "HEARTBEAT")[-1]
    assert hb.type == mavlink.MAV_TYPE_GROUND_ROVER
    assert hb.autopilot == mavlink.MAV_AUTOPILOT_GENERIC     # MAVProxy ignores INVALID
    assert hb.mavlink_version == 3
    assert not hb.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED
    assert hb.system_status == mavlink.MAV_STATE_STANDBY
    assert rig.gcs.conn.WIRE_PROTOCOL_VERSION == "2.0" and hb.get_header().mlen > 0


@pytest.mark.parametrize("state,armed,status", [
    ("running", True, mavlink.MAV_STATE_ACTIVE), ("paused", True, mavlink.MAV_STATE_ACTIVE),
    ("done", False, mavlink.MAV_STATE_STANDBY), ("failed", False, mavlink.MAV_STATE_CRITICAL),
    ("estopped", False, mavlink.MAV_STATE_FLIGHT_TERMINATION)])
def test_heartbeat_reflects_the_mission_state(rig, state, armed, status):
    rig.vehicle.set_mission_state(state)
    hb = of_type(rig.run(1.1), "HEARTBEAT")[-1]
    assert bool(hb.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED) == armed
    assert hb.custom_mode == mode_of_state(state).custom_mode
    assert hb.system_status == status
    assert rig.gcs.telemetry()["state"] == state


def test_rates_heartbeat_1hz_and_pose_at_telemetry_hz():
    r = Rig(options=VehicleOptions(telemetry_hz=4.0))
    try:
        r.gcs.connect()
        r.vehicle.set_pose(10, 20, 30)
        got = r.run(10.0)
        for kind, n in (("HEARTBEAT", 10), ("SYS_STATUS", 10), ("LOCAL_POSITION_NED", 40), ("ATTITUDE", 40)):
            assert abs(len(of_type(got, kind)) - n) <= 1, kind
    finally:
        r.close()


def test_local_position_ned_maps_field_y_to_north(rig):
    rig.vehicle.set_pose(120.0, 45.0, 250.0, vx=-8.0, vy=3.0, yaw_rate_dps=-12.0)
    got = rig.run(0.5)
    lp, att = of_type(got, "LOCAL_POSITION_NED")[-1], of_type(got, "ATTITUDE")[-1]
    assert (lp.x, lp.y, lp.z) == pytest.approx((0.45, 1.20, 0.0))
    assert (lp.vx, lp.vy) == pytest.approx((0.03, -0.08))
    assert att.yaw == pytest.approx(math.radians(250.0 - 360.0))
    assert att.yawspeed == pytest.approx(math.radians(-12.0))
    assert (att.roll, att.pitch) == (0.0, 0.0)
    assert lp.time_boot_ms == att.time_boot_ms and lp.time_boot_ms > 0


def test_pose_telemetry_round_trips_through_the_client(rig):
    # a known truth, moved with the field's own forward geometry; the client recovers it
    x, y = advance(50.0, 60.0, 30.0, 40.0)
    rig.vehicle.set_pose(x, y, 30.0)
    rig.run(0.5)
    pose = rig.gcs.telemetry()["pose"]
    assert (pose["x_cm"], pose["y_cm"]) == pytest.approx((x, y), abs=1e-4)
    assert pose["theta_deg"] == pytest.approx(30.0, abs=1e-4)


def test_mission_current_streamed_before_and_while_running(rig):
    rig.gcs.upload_mission([{"waypoint": [1, 1]}, {"waypoint": [2, 2]}, {"fire": 1}])
    before = of_type(rig.run(2.1), "MISSION_CURRENT")
    assert len(before) >= 2 and before[-1].mission_state == mavlink.MISSION_STATE_NOT_STARTED
    rig.vehicle.set_mission_state("running")
    mc = of_type(rig.run(2.1), "MISSION_CURRENT")
    assert len(mc) >= 2
    assert (mc[-1].seq, mc[-1].total, mc[-1].mission_state) == (0, 3, mavlink.MISSION_STATE_ACTIVE)
    rig.vehicle.item_reached(0)
    rig.vehicle.set_current(1)
    got = rig.run(0.05)
    assert [m.seq for m in of_type(got, "MISSION_ITEM_REACHED")] == [0]
    assert of_type(got, "MISSION_CURRENT")[-1].seq == 1
    with pytest.raises(ValueError):
        rig.vehicle.set_current(3)


def test_statustext_chunks_reassemble(rig):
    long_text = "waypoint 3 reached; heading error 4.2 deg; " * 4   # 176 chars
    rig.vehicle.statustext("notice", long_text)
    got = of_type(rig.run(0.05), "STATUSTEXT")
    assert len(got) == 4 and len({m.id for m in got}) == 1 and got[0].id != 0
    assert [m.chunk_seq for m in got] == [0, 1, 2, 3]
    assert rig.gcs.statustexts[-1] == (mavlink.MAV_SEVERITY_NOTICE, long_text)


def test_statustext_chunk_rules():
    assert statustext_chunks("short") == [b"short"]
    assert statustext_chunks("x" * 50) == [b"x" * 50]                       # fits: one chunk
    assert statustext_chunks("x" * 100) == [b"x" * 50, b"x" * 50, b""]      # NUL-terminating chunk
    cut = statustext_chunks("y" * 1000, max_chunks=4)
    assert b"".join(cut) == b"y" * 196 + b"..." and len(cut) == 4
    assert statustext_chunks("caf\u00e9") == [b"caf?"]                      # ASCII on the wire


def test_link_loss_after_timeout_and_back(rig):
    rig.run(1.0)
    assert not rig.vehicle.link_lost(rig.t)
    rig.vehicle.drain_events()
    t_silent = rig.t
    for _ in range(500):                 # the GCS stops polling, so stops its heartbeats
        rig.step()
        if rig.vehicle.link_lost(rig.t):
            break
    # the last heartbeat came at most 1 s before going silent; lost 3 s after it
    assert t_silent + 2.0 <= rig.t <= t_silent + 3.1
    assert rig.vehicle.drain_events() == [{"kind": "link_lost"}]
    rig.run(0.1)
    assert not rig.vehicle.link_lost(rig.t)
    assert rig.vehicle.drain_events() == [{"kind": "link_regained"}]


def test_no_link_before_any_ground_station():
    r = Rig()
    try:
        for _ in range(500):
            r.step()
        assert not r.vehicle.link_lost(r.t) and r.vehicle.link_age(r.t) is None
    finally:
        r.close()


@pytest.mark.parametrize("kind", ["launcher_jam", "localization_retry", "time_limit", "warning"])
def test_a_retry_or_a_warning_reaches_the_ground_station_as_a_warning(kind):
    assert event_severity(kind, {}) == SEVERITIES["warning"]


def test_routine_events_stay_info():
    assert event_severity("localized", {}) == SEVERITIES["info"]
