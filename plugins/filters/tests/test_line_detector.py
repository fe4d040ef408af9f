import math

import numpy as np
import pytest

from plugins.filters.line_detector import LineDetector

FLOOR, LINE = 50.0, 15.0


def profile(u_cm: float, width_cm: float = 1.0, blur_cm: float = 0.6) -> float:
    """Reflected light of a sensor at u from a line's centre: a linear ramp over
    the blur on each edge, symmetric about the centre (independent of the detector)."""
    d = abs(u_cm) - 0.5 * width_cm
    f = min(max(0.5 - d / (2.0 * blur_cm), 0.0), 1.0)
    return FLOOR + (LINE - FLOOR) * f


def sweep(detector, centre_t: float, speed: float, dt: float, t0: float = 0.0, t1: float = 2.0, noise=None):
    """Feed samples of a sensor passing the line centre at centre_t; return the crossings."""
    out = []
    n = int(round((t1 - t0) / dt))
    for i in range(n + 1):
        t = t0 + i * dt
        v = profile((t - centre_t) * speed)
        if noise is not None:
            v += noise()
        c = detector.push(t, v)
        if c is not None:
            out.append(c)
    return out


@pytest.mark.parametrize("phase", [0.0, 0.003, 0.0071, 0.013])
def test_centre_time_recovered_whatever_the_sampling_phase(phase):
    # asymmetric thresholds around the mid level 32.5: the state is hysteretic,
    # but the times are taken at the mid level, so the centre is not biased
    det = LineDetector(line_below=25.0, floor_above=40.0)
    crossings = sweep(det, centre_t=1.0 + phase, speed=10.0, dt=0.02)
    assert len(crossings) == 1
    assert crossings[0].t_centre == pytest.approx(1.0 + phase, abs=1e-9)
    # the mid level is reached at |u| = 0.5 cm (the edge): entry/exit 0.1 s either side at 10 cm/s
    assert crossings[0].duration == pytest.approx(0.1, abs=1e-9)
    # the blur is wider than the line: at best 11/12 of the light is taken away
    assert LINE + (FLOOR - LINE) / 12 - 1e-9 <= crossings[0].darkest < 20.0


def test_noise_near_a_threshold_does_not_make_extra_lines():
    rng = np.random.default_rng(4)
    det = LineDetector(line_below=27.0, floor_above=38.0)
    out = []
    # a signal hovering at 36 +- 1 (between the thresholds, after one clear entry)
    for i, v in enumerate([50, 50, 20, 20] + list(36 + rng.normal(0, 1.0, 200)) + [50, 50]):
        c = det.push(i * 0.01, float(v))
        if c is not None:
            out.append(c)
    assert len(out) == 1


def test_a_pass_that_began_before_the_first_light_sample_is_not_reported():
    det = LineDetector(27.0, 38.0)
    for i, v in enumerate([20, 18, 20, 45, 50]):
        assert det.push(i * 0.01, v) is None
    assert det.incomplete == 1
    assert not det.on_line


def test_two_lines_and_noise_give_two_centres():
    rng = np.random.default_rng(1)
    det = LineDetector(27.0, 38.0)
    a = sweep(det, centre_t=0.5, speed=15.0, dt=0.01, t0=0.0, t1=1.0, noise=lambda: rng.normal(0, 1.0))
    b = sweep(det, centre_t=1.7, speed=15.0, dt=0.01, t0=1.01, t1=2.5, noise=lambda: rng.normal(0, 1.0))
    assert [len(a), len(b)] == [1, 1]
    # noise of 1 on a ramp of 35 over 1.2 cm at 15 cm/s: the centre is good to a few ms
    assert a[0].t_centre == pytest.approx(0.5, abs=0.01)
    assert b[0].t_centre == pytest.approx(1.7, abs=0.01)


def test_thresholds_must_be_ordered():
    with pytest.raises(ValueError):
        LineDetector(38.0, 27.0)


def test_reset_forgets_the_state():
    det = LineDetector(27.0, 38.0)
    det.push(0.0, 50.0)
    det.push(0.01, 10.0)
    assert det.on_line
    det.reset()
    assert not det.on_line and det.state is None
    assert math.isclose(det.mid, 32.5)
