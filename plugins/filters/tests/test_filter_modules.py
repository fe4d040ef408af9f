import os

import pytest

from executive import SensorFrame, SourceErrors, default_registry, load_robot_config
from plugins.filters.colour_filter import ColourMeanFilter, FilterConfigError
from plugins.filters.filter_math import median
from plugins.filters.ultrasonic_filter import UltrasonicMedianFilter
from plugins.filters.windowed_signal import WindowedSignal


def feed_us(f, readings, dt=0.02):
    out = []
    for i, r in enumerate(readings):
        f.update(SensorFrame(t=i * dt, ultrasonic_cm=r), i * dt)
        out.append(f.distance_cm)
    return out


def test_moving_median_rejects_no_echo_readings():
    f = UltrasonicMedianFilter(mode="moving", size=5)
    out = feed_us(f, [30, 255, 31, 255, 29, 30, 255, 255])
    # nothing until five samples; then the median of the last five
    assert out[:4] == [None] * 4
    assert out[4:7] == [31.0, 31.0, 31.0]   # two no-echo readings in each window: still a distance
    assert out[7] == 255.0                  # 255 29 30 255 255: three of five are no-echo
    assert f.count == 4


def test_batch_median_emits_once_per_batch():
    f = UltrasonicMedianFilter(mode="batch", size=3)
    out = feed_us(f, [10, 255, 12, 40, 41, 255])
    assert out == [None, None, 12.0, 12.0, 12.0, 41.0]
    assert f.count == 2


def test_ultrasonic_calibration_and_value_time():
    f = UltrasonicMedianFilter(mode="moving", size=3, offset_cm=-2.0, scale=1.1)
    feed_us(f, [10, 20, 30])
    assert f.distance_cm == pytest.approx(1.1 * 20 - 2.0)
    assert f.window == 3


def test_a_window_value_stands_for_the_centre_time_of_its_samples():
    sig = WindowedSignal("moving", 3, median, 0.0, 1.0)
    assert [sig.push(t, v) for t, v in ((0.0, 10), (0.02, 20), (0.04, 30))] == [False, False, True]
    # a window of three samples at 0, 0.02, 0.04 stands for the middle one
    assert sig.value == 20.0 and sig.t_value == pytest.approx(0.02) and sig.count == 1
    sig.push(0.06, 40)
    assert sig.t_value == pytest.approx(0.04)


def test_missing_ultrasonic_reading_is_skipped():
    f = UltrasonicMedianFilter(size=1)
    f.update(SensorFrame(ultrasonic_cm=None), 0.0)
    assert f.distance_cm is None and f.count == 0


def frames_colour(values_left, values_right, dt=0.02):
    return [(SensorFrame(t=i * dt, colour={"left": l, "right": r}), i * dt)
            for i, (l, r) in enumerate(zip(values_left, values_right))]


def test_colour_mean_per_sensor_calibration():
    f = ColourMeanFilter(mode="moving", size=2, left_offset=5.0, right_scale=0.5)
    for frame, now in frames_colour([40, 42], [80, 84]):
        f.update(frame, now)
    assert f.value("left") == pytest.approx(41 + 5.0)
    assert f.value("right") == pytest.approx(0.5 * 82)
    assert f.count == 1


def test_colour_line_crossing_reported_with_its_centre_time():
    f = ColourMeanFilter(mode="moving", size=3, line_below=27, floor_above=38)
    left = [50] * 10 + [15] * 5 + [50] * 10
    right = [50] * 25
    for frame, now in frames_colour(left, right):
        f.update(frame, now)
    events = f.crossings_since(0)
    assert [(s, side) for s, side, _ in events] == [(1, "left")]
    # the dark samples are at 0.20 .. 0.28 s: the line's centre at 0.24 s; the
    # moving mean's delay is taken out by its centre time
    assert events[0][2].t_centre == pytest.approx(0.24, abs=1e-9)
    assert f.crossings_since(1) == []
    assert not f.on_line("left")


def test_colour_thresholds_must_be_ordered():
    with pytest.raises(FilterConfigError):
        ColourMeanFilter(line_below=40, floor_above=30)


@pytest.mark.parametrize("role, setting", [("ultrasonic_filter", "size: 0"), ("colour_filter", "size: -3"),
                                           ("ultrasonic_filter", "scale: -1.0")])
def test_impossible_settings_are_rejected_at_load_with_file_and_line(tmp_path, role, setting):
    use = "median" if role == "ultrasonic_filter" else "mean"
    path = os.path.join(str(tmp_path), "robot.yaml")
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(f"robot: r\nmodules:\n  driver: {{use: sim}}\n  {role}:\n    use: {use}\n    {setting}\n")
    with pytest.raises(SourceErrors) as info:
        load_robot_config(path, default_registry())
    text = str(info.value)
    assert f"{path}:6:" in text
    assert setting.split(":")[0] in text


def test_the_filters_register_under_their_roles():
    from executive import ColourFilter, Registry, UltrasonicFilter
    from plugins.filters import register

    registry = Registry()
    register(registry)   # the registry refuses a module that breaks its role's contract
    assert issubclass(registry.module_class("ultrasonic_filter", "median"), UltrasonicFilter)
    assert issubclass(registry.module_class("colour_filter", "mean"), ColourFilter)
