"""Turning points about a centre (executive.geometry.turn_about, turn_all_about), clockwise as
headings turn. The corrector turns its track with them; the navigation's recovery applies a
re-localization to an older estimate with them."""
import math
import random

import pytest

from executive import Pose, advance, turn_about, turn_all_about


def test_turn_about_by_hand():
    # a quarter turn clockwise about the origin takes north (0, 1) to east (1, 0)
    assert turn_about(0.0, 1.0, 0.0, 0.0, 90.0) == pytest.approx((1.0, 0.0))
    assert turn_about(3.0, 2.0, 2.0, 2.0, 180.0) == pytest.approx((1.0, 2.0))
    assert turn_about(5.0, 7.0, 5.0, 7.0, 33.0) == (5.0, 7.0)


def test_a_turned_point_moves_with_the_heading():
    # the point d ahead of a pose, turned with the pose by dtheta about it, is d ahead at the new heading
    rng = random.Random(3)
    for _ in range(200):
        x, y, theta, d, dtheta = (rng.uniform(-300, 300), rng.uniform(-300, 300), rng.uniform(0, 360),
                                  rng.uniform(-50, 50), rng.uniform(-180, 180))
        ahead = advance(x, y, theta, d)
        assert turn_about(*ahead, x, y, dtheta) == pytest.approx(advance(x, y, theta + dtheta, d), abs=1e-9)


def test_turning_many_points_gives_exactly_what_turning_each_gives():
    rng = random.Random(8)
    for _ in range(200):
        cx, cy, dtheta = rng.uniform(-400, 400), rng.uniform(-400, 400), rng.uniform(-30, 30)
        points = [(rng.uniform(-400, 400), rng.uniform(-400, 400)) for _ in range(rng.randint(0, 20))]
        assert turn_all_about(points, cx, cy, dtheta) == [turn_about(px, py, cx, cy, dtheta) for px, py in points]


def test_a_turn_keeps_distances_to_the_centre():
    rng = random.Random(5)
    for _ in range(200):
        cx, cy, px, py = (rng.uniform(-400, 400) for _ in range(4))
        tx, ty = turn_about(px, py, cx, cy, rng.uniform(-360, 360))
        assert math.hypot(tx - cx, ty - cy) == pytest.approx(math.hypot(px - cx, py - cy), rel=1e-12, abs=1e-9)
        assert Pose(tx, ty).distance_to(Pose(cx, cy)) == pytest.approx(math.hypot(px - cx, py - cy), abs=1e-9)
