"""The simulator's shortcuts for speed, each against the exact path it replaces."""
from __future__ import annotations

import pymunk
import pytest

from executive.geometry import Pose
from plugins.sim.tests.helpers import drive, world
from plugins.sim.world import MOTORS


def _count_casts(w):
    calls = []
    original = w._rays.nearest

    def nearest(start, ends):
        calls.append(start)
        return original(start, ends)
    w._rays.nearest = nearest
    return calls


def test_the_ultrasonic_casts_its_rays_once_while_the_robot_stands_still():
    w = world("default.yaml", us_valid_fraction=1.0)
    w.place(Pose(120.0, 90.0, 30.0))
    casts = _count_casts(w)
    exact = w._cast_ultrasonic()
    readings = []
    for _ in range(20):
        readings.append(w.ultrasonic_true_cm())
        w.ultrasonic_cm()
        w.step(0.02)
    assert len(casts) == 2 and readings == [exact] * 20   # the exact cast above, then one


def test_the_cached_ultrasonic_distance_is_the_exact_cast_while_driving():
    w = world("default.yaml")
    w.place(Pose(60.0, 60.0, 45.0))
    for k in range(400):
        if k % 40 == 0:
            drive(w, 0.0 if k % 80 == 0 else 300.0 + k, 250.0 - k / 2)   # stops and arcs, in turn
        w.step(0.02)
        assert w.ultrasonic_true_cm() == w._cast_ultrasonic()


def test_a_sub_step_calls_chipmunk_directly_not_pymunks_wrapper(monkeypatch):
    # Space.step's wrapper (its checks, its add/remove queues, which this world never
    # uses once built) cost more than Chipmunk's step; test_drive's
    # test_public_pymunk_calls_give_the_same_world runs the wrapper path against it
    calls = []
    original = pymunk.Space.step
    monkeypatch.setattr(pymunk.Space, "step", lambda self, dt: (calls.append(dt), original(self, dt)))
    w = world("default.yaml")
    drive(w, 300.0, 300.0)
    w.step(1.0)
    assert w.true_pose().distance_to(w.start_pose) > 10.0 and calls == []


def test_the_quick_line_test_gives_the_exact_fractions_everywhere():
    # seeded random poses over whole fields, half of them put on or next to a gridline
    import random
    rnd = random.Random(17)
    quick = 0
    for name in ("default.yaml", "empty.yaml", "clear.yaml"):
        w = world(name)
        T, (nx, ny) = w.field.tile_cm, w.field.size_tiles
        for k in range(3000):
            x, y = rnd.uniform(15.0, nx * T - 15.0), rnd.uniform(15.0, ny * T - 15.0)
            if k % 2:   # the midpoint between the sensors near a line, within its reach ± the sensors' spread
                x = round(x / T) * T + rnd.uniform(-8.0, 8.0)
            heading = rnd.choice([0.0, 90.0, 180.0, 270.0]) if k % 3 == 0 else rnd.uniform(0.0, 360.0)
            w.place(Pose(x, y, heading))
            fast = w.line_fractions()
            quick += fast == [0.0, 0.0] and w._line_fractions_exact() == [0.0, 0.0]
            assert fast == w._line_fractions_exact(), (name, x, y, heading)
    assert quick > 1000      # the quick path was taken (and agreed) often


def test_the_tacho_counts_name_every_motor_in_order():
    w = world("default.yaml")
    for motor, dps in zip(("left", "right", "m1", "m2"), (300.0, -200.0, 100.0, -50.0)):
        w.set_motor_speed(motor, dps)
    w.step(0.37)
    counts = w.tacho_counts()
    assert list(counts) == list(MOTORS) and counts == {m: w.tacho_deg(m) for m in MOTORS}
    assert counts["left"] > 0 > counts["right"]


def test_the_draws_come_in_blocks_in_the_order_they_are_needed():
    import numpy as np

    from plugins.sim.world import _Draws
    draws, ref = _Draws(np.random.default_rng(5)), np.random.default_rng(5)
    normals = [draws.normal() for _ in range(1500)]           # two blocks of normals, then one of uniforms
    uniforms = [draws.uniform() for _ in range(10)]
    block = _Draws.BLOCK
    expected_normals = ref.standard_normal(block).tolist() + ref.standard_normal(block).tolist()
    assert normals == expected_normals[:1500] and uniforms == ref.random(block).tolist()[:10]


def test_a_ray_that_misses_does_not_change_the_nearest_hit():
    # the raw query leaves its info's alpha at 1.0 on a miss; a hit before or after a miss counts alone
    w = world("empty.yaml")
    w.place(Pose(180.0, 180.0, 90.0))            # the east wall's face 185.76 cm ahead of the axle
    sx, sy = 188.0, 180.0
    hit = w._rays.nearest((sx, sy), [(sx + 256.0, sy)])
    assert hit == w._rays.nearest((sx, sy), [(sx + 10.0, sy), (sx + 256.0, sy), (sx, sy + 5.0)])
    assert hit == w._rays.nearest((sx, sy), [(sx + 256.0, sy), (sx + 10.0, sy)]) == pytest.approx(177.76 / 256.0)
    assert w._rays.nearest((sx, sy), [(sx + 10.0, sy + 1.0), (sx + 5.0, sy)]) == 1.0   # nothing within 10 cm


def test_the_colour_readings_are_clamped_as_min_max_would_clamp_them():
    """colours() clamps each rounded reading to 0..100 with a comparison: the same floats as
    float(min(max(round(...), 0), 100)), on readings noisy enough to pass both ends."""
    w = world(seed=3, colour_sigma=80.0)
    draws, normal = [], w._colour_draws.normal

    def recorded():
        draws.append(normal())
        return draws[-1]
    w._colour_draws.normal = recorded
    m = w.model
    floor, span = m.colour_floor, m.colour_line - m.colour_floor
    seen = set()
    drive(w, 400.0, 380.0)
    for _ in range(600):
        w.step(m.colour_period_s)
        del draws[:]
        got = w.colours()
        fractions = w.line_fractions()
        assert len(draws) == 2
        want = [float(min(max(round(floor + span * f + m.colour_sigma * d), 0), 100))
                for f, d in zip(fractions, draws)]
        assert got == want and all(type(v) is float for v in got)
        seen.update(got)
    assert {0.0, 100.0} <= seen and len(seen) > 50


@pytest.mark.parametrize("us_min_cm", [3.0, 300.0])   # (a minimum above the maximum is accepted)
def test_the_ultrasonic_readings_are_clamped_as_min_max_would_clamp_them(us_min_cm):
    """ultrasonic_cm() clamps each reading to [us_min_cm, us_max_cm] with comparisons: the same
    ints as int(min(max(reading, us_min_cm), us_max_cm)), on readings noisy enough to pass both ends."""
    w = world(seed=4, us_sigma_cm=150.0, us_min_cm=us_min_cm)
    m, draws = w.model, []
    for name in ("normal", "uniform"):
        def recorded(draw=getattr(w._us_draws, name), name=name):
            draws.append((name, draw()))
            return draws[-1][1]
        setattr(w._us_draws, name, recorded)
    seen = set()
    drive(w, 200.0, -200.0)   # turning on the spot: walls near and far
    for _ in range(800):
        w.step(m.us_period_s)
        del draws[:]
        got = w.ultrasonic_cm()
        d = dict(draws)
        if d["uniform"] >= m.us_valid_fraction:
            want = int(m.us_max_cm)
        else:
            true = w.ultrasonic_true_cm()
            reading = round(true + m.us_sigma_cm * d["normal"]) if true < m.us_max_cm else m.us_max_cm
            want = int(min(max(reading, m.us_min_cm), m.us_max_cm))
        assert got == want and type(got) is int
        seen.add(got)
    if us_min_cm < m.us_max_cm:
        assert {int(m.us_min_cm), int(m.us_max_cm)} <= seen and len(seen) > 50
    else:
        assert seen == {int(m.us_max_cm)}
