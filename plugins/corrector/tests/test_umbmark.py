import pytest

from executive import Pose
from plugins.corrector.umbmark_math import (centre_of_gravity, emax_syst, field_return_error, in_start_frame,
                                            return_error)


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


def test_field_return_error_ignores_a_start_heading_error():
    # the estimate starts 1 cm west of the truth and 2° off; it ends 3 cm west: 2 cm worse
    ex, ey = field_return_error(Pose(100.0, 100.0, 0.0), Pose(150.0, 80.0, 7.0),
                                Pose(99.0, 100.0, 2.0), Pose(147.0, 80.5, 3.0))
    assert (ex, ey) == pytest.approx((2.0, -0.5))
    start = Pose(10.0, 20.0, 0.0)   # starts that agree: the same as return_error
    end_true, end_est = Pose(11.0, 22.0, 5.0), Pose(10.0, 20.0, 0.0)
    assert field_return_error(start, end_true, start, end_est) == pytest.approx(
        return_error(start, end_true, start, end_est))


def test_return_error_on_other_axes():
    # the same error, expressed on the axes of a start heading east: forward is +x
    ex, ey = return_error(Pose(0.0, 0.0, 0.0), Pose(1.0, 2.0, 0.0), Pose(0.0, 0.0, 0.0), Pose(0.0, 0.0, 0.0),
                          axes=Pose(0.0, 0.0, 90.0))
    assert (ex, ey) == pytest.approx((2.0, -1.0))


def test_umbmark_results_by_hand_and_without_ground_truth():
    from plugins.corrector.behaviours import umbmark_results

    runs = [{"direction": "cw", "error": [1.0, 0.0], "odometer_error": [10.0, 0.0]},
            {"direction": "ccw", "error": [0.0, -2.0], "odometer_error": [0.0, 30.0]}]
    u = umbmark_results(runs, "on")
    assert u["runs"] == {"cw": 1, "ccw": 1}
    assert u["corrector_on"]["emax_syst_cm"] == 2.0 and u["corrector_off"]["emax_syst_cm"] == 30.0
    assert u["improvement"] == 15.0
    # one direction only, or no truth (a real robot): no figure rather than a wrong one
    assert umbmark_results(runs[:1], "on")["corrector_on"]["emax_syst_cm"] is None
    blind = [{"direction": d, "error": None, "odometer_error": None} for d in ("cw", "ccw")]
    assert umbmark_results(blind, "on")["improvement"] is None
