"""Ultrasonic cone and noise, colour sensors over gridlines, ray queries."""
from __future__ import annotations

import math

import numpy as np
import pytest

from executive.geometry import Pose
from plugins.sim import world as world_module
from plugins.sim.tests.helpers import EXACT, GEOMETRY, drive, world

T = 30.48


def write_field(tmp_path, obstacles: str) -> str:
    path = tmp_path / "field.yaml"
    path.write_text("field:\n  start: {pose: [1, 1, 0]}\n  obstacles:\n" + obstacles)
    return str(path)


def test_ultrasonic_true_distance_to_a_wall():
    w = world(**EXACT)
    w.place(Pose(100.0, 100.0, 270.0))          # facing the west wall
    expected = 100.0 - GEOMETRY.ultrasonic_offset_cm   # the centre ray hits it square on
    assert w.ultrasonic_true_cm() == pytest.approx(expected, abs=1e-6)
    w.place(Pose(100.0, 100.0, 300.0))          # 30° off the wall's normal: a cone edge ray is 15° off
    sx = 100.0 - GEOMETRY.ultrasonic_offset_cm * math.sin(math.radians(60.0))
    assert w.ultrasonic_true_cm() == pytest.approx(sx / math.cos(math.radians(15.0)), abs=1e-6)


def test_ultrasonic_noise_model():
    w = world(**EXACT, us_period_s=0.02)
    w.place(Pose(100.0, 100.0, 270.0))
    true_cm = 100.0 - GEOMETRY.ultrasonic_offset_cm
    readings = []
    for _ in range(900):
        readings.append(w.ultrasonic_cm())
        w.step(0.02)
    readings = np.array(readings)
    valid = readings[readings != 255]
    assert abs(len(valid) / len(readings) - 2.0 / 3.0) < 0.05
    assert abs(valid.mean() - true_cm) < 0.5
    assert np.mean(np.abs(valid - true_cm) <= 1) > 0.97   # σ 0.5 cm, whole cm
    assert all(isinstance(r, int) for r in readings[:5].tolist())


def test_ultrasonic_sample_period_holds_the_value():
    w = world(**EXACT, us_period_s=0.1)
    w.place(Pose(100.0, 100.0, 270.0))
    first = [w.ultrasonic_cm()]
    for _ in range(4):                 # 0.08 s later: still the same sample
        w.step(0.02)
        first.append(w.ultrasonic_cm())
    assert len(set(first)) == 1
    uniform, draws = w._us_draws.uniform, []
    w._us_draws.uniform = lambda: draws.append(1) or uniform()
    w.step(0.02)
    w.ultrasonic_cm()
    assert draws == [1]      # a new sample was drawn at 0.1 s


def test_ultrasonic_out_of_range_reads_255():
    w = world(**EXACT)
    w.place(Pose(20.0, 180.0, 90.0))            # east wall 337 cm away
    readings = []
    for _ in range(50):
        readings.append(w.ultrasonic_cm())
        w.step(0.02)
    assert readings == [255] * 50


def test_ultrasonic_cone_sees_an_obstacle_off_axis(tmp_path):
    # robot at (100, 100) heading north; sensor at (100, 108). A cylinder 10° to the
    # right (clockwise) at 108 cm: the ray through its centre meets it at 100 cm.
    sx, sy = 100.0, 100.0 + GEOMETRY.ultrasonic_offset_cm
    cx, cy = sx + 108.0 * math.sin(math.radians(10)), sy + 108.0 * math.cos(math.radians(10))
    path = write_field(tmp_path, f"    - cylinder: {{center: [{cx / T}, {cy / T}], radius_cm: 8}}\n")
    w = world(path, **EXACT)
    w.place(Pose(100.0, 100.0, 0.0))
    assert w.ultrasonic_true_cm() == pytest.approx(100.0, abs=1e-3)
    w.place(Pose(100.0, 100.0, 40.0))           # now 30° off: outside the ±15° cone, and
    assert w.ultrasonic_true_cm() == 255.0      # the walls that way are > 255 cm from the sensor


def test_raw_and_public_ray_queries_agree():
    w = world("default.yaml", **EXACT)
    public = world_module._RayCaster(w.space)
    public._raw = False
    rng = np.random.default_rng(0)
    for _ in range(50):
        start = tuple(rng.uniform(10, 350, 2))
        ends = [tuple(rng.uniform(-50, 420, 2)) for _ in range(3)]
        assert w._rays.nearest(start, ends) == pytest.approx(public.nearest(start, ends), abs=1e-9)


def test_strip_fraction_against_numerical_integration():
    r, half = 0.6, 0.5
    g = np.linspace(-r, r, 801)
    gx, gy = np.meshgrid(g, g)
    inside = gx ** 2 + gy ** 2 <= r * r
    for u in (0.0, 0.3, 0.6, 0.95, 1.2):
        on = inside & (np.abs(gx + u) <= half)
        assert world_module._strip_fraction(u, half, r) == pytest.approx(on.sum() / inside.sum(), abs=0.01)
    assert world_module._strip_fraction(0.0, 0.5, 0.4) == 1.0
    assert world_module._strip_fraction(0.5, 0.5, 0.0) == 1.0


def dips(xs, values, threshold=32.5, gap_cm=3.0):
    """Centres (mean x) of the groups of readings below the threshold, a group
    ending where no dark reading follows within gap_cm (noise splits a run)."""
    dark = [x for x, v in zip(xs, values) if v < threshold]
    groups = []
    for x in dark:
        if groups and x - groups[-1][-1] <= gap_cm:
            groups[-1].append(x)
        else:
            groups.append([x])
    return [sum(g) / len(g) for g in groups]


def test_colour_dips_sit_on_the_gridlines():
    w = world(**EXACT, colour_period_s=0.0)
    y = 1.5 * T                                  # tile row centre: both sensors clear of the y lines
    w.place(Pose(20.0, y, 90.0))                 # heading east across x = T, 2T, ... 6T
    drive(w, 120, 120)
    xs, left, right = [], [], []
    while w.true_pose().x_cm < 6.3 * T:
        w.step(0.005)
        p = w.true_pose()
        xs.append(p.x_cm - GEOMETRY.colour_behind_cm)   # both sensors are behind the axle
        left.append(w.colour("left"))
        right.append(w.colour("right"))
    xs = np.array(xs)
    for values in (np.array(left), np.array(right)):
        centres = dips(xs, values)
        assert len(centres) == 6
        for k, c in enumerate(centres, start=1):
            assert abs(c - k * T) < 1.0
        on_line = np.min(np.abs(xs[:, None] - T * np.arange(1, 7)[None, :]), axis=1) < 0.05
        far = np.min(np.abs(xs[:, None] - T * np.arange(1, 7)[None, :]), axis=1) > 2.0
        assert abs(np.median(values[on_line]) - 15.0) <= 2.0
        assert abs(np.median(values[far]) - 50.0) <= 1.0
        assert 1.5 < values[far].std() < 4.5          # σ 3 noise


def test_colour_left_and_right_are_on_their_sides():
    # heading north with the axle 6 cm east of x = 2T: the left sensor rides the line
    g = GEOMETRY
    w = world(**EXACT, colour_period_s=0.0, colour_sigma=0.0)
    w.place(Pose(2 * T + g.colour_separation_cm / 2, 1.5 * T, 0.0))
    assert w.colour("left") == 15.0 and w.colour("right") == 50.0
    w.place(Pose(2 * T - g.colour_separation_cm / 2, 1.5 * T, 0.0))
    assert w.colour("left") == 50.0 and w.colour("right") == 15.0
    # heading east, the left sensor is the northern one
    w.place(Pose(1.5 * T, 2 * T - g.colour_separation_cm / 2, 90.0))
    assert w.colour("left") == 15.0 and w.colour("right") == 50.0
