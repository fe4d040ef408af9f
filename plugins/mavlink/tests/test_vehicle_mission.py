"""Mission microservice over loopback UDP: upload, download, clear, set current, loss."""
import pytest

from executive.geometry import TILE_CM
from plugins.mavlink.gcs_client import MissionError
from plugins.mavlink.mission import fire, waypoint

from .helpers import Rig, make_lossy, mavlink, of_type

MISSION = [{"waypoint": [1, 2]}, {"fire": 2}, {"waypoint": [3.5, 4]}, {"waypoint": [7, 0.5]}]
EXPECTED = [waypoint(1 * TILE_CM, 2 * TILE_CM), fire(2), waypoint(3.5 * TILE_CM, 4 * TILE_CM),
            waypoint(7 * TILE_CM, 0.5 * TILE_CM)]
MISSION_TYPE = mavlink.MAV_MISSION_TYPE_MISSION


def item_int(mav, seq, x_ned, y_ned, command=mavlink.MAV_CMD_NAV_WAYPOINT, frame=mavlink.MAV_FRAME_LOCAL_NED,
             p1=0.0):
    mav.mission_item_int_send(1, 1, seq, frame, command, 0, 1, p1, 0, 0, 0, x_ned, y_ned, 0, MISSION_TYPE)


def acks(msgs):
    return [m.type for m in of_type(msgs, "MISSION_ACK")]


def test_upload_then_download_round_trip(rig):
    rig.gcs.upload_mission(MISSION)
    assert rig.vehicle.mission_items() == EXPECTED
    assert {"kind": "mission", "count": 4} in rig.vehicle.drain_events()
    assert rig.gcs.download_mission() == EXPECTED
    s = rig.vehicle.stats()
    assert s["uploads_ok"] == 1 and s["uploads_failed"] == 0 and s["upload_retries"] == 0


def test_waypoint_wire_form_is_ned_metres_1e4(rig):
    rig.gcs.upload_mission([{"waypoint": [1, 2]}])
    rig.mav.mission_request_int_send(1, 1, 0, MISSION_TYPE)
    item, = of_type(rig.run(0.05), "MISSION_ITEM_INT")
    assert (item.frame, item.command) == (mavlink.MAV_FRAME_LOCAL_NED, mavlink.MAV_CMD_NAV_WAYPOINT)
    # field (1 T, 2 T) = (30.48, 60.96) cm: NED north 0.6096 m, east 0.3048 m
    assert (item.x, item.y) == (6096, 3048)


def test_download_tolerates_several_requests_at_once_and_no_ack(rig):
    rig.gcs.upload_mission(MISSION)
    rig.mav.mission_request_list_send(1, 1, MISSION_TYPE)
    for seq in (0, 1, 2, 3, 2):                     # MAVProxy's burst, one repeated
        rig.mav.mission_request_int_send(1, 1, seq, MISSION_TYPE)
    got = rig.run(0.05)
    assert of_type(got, "MISSION_COUNT")[0].count == 4
    assert [m.seq for m in of_type(got, "MISSION_ITEM_INT")] == [0, 1, 2, 3, 2]
    # deprecated MISSION_REQUEST is answered with the float MISSION_ITEM
    rig.mav.mission_request_send(1, 1, 2, MISSION_TYPE)
    item, = of_type(rig.run(0.05), "MISSION_ITEM")
    assert (item.x, item.y) == pytest.approx((1.2192, 1.0668))
    # a request past the end is an INVALID_SEQUENCE ack; no final ACK is ever needed
    rig.mav.mission_request_int_send(1, 1, 4, MISSION_TYPE)
    assert acks(rig.run(0.05)) == [mavlink.MAV_MISSION_INVALID_SEQUENCE]
    assert rig.vehicle.mission_items() == EXPECTED


def test_clear_and_set_current(rig):
    rig.gcs.upload_mission(MISSION)
    rig.gcs.set_current(2)
    assert rig.vehicle.current == 2
    rig.mav.mission_set_current_send(1, 1, 9)      # no such item: unchanged, said so
    got = rig.run(0.05)
    assert of_type(got, "MISSION_CURRENT")[-1].seq == 2
    assert any("no mission item 9" in m.text for m in of_type(got, "STATUSTEXT"))
    assert rig.gcs.command(mavlink.MAV_CMD_DO_SET_MISSION_CURRENT, 1) == mavlink.MAV_RESULT_ACCEPTED
    assert rig.vehicle.current == 1
    rig.gcs.clear_mission()
    assert rig.vehicle.mission_items() == []
    events = [e["kind"] for e in rig.vehicle.drain_events()]
    assert events.count("set_current") == 2 and events[-1] == "mission_cleared"
    assert rig.gcs.download_mission() == []


def test_upload_with_30_percent_of_gcs_messages_dropped_completes_through_retries(rig):
    counts = make_lossy(rig.gcs.conn, drop=0.3, seed=7)
    items = [{"waypoint": [1 + i % 6, 1 + i // 6]} for i in range(20)] + [{"fire": 3}]
    rig.gcs.upload_mission(items, timeout=30.0)
    assert counts["dropped"] >= 5
    assert [(r.get("x_cm"), r.get("y_cm")) for r in rig.vehicle.mission_items()][:3] == \
        [pytest.approx((TILE_CM * (1 + i), TILE_CM)) for i in range(3)]
    assert len(rig.vehicle.mission_items()) == 21
    s = rig.vehicle.stats()
    assert s["uploads_ok"] == 1 and s["upload_retries"] >= 1


def test_out_of_order_and_duplicate_items(rig):
    rig.mav.mission_count_send(1, 1, 3, MISSION_TYPE)
    got = rig.run(0.05)
    assert [m.seq for m in of_type(got, "MISSION_REQUEST_INT")] == [0]
    item_int(rig.mav, 2, 3000, 4000)                # early: kept, 0 is still asked for
    item_int(rig.mav, 0, 1000, 2000)
    item_int(rig.mav, 0, 1000, 2500)                # duplicate: the latest wins
    got = rig.run(0.05)
    assert [m.seq for m in of_type(got, "MISSION_REQUEST_INT")] == [1]
    item_int(rig.mav, 1, 2000, 3000)
    got = rig.run(0.05)
    assert acks(got) == [mavlink.MAV_MISSION_ACCEPTED]
    assert rig.vehicle.mission_items() == [waypoint(25.0, 10.0), waypoint(30.0, 20.0), waypoint(40.0, 30.0)]
    assert rig.vehicle.stats()["upload_duplicates"] == 1


def test_broken_upload_fails_after_retries_and_keeps_the_old_mission(rig):
    rig.gcs.upload_mission(MISSION)
    rig.vehicle.drain_events()
    rig.mav.mission_count_send(1, 1, 3, MISSION_TYPE)
    rig.run(0.02)
    item_int(rig.mav, 0, 1000, 1000)                # then the GCS goes silent
    got = rig.run(2.0)
    requests = [m.seq for m in of_type(got, "MISSION_REQUEST_INT")]
    assert requests == [1, 1, 1, 1, 1, 1]           # first ask + 5 re-requests of item 1
    assert acks(got) == [mavlink.MAV_MISSION_OPERATION_CANCELLED]
    assert rig.vehicle.mission_items() == EXPECTED
    assert not [e for e in rig.vehicle.drain_events() if e["kind"] == "mission"]
    s = rig.vehicle.stats()
    assert s["uploads_failed"] == 1 and s["upload_retries"] == 5


def test_failure_comes_six_timeouts_after_the_last_progress():
    r = Rig()
    try:
        r.gcs.connect()
        r.mav.mission_count_send(1, 1, 2, MISSION_TYPE)
        r.step()
        start = r.t
        when = None
        while when is None and r.t < start + 3:
            r.step()
            if acks(r.gcs.poll()):
                when = r.t
        assert when == pytest.approx(start + 6 * 0.25, abs=0.02)
    finally:
        r.close()


def test_deprecated_mission_item_is_accepted_and_answered_in_kind(rig):
    rig.mav.mission_count_send(1, 1, 2, MISSION_TYPE)
    rig.run(0.02)
    rig.mav.mission_item_send(1, 1, 0, mavlink.MAV_FRAME_LOCAL_NED, mavlink.MAV_CMD_NAV_WAYPOINT, 0, 1,
                              0, 0, 0, 0, 0.5, 0.25, 0, MISSION_TYPE)   # metres
    got = rig.run(0.02)
    assert [m.seq for m in of_type(got, "MISSION_REQUEST")] == [1]     # asked the old way now
    rig.mav.mission_item_send(1, 1, 1, mavlink.MAV_FRAME_MISSION, mavlink.MAV_CMD_USER_1, 0, 1,
                              4, 0, 0, 0, 0, 0, 0, MISSION_TYPE)
    assert acks(rig.run(0.02)) == [mavlink.MAV_MISSION_ACCEPTED]
    assert rig.vehicle.mission_items() == [waypoint(25.0, 50.0), fire(4)]


def test_mavproxy_1e7_scaled_waypoints_land_on_the_same_points(rig):
    rig.mav.mission_count_send(1, 1, 2, MISSION_TYPE)
    rig.run(0.02)
    item_int(rig.mav, 0, int(0.6096 * 1e7), int(0.3048 * 1e7))       # what `wp load` sends for metres
    rig.run(0.02)
    item_int(rig.mav, 1, 6096, 3048)                                   # the MAVLink form
    assert acks(rig.run(0.02)) == [mavlink.MAV_MISSION_ACCEPTED]
    a, b = rig.vehicle.mission_items()
    assert (a["x_cm"], a["y_cm"]) == pytest.approx((b["x_cm"], b["y_cm"]), abs=1e-3)
    assert (b["x_cm"], b["y_cm"]) == pytest.approx((30.48, 60.96))


@pytest.mark.parametrize("command,frame,x,y,result", [
    (mavlink.MAV_CMD_NAV_TAKEOFF, mavlink.MAV_FRAME_LOCAL_NED, 0, 0, mavlink.MAV_MISSION_UNSUPPORTED),
    (mavlink.MAV_CMD_NAV_WAYPOINT, mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT, 0, 0,
     mavlink.MAV_MISSION_UNSUPPORTED_FRAME),
    (mavlink.MAV_CMD_NAV_WAYPOINT, mavlink.MAV_FRAME_LOCAL_NED, 30000, 1000,
     mavlink.MAV_MISSION_INVALID_PARAM5_X),          # 3 m north of an 8-tile (2.44 m) field
])
def test_rejected_item_aborts_the_upload_with_its_result_and_keeps_the_old_mission(rig, command, frame, x, y,
                                                                                   result):
    rig.gcs.upload_mission(MISSION)
    rig.mav.mission_count_send(1, 1, 2, MISSION_TYPE)
    rig.run(0.02)
    item_int(rig.mav, 0, x, y, command=command, frame=frame)
    got = rig.run(0.02)
    assert acks(got) == [result]
    assert rig.vehicle.mission_items() == EXPECTED
    assert any("old mission kept" in m.text for m in of_type(got, "STATUSTEXT"))
    assert rig.vehicle.stats()["uploads_failed"] == 1


def test_client_raises_the_vehicles_mission_result(rig):
    with pytest.raises(MissionError) as e:
        rig.gcs.upload_mission([{"waypoint": [1, 20]}])        # 20 tiles north of an 8-tile field
    assert e.value.result == mavlink.MAV_MISSION_INVALID_PARAM5_X


def test_empty_upload_clears_and_other_mission_types_are_refused(rig):
    rig.gcs.upload_mission(MISSION)
    rig.gcs.upload_mission([])
    assert rig.vehicle.mission_items() == []
    rig.mav.mission_count_send(1, 1, 2, mavlink.MAV_MISSION_TYPE_RALLY)      # fences: test_vehicle_fence.py
    got = rig.run(0.05)
    ack, = of_type(got, "MISSION_ACK")
    assert (ack.type, ack.mission_type) == (mavlink.MAV_MISSION_UNSUPPORTED, mavlink.MAV_MISSION_TYPE_RALLY)
    assert any("rally points are not supported" in text for _, text in rig.gcs.statustexts)
    rig.mav.mission_request_list_send(1, 1, mavlink.MAV_MISSION_TYPE_RALLY)   # MAVProxy asks on connect
    count, = of_type(rig.run(0.05), "MISSION_COUNT")
    assert (count.count, count.mission_type) == (0, mavlink.MAV_MISSION_TYPE_RALLY)


def test_lost_final_ack_is_repeated_when_the_gcs_resends_the_last_item(rig):
    rig.gcs.upload_mission(MISSION)
    rig.vehicle.drain_events()
    rig.gcs._send_item(3, EXPECTED[3])
    assert acks(rig.run(0.05)) == [mavlink.MAV_MISSION_ACCEPTED]
    assert rig.vehicle.drain_events() == []                      # nothing committed twice


def test_second_uploader_is_denied_while_an_upload_runs(rig):
    from plugins.mavlink.gcs_client import GroundStation
    other = GroundStation(f"udpout:127.0.0.1:{rig.port}", source_system=254, clock=lambda: rig.t, idle=rig.step)
    try:
        other.poll()
        rig.mav.mission_count_send(1, 1, 2, MISSION_TYPE)
        rig.run(0.02)
        other.conn.mav.mission_count_send(1, 1, 1, MISSION_TYPE)
        rig.step()
        assert [m.type for m in of_type(other.poll(), "MISSION_ACK")] == [mavlink.MAV_MISSION_DENIED]
    finally:
        other.close()


def test_the_ground_station_uploads_again_when_the_vehicle_gives_up(rig):
    """Every item of the first attempt is lost: the vehicle re-requests 5 times, cancels,
    and the ground station starts the upload again, which then completes."""
    write = rig.gcs.conn.write
    dropped = []

    def lose_first_items(buf):
        msgid = int.from_bytes(bytes(buf[7:10]), "little") if buf[0] == 0xFD else buf[5]
        if msgid == mavlink.MAVLINK_MSG_ID_MISSION_ITEM_INT and len(dropped) < 6:
            dropped.append(msgid)
            return
        write(buf)

    rig.gcs.conn.write = lose_first_items
    items = [waypoint(30.48, 60.96), waypoint(91.44, 60.96)]
    rig.gcs.upload_mission(items, timeout=10)
    assert len(dropped) == 6
    stats = rig.vehicle.stats()
    assert stats["uploads_failed"] == 1 and stats["uploads_ok"] == 1
    assert [(r["x_cm"], r["y_cm"]) for r in rig.vehicle.mission_items()] == [(30.48, 60.96), (91.44, 60.96)]
