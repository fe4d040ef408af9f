"""drive / rotate / stop through the test kit, on the simulator (errors off)."""
import math

import pytest

from plugins.motion.motion_math import ramp_speed, wheel_deg_for_distance, wheel_deg_for_rotation

import os

FIELD = "missions/fields/open.yaml"
NEAR_WALL = os.path.join(os.path.dirname(__file__), "fields", "near_wall.yaml")
EXACT = dict(field=FIELD, slip_sigma=0.0)


def test_wheel_angles_by_hand():
    # a 5.6 cm wheel rolls 17.59 cm per turn
    assert wheel_deg_for_distance(math.pi * 5.6, 5.6) == pytest.approx(360.0)
    # 90° in place on a 15 cm wheelbase: each wheel rolls 11.78 cm = 241.07°
    assert wheel_deg_for_rotation(90, 15.0, 5.6) == pytest.approx(11.780972 / (math.pi * 5.6) * 360, rel=1e-6)
    assert ramp_speed(1000, 360) == 360 and ramp_speed(1, 360) == 40 and ramp_speed(50, 360) == 200


def test_drive_forward(run_behaviour):
    result = run_behaviour("drive: {distance_cm: 30}", **EXACT)
    assert result.status == "SUCCESS"
    assert abs(result.travel_cm() - 30) < 0.5
    # straight: the heading did not change
    assert abs((result.pose_true.theta_deg - result.start_true.theta_deg + 180) % 360 - 180) < 1.0


def test_drive_backwards(run_behaviour):
    result = run_behaviour("drive: {distance_cm: -20, speed_dps: 200}", **EXACT)
    assert result.status == "SUCCESS"
    start, end = result.start_true, result.pose_true
    th = math.radians(start.theta_deg)
    along = (end.x_cm - start.x_cm) * math.sin(th) + (end.y_cm - start.y_cm) * math.cos(th)
    assert along == pytest.approx(-20, abs=0.5)


@pytest.mark.parametrize("angle", [90, -90, 180, 360])
def test_rotate_in_place(run_behaviour, angle):
    result = run_behaviour(f"rotate: {{angle_deg: {angle}}}", **EXACT)
    assert result.status == "SUCCESS"
    turned = (result.pose_true.theta_deg - result.start_true.theta_deg) % 360
    assert min(abs(turned - angle % 360), 360 - abs(turned - angle % 360)) < 2.0
    assert result.travel_cm() < 0.5  # in place


def test_stop_succeeds_at_once(run_behaviour):
    result = run_behaviour("stop")
    assert result.status == "SUCCESS" and result.ticks == 1


def test_drive_into_wall_stops_at_the_wall_while_the_wheels_slip(run_behaviour):
    # open-loop on the tachometers: the motors keep turning against the wall, so
    # the drive "succeeds" while the robot stands at the wall and the odometer is wrong
    result = run_behaviour("drive: {distance_cm: 100}", field=NEAR_WALL)
    assert result.status == "SUCCESS"
    assert result.stats["collisions"] >= 1
    # the robot stopped at the wall (axle ~12 cm from it), it did not sink into it
    assert 8.0 < result.pose_true.x_cm < 14.0
    # the odometer (started at the field's known start pose) believes the whole 100 cm were driven
    assert abs(result.pose_est.distance_to(result.start_true) - 100) < 2 and result.travel_cm() < 40
