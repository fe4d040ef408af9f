"""Fence uploads (MAV_MISSION_TYPE_FENCE): exclusion polygons and circles, local or global, become
the no-go zones (blackboard `no_go`, field cm); what we do not support is refused by the protocol."""
import pytest

from plugins.mavlink.geo import Origin, field_to_geo
from plugins.mavlink.vehicle import VehicleOptions

from .helpers import Rig, mavlink, of_type

FENCE = mavlink.MAV_MISSION_TYPE_FENCE
LOCAL = mavlink.MAV_FRAME_LOCAL_NED
VERTEX, CIRCLE = mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_EXCLUSION, mavlink.MAV_CMD_NAV_FENCE_CIRCLE_EXCLUSION
ORIGIN = Origin(47.3977, 8.5456, 0.0)


def ned(x_cm, y_cm):
    """LOCAL_NED MISSION_ITEM_INT x/y of a field point: north = field y, east = field x, metres * 1e4."""
    return round(y_cm / 100 * 1e4), round(x_cm / 100 * 1e4)


def upload_fence(rig, items, mission_type=FENCE):
    """items: (command, frame, param1, x, y); the MISSION_ACKs seen."""
    rig.mav.mission_count_send(1, 1, len(items), mission_type)
    acks = []
    for _ in range(100):
        for m in rig.run(0.01):
            if m.get_type() == "MISSION_REQUEST_INT":
                assert m.mission_type == mission_type
                command, frame, p1, x, y = items[m.seq]
                rig.mav.mission_item_int_send(1, 1, m.seq, frame, command, 0, 1, p1, 0, 0, 0, x, y, 0, mission_type)
            elif m.get_type() == "MISSION_ACK":
                acks.append((m.type, m.mission_type))
        if acks:
            return acks
    return acks


SQUARE = [(100.0, 100.0), (160.0, 100.0), (160.0, 160.0), (100.0, 160.0)]


def test_a_local_polygon_and_circle_become_no_go_zones(rig):
    items = [(VERTEX, LOCAL, 4, *ned(*p)) for p in SQUARE] + [(CIRCLE, LOCAL, 0.25, *ned(60.0, 200.0))]
    assert upload_fence(rig, items) == [(mavlink.MAV_MISSION_ACCEPTED, FENCE)]
    assert rig.vehicle.no_go() == [{"polygon": [list(p) for p in SQUARE]},
                                   {"circle": {"center": [60.0, 200.0], "radius_cm": 25.0}}]
    events = rig.vehicle.drain_events()
    assert {"kind": "fence", "zones": rig.vehicle.no_go()} in events
    assert rig.vehicle.mission_items() == []                      # the mission is another list
    # downloaded as it came
    rig.mav.mission_request_list_send(1, 1, FENCE)
    assert of_type(rig.run(0.05), "MISSION_COUNT")[-1].count == 5
    rig.mav.mission_request_int_send(1, 1, 4, FENCE)
    item, = of_type(rig.run(0.05), "MISSION_ITEM_INT")
    assert (item.command, item.frame, item.param1, item.x, item.y, item.mission_type) == \
        (CIRCLE, LOCAL, 0.25, *ned(60.0, 200.0), FENCE)
    # cleared
    rig.mav.mission_clear_all_send(1, 1, FENCE)
    rig.run(0.05)
    assert rig.vehicle.no_go() == [] and {"kind": "fence", "zones": []} in rig.vehicle.drain_events()


def test_a_global_fence_needs_the_origin():
    r = Rig(options=VehicleOptions(origin=ORIGIN))
    try:
        r.gcs.connect()
        e7 = [tuple(round(v * 1e7) for v in field_to_geo(ORIGIN, *p)) for p in SQUARE[:3]]
        frame = mavlink.MAV_FRAME_GLOBAL_INT
        assert upload_fence(r, [(VERTEX, frame, 3, *p) for p in e7]) == [(mavlink.MAV_MISSION_ACCEPTED, FENCE)]
        polygon, = r.vehicle.no_go()
        for got, want in zip(polygon["polygon"], SQUARE[:3]):
            assert got == pytest.approx(list(want), abs=1.0)
    finally:
        r.close()


@pytest.mark.parametrize("items,result,why", [
    ([(mavlink.MAV_CMD_NAV_FENCE_POLYGON_VERTEX_INCLUSION, LOCAL, 3, 0, 0)] * 3, "UNSUPPORTED", "inclusion"),
    ([(mavlink.MAV_CMD_NAV_FENCE_CIRCLE_INCLUSION, LOCAL, 1, 0, 0)], "UNSUPPORTED", "inclusion"),
    ([(mavlink.MAV_CMD_NAV_FENCE_RETURN_POINT, LOCAL, 0, 0, 0)], "UNSUPPORTED", "return point"),
    ([(VERTEX, LOCAL, 4, 0, 0)] * 3, "INVALID_PARAM1", "not its vertices"),        # 3 of 4 vertices
    ([(VERTEX, LOCAL, 2, 0, 0)] * 2, "INVALID_PARAM1", "vertex count"),
    ([(CIRCLE, LOCAL, -1, 0, 0)], "INVALID_PARAM1", "radius"),
    ([(CIRCLE, mavlink.MAV_FRAME_GLOBAL_INT, 1, 473977000, 85456000)], "UNSUPPORTED_FRAME", "geographic origin"),
])
def test_fences_we_do_not_support_are_refused_and_the_old_one_kept(rig, items, result, why):
    good = [(CIRCLE, LOCAL, 0.2, *ned(50, 50))]
    assert upload_fence(rig, good) == [(mavlink.MAV_MISSION_ACCEPTED, FENCE)]
    before = rig.vehicle.no_go()
    mark = len(rig.gcs.statustexts)
    assert upload_fence(rig, items) == [(getattr(mavlink, "MAV_MISSION_" + result), FENCE)]
    assert rig.vehicle.no_go() == before
    assert any(why in text for _, text in rig.gcs.statustexts[mark:])


def test_rally_points_are_refused(rig):
    assert upload_fence(rig, [(mavlink.MAV_CMD_NAV_RALLY_POINT, LOCAL, 0, 0, 0)], mavlink.MAV_MISSION_TYPE_RALLY) \
        == [(mavlink.MAV_MISSION_UNSUPPORTED, mavlink.MAV_MISSION_TYPE_RALLY)]
