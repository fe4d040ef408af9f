import math
import random

import pytest

from executive import wrap180, wrap360
from plugins.localization.ultrasonic_math import (coordinate_from_wall_reading, heading_correction,
                                                  position_from_walls, swept_arc_midpoint)

FIELD_CM = 8 * 30.48
MAX_RANGE_CM = 255.0


# ---------------------------------------------------------------- forward model
def wall_distance_ray(x, y, theta_deg, field_cm=FIELD_CM):
    """(distance, wall) from (x, y) along theta to the first of the four walls."""
    t = math.radians(theta_deg)
    dx, dy = math.sin(t), math.cos(t)
    hits = []
    if dx < -1e-12:
        hits.append((-x / dx, "west"))
    if dx > 1e-12:
        hits.append(((field_cm - x) / dx, "east"))
    if dy < -1e-12:
        hits.append((-y / dy, "south"))
    if dy > 1e-12:
        hits.append(((field_cm - y) / dy, "north"))
    return min(hits)


class Robot:
    """Robot rotating in place at (p, p); the sensor looks along the heading from
    sensor_offset in front of the rotation centre; odometer = true - odo_offset."""

    STEP_DEG = 0.5

    def __init__(self, p, sensor_offset, threshold, odo_offset):
        self.p, self.sensor_offset = p, sensor_offset
        self.threshold, self.odo_offset = threshold, odo_offset

    def reading(self, h):
        t = math.radians(h)
        sx, sy = self.p + self.sensor_offset * math.sin(t), self.p + self.sensor_offset * math.cos(t)
        return min(wall_distance_ray(sx, sy, h)[0], MAX_RANGE_CM)

    def seen(self, h):
        return self.reading(h) < self.threshold

    def turn_until(self, h, sign, want_seen):
        """Turn from h (sign +1 clockwise) to just past where seen() becomes want_seen."""
        prev = h
        for k in range(1, int(720 / self.STEP_DEG)):
            cur = h + sign * k * self.STEP_DEG
            if self.seen(cur) == want_seen:
                lo, hi = prev, cur
                for _ in range(60):
                    mid = 0.5 * (lo + hi)
                    if self.seen(mid) == want_seen:
                        hi = mid
                    else:
                        lo = mid
                return hi
            prev = cur
        raise AssertionError("edge never found")

    def odo(self, h):
        return wrap360(h - self.odo_offset)

    def localize(self, h0, edge, first_direction):
        """The documented procedure; returns odometer (alpha, beta)."""
        s = 1 if first_direction == "cw" else -1
        want = edge == "falling"  # falling: stop when the wall appears
        h = h0
        if self.seen(h) == want:  # e.g. facing the wall before a falling-edge run
            h = self.turn_until(h, s, not want)
        alpha = self.turn_until(h, s, want)
        h = self.turn_until(alpha, -s, not want)
        beta = self.turn_until(h, -s, want)
        return self.odo(alpha), self.odo(beta)


# ---------------------------------------------------------------- hand cases
def test_swept_arc_midpoint_hand_cases():
    assert swept_arc_midpoint(10.0, 50.0, "cw") == pytest.approx(30.0)
    assert swept_arc_midpoint(10.0, 50.0, "ccw") == pytest.approx(210.0)  # long way round
    assert swept_arc_midpoint(350.0, 30.0, "cw") == pytest.approx(10.0)
    assert swept_arc_midpoint(140.0, 290.0, "ccw") == pytest.approx(35.0)
    with pytest.raises(ValueError):
        swept_arc_midpoint(20.0, 20.0, "cw")
    with pytest.raises(ValueError):
        swept_arc_midpoint(20.0, 30.0, "left")


def test_falling_edge_hand_case_arc_over_180():
    # wall seen for true headings (150, 300); odometer reads 10 deg low.
    # cw until wall: alpha = 150-10; ccw through the 210 deg open arc: beta = 300-10.
    assert heading_correction(140.0, 290.0, "falling") == pytest.approx(10.0)
    # the short-arc midpoint of 140 and 290 would be 215: 180 deg off
    assert heading_correction(140.0, 290.0, "falling", "ccw") == pytest.approx(wrap180(45 - 215))


def test_rising_edge_hand_case():
    # wall seen for true headings (120, 330); odometer 20 deg low.
    # cw until the wall disappears: alpha = 330-20; ccw back across it: beta = 120-20.
    assert heading_correction(310.0, 100.0, "rising", "cw") == pytest.approx(20.0)
    # first rotation ccw: alpha = 120-20, then cw: beta = 330-20
    assert heading_correction(100.0, 310.0, "rising", "ccw") == pytest.approx(20.0)


def test_falling_edge_first_ccw_hand_case():
    # wall seen for true (150, 300), odometer 30 deg high: ccw until wall at 300+30,
    # then cw through the open arc until wall at 150+30 (=510 unwrapped)
    assert heading_correction(330.0, 180.0, "falling", "ccw") == pytest.approx(-30.0)


def test_bad_arguments():
    with pytest.raises(ValueError):
        heading_correction(1.0, 2.0, "sideways")
    with pytest.raises(ValueError):
        heading_correction(1.0, 2.0, "falling", "clockwise")
    with pytest.raises(ValueError):
        heading_correction(5.0, 365.0, "falling")


# ---------------------------------------------------------------- forward-model round trips
@pytest.mark.parametrize("edge", ["falling", "rising"])
@pytest.mark.parametrize("first", ["cw", "ccw"])
def test_recovers_true_heading_single_wall_arc(edge, first):
    rng = random.Random(f"{edge}-{first}")
    longer_than_180 = 0
    for _ in range(40):
        p = rng.uniform(6.0, 26.0)                  # on the corner tile's diagonal
        offset = rng.uniform(0.0, 8.0)
        # threshold above the sensor-to-corner distance: one wall-seen arc
        threshold = rng.uniform(p * math.sqrt(2) - offset + 3.0, 70.0)
        robot = Robot(p, offset, threshold, odo_offset=rng.uniform(-180.0, 180.0))
        alpha, beta = robot.localize(rng.uniform(0.0, 360.0), edge, first)
        dtheta = heading_correction(alpha, beta, edge, first)
        assert wrap180(dtheta - robot.odo_offset) == pytest.approx(0.0, abs=1e-7)
        sweep = wrap360(beta - alpha) if first == "ccw" else wrap360(alpha - beta)
        longer_than_180 += sweep > 180.0
    if edge == "rising":
        assert longer_than_180 == 40  # the wall arc is always > 180 here


@pytest.mark.parametrize("first", ["cw", "ccw"])
def test_falling_edge_split_wall_arc_open_arc_over_180(first):
    # Threshold below the distance to the corner: the walls are seen in two arcs
    # (near 180 and 270) and the open arc swept by the reverse rotation exceeds
    # 180 deg. The procedure is valid when it starts in the open field.
    rng = random.Random(99)
    for _ in range(40):
        p = rng.uniform(15.0, 26.0)
        threshold = rng.uniform(p + 3.0, p * math.sqrt(2) - 3.0)
        robot = Robot(p, 0.0, threshold, odo_offset=rng.uniform(-180.0, 180.0))
        start = rng.uniform(10.0, 80.0)  # facing out of the corner
        alpha, beta = robot.localize(start, "falling", first)
        sweep = wrap360(alpha - beta) if first == "cw" else wrap360(beta - alpha)
        assert sweep > 180.0
        dtheta = heading_correction(alpha, beta, "falling", first)
        assert wrap180(dtheta - robot.odo_offset) == pytest.approx(0.0, abs=1e-7)
        # the short-arc shortcut gets these wrong by 180 deg
        short_mid = wrap360(alpha + 0.5 * wrap180(beta - alpha))
        assert abs(wrap180(45.0 - short_mid - robot.odo_offset)) == pytest.approx(180.0, abs=1e-6)


# ---------------------------------------------------------------- position from walls
def test_position_from_walls_round_trip():
    rng = random.Random(8)
    for _ in range(100):
        x, y = rng.uniform(3, 60), rng.uniform(3, 60)
        o = rng.uniform(0, 8)
        robot_w = wall_distance_ray(x + o * math.sin(math.radians(270)), y, 270.0)
        robot_s = wall_distance_ray(x, y + o * math.cos(math.radians(180)), 180.0)
        assert robot_w[1] == "west" and robot_s[1] == "south"
        assert position_from_walls(robot_w[0], robot_s[0], o) == pytest.approx((x, y))


def test_position_from_walls_hand_case():
    # sensor 5 cm ahead, reads 10 cm to the west wall and 20 cm to the south wall
    assert position_from_walls(10.0, 20.0, 5.0) == pytest.approx((15.0, 25.0))


def test_coordinate_from_oblique_wall_reading():
    rng = random.Random(12)
    checked = 0
    for _ in range(300):
        x, y, o = rng.uniform(3, 60), rng.uniform(3, 60), rng.uniform(0, 8)
        h = rng.uniform(0, 360)
        t = math.radians(h)
        dist, wall = wall_distance_ray(x + o * math.sin(t), y + o * math.cos(t), h)
        if wall not in ("west", "south"):
            continue
        got = coordinate_from_wall_reading(dist, h, wall, o)
        assert got == pytest.approx(x if wall == "west" else y)
        checked += 1
    assert checked > 50


def test_coordinate_from_wall_reading_rejects_heading_away_from_wall():
    with pytest.raises(ValueError):
        coordinate_from_wall_reading(10.0, 90.0, "west")
    with pytest.raises(ValueError):
        coordinate_from_wall_reading(10.0, 0.0, "south")
    with pytest.raises(ValueError):
        coordinate_from_wall_reading(10.0, 180.0, "north")
