import math
import random

import pytest

from plugins.odometry.odometry_math import end_of_step_step, midpoint_step, tacho_to_cm

WHEELBASE = 15.0


def exact_arc_end(x, y, theta_deg, arc_cm, turn_deg):
    """End of a constant-curvature arc, from its centre of curvature.

    Independent of the odometry code: a clockwise turn (turn_deg > 0) has its
    centre of curvature on the robot's right, at radius arc/turn; the robot
    ends on that circle rotated by the turn.
    """
    if turn_deg == 0.0:
        t = math.radians(theta_deg)
        return x + arc_cm * math.sin(t), y + arc_cm * math.cos(t)
    radius = arc_cm / math.radians(turn_deg)  # signed: negative for a left turn
    t0 = math.radians(theta_deg)
    t1 = math.radians(theta_deg + turn_deg)
    # right-hand normal of heading t is (cos t, -sin t)
    cx, cy = x + radius * math.cos(t0), y - radius * math.sin(t0)
    return cx - radius * math.cos(t1), cy + radius * math.sin(t1)


def wheels_for_arc(arc_cm, turn_deg, wheelbase=WHEELBASE):
    half = 0.5 * wheelbase * math.radians(turn_deg)
    return arc_cm + half, arc_cm - half


def test_exact_arc_helper_quarter_circle():
    # hand case: quarter circle of radius 10 turning right from north ends at (10, 10)
    ex, ey = exact_arc_end(0.0, 0.0, 0.0, 10.0 * math.pi / 2, 90.0)
    assert ex == pytest.approx(10.0)
    assert ey == pytest.approx(10.0)
    # and turning left ends at (-10, 10)
    ex, ey = exact_arc_end(0.0, 0.0, 0.0, 10.0 * math.pi / 2, -90.0)
    assert (ex, ey) == pytest.approx((-10.0, 10.0))


def test_spec_figure_one_step_errors():
    # docs/conventions.md: 25 cm arc of 47.7 deg, wheelbase 15: dL = 31.24 cm, dR = 18.76 cm
    d_left, d_right = wheels_for_arc(25.0, 47.7)
    assert d_left == pytest.approx(31.2439, abs=1e-4)
    assert d_right == pytest.approx(18.7561, abs=1e-4)
    ex, ey = exact_arc_end(0.0, 0.0, 0.0, 25.0, 47.7)

    mx, my, mth = midpoint_step(0.0, 0.0, 0.0, d_left, d_right, WHEELBASE)
    sx, sy, sth = end_of_step_step(0.0, 0.0, 0.0, d_left, d_right, WHEELBASE)
    mid_err = math.hypot(mx - ex, my - ey)
    end_err = math.hypot(sx - ex, sy - ey)

    # closed forms: chord = 2R sin(a/2); midpoint error = arc - chord,
    # end-of-step error = |arc at a - chord at a/2| (law of cosines)
    a = math.radians(47.7)
    chord = 2.0 * (25.0 / a) * math.sin(a / 2.0)
    assert mid_err == pytest.approx(25.0 - chord, rel=1e-9)
    assert end_err == pytest.approx(
        math.sqrt(25.0 ** 2 + chord ** 2 - 2 * 25.0 * chord * math.cos(a / 2.0)), rel=1e-9)
    # the rounded figures docs/conventions.md gives
    assert mid_err == pytest.approx(0.72, abs=0.01)
    assert end_err == pytest.approx(10.2, abs=0.05)
    # both get the heading right
    assert mth == pytest.approx(47.7)
    assert sth == pytest.approx(47.7)


@pytest.mark.parametrize("turn_deg", [47.7, -47.7, 180.0, -300.0])
def test_many_small_steps_converge_to_exact_arc(turn_deg):
    x0, y0, th0 = 12.0, -3.0, 200.0
    ex, ey = exact_arc_end(x0, y0, th0, 25.0, turn_deg)
    d_left, d_right = wheels_for_arc(25.0, turn_deg)

    def run(step, n):
        x, y, th = x0, y0, th0
        for _ in range(n):
            x, y, th = step(x, y, th, d_left / n, d_right / n, WHEELBASE)
        return math.hypot(x - ex, y - ey), th

    mid_errs = [run(midpoint_step, n)[0] for n in (10, 20, 40)]
    end_errs = [run(end_of_step_step, n)[0] for n in (10, 20, 40)]
    # midpoint is second order (halving the step quarters the error),
    # end-of-step first order (halving the step halves the error)
    assert mid_errs[1] / mid_errs[0] == pytest.approx(0.25, abs=0.01)
    assert mid_errs[2] / mid_errs[1] == pytest.approx(0.25, abs=0.01)
    assert end_errs[2] / end_errs[1] == pytest.approx(0.5, abs=0.05)
    err_1000, th = run(midpoint_step, 1000)
    assert err_1000 < 1e-4 * 25.0
    assert th == pytest.approx((th0 + turn_deg) % 360.0)


def test_straight_line_is_exact():
    x, y, th = midpoint_step(1.0, 2.0, 90.0, 10.0, 10.0, WHEELBASE)
    assert (x, y, th) == pytest.approx((11.0, 2.0, 90.0))
    x, y, th = end_of_step_step(1.0, 2.0, 180.0, -4.0, -4.0, WHEELBASE)
    assert (x, y, th) == pytest.approx((1.0, 6.0, 180.0))  # backwards while facing south


def test_pure_rotation_leaves_position_unchanged():
    rng = random.Random(4)
    for _ in range(50):
        x, y, th = rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(0, 360)
        w = rng.uniform(-20, 20)
        for step in (midpoint_step, end_of_step_step):
            nx, ny, nth = step(x, y, th, w, -w, WHEELBASE)
            assert (nx, ny) == (x, y)
            expected = (th + math.degrees(2 * w / WHEELBASE)) % 360.0
            assert math.isclose(nth, expected, abs_tol=1e-9) or \
                math.isclose(abs(nth - expected), 360.0, abs_tol=1e-9)


def test_clockwise_sign_left_wheel_further():
    # left wheel further -> clockwise -> heading increases, drifts east from north
    x, y, th = midpoint_step(0.0, 0.0, 0.0, 11.0, 9.0, WHEELBASE)
    assert th == pytest.approx(math.degrees(2.0 / WHEELBASE))
    assert x > 0.0 and y > 0.0


def test_heading_wraps_to_0_360():
    # one quarter turn clockwise from 350 -> 80
    q = WHEELBASE * math.pi / 4  # each wheel, giving dtheta = pi/2
    _, _, th = midpoint_step(0.0, 0.0, 350.0, q, -q, WHEELBASE)
    assert th == pytest.approx(80.0)
    _, _, th = midpoint_step(0.0, 0.0, 10.0, -q, q, WHEELBASE)
    assert th == pytest.approx(280.0)
    # exactly a full turn lands in [0, 360)
    _, _, th = midpoint_step(0.0, 0.0, 0.0, 2 * q, -2 * q, WHEELBASE)
    _, _, th = midpoint_step(0.0, 0.0, th, 2 * q, -2 * q, WHEELBASE)
    assert 0.0 <= th < 360.0
    assert min(th, 360.0 - th) == pytest.approx(0.0, abs=1e-9)


def test_tacho_to_cm():
    assert tacho_to_cm(360.0, 5.6) == pytest.approx(math.pi * 5.6)
    assert tacho_to_cm(-90.0, 4.0) == pytest.approx(-math.pi)
    assert tacho_to_cm(0.0, 5.6) == 0.0
    with pytest.raises(ValueError):
        tacho_to_cm(10.0, 0.0)


def test_bad_wheelbase_rejected():
    with pytest.raises(ValueError):
        midpoint_step(0, 0, 0, 1, 1, 0.0)
    with pytest.raises(ValueError):
        end_of_step_step(0, 0, 0, 1, 1, -15.0)
