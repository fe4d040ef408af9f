import pytest

from executive import Pose
from plugins.corrector.umbmark_math import centre_of_gravity, emax_syst, in_start_frame, return_error


def test_return_error_is_true_minus_estimate_when_starts_agree():
    start = Pose(10.0, 20.0, 0.0)
    ex, ey = return_error(start, Pose(11.0, 22.0, 5.0), start, Pose(10.0, 20.0, 0.0))
    assert (ex, ey) == pytest.approx((1.0, 2.0))


def test_return_error_in_the_frame_of_each_start():
    # the truth moved 2 forward and 1 right of its start heading (north); the estimate
    # started facing east and did not move: the error, on east-facing axes, is
    # 2 forward (east, +x) and 1 right (south, -y)
    ex, ey = return_error(Pose(0.0, 0.0, 0.0), Pose(1.0, 2.0, 0.0), Pose(50.0, 50.0, 90.0), Pose(50.0, 50.0, 90.0))
    assert (ex, ey) == pytest.approx((2.0, -1.0))


def test_in_start_frame_by_hand():
    assert in_start_frame(Pose(0, 0, 90.0), Pose(3.0, 0.0, 0.0)) == pytest.approx((3.0, 0.0))
    assert in_start_frame(Pose(0, 0, 0.0), Pose(3.0, 0.0, 0.0)) == pytest.approx((0.0, 3.0))


def test_emax_syst_by_hand():
    cw = [(1.0, 0.0), (3.0, 0.0)]           # c.g. (2, 0)
    ccw = [(0.0, 4.0), (0.0, -2.0)]         # c.g. (0, 1)
    assert centre_of_gravity(cw) == pytest.approx((2.0, 0.0))
    assert emax_syst(cw, ccw) == pytest.approx(2.0)
    assert emax_syst([(3.0, 4.0)], [(0.0, 1.0)]) == pytest.approx(5.0)
    with pytest.raises(ValueError):
        centre_of_gravity([])
