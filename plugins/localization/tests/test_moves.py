import math

import pytest

from plugins.localization.moves import along_track_remaining, body_rate_to_wheel_dps, speed_to_wheel_dps


def test_wheel_speed_for_a_turn_in_place():
    # a 90 deg/s turn: each wheel rolls pi/2 * 7.5 cm per second on a 5.6 cm wheel
    wheel_cm_s = math.radians(90.0) * 7.5
    assert body_rate_to_wheel_dps(90.0, 15.0, 5.6) == pytest.approx(wheel_cm_s / (math.pi * 5.6) * 360.0)


def test_wheel_speed_for_a_speed():
    # one wheel circumference per second is 360 deg/s
    assert speed_to_wheel_dps(math.pi * 5.6, 5.6) == pytest.approx(360.0)


def test_along_track_remaining():
    assert along_track_remaining(0.0, 0.0, 3.0, 4.0, 0.6, 0.8) == pytest.approx(5.0)
    assert along_track_remaining(4.0, 0.0, 3.0, 0.0, 1.0, 0.0) == pytest.approx(-1.0)   # passed it
