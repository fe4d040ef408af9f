import math

import pytest

from executive import LocalizationError, wrap180
from plugins.localization.light_math import fix_from_crossings, rotation_scale, sensor_placement

PLACEMENT = sensor_placement(5.0, 12.0)


def test_sensor_placement_by_hand():
    d_left, b_left = PLACEMENT["left"]
    d_right, b_right = PLACEMENT["right"]
    assert d_left == pytest.approx(math.sqrt(61.0)) and d_right == pytest.approx(math.sqrt(61.0))
    # behind (180) and to the left (toward 270) by atan(6/5) = 50.19 deg
    assert b_left == pytest.approx(180.0 + math.degrees(math.atan2(6.0, 5.0)))
    assert b_right == pytest.approx(180.0 - math.degrees(math.atan2(6.0, 5.0)))


def crossing_headings(cx, cy, d, bearing, start_true, sweep_true):
    """True headings (unwrapped, increasing) at which a sensor at (d, bearing) on a robot
    turning clockwise in place at (cx, cy) is on the line x = 0 or y = 0.

    Independent forward geometry: the sensor is at centre + d*(sin phi, cos phi),
    phi = heading + bearing; it is on x = 0 when sin phi = -cx/d and on y = 0 when
    cos phi = -cy/d.
    """
    a = math.degrees(math.asin(-cx / d))
    b = math.degrees(math.acos(-cy / d))
    phis = [a, 180.0 - a, b, -b]
    out = []
    for phi in phis:
        h = phi - bearing
        # every turn of the sweep that passes this sensor angle
        k = math.ceil((start_true - h) / 360.0)
        h += 360.0 * k
        while h <= start_true + sweep_true:
            out.append(h)
            h += 360.0
    return sorted(out)


@pytest.mark.parametrize("cx, cy, start_true, offset, scale", [
    (0.0, 0.0, 100.0, 0.0, 1.0),
    (-1.3, 2.1, 37.0, -8.0, 1.004),
    (2.5, -3.0, 300.0, 12.0, 0.996),
    (-4.0, -4.5, 210.0, 25.0, 1.01),
])
def test_fix_round_trip_both_sensors(cx, cy, start_true, offset, scale):
    """The odometer reads h = h0 + scale * (true - true0) with h0 = true0 + offset."""
    h0 = start_true + offset
    sweep_true = 470.0 / scale
    by_side = {}
    for side, (d, bearing) in PLACEMENT.items():
        true_h = crossing_headings(cx, cy, d, bearing, start_true, sweep_true)
        by_side[side] = [h0 + scale * (t - start_true) for t in true_h]
    fix = fix_from_crossings(by_side, PLACEMENT, h_ref=h0)
    assert fix.x_cm == pytest.approx(cx, abs=1e-6)
    assert fix.y_cm == pytest.approx(cy, abs=1e-6)
    assert fix.scale == pytest.approx(scale, abs=1e-9)
    h_end = h0 + 470.0
    true_end = start_true + 470.0 / scale
    assert wrap180(fix.true_heading(h_end) - true_end) == pytest.approx(0.0, abs=1e-6)


def test_rotation_scale_without_a_repeat_is_one():
    assert rotation_scale({"left": [10.0, 100.0, 190.0, 280.0]}) == 1.0
    assert rotation_scale({"left": [0.0, 90.0, 180.0, 270.0, 361.8]}) == pytest.approx(1.005)


def test_one_sensor_is_enough():
    true_h = crossing_headings(1.0, -2.0, *PLACEMENT["right"], 50.0, 380.0)
    fix = fix_from_crossings({"left": [], "right": true_h}, PLACEMENT, h_ref=50.0)
    assert fix.x_cm == pytest.approx(1.0, abs=1e-6) and fix.y_cm == pytest.approx(-2.0, abs=1e-6)


def test_fewer_than_four_crossings_fails_with_the_counts():
    with pytest.raises(LocalizationError) as info:
        fix_from_crossings({"left": [10.0, 95.0, 190.0], "right": []}, PLACEMENT, h_ref=0.0)
    text = str(info.value)
    assert "left sensor saw 3 line crossings" in text and "right sensor saw 0 line crossings" in text
