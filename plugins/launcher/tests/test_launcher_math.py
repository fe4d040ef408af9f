import math

import pytest

from executive import advance
from plugins.launcher.launcher_math import (JamRetry, Step, aim_heading, backoff_goal, fire_sequence, jam_text,
                                           jam_verdict, with_return_to_rest)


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


def test_return_to_rest_appends_the_opposite_net_moves():
    steps = [Step("m2", 360.0, 400.0), Step("m2", -300.0, 400.0), Step("m1", -120.0, 300.0),
             Step("m1", 200.0, 600.0)]
    out = with_return_to_rest(steps, 250.0)
    assert out[:4] == steps
    assert out[4:] == [Step("m2", -60.0, 250.0), Step("m1", -80.0, 250.0)]
    assert with_return_to_rest(steps[:2] + [Step("m2", -60.0, 1.0)], 250.0) == steps[:2] + [Step("m2", -60.0, 1.0)]


@pytest.mark.parametrize("dx, dy, expected", [
    (0.0, 50.0, 0.0), (50.0, 0.0, 90.0), (0.0, -50.0, 180.0), (-50.0, 0.0, 270.0),
    (30.0, 30.0, 45.0), (-30.0, -30.0, 225.0),
])
def test_aim_heading(dx, dy, expected):
    assert aim_heading(100.0, 80.0, 100.0 + dx, 80.0 + dy) == pytest.approx(expected)


def test_aiming_then_shooting_hits_the_target():
    # round trip: aim at the target from anywhere, a ball flying exactly the distance lands on it
    for (x, y), (tx, ty) in [((30.0, 30.0), (200.0, 250.0)), ((250.0, 40.0), (10.0, 300.0)),
                             ((100.0, 100.0), (100.0, 20.0))]:
        theta = aim_heading(x, y, tx, ty)
        lx, ly = advance(x, y, theta, math.hypot(tx - x, ty - y))
        assert (lx, ly) == pytest.approx((tx, ty))


def test_launch_crossings_best_first():
    from plugins.launcher.launcher_math import launch_crossings
    t = 30.48
    points = launch_crossings((9.5 * t, 9.5 * t), 150.0, (12, 12), t, 6.0, robot_cm=(6 * t, 4 * t))
    assert points[0] == (6, 6)                               # 150.9 cm
    assert points[1:5] == [(8, 5), (5, 8), (11, 5), (5, 11)]  # 144.6 cm each, the nearest the robot first
    assert all(1 <= i <= 11 and 1 <= j <= 11 for i, j in points)
    assert launch_crossings((2 * t, 2 * t), 150.0, (4, 4), t, 10.0) == []
    # beyond the range: refused
    from plugins.launcher.launcher_math import beyond_range
    assert beyond_range(156.0, 150.0, 5.0) and not beyond_range(155.0, 150.0, 5.0)


def test_a_jammed_motor_backs_off_against_the_step():
    assert backoff_goal(312.0, Step("m2", 380.0, 600.0), 15.0) == 297.0     # winding: back counter-wise
    assert backoff_goal(-50.0, Step("m1", -135.0, 400.0), 15.0) == -35.0    # loading: back clockwise
    assert backoff_goal(10.0, Step("m1", 230.0, 800.0), 0.0) == 10.0        # no back-off: stays


def test_a_shot_retries_a_jam_up_to_its_bound_then_fails_with_the_reason():
    text = jam_text(Step("m1", -135.0, 400.0), 2, 5, 12.4, 3.0)
    assert text == "launcher motor m1 jammed (turned 12° of 135° in 3 s, step 3 of 5)"
    policy = JamRetry(retries=2, backoff_deg=15.0)
    assert jam_verdict(text, 1, policy) == (True, text + ": backing off 15°, retry 1 of 2")
    assert jam_verdict(text, 2, policy) == (True, text + ": backing off 15°, retry 2 of 2")
    assert jam_verdict(text, 3, policy) == (False, text + ": still jammed after 2 retries, each after backing "
                                                          "off 15°")
    assert jam_verdict(text, 2, JamRetry(1, 5.0)) == (False, text + ": still jammed after 1 retry, each after "
                                                                     "backing off 5°")
    assert jam_verdict(text, 1, JamRetry(0)) == (False, text)   # no retries: the first jam fails
