"""A collision the ultrasonic never saw: noticing it (WallCheck) and recovering (Recovery)."""
import math
import random

import pytest

from executive import Pose, centre_across_line
from plugins.navigation.recovery import (WallCheck, corrected, line_heading, same_line,
                                         wall_range_cm)
from plugins.navigation.tests.conftest import events

T = 30.48
FIELD = (12 * T, 12 * T)


def test_wall_range_along_the_heading():
    assert wall_range_cm(100.0, 50.0, 0.0, FIELD) == pytest.approx(12 * T - 50.0)
    assert wall_range_cm(100.0, 50.0, 90.0, FIELD) == pytest.approx(12 * T - 100.0)
    assert wall_range_cm(100.0, 50.0, 180.0, FIELD) == pytest.approx(50.0)
    assert wall_range_cm(100.0, 50.0, 270.0, FIELD) == pytest.approx(100.0)
    assert wall_range_cm(100.0, 100.0, 225.0, FIELD) == pytest.approx(100.0 * math.sqrt(2))   # into the corner
    assert wall_range_cm(-1.0, 50.0, 0.0, FIELD) == 0.0


def test_wall_check_trips_on_echoes_beyond_the_wall_only():
    check = WallCheck(margin_cm=4.0, count=2, sensor_offset_cm=8.0)
    pose = Pose(100.0, 200.0, 0.0)                       # the north wall 365.76 - 208 = 157.8 cm ahead
    assert not check.push(pose, 150.0, FIELD)            # an obstacle: shorter, no news
    assert not check.push(pose, 161.0, FIELD)            # within the margin (noise, rounding)
    assert not check.push(pose, 170.0, FIELD)            # one echo beyond ...
    assert not check.push(pose, None, FIELD)             # (no echo: skipped)
    assert check.push(pose, 171.0, FIELD)                # ... and a second in a row: collision
    assert check.last == (171.0, pytest.approx(157.76))
    check.reset()
    assert not check.push(pose, 171.0, FIELD)
    assert not WallCheck(margin_cm=0.0).push(pose, 300.0, FIELD)   # 0: off


def _crossing_travels(theta_deg, line, axis, start=(150.0, 75.0), b=5.0, sep=12.0):
    """Backing from `start` at the true heading: the travel at which each colour sensor is on the line."""
    t = math.radians(theta_deg)
    f, r = (math.sin(t), math.cos(t)), (math.cos(t), -math.sin(t))
    k = 0 if axis == "x" else 1
    out = []
    for lateral in (-sep / 2, sep / 2):                  # left, right
        p0 = start[k] - b * f[k] + lateral * r[k]
        out.append((p0 - line) / f[k])                   # p0 - s f = line
    return out


@pytest.mark.parametrize("theta, axis, line", [(76.5, "x", 121.92), (90.0, "x", 121.92), (260.0, "x", 182.88),
                                               (100.0, "x", 121.92), (10.0, "y", 60.96), (349.0, "y", 60.96),
                                               (190.0, "y", 91.44), (180.0, "y", 91.44)])
def test_line_heading_and_position_recover_the_true_pose(theta, axis, line):
    s_left, s_right = _crossing_travels(theta, line, axis)
    estimate = theta + 12.0                              # the estimate is off; it only picks the side
    assert line_heading(s_right - s_left, 12.0, estimate, axis) == pytest.approx(theta % 360.0)
    # the centre's coordinate when the left sensor is on the line
    t = math.radians(theta)
    centre = (150.0 - s_left * math.sin(t), 75.0 - s_left * math.cos(t))
    assert centre_across_line(line, axis, theta, 5.0, 12.0, "left") == pytest.approx(centre[0 if axis == "x" else 1])


def test_same_line_pairs_crossings_of_one_line():
    assert same_line([17.2], [48.7, 51.6], 12.0) is None           # a grazing crossing dropped: different lines
    assert same_line([17.2, 48.7], [51.6], 12.0) == (48.7, 51.6)
    assert same_line([], [3.0], 12.0) is None


def test_corrected_applies_the_relocalization_to_an_older_estimate():
    before, after = Pose(100.0, 100.0, 90.0), Pose(95.0, 90.0, 80.0)    # 10° anticlockwise, shifted
    assert corrected(before, before, after) == after
    p = corrected(Pose(110.0, 100.0, 90.0), before, after)               # 10 cm ahead of `before`
    assert (p.x_cm, p.y_cm, p.theta_deg) == (pytest.approx(95.0 + 10 * math.cos(math.radians(10))),
                                             pytest.approx(90.0 + 10 * math.sin(math.radians(10))),
                                             pytest.approx(80.0))


def test_a_clipped_obstacle_is_noticed_and_the_robot_recovers(scene):
    # a cylinder 13 cm beside the path (the body is 16 cm wide), and obstacle detection off, so the
    # robot clips it: held and turned 13°, its estimate runs on. The ultrasonic reads past the wall
    # the estimate puts ahead; the robot backs off, re-localizes on two gridlines, goes round
    beside = {"cylinder": {"center": [5.5, 2.5 + 13.0 / T], "radius_cm": 8}}
    r = scene("go_to: {target: [10, 2.5]}", start=(1.0, 2.5, 90.0), obstacles=[beside],
              modules={"pilot": {"use": "watchful", "obstacle_cm": 0, "wall_margin_cm": 4, "wall_count": 2}})
    assert r.status == "SUCCESS", r.reason
    collision, bumped = events(r, "collision"), events(r, "bumped")
    assert len(collision) == 1 and len(bumped) == 1 and 0 < bumped[0]["t"] - collision[0]["t"] < 1.0
    fixes = events(r, "relocalized")
    assert [f["axis"] for f in fixes[:2]] == ["x", "y"] and len(events(r, "recovered")) == 1
    assert math.hypot(r.pose_true.x_cm - 10 * T, r.pose_true.y_cm - 2.5 * T) < 2.0
    assert r.pose_true.distance_to(r.pose_est) < 2.0


def test_without_recovery_the_collision_fails_the_trip_with_the_reason(scene):
    beside = {"cylinder": {"center": [5.5, 2.5 + 13.0 / T], "radius_cm": 8}}
    r = scene("go_to: {target: [10, 2.5]}", start=(1.0, 2.5, 90.0), obstacles=[beside],
              modules={"pilot": {"use": "watchful", "obstacle_cm": 0, "wall_margin_cm": 4, "wall_count": 2,
                                 "recover": False}})
    assert r.status == "FAILURE" and "collision suspected at" in r.reason and "held or turned" in r.reason
    assert r.sim_time_s < 15.0 and all(v == 0.0 for v in r.robot.commands.values())


def test_corrected_is_the_formula_it_had_before_it_used_the_engines_turn():
    # recovery's own rotation, as it was written before it shared executive.turn_about
    def by_hand(pose, before, after):
        a = math.radians(after.theta_deg - before.theta_deg)
        dx, dy = pose.x_cm - before.x_cm, pose.y_cm - before.y_cm
        rx, ry = dx * math.cos(a) + dy * math.sin(a), -dx * math.sin(a) + dy * math.cos(a)
        return after.x_cm + rx, after.y_cm + ry, (pose.theta_deg + after.theta_deg - before.theta_deg) % 360.0

    rng = random.Random(11)
    for _ in range(500):
        pose, before, after = (Pose(rng.uniform(0, 370), rng.uniform(0, 370), rng.uniform(0, 360)) for _ in range(3))
        got = corrected(pose, before, after)
        assert (got.x_cm, got.y_cm, got.theta_deg) == pytest.approx(by_hand(pose, before, after), abs=1e-9)
