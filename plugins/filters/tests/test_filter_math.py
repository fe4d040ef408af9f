import math
import random

import pytest

from plugins.filters.filter_math import (BatchFilter, MovingWindowFilter, OffsetCalibration,
                                         chain, mean, median)


def sorted_median(values):
    s = sorted(values)
    n = len(s)
    return s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])


def ultrasonic_reading(rng, true_cm):
    """The default ultrasonic model (docs/conventions.md), noise-free part: the true distance 2/3 of the time, else 255."""
    return true_cm if rng.random() < 2.0 / 3.0 else 255.0


def test_median_hand_cases():
    assert median([3, 1, 2]) == 2.0
    assert median([4, 1, 3, 2]) == 2.5
    assert median([7]) == 7.0
    assert median([5, 5, 255, 5, 255]) == 5.0
    assert median((x for x in [10, -1])) == 4.5  # any iterable
    with pytest.raises(ValueError):
        median([])


def test_mean_hand_cases():
    assert mean([1, 2, 3, 4]) == 2.5
    # the design's example: 2/3 of readings 25, 1/3 of them 255 -> 2x/3 + 85
    assert mean([25, 25, 255]) == pytest.approx(2 * 25 / 3 + 85)
    assert mean([25, 25, 255]) == pytest.approx(101.6667, abs=1e-4)
    with pytest.raises(ValueError):
        mean([])


def test_median_matches_sorted_median_on_random_data():
    rng = random.Random(1)
    for _ in range(500):
        n = rng.randint(1, 40)
        data = [rng.choice([rng.gauss(0, 10), float(rng.randint(0, 5))]) for _ in range(n)]
        assert median(data) == sorted_median(data)
        assert mean(data) == pytest.approx(sum(data) / n)


def test_median_does_not_modify_its_input():
    data = [5.0, 1.0, 4.0, 2.0, 3.0]
    median(data)
    assert data == [5.0, 1.0, 4.0, 2.0, 3.0]


@pytest.mark.parametrize("n", [5, 7, 9, 15])
def test_ultrasonic_median_recovers_true_distance(n):
    rng = random.Random(100 + n)
    true_cm = 25.0
    trials = 3000
    hits = 0
    for _ in range(trials):
        window = [ultrasonic_reading(rng, true_cm) for _ in range(n)]
        m = median(window)
        assert m in (true_cm, 255.0)  # odd window: always one of the two values
        hits += m == true_cm
    # the median is the true distance iff at least (n+1)/2 readings are true
    p = 2.0 / 3.0
    expected = sum(math.comb(n, k) * p ** k * (1 - p) ** (n - k) for k in range((n + 1) // 2, n + 1))
    rate = hits / trials
    sigma = math.sqrt(expected * (1 - expected) / trials)
    assert abs(rate - expected) < 4 * sigma
    assert rate > 0.75


def test_ultrasonic_median_probability_grows_with_window():
    rng = random.Random(7)
    rates = []
    for n in (1, 5, 15, 31):
        hits = sum(median([ultrasonic_reading(rng, 40.0) for _ in range(n)]) == 40.0
                   for _ in range(2000))
        rates.append(hits / 2000)
    assert rates == sorted(rates)
    assert rates[-1] > 0.95


def test_ultrasonic_mean_is_biased_as_the_design_says():
    rng = random.Random(3)
    true_cm = 25.0
    samples = [ultrasonic_reading(rng, true_cm) for _ in range(30000)]
    # 2x/3 + 85 = 101.67 cm for x = 25, statistical tolerance ~4 sigma
    sigma = (255 - true_cm) * math.sqrt(2 / 9) / math.sqrt(len(samples))
    assert abs(mean(samples) - (2 * true_cm / 3 + 85)) < 4 * sigma
    assert median(samples) == true_cm


def test_ultrasonic_with_spec_noise_median_stays_near_truth():
    # docs/conventions.md: true readings have sigma 0.5 cm, whole cm
    rng = random.Random(11)
    true_cm = 30.0
    bad = 0
    for _ in range(2000):
        window = [float(round(rng.gauss(true_cm, 0.5))) if rng.random() < 2 / 3 else 255.0
                  for _ in range(9)]
        m = median(window)
        if m == 255.0:
            bad += 1
        else:
            assert abs(m - true_cm) <= 2.0
    assert bad / 2000 < 0.2  # binomial: P(fewer than 5 of 9 true) = 0.145


def test_batch_filter_emits_once_per_batch():
    f = BatchFilter(3, mean)
    out = [f.push(v) for v in [1, 2, 3, 10, 20, 30, 5]]
    assert out == [None, None, 2.0, None, None, 20.0, None]
    f.reset()
    assert [f.push(v) for v in [7, 8, 9]] == [None, None, 8.0]


def test_batch_filter_reset_discards_partial_batch():
    f = BatchFilter(2, median)
    f.push(100.0)
    f.reset()
    assert f.push(1.0) is None
    assert f.push(3.0) == 2.0


def test_moving_window_filter_after_full():
    f = MovingWindowFilter(3, median)
    out = [f.push(v) for v in [1, 255, 3, 4, 255, 255, 7]]
    assert out == [None, None, 3.0, 4.0, 4.0, 255.0, 255.0]
    f.reset()
    assert f.push(9.0) is None


def test_moving_window_filter_emit_before_full():
    f = MovingWindowFilter(3, mean, emit_before_full=True)
    out = [f.push(v) for v in [3, 5, 7, 9]]
    assert out == [3.0, 4.0, 5.0, 7.0]


def test_moving_window_matches_recomputation():
    rng = random.Random(5)
    data = [rng.uniform(0, 100) for _ in range(200)]
    f = MovingWindowFilter(7, median)
    for i, v in enumerate(data):
        out = f.push(v)
        if i < 6:
            assert out is None
        else:
            assert out == sorted_median(data[i - 6:i + 1])


@pytest.mark.parametrize("bad", [0, -1, 2.5, True, "3"])
def test_size_must_be_positive_integer(bad):
    with pytest.raises(ValueError):
        BatchFilter(bad, median)
    with pytest.raises(ValueError):
        MovingWindowFilter(bad, median)


def test_size_one_passes_samples_through():
    assert BatchFilter(1, median).push(4.0) == 4.0
    assert MovingWindowFilter(1, mean).push(-2.0) == -2.0


def test_offset_calibration():
    c = OffsetCalibration(offset=-2.0, scale=1.5)
    assert c.apply(10.0) == 13.0
    assert c(0.0) == -2.0
    assert c.push(2.0) == 1.0
    assert OffsetCalibration(3.0).apply(4.0) == 7.0
    with pytest.raises(ValueError):
        OffsetCalibration(float("nan"))


def test_chain_calibrates_then_filters():
    pipe = chain(OffsetCalibration(offset=1.0, scale=2.0), BatchFilter(3, median))
    out = [pipe.push(v) for v in [1.0, 5.0, 2.0, 0.0, 0.0, 0.0]]
    # calibrated: 3, 11, 5 -> median 5; then 1, 1, 1 -> 1
    assert out == [None, None, 5.0, None, None, 1.0]


def test_chain_of_two_filters_and_reset():
    pipe = chain(BatchFilter(2, mean), MovingWindowFilter(2, mean))
    out = [pipe.push(v) for v in [0, 2, 4, 6, 8, 10]]
    # batches: 1, 5, 9 -> moving window of 2: None, 3, 7
    assert out == [None, None, None, 3.0, None, 7.0]
    pipe.reset()
    assert [pipe.push(v) for v in [1, 1]] == [None, None]


def test_chain_rejects_non_stage():
    with pytest.raises(ValueError):
        chain()
    with pytest.raises(ValueError):
        chain(42)
