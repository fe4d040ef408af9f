import math

import pytest

from plugins.launcher.launcher_math import (Magazine, MagazineEmpty, Step, aim_heading,
                                            fire_sequence, landing_point, launch_position)


def test_fire_sequence_order_motors_and_signs():
    steps = fire_sequence(cock_deg=720.0, load_deg=90.0, fire_deg=45.0)
    assert [s.motor for s in steps] == ["m2", "m2", "m1", "m1"]
    cock, unwind, load, fire = steps
    assert cock.target_deg_delta == 720.0          # wind and cock
    assert unwind.target_deg_delta == -720.0       # reverse by the same amount
    assert load.target_deg_delta == -90.0          # m1 counter-clockwise loads
    assert fire.target_deg_delta == 45.0           # m1 clockwise releases the pin
    assert all(s.speed_dps > 0.0 for s in steps)
    # m2 ends where it started; m1 ends load - fire counter-clockwise of its start
    assert cock.target_deg_delta + unwind.target_deg_delta == 0.0


def test_fire_sequence_custom_unwind_and_speeds():
    steps = fire_sequence(360.0, 80.0, 30.0, unwind_deg=300.0, cock_dps=200.0,
                          load_dps=100.0, fire_dps=900.0)
    assert steps == [Step("m2", 360.0, 200.0), Step("m2", -300.0, 200.0),
                     Step("m1", -80.0, 100.0), Step("m1", 30.0, 900.0)]


@pytest.mark.parametrize("kwargs", [
    dict(cock_deg=0.0, load_deg=90.0, fire_deg=45.0),
    dict(cock_deg=360.0, load_deg=-90.0, fire_deg=45.0),
    dict(cock_deg=360.0, load_deg=90.0, fire_deg=45.0, fire_dps=0.0),
    dict(cock_deg=360.0, load_deg=90.0, fire_deg=45.0, unwind_deg=-1.0),
    dict(cock_deg=math.nan, load_deg=90.0, fire_deg=45.0),
])
def test_fire_sequence_rejects_non_positive_magnitudes(kwargs):
    with pytest.raises(ValueError):
        fire_sequence(**kwargs)


def test_magazine_counts_down_and_raises_when_empty():
    mag = Magazine(2)
    assert mag.count == 2 and not mag.empty
    assert mag.take() == 1
    assert mag.take() == 0
    assert mag.empty
    with pytest.raises(MagazineEmpty):
        mag.take()
    assert mag.count == 0  # a failed take changes nothing


@pytest.mark.parametrize("bad", [-1, 1.5])
def test_magazine_rejects_bad_counts(bad):
    with pytest.raises(ValueError):
        Magazine(bad)


def test_empty_magazine():
    with pytest.raises(MagazineEmpty):
        Magazine(0).take()


@pytest.mark.parametrize("dx, dy, expected", [
    (0.0, 50.0, 0.0), (50.0, 0.0, 90.0), (0.0, -50.0, 180.0), (-50.0, 0.0, 270.0),
    (30.0, 30.0, 45.0), (-30.0, -30.0, 225.0),
])
def test_aim_heading(dx, dy, expected):
    assert aim_heading(100.0, 80.0, 100.0 + dx, 80.0 + dy) == pytest.approx(expected)


def test_landing_point_hand_computed():
    # 60° east of north, 100 cm: x += 100 sin 60, y += 100 cos 60
    x, y = landing_point(10.0, 20.0, 60.0, 100.0)
    assert x == pytest.approx(10.0 + 50.0 * math.sqrt(3.0))
    assert y == pytest.approx(70.0)


def test_aiming_then_shooting_hits_the_target():
    # round trip: aim at the target from anywhere, shoot with exactly the right range
    for (x, y), (tx, ty) in [((30.0, 30.0), (200.0, 250.0)), ((250.0, 40.0), (10.0, 300.0)),
                             ((100.0, 100.0), (100.0, 20.0))]:
        theta = aim_heading(x, y, tx, ty)
        lx, ly = landing_point(x, y, theta, math.hypot(tx - x, ty - y))
        assert (lx, ly) == pytest.approx((tx, ty))


def test_launch_position_is_the_inverse_of_landing_point():
    for theta in (0.0, 33.0, 90.0, 200.0, 359.0):
        sx, sy = launch_position(150.0, 240.0, theta, 120.0)
        assert landing_point(sx, sy, theta, 120.0) == pytest.approx((150.0, 240.0))
        assert math.hypot(150.0 - sx, 240.0 - sy) == pytest.approx(120.0)
        assert aim_heading(sx, sy, 150.0, 240.0) == pytest.approx(theta)
