import math

import pytest

from executive.geometry import advance
from plugins.mavlink import frames


def test_field_point_maps_to_ned_north_east_in_metres():
    # 30 cm east, 100 cm north of the origin: NED north 1.0 m, east 0.3 m
    assert frames.field_to_ned_m(30.0, 100.0) == pytest.approx((1.0, 0.3))
    assert frames.ned_m_to_field(1.0, 0.3) == pytest.approx((30.0, 100.0))


FIELD = (365.76, 365.76)   # 12 x 12 tiles


def test_mission_int_is_ned_metres_times_1e4():
    assert frames.field_to_mission_int(30.48, 60.96) == (6096, 3048)
    assert frames.decode_local_xy(6096, 3048) == pytest.approx((30.48, 60.96))


def test_mavproxy_1e7_form_decodes_to_the_same_point():
    # MAVProxy sends file metres * 1e7: 0.6096 m north, 0.3048 m east
    x, y = int(0.6096 * 1e7), int(0.3048 * 1e7)
    assert frames.decode_local_xy(x, y, field_cm=FIELD) == pytest.approx((30.48, 60.96), abs=1e-4)
    assert frames.decode_local_xy(x, y) == pytest.approx((30480.0, 60960.0), abs=1e-1)   # no field: no guess
    assert frames.decode_local_xy(x, y, mode="1e7") == pytest.approx((30.48, 60.96), abs=1e-4)
    # forcing 1e4 reads it 1000 times too far
    assert frames.decode_local_xy(x, y, mode="1e4") == pytest.approx((30480.0, 60960.0), abs=1e-1)


def test_scale_detection_reads_1e7_only_when_that_alone_is_inside_the_field():
    assert frames.int_xy_scale(12000, 20000, field_cm=FIELD) == 1e4      # inside read as 1e4
    assert frames.int_xy_scale(12000000, 20000000, field_cm=FIELD) == 1e7
    assert frames.int_xy_scale(990000, 10000, field_cm=FIELD) == 1e4     # 99 m north: outside either way
    assert frames.int_xy_scale(-12000000, 20000000, field_cm=FIELD) == 1e4
    assert frames.int_xy_scale(12000000, 400000, field_cm=FIELD) == 1e4     # read 1e7: 4 cm from a wall
    assert frames.int_xy_scale(12000000, 500000, field_cm=FIELD) == 1e7     # 5 cm: a robot centre can be
    assert frames.int_xy_scale(12000000, 20000000) == 1e4                 # no field known: MAVLink's
    with pytest.raises(ValueError):
        frames.int_xy_scale(0, 0, mode="metres")


@pytest.mark.parametrize("theta,yaw", [(0, 0.0), (90, math.pi / 2), (180, math.pi), (270, -math.pi / 2),
                                       (359, math.radians(-1))])
def test_heading_to_yaw(theta, yaw):
    assert frames.heading_to_yaw(theta) == pytest.approx(yaw)
    assert frames.yaw_to_heading(frames.heading_to_yaw(theta)) == pytest.approx(theta % 360)


def test_yaw_and_ned_agree_on_a_straight_move():
    # moving d along heading theta in the field moves (d cos yaw, d sin yaw) in NED
    for theta in (0, 30, 135, 250, 333):
        x, y = advance(10.0, 20.0, theta, 50.0)
        n0, e0 = frames.field_to_ned_m(10.0, 20.0)
        n1, e1 = frames.field_to_ned_m(x, y)
        yaw = frames.heading_to_yaw(theta)
        assert (n1 - n0, e1 - e0) == pytest.approx((0.5 * math.cos(yaw), 0.5 * math.sin(yaw)))


def test_velocity_maps_like_position():
    assert frames.field_velocity_to_ned(10.0, -20.0) == pytest.approx((-0.2, 0.1))
