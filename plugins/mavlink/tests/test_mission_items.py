"""Pure mission pieces: item decoding and the upload state machine's timing."""
import pytest

from plugins.mavlink.mission import (MAV_CMD_DO_SET_SERVO, MAV_CMD_NAV_WAYPOINT, MAV_CMD_USER_1,
                                     MAV_FRAME_LOCAL_NED, MAV_MISSION_INVALID_PARAM1,
                                     MAV_MISSION_INVALID_PARAM5_X, MAV_MISSION_INVALID_PARAM6_Y,
                                     MAV_MISSION_UNSUPPORTED, MAV_MISSION_UNSUPPORTED_FRAME, ItemRejected,
                                     MissionUpload, decode_item, encode_item, fire, waypoint)

FIELD = (243.84, 182.88)   # 8 x 6 tiles


def test_waypoint_item_int_and_float_forms():
    r = decode_item(MAV_CMD_NAV_WAYPOINT, MAV_FRAME_LOCAL_NED, 0, 12192, 6096, is_int=True, field_cm=FIELD)
    assert (r["x_cm"], r["y_cm"]) == pytest.approx((60.96, 121.92))
    assert r["point"] == pytest.approx([2.0, 4.0])
    r2 = decode_item(MAV_CMD_NAV_WAYPOINT, MAV_FRAME_LOCAL_NED, 0, 1.2192, 0.6096, is_int=False)
    assert r2 == r


def test_fire_items():
    assert decode_item(MAV_CMD_USER_1, 2, 3, 0, 0, is_int=True) == fire(3)
    assert decode_item(MAV_CMD_USER_1, 0, 0, 0, 0, is_int=True) == fire(1)     # 0 means one ball
    assert decode_item(MAV_CMD_DO_SET_SERVO, 0, 9, 1900, 0, is_int=True) == fire(1)
    with pytest.raises(ItemRejected) as e:
        decode_item(MAV_CMD_USER_1, 2, 1.5, 0, 0, is_int=True)
    assert e.value.result == MAV_MISSION_INVALID_PARAM1


@pytest.mark.parametrize("command,frame,x,y,result", [
    (22, MAV_FRAME_LOCAL_NED, 0, 0, MAV_MISSION_UNSUPPORTED),                    # NAV_TAKEOFF
    (MAV_CMD_NAV_WAYPOINT, 3, 0, 0, MAV_MISSION_UNSUPPORTED_FRAME),              # GLOBAL_RELATIVE_ALT
    (MAV_CMD_NAV_WAYPOINT, MAV_FRAME_LOCAL_NED, 19000, 1000, MAV_MISSION_INVALID_PARAM5_X),  # 1.9 m north
    (MAV_CMD_NAV_WAYPOINT, MAV_FRAME_LOCAL_NED, 1000, -10, MAV_MISSION_INVALID_PARAM6_Y),    # west of x=0
])
def test_rejections_carry_the_mission_result(command, frame, x, y, result):
    with pytest.raises(ItemRejected) as e:
        decode_item(command, frame, 0, x, y, is_int=True, field_cm=FIELD)
    assert e.value.result == result


def test_encode_decode_round_trip():
    for rec in (waypoint(12.34, 150.0), fire(4)):
        for as_int in (True, False):
            f = encode_item(rec, as_int=as_int)
            back = decode_item(f["command"], f["frame"], f["param1"], f["x"], f["y"], is_int=as_int)
            assert back == rec


def test_upload_requests_then_retries_every_timeout_then_fails():
    up = MissionUpload(2, (255, 190), timeout_s=0.25, max_retries=5)
    assert up.poll(0.0) == (up.REQUEST, 0)
    assert up.poll(0.2) is None
    for k in range(1, 6):                       # five re-requests, 0.25 s apart
        assert up.poll(0.25 * k) == (up.REQUEST, 0)
        assert up.retries == k
        assert up.poll(0.25 * k + 0.1) is None
    assert up.poll(1.5) == (up.FAILED, 0)


def test_upload_progress_resets_retries_and_takes_items_out_of_order():
    up = MissionUpload(3, (255, 190))
    up.poll(0.0)
    up.poll(0.3)                                # one retry of item 0
    assert up.receive(2, fire(1))               # early item 2 is kept
    assert up.receive(0, fire(2))
    assert up.poll(0.31) == (up.REQUEST, 1)     # next missing, at once, retries reset
    assert up.retries == 0
    assert up.receive(0, fire(5))               # a duplicate: latest wins
    assert up.duplicates == 1
    assert not up.receive(3, fire(1))           # outside 0..count-1
    assert up.receive(1, fire(3))
    assert up.poll(0.32) == (up.COMPLETE, None)
    assert up.items() == [fire(5), fire(3), fire(1)]
