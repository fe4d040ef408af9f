"""The filters' per-cycle paths (issue 17) give exactly what the general ones give, on seeded random input."""
import random

import pytest

from executive import SensorFrame
from plugins.filters.colour_filter import ColourMeanFilter
from plugins.filters.filter_math import BatchFilter, MovingWindowFilter, OffsetCalibration, chain, mean, median
from plugins.filters.line_detector import LineDetector
from plugins.filters.windowed_signal import WindowedSignal


@pytest.mark.parametrize("mode", ["moving", "batch"])
@pytest.mark.parametrize("reducer", [median, mean])
def test_a_windowed_signal_gives_what_the_chain_of_its_stages_gives(mode, reducer):
    rng = random.Random(17)
    for _ in range(40):
        size = rng.randint(1, 9)
        offset, scale = rng.uniform(-10.0, 10.0), rng.uniform(0.1, 3.0)
        sig = WindowedSignal(mode, size, reducer, offset, scale)
        window = MovingWindowFilter(size, reducer) if mode == "moving" else BatchFilter(size, reducer)
        general = chain(OffsetCalibration(offset, scale), window)
        for round_ in range(2):   # and again after a reset: nothing of the first round is left
            times, outputs = [], 0
            for i in range(60):
                # repeated values too (a sensor's reading often stays), ints as the drivers give them
                raw = rng.choice([rng.uniform(0.0, 255.0), 255, 30, rng.randint(0, 100)])
                out = general.push(float(raw))
                times.append(0.02 * i + rng.uniform(0.0, 0.01))
                assert sig.push(times[-1], raw) == (out is not None)
                if out is not None:
                    outputs += 1
                    assert sig.value == out   # exactly: the same floats
                    assert sig.t_value == sum(times[-size:]) / len(times[-size:])
                    assert sig.count == outputs
            assert outputs >= 60 // size
            sig.reset()
            general.reset()
            assert sig.value is None and sig.t_value is None and sig.count == 0


def test_crossings_since_gives_every_kept_crossing_after_the_serial():
    """More crossings than are kept: any serial (old, current, future) against a filter of all kept."""
    rng = random.Random(5)
    f = ColourMeanFilter(mode="moving", size=3)
    t = 0.0
    for _ in range(3 * f.EVENTS_KEPT):
        for value in [50.0] * rng.randint(3, 8) + [15.0] * rng.randint(3, 6):
            side = rng.choice(["left", "right"])
            f.update(SensorFrame(t=t, colour={side: value}), t)
            t += 0.02
        if rng.random() < 0.3:
            kept = list(f._events)   # the general path: a filter of everything kept
            assert [e[0] for e in kept] == list(range(f.line_count - len(kept) + 1, f.line_count + 1))
            for serial in range(-2, f.line_count + 3):
                assert f.crossings_since(serial) == [e for e in kept if e[0] > serial]
    assert f.line_count > f.EVENTS_KEPT and len(f.crossings_since(0)) == f.EVENTS_KEPT


def test_empty_windows_are_refused_by_both_reducers():
    for reducer in (median, mean):
        for empty in ([], (), iter([])):
            with pytest.raises(ValueError, match="at least one sample"):
                reducer(empty)


def _reference_mid_crossing(samples, mid, falling):
    """The latest crossing of mid in the given direction among the samples (pairs, newest first)."""
    for (t0, v0), (t1, v1) in reversed(list(zip(samples, samples[1:]))):
        if (falling and v0 >= mid > v1) or (not falling and v0 <= mid < v1):
            return t0 + min(max((mid - v0) / (v1 - v0), 0.0), 1.0) * (t1 - t0)
    return None


def test_line_times_come_from_the_kept_samples_as_a_search_of_them_says():
    """The detector keeps times and values in two deques: its line times are what a search of the
    last `history` (t, value) pairs gives, also when the entry has left a short history."""
    rng = random.Random(11)
    for history in (2, 3, 8, 512):
        det = LineDetector(27.0, 38.0, history=history)
        samples, found = [], 0
        for i in range(3000):
            value = rng.choice([rng.uniform(10.0, 55.0), 15.0, 50.0, 32.5])
            samples.append((0.02 * i, value))
            entering = det.state is False and value < det.line_below
            crossing = det.push(0.02 * i, value)
            kept = samples[-history:]
            if entering:
                assert det._t_enter == _reference_mid_crossing(kept, det.mid, True)
            if crossing is not None:
                found += 1
                assert crossing.t_exit == _reference_mid_crossing(kept, det.mid, False)
        assert found > 50
