import math
import random

import pytest

from executive import TILE_CM, centre_across_line, wrap180
from plugins.corrector.corrector_math import (LineFix, heading_error_deg,
                                              line_axis_for_heading, line_fix, nearest_axis_heading,
                                              nearest_gridline)


# ---------------------------------------------------------------- forward model
def sensor_xy(cx, cy, theta_deg, behind, separation, sensor):
    """Sensor position from the robot frame: behind the centre, left/right of it."""
    t = math.radians(theta_deg)
    fx, fy = math.sin(t), math.cos(t)      # forward
    rx, ry = math.cos(t), -math.sin(t)     # to the robot's right
    lateral = 0.5 * separation * (1 if sensor == "right" else -1)
    return cx - behind * fx + lateral * rx, cy - behind * fy + lateral * ry


def drive_across_line(x0, y0, theta_deg, behind, separation, line_axis, line_coord, forward=True):
    """Drive straight from (x0, y0); return (first sensor, s, centre at second hit).

    Each sensor's crossing is found by bisection on its travel-parametrised
    position; s is the signed centre travel (negative when reversing)."""
    t = math.radians(theta_deg)
    k = 0 if line_axis == "x" else 1
    sign = 1.0 if forward else -1.0

    def centre(travel):
        return x0 + travel * math.sin(t), y0 + travel * math.cos(t)

    def side_of_line(sensor, travel):
        return sensor_xy(*centre(travel), theta_deg, behind, separation, sensor)[k] - line_coord

    hits = {}
    for sensor in ("left", "right"):
        lo, hi = 0.0, sign * 200.0
        assert (side_of_line(sensor, lo) > 0) != (side_of_line(sensor, hi) > 0)
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            if (side_of_line(sensor, mid) > 0) == (side_of_line(sensor, lo) > 0):
                lo = mid
            else:
                hi = mid
        hits[sensor] = 0.5 * (lo + hi)
    first = min(hits, key=lambda s: abs(hits[s]))
    second = "right" if first == "left" else "left"
    return first, hits[second] - hits[first], centre(hits[second])


# ---------------------------------------------------------------- hand cases
def test_heading_error_hand_cases():
    assert heading_error_deg(10.0, 10.0, "left") == pytest.approx(45.0)  # asin would say 90
    assert heading_error_deg(10.0, 10.0, "right") == pytest.approx(-45.0)
    assert heading_error_deg(0.0, 12.0, "left") == 0.0
    assert heading_error_deg(12.0 / math.sqrt(3), 12.0, "left") == pytest.approx(30.0)
    # reversing: travel negative, the right sensor leads when turned clockwise
    assert heading_error_deg(-10.0, 10.0, "right") == pytest.approx(45.0)


def test_heading_error_bad_input():
    with pytest.raises(ValueError):
        heading_error_deg(1.0, 0.0, "left")
    with pytest.raises(ValueError):
        heading_error_deg(1.0, 10.0, "middle")


def test_nearest_gridline():
    assert nearest_gridline(40.0, TILE_CM, 8) == pytest.approx(TILE_CM)
    assert nearest_gridline(50.0, TILE_CM, 8) == pytest.approx(2 * TILE_CM)
    assert nearest_gridline(3.0, TILE_CM, 8) == pytest.approx(TILE_CM)       # not the wall
    assert nearest_gridline(300.0, TILE_CM, 8) == pytest.approx(7 * TILE_CM)  # not the wall
    assert nearest_gridline(-20.0, 10.0, 3) == pytest.approx(10.0)
    with pytest.raises(ValueError):
        nearest_gridline(10.0, TILE_CM, 1)
    with pytest.raises(ValueError):
        nearest_gridline(10.0, 0.0, 8)


def test_axis_helpers():
    assert nearest_axis_heading(3.0) == 0.0
    assert nearest_axis_heading(356.0) == 0.0
    assert nearest_axis_heading(100.0) == 90.0
    assert nearest_axis_heading(-95.0) == 270.0
    assert nearest_axis_heading(181.0) == 180.0
    assert line_axis_for_heading(2.0) == "y"
    assert line_axis_for_heading(178.0) == "y"
    assert line_axis_for_heading(88.0) == "x"
    assert line_axis_for_heading(271.0) == "x"


# ---------------------------------------------------------------- forward-model round trips
@pytest.mark.parametrize("nominal", [0.0, 90.0, 180.0, 270.0])
@pytest.mark.parametrize("forward", [True, False])
def test_recovers_heading_and_coordinate(nominal, forward):
    rng = random.Random(f"{nominal}-{forward}")
    for _ in range(50):
        eps = rng.uniform(-20.0, 20.0)
        theta = (nominal + eps) % 360.0
        behind, sep = rng.uniform(0.0, 10.0), rng.uniform(4.0, 16.0)
        axis = line_axis_for_heading(nominal)
        k = 0 if axis == "x" else 1
        line = 3 * TILE_CM
        # start 20 cm before the line in the direction of travel, anywhere along it
        travel_dir = math.sin(math.radians(nominal)) if k == 0 else math.cos(math.radians(nominal))
        start_across = line - (20.0 if forward else -20.0) * round(travel_dir)
        start_along = rng.uniform(40.0, 150.0)
        x0, y0 = (start_across, start_along) if k == 0 else (start_along, start_across)
        first, s, (cx, cy) = drive_across_line(x0, y0, theta, behind, sep, axis, line, forward)

        assert (s > 0) == forward or abs(eps) < 1e-9
        eps_got = heading_error_deg(s, sep, first)
        assert eps_got == pytest.approx(eps, abs=1e-7)
        second = "right" if first == "left" else "left"
        coord = centre_across_line(line, axis, nominal + eps_got, behind, sep, second)
        assert coord == pytest.approx(cx if k == 0 else cy, abs=1e-7)

        # the combined helper, from a rough heading estimate
        fix = line_fix(theta + rng.uniform(-25.0, 25.0), s, first, line, behind, sep)
        assert isinstance(fix, LineFix)
        assert fix.line_axis == axis
        assert wrap180(fix.theta_deg - theta) == pytest.approx(0.0, abs=1e-7)
        assert fix.coord_cm == pytest.approx(cx if k == 0 else cy, abs=1e-7)


def test_asin_would_be_wrong():
    # at 20 deg the travel between hits is c*tan(20); asin(s/c) = 21.3 deg
    first, s, _ = drive_across_line(50.0, 70.0, 20.0, 5.0, 10.0, "y", 3 * TILE_CM)
    assert first == "left"
    assert s == pytest.approx(10.0 * math.tan(math.radians(20.0)), abs=1e-9)
    assert heading_error_deg(s, 10.0, first) == pytest.approx(20.0, abs=1e-9)
    assert math.degrees(math.asin(s / 10.0)) == pytest.approx(21.34, abs=0.01)


def test_nearest_gridline_finds_the_crossed_line_from_a_rough_estimate():
    rng = random.Random(3)
    for _ in range(100):
        line = rng.randint(1, 7) * TILE_CM
        est = line + rng.uniform(-14.0, 14.0)  # estimate within half a tile
        assert nearest_gridline(est, TILE_CM, 8) == pytest.approx(line)
