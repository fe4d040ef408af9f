"""The simulator's shortcuts for speed, each against the exact path it replaces."""
from __future__ import annotations

import pymunk

from executive.geometry import Pose
from plugins.sim.tests.helpers import drive, world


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
