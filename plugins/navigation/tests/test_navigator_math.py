import math
import statistics

import pytest

from executive import Pose, advance
from plugins.navigation.navigator_math import (NavigatorParams, drive_speeds, heading_to,
                                               rotate_speeds, turn_angle)
from plugins.navigation.tests.unicycle import step

PARAMS = NavigatorParams()


# --- heading_to / turn_angle -------------------------------------------------

@pytest.mark.parametrize("tx, ty, expected", [
    (0.0, 10.0, 0.0),      # north
    (10.0, 10.0, 45.0),
    (10.0, 0.0, 90.0),     # east
    (10.0, -10.0, 135.0),
    (0.0, -10.0, 180.0),
    (-10.0, -10.0, 225.0),
    (-10.0, 0.0, 270.0),   # west
    (-10.0, 10.0, 315.0),
    (math.sqrt(3.0), 1.0, 60.0),
])
def test_heading_to_compass(tx, ty, expected):
    assert heading_to(5.0, 7.0, 5.0 + tx, 7.0 + ty) == pytest.approx(expected, abs=1e-9)


def test_heading_to_round_trips_with_advance():
    for theta in (0.0, 12.5, 90.0, 179.0, 181.0, 269.9, 359.0):
        tx, ty = advance(3.0, -4.0, theta, 50.0)
        assert heading_to(3.0, -4.0, tx, ty) == pytest.approx(theta, abs=1e-9)


def test_heading_to_is_continuous_across_the_x_axis():
    # The seed's atan(dy/dx) jumps between +90 and -90 here; atan2(dx, dy) does not.
    above = heading_to(0.0, 0.0, 100.0, 0.01)
    below = heading_to(0.0, 0.0, 100.0, -0.01)
    assert above == pytest.approx(90.0 - math.degrees(0.01 / 100.0), abs=1e-9)
    assert below == pytest.approx(90.0 + math.degrees(0.01 / 100.0), abs=1e-9)
    west_above = heading_to(0.0, 0.0, -100.0, 0.01)
    west_below = heading_to(0.0, 0.0, -100.0, -0.01)
    assert abs(turn_angle(west_above, west_below)) < 0.02


@pytest.mark.parametrize("current, target, expected", [
    (0.0, 90.0, 90.0),
    (90.0, 0.0, -90.0),
    (350.0, 10.0, 20.0),
    (10.0, 350.0, -20.0),
    (0.0, 180.0, 180.0),
    (180.0, 0.0, 180.0),   # half turn is always +180 (clockwise)
    (10.0, 190.0, 180.0),
    (0.0, 181.0, -179.0),
    (720.0, -45.0, -45.0),
])
def test_turn_angle(current, target, expected):
    assert turn_angle(current, target) == pytest.approx(expected, abs=1e-9)


# --- drive_speeds: single commands -----------------------------------------

def test_on_the_line_and_aligned_drives_straight_at_cruise():
    left, right, done = drive_speeds(Pose(0.0, 0.0, 0.0), (0.0, 0.0), (0.0, 100.0), 300.0)
    assert not done
    assert left == pytest.approx(300.0) and right == pytest.approx(300.0)


def test_right_of_a_northbound_line_turns_left():
    # pose 2 cm east of the line x = 0, facing north: steer counter-clockwise
    left, right, done = drive_speeds(Pose(2.0, 10.0, 0.0), (0.0, 0.0), (0.0, 100.0), 300.0)
    assert not done and left < right


def test_heading_left_of_an_eastbound_line_turns_clockwise():
    # on the line y = 30 going east but pointing 10 degrees left (north of east)
    left, right, done = drive_speeds(Pose(10.0, 30.0, 80.0), (0.0, 30.0), (100.0, 30.0), 300.0)
    assert not done and left > right
    # the turn is proportional to the heading error towards the look-ahead point (here 10°)
    turn_rate = PARAMS.heading_gain_per_s * 10.0  # °/s of the body
    wheel_diff = turn_rate * PARAMS.wheelbase_cm / PARAMS.wheel_diameter_cm
    assert (left - right) / 2.0 == pytest.approx(wheel_diff, rel=1e-9)


def test_target_behind_turns_on_the_spot():
    left, right, done = drive_speeds(Pose(0.0, 0.0, 180.0), (0.0, 0.0), (0.0, 100.0), 300.0)
    assert not done
    assert left == pytest.approx(-right)


@pytest.mark.parametrize("y, done", [
    (99.6, True),    # 0.4 cm to go: within the default 0.5 cm
    (99.4, False),   # 0.6 cm to go
    (130.0, True),   # passed the target
    (99.6 - 20.0, False),
])
def test_done_on_along_track_remaining(y, done):
    # 3 cm off the line does not matter for done: only the along-track distance does
    left, right, is_done = drive_speeds(Pose(3.0, y, 0.0), (0.0, 0.0), (0.0, 100.0), 300.0)
    assert is_done is done
    if done:
        assert (left, right) == (0.0, 0.0)


def test_slows_down_near_the_target_but_not_below_the_floor():
    far, _, _ = drive_speeds(Pose(0.0, 50.0, 0.0), (0.0, 0.0), (0.0, 100.0), 400.0)
    near, _, _ = drive_speeds(Pose(0.0, 95.0, 0.0), (0.0, 0.0), (0.0, 100.0), 400.0)
    nearest, _, _ = drive_speeds(Pose(0.0, 99.0, 0.0), (0.0, 0.0), (0.0, 100.0), 400.0)
    assert far == pytest.approx(400.0)
    assert near == pytest.approx(400.0 * 5.0 / PARAMS.slow_radius_cm)
    assert nearest == pytest.approx(PARAMS.min_drive_dps)


def test_wheel_speeds_are_capped_keeping_the_ratio():
    params = NavigatorParams(max_wheel_dps=500.0)
    left, right, _ = drive_speeds(Pose(0.0, 0.0, 60.0), (0.0, 0.0), (0.0, 100.0), 480.0, params)
    assert max(abs(left), abs(right)) == pytest.approx(500.0)
    uncapped_l, uncapped_r, _ = drive_speeds(Pose(0.0, 0.0, 60.0), (0.0, 0.0), (0.0, 100.0), 480.0)
    assert left / right == pytest.approx(uncapped_l / uncapped_r)


def test_zero_length_leg_drives_from_the_pose():
    left, right, done = drive_speeds(Pose(0.0, 0.0, 90.0), (5.0, 5.0), (5.0, 5.0), 300.0)
    # heading 90, target at 45: turn left while moving forward
    assert not done and left < right and left + right > 0.0
    assert drive_speeds(Pose(5.0, 5.2, 0.0), (5.0, 5.0), (5.0, 5.0), 300.0)[2]


# --- drive_speeds: closed loop on an exact kinematic model -----------------

def drive_leg(start, target, theta0, cruise_dps=360.0, dt=0.02, params=PARAMS, max_time=60.0,
              from_xy=None):
    """Closed loop from start (or from_xy) until done: final pose, all poses, turn commands."""
    x0, y0 = from_xy if from_xy is not None else start
    pose = Pose(x0, y0, theta0)
    poses, turns = [pose], []
    for _ in range(int(max_time / dt)):
        left, right, done = drive_speeds(pose, start, target, cruise_dps, params)
        if done:
            return pose, poses, turns
        turns.append(left - right)
        pose = step(pose, left, right, dt, params.wheel_diameter_cm, params.wheelbase_cm)
        poses.append(pose)
    raise AssertionError("leg never finished")


def leg_errors(poses, start, target):
    """Along-track distance, cross-track error and heading error of each pose."""
    sx, sy = start
    length = math.hypot(target[0] - sx, target[1] - sy)
    ux, uy = (target[0] - sx) / length, (target[1] - sy) / length
    leg_heading = math.degrees(math.atan2(ux, uy))
    out = []
    for p in poses:
        dx, dy = p.x_cm - sx, p.y_cm - sy
        along = dx * ux + dy * uy
        cross = dx * uy - dy * ux
        heading_err = (p.theta_deg - leg_heading + 180.0) % 360.0 - 180.0
        out.append((along, cross, heading_err))
    return out


def sign_flips(values, dead_band):
    signs = [1 if v > 0 else -1 for v in values if abs(v) > dead_band]
    return sum(1 for a, b in zip(signs, signs[1:]) if a != b)


LEG_HEADINGS = [0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0, 17.0, 123.0, 251.0, 333.0]


@pytest.mark.parametrize("leg_heading", LEG_HEADINGS)
@pytest.mark.parametrize("initial_error", [5.0, -5.0])
def test_straight_legs_reach_the_target_and_hold_the_line(leg_heading, initial_error):
    start = (100.0, 120.0)
    target = advance(start[0], start[1], leg_heading, 2 * 30.48)
    final, poses, turns = drive_leg(start, target, leg_heading + initial_error)

    assert math.hypot(final.x_cm - target[0], final.y_cm - target[1]) < 1.0
    errors = leg_errors(poses, start, target)
    settled = [h for along, _, h in errors if along >= 20.0]
    assert len(settled) > 10
    assert statistics.pstdev(settled) < 0.5
    assert max(abs(h) for h in settled) < 1.5
    assert max(abs(c) for _, c, _ in errors) < 2.0
    # one correction and at most a small overshoot back, no chatter
    assert sign_flips(turns, dead_band=1.0) <= 2


@pytest.mark.parametrize("cruise_dps, dt", [(720.0, 0.02), (360.0, 0.05), (150.0, 0.1)])
def test_converges_at_other_speeds_and_control_rates(cruise_dps, dt):
    start, target = (0.0, 0.0), (0.0, 150.0)
    final, poses, turns = drive_leg(start, target, 5.0, cruise_dps=cruise_dps, dt=dt)
    assert math.hypot(final.x_cm - target[0], final.y_cm - target[1]) < 1.0
    assert sign_flips(turns, dead_band=1.0) <= 2


@pytest.mark.parametrize("y_offset", [0.0, 0.5, -0.5, 3.0])
@pytest.mark.parametrize("direction", [1.0, -1.0])
def test_leg_along_the_x_axis_converges(y_offset, direction):
    # The design's "bouncing" case: driving parallel to x, starting a little off the line.
    start = (150.0, 30.48)
    target = (150.0 + direction * 4 * 30.48, 30.48)
    leg_heading = 90.0 if direction > 0 else 270.0
    final, poses, turns = drive_leg(start, target, leg_heading + 5.0,
                                    from_xy=(start[0], start[1] + y_offset))
    assert math.hypot(final.x_cm - target[0], final.y_cm - target[1]) < 1.0
    errors = leg_errors(poses, start, target)
    late = [c for along, c, _ in errors if along >= 60.0]
    assert max(abs(c) for c in late) < 0.3
    assert sign_flips(turns, dead_band=1.0) <= 2


def test_starting_far_off_heading_still_arrives():
    # facing away from the target: turns on the spot first, then drives
    final, _, _ = drive_leg((0.0, 0.0), (60.0, 0.0), 250.0)
    assert math.hypot(final.x_cm - 60.0, final.y_cm) < 1.0


# --- rotate_speeds ------------------------------------------------------------

def rotate(theta0, target, max_dps=500.0, dt=0.02, params=PARAMS):
    pose = Pose(0.0, 0.0, theta0)
    signs = []
    for _ in range(int(20.0 / dt)):
        left, right, done = rotate_speeds(pose.theta_deg, target, max_dps, params)
        if done:
            return pose, signs
        assert left == pytest.approx(-right)  # on the spot
        assert abs(left) <= max_dps
        signs.append(1 if left > 0 else -1)
        pose = step(pose, left, right, dt, params.wheel_diameter_cm, params.wheelbase_cm)
    raise AssertionError("rotation never finished")


@pytest.mark.parametrize("theta0, target, clockwise", [
    (0.0, 90.0, True),
    (90.0, 0.0, False),
    (350.0, 10.0, True),
    (10.0, 350.0, False),
    (30.0, 200.0, True),   # 170° clockwise beats 190° counter-clockwise
    (200.0, 30.0, False),
    (0.0, 180.0, True),    # exact half turn: +180, clockwise
])
def test_rotation_takes_the_minimal_way_and_stops_within_tolerance(theta0, target, clockwise):
    final, signs = rotate(theta0, target)
    assert abs(turn_angle(final.theta_deg, target)) <= PARAMS.rotate_tolerance_deg
    assert signs and all(s == (1 if clockwise else -1) for s in signs)  # never reverses


def test_rotation_slows_down_near_the_target():
    far = rotate_speeds(0.0, 90.0, 600.0)[0]
    near = rotate_speeds(0.0, 10.0, 600.0)[0]
    nearest = rotate_speeds(0.0, 0.6, 600.0)[0]
    assert far == pytest.approx(600.0)
    wheel_deg_to_go = 10.0 * PARAMS.wheelbase_cm / PARAMS.wheel_diameter_cm
    assert near == pytest.approx(PARAMS.rotate_gain_per_s * wheel_deg_to_go)
    assert nearest == pytest.approx(PARAMS.min_rotate_dps)


def test_rotation_done_within_tolerance():
    assert rotate_speeds(10.0, 10.4, 300.0) == (0.0, 0.0, True)
    assert rotate_speeds(359.8, 0.2, 300.0) == (0.0, 0.0, True)
    assert not rotate_speeds(10.0, 10.6, 300.0)[2]
    assert rotate_speeds(10.0, 12.0, 300.0, NavigatorParams(rotate_tolerance_deg=3.0))[2]
