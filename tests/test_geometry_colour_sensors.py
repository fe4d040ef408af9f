"""The two colour sensors' geometry (executive.geometry): where each sensor is for a centre
pose, and the centre's coordinate across a gridline when a sensor is on it. The corrector and
the navigation's recovery both use them."""
import math
import random

import pytest

from executive import centre_across_line, colour_sensor_position


def test_sensor_position_by_hand():
    assert colour_sensor_position(10.0, 20.0, 0.0, 5.0, 12.0, "left") == pytest.approx((4.0, 15.0))
    assert colour_sensor_position(10.0, 20.0, 0.0, 5.0, 12.0, "right") == pytest.approx((16.0, 15.0))
    # facing east: behind is west, the left side is north
    assert colour_sensor_position(10.0, 20.0, 90.0, 5.0, 12.0, "left") == pytest.approx((5.0, 26.0))


def test_centre_across_line_by_hand():
    # facing north, horizontal line y = 100, right sensor 5 behind and 5 right
    assert centre_across_line(100.0, "y", 0.0, 5.0, 10.0, "right") == pytest.approx(105.0)
    # facing east, vertical line x = 60, left sensor (5 behind, 5 to the north)
    assert centre_across_line(60.0, "x", 90.0, 5.0, 10.0, "left") == pytest.approx(65.0)
    # facing south: the sensors behind are north of the centre
    assert centre_across_line(30.0, "y", 180.0, 4.0, 10.0, "left") == pytest.approx(26.0)


@pytest.mark.parametrize("bad", [dict(line_axis="z"), dict(sensor="centre")])
def test_a_wrong_axis_or_sensor_is_refused(bad):
    args = dict(line_cm=0.0, line_axis="x", heading_deg=0.0, behind_cm=1.0, separation_cm=1.0, sensor="left") | bad
    with pytest.raises(ValueError, match=repr(next(iter(bad.values())))):
        centre_across_line(**args)
    if "sensor" in bad:
        with pytest.raises(ValueError):
            colour_sensor_position(0.0, 0.0, 0.0, 1.0, 1.0, bad["sensor"])


def test_the_centre_across_the_line_puts_the_sensor_on_it():
    rng = random.Random(7)
    for _ in range(500):
        heading, behind, sep = rng.uniform(0, 360), rng.uniform(0, 10), rng.uniform(1, 20)
        sensor, axis, line = rng.choice(["left", "right"]), rng.choice("xy"), rng.uniform(-100, 400)
        centre = centre_across_line(line, axis, heading, behind, sep, sensor)
        other = rng.uniform(-100, 400)        # the coordinate along the line does not matter
        x, y = (centre, other) if axis == "x" else (other, centre)
        sx, sy = colour_sensor_position(x, y, heading, behind, sep, sensor)
        assert (sx if axis == "x" else sy) == pytest.approx(line, abs=1e-9)
        # the sensors are separation apart, behind the axle
        lx, ly = colour_sensor_position(x, y, heading, behind, sep, "left")
        rx, ry = colour_sensor_position(x, y, heading, behind, sep, "right")
        assert math.hypot(rx - lx, ry - ly) == pytest.approx(sep)
        assert math.hypot((lx + rx) / 2 - x, (ly + ry) / 2 - y) == pytest.approx(behind, abs=1e-9)
