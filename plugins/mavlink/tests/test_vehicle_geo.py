"""A geographic origin on the vehicle: GPS_GLOBAL_ORIGIN, HOME_POSITION, GLOBAL_POSITION_INT,
mission items in global frames; without one, global items are refused."""
import pytest

from plugins.mavlink.geo import Origin, field_to_geo, geo_to_field
from plugins.mavlink.vehicle import VehicleOptions

from .helpers import Rig, mavlink, of_type

ORIGIN = Origin(47.3977, 8.5456, 30.0, 488.0)
MISSION_TYPE = mavlink.MAV_MISSION_TYPE_MISSION
GLOBAL_REL = mavlink.MAV_FRAME_GLOBAL_RELATIVE_ALT_INT


@pytest.fixture
def georig():
    r = Rig(options=VehicleOptions(origin=ORIGIN))
    r.gcs.connect()
    yield r
    assert r.vehicle.stats()["handler_errors"] == 0
    r.close()


def upload(rig, items, as_int=True):
    """(frame, x, y) waypoints by hand (MAVSDK's form); the MISSION_ACK types seen."""
    rig.mav.mission_count_send(1, 1, len(items), MISSION_TYPE)
    acks = []
    for _ in range(200):
        for m in rig.run(0.01):
            if m.get_type() == "MISSION_REQUEST_INT" or m.get_type() == "MISSION_REQUEST":
                frame, x, y = items[m.seq]
                send = rig.mav.mission_item_int_send if as_int else rig.mav.mission_item_send
                send(1, 1, m.seq, frame, mavlink.MAV_CMD_NAV_WAYPOINT, int(m.seq == 0), 1,
                     0.5, 1.0, 0.0, float("nan"), x, y, 5.0, MISSION_TYPE)
            elif m.get_type() == "MISSION_ACK":
                acks.append(m.type)
        if acks:
            return acks
    return acks


def e7(lat_lon):
    return round(lat_lon[0] * 1e7), round(lat_lon[1] * 1e7)


def test_without_an_origin_a_global_waypoint_is_refused_with_a_reason(rig):
    lat, lon = e7(field_to_geo(ORIGIN, 60.0, 60.0))
    assert upload(rig, [(GLOBAL_REL, lat, lon)]) == [mavlink.MAV_MISSION_UNSUPPORTED_FRAME]
    assert rig.vehicle.mission_items() == []
    assert any("geographic origin" in text for _, text in rig.gcs.statustexts)
    got = rig.run(1.1)
    assert not of_type(got, "GPS_GLOBAL_ORIGIN") and not of_type(got, "HOME_POSITION")
    assert rig.gcs.command(mavlink.MAV_CMD_REQUEST_MESSAGE, mavlink.MAVLINK_MSG_ID_HOME_POSITION) == \
        mavlink.MAV_RESULT_DENIED


@pytest.mark.parametrize("frame", [GLOBAL_REL, mavlink.MAV_FRAME_GLOBAL_INT, mavlink.MAV_FRAME_GLOBAL])
def test_global_waypoints_land_in_the_field_within_a_centimetre(georig, frame):
    points = [(91.44, 60.96), (200.0, 230.5)]
    items = [(frame, *e7(field_to_geo(ORIGIN, *p))) for p in points]
    assert upload(georig, items) == [mavlink.MAV_MISSION_ACCEPTED]
    got = georig.vehicle.mission_items()
    for record, (x, y) in zip(got, points):
        assert abs(record["x_cm"] - x) < 1.0 and abs(record["y_cm"] - y) < 1.0
        assert record["frame"] == frame
    # the download gives back exactly what came
    georig.mav.mission_request_int_send(1, 1, 1, MISSION_TYPE)
    item, = of_type(georig.run(0.05), "MISSION_ITEM_INT")
    assert (item.frame, item.x, item.y) == items[1]


def test_a_float_mission_item_carries_degrees(georig):
    lat, lon = field_to_geo(ORIGIN, 120.0, 150.0)
    assert upload(georig, [(GLOBAL_REL, lat, lon)], as_int=False) == [mavlink.MAV_MISSION_ACCEPTED]
    record, = georig.vehicle.mission_items()
    # MISSION_ITEM's float32 latitude: about 0.4 m of resolution at 47 degrees
    assert abs(record["x_cm"] - 120.0) < 60 and abs(record["y_cm"] - 150.0) < 60


def test_a_global_waypoint_outside_the_field_is_refused(georig):
    lat, lon = e7(field_to_geo(ORIGIN, -200.0, 100.0))
    assert upload(georig, [(GLOBAL_REL, lat, lon)]) == [mavlink.MAV_MISSION_INVALID_PARAM6_Y]


def test_origin_home_and_global_position_are_sent(georig):
    georig.vehicle.set_pose(120.0, 45.0, 250.0, vx=0.0, vy=10.0)
    got = georig.run(1.1)
    origin, home = of_type(got, "GPS_GLOBAL_ORIGIN")[-1], of_type(got, "HOME_POSITION")[-1]
    assert (origin.latitude, origin.longitude, origin.altitude) == (473977000, 85456000, 488000)
    assert (home.latitude, home.longitude, home.altitude) == (473977000, 85456000, 488000)
    assert (home.x, home.y, home.z) == (0.0, 0.0, 0.0)
    gp = of_type(got, "GLOBAL_POSITION_INT")[-1]
    x, y = geo_to_field(ORIGIN, gp.lat / 1e7, gp.lon / 1e7)
    assert (x, y) == pytest.approx((120.0, 45.0), abs=1.0)
    assert gp.hdg == round((250.0 + 30.0) % 360 * 100)
    assert (gp.relative_alt, gp.alt) == (0, 488000)
    # field +y at bearing 30: 10 cm/s north-north-east
    assert (gp.vx, gp.vy) == (9, 5)
    assert gp.time_boot_ms == of_type(got, "LOCAL_POSITION_NED")[-1].time_boot_ms
    assert georig.gcs.command(mavlink.MAV_CMD_REQUEST_MESSAGE, mavlink.MAVLINK_MSG_ID_HOME_POSITION) == \
        mavlink.MAV_RESULT_ACCEPTED
    assert of_type(georig.run(0.02), "HOME_POSITION")
