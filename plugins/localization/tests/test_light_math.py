import math
import random

import pytest

from executive import wrap180
from plugins.localization.light_math import LightFix, light_fix


# ---------------------------------------------------------------- forward model
def sensor_position(x, y, heading_deg, d, sensor_bearing_deg):
    t = math.radians(heading_deg + sensor_bearing_deg)
    return x + d * math.sin(t), y + d * math.cos(t)


def crossing_headings(x, y, d, sensor_bearing_deg, start_deg, direction, odo_offset):
    """Odometer headings (unwrapped, in rotation order) at which the sensor crosses
    x = 0 or y = 0 while the robot at (x, y) turns a full circle from start_deg.

    Found numerically (scan, then bisection) from the sensor's position alone.
    """
    sign = 1.0 if direction == "cw" else -1.0
    step = 0.25
    found = []
    for axis in (0, 1):
        def f(h):
            return sensor_position(x, y, h, d, sensor_bearing_deg)[axis]
        prev = 0.0
        for k in range(1, int(360 / step) + 1):
            cur = k * step
            a, b = start_deg + sign * prev, start_deg + sign * cur
            if (f(a) > 0) != (f(b) > 0):
                lo, hi = prev, cur
                for _ in range(60):
                    mid = 0.5 * (lo + hi)
                    if (f(start_deg + sign * mid) > 0) == (f(a) > 0):
                        lo = mid
                    else:
                        hi = mid
                found.append(0.5 * (lo + hi))
            prev = cur
    found.sort()  # turned angle since the start
    # true heading at each crossing, as the odometer reads it
    return [start_deg + sign * turned - odo_offset for turned in found]


def assert_fix(fix, x, y, odo_offset, tol=1e-7):
    assert fix.x_cm == pytest.approx(x, abs=tol)
    assert fix.y_cm == pytest.approx(y, abs=tol)
    assert wrap180(fix.dtheta_deg - odo_offset) == pytest.approx(0.0, abs=tol)


# ---------------------------------------------------------------- hand cases
def test_hand_case_third_quadrant_sensor_behind():
    # d = 10, centre (-5, -5): sensor crosses x=0 at sensor bearings 30, 150
    # (headings 210, 330) and y=0 at bearings 60, 300 (headings 240, 120);
    # smaller arcs 120 deg each -> x = y = -10*cos(60) = -5 (the documented formula)
    fix = light_fix([120.0, 210.0, 240.0, 330.0], 10.0)
    assert isinstance(fix, LightFix)
    assert (fix.x_cm, fix.y_cm, fix.dtheta_deg) == pytest.approx((-5.0, -5.0, 0.0), abs=1e-9)


def test_hand_case_sensor_in_front_first_quadrant():
    # d = 10, centre (5, 5), sensor ahead: x=0 crossed at bearing 210, 330;
    # y=0 at 120, 240 (cos = -0.5). Odometer reads 10 deg high.
    fix = light_fix([h + 10.0 for h in (120.0, 210.0, 240.0, 330.0)], 10.0, sensor_bearing_deg=0.0)
    assert (fix.x_cm, fix.y_cm, fix.dtheta_deg) == pytest.approx((5.0, 5.0, -10.0), abs=1e-9)


# ---------------------------------------------------------------- forward-model round trips
@pytest.mark.parametrize("qx,qy", [(-1, -1), (1, -1), (1, 1), (-1, 1)])
@pytest.mark.parametrize("sensor_bearing", [180.0, 0.0, 90.0, 233.0])
@pytest.mark.parametrize("direction", ["cw", "ccw"])
def test_all_quadrants(qx, qy, sensor_bearing, direction):
    d = 12.0
    x, y = qx * 0.45 * d, qy * 0.6 * d
    for odo_offset in (-35.0, 0.0, 17.0, 40.0):
        hs = crossing_headings(x, y, d, sensor_bearing, 77.0, direction, odo_offset)
        assert len(hs) == 4
        assert_fix(light_fix(hs, d, sensor_bearing), x, y, odo_offset)


def test_random_poses_inside_0_7_d():
    rng = random.Random(2024)
    for _ in range(150):
        d = rng.uniform(5.0, 15.0)
        x, y = rng.uniform(-0.7, 0.7) * d, rng.uniform(-0.7, 0.7) * d
        bearing = rng.choice([180.0, rng.uniform(0, 360)])
        off = rng.uniform(-40.0, 40.0)
        hs = crossing_headings(x, y, d, bearing, rng.uniform(0, 360), rng.choice(["cw", "ccw"]), off)
        rng.shuffle(hs)
        fix = light_fix(hs, d, bearing)
        assert_fix(fix, x, y, off)
        assert fix.pair_mismatch_deg < 1e-7


def test_crossing_outside_sensor_circle_but_within_d_of_both_lines():
    # x^2 + y^2 > d^2: crossings no longer alternate x, y, x, y
    d = 10.0
    for x, y in [(-9.0, -8.0), (8.5, -9.5), (9.0, 9.0), (-7.5, 9.2)]:
        assert x * x + y * y > d * d
        hs = crossing_headings(x, y, d, 180.0, 10.0, "cw", 12.0)
        assert_fix(light_fix(hs, d), x, y, 12.0)


def test_noisy_crossings_give_small_errors():
    rng = random.Random(5)
    d = 12.0
    for _ in range(100):
        x, y = rng.uniform(-0.7, 0.7) * d, rng.uniform(-0.7, 0.7) * d
        hs = crossing_headings(x, y, d, 180.0, rng.uniform(0, 360), "cw", 5.0)
        noisy = [h + rng.gauss(0.0, 0.2) for h in hs]
        fix = light_fix(noisy, d)
        # 0.2 deg noise on each crossing: half-arc error ~0.14 deg -> ~0.03 cm at d = 12
        assert abs(fix.x_cm - x) < 0.2 and abs(fix.y_cm - y) < 0.2
        assert abs(wrap180(fix.dtheta_deg - 5.0)) < 1.0


def test_common_detection_lag_shifts_only_the_heading():
    # every crossing detected 2 deg late in a clockwise turn: same position,
    # heading correction off by exactly the lag
    d, x, y = 10.0, -3.0, 4.0
    hs = crossing_headings(x, y, d, 180.0, 0.0, "cw", 0.0)
    fix = light_fix([h + 2.0 for h in hs], d)
    assert (fix.x_cm, fix.y_cm) == pytest.approx((x, y), abs=1e-7)
    assert fix.dtheta_deg == pytest.approx(-2.0, abs=1e-7)


# ---------------------------------------------------------------- bad input
@pytest.mark.parametrize("n", [0, 3, 5])
def test_wrong_number_of_crossings(n):
    with pytest.raises(ValueError, match="exactly 4"):
        light_fix([10.0 * i for i in range(n)], 10.0)


def test_crossings_that_cannot_be_paired():
    with pytest.raises(ValueError, match="cannot be paired"):
        light_fix([0.0, 10.0, 20.0, 30.0], 10.0)


def test_bad_sensor_distance():
    with pytest.raises(ValueError):
        light_fix([120.0, 210.0, 240.0, 330.0], 0.0)
    with pytest.raises(ValueError):
        light_fix([120.0, float("nan"), 240.0, 330.0], 10.0)
