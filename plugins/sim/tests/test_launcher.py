"""Ball launcher: the cock / load / fire state machine and where balls land."""
from __future__ import annotations

import math

import numpy as np

from executive.geometry import Pose
from plugins.sim.tests.helpers import EXACT, launch_cycle, turn_motor_to, world

T = 30.48


def actions(w):
    return [e.get("action", e["kind"]) for e in w.drain_events()]


def field_with_target(tmp_path, center_cm, radius_cm=15.0, obstacles="") -> str:
    path = tmp_path / "field.yaml"
    path.write_text("field:\n  start: {pose: [1, 1, 0]}\n"
                    f"  targets:\n    - {{center: [{center_cm[0] / T}, {center_cm[1] / T}], radius_cm: {radius_cm}}}\n"
                    + (f"  obstacles:\n{obstacles}" if obstacles else ""))
    return str(path)


def test_full_sequence_uses_the_magazine_and_nothing_fires_when_empty():
    w = world(**EXACT, balls=2)
    w.place(Pose(60.0, 60.0, 45.0))
    launch_cycle(w)
    assert actions(w) == ["cocked", "loaded", "shot"]
    assert w.balls_left == 1 and w.stats()["shots"] == 1
    launch_cycle(w)
    assert actions(w) == ["cocked", "loaded", "shot"]
    assert w.balls_left == 0
    launch_cycle(w)
    assert actions(w) == ["cocked", "magazine_empty", "dry_fire"]
    assert w.stats()["shots"] == 2 and w.balls_left == 0
    assert not w.cocked and not w.loaded
    assert w.true_pose().distance_to(Pose(60.0, 60.0)) < 1e-6   # the launcher does not move the robot


def test_firing_needs_the_string_unwound_and_the_bow_cocked():
    w = world(**EXACT, balls=3)
    w.place(Pose(60.0, 60.0, 45.0))
    m = w.model
    turn_motor_to(w, "m1", -m.launcher_load_deg - 5)       # load first: fine
    turn_motor_to(w, "m1", 0.0)
    turn_motor_to(w, "m1", m.launcher_fire_deg + 5)        # trip without cocking
    turn_motor_to(w, "m1", 0.0)
    assert actions(w) == ["loaded", "not_cocked"]
    turn_motor_to(w, "m2", m.launcher_cock_deg + 5)        # cocked, m2 not reversed
    turn_motor_to(w, "m1", m.launcher_fire_deg + 5)
    turn_motor_to(w, "m1", 0.0)
    assert actions(w) == ["cocked", "string_wound"]
    assert w.loaded and w.cocked and w.stats()["shots"] == 0
    turn_motor_to(w, "m2", 0.0)                            # reverse m2: the elastic is free
    turn_motor_to(w, "m1", m.launcher_fire_deg + 5)
    assert actions(w) == ["shot"]
    assert w.balls_left == 2


def test_a_half_turn_does_nothing_and_each_excursion_acts_once():
    w = world(**EXACT, balls=3)
    m = w.model
    turn_motor_to(w, "m1", -0.8 * m.launcher_load_deg)    # not far enough
    turn_motor_to(w, "m1", -m.launcher_load_deg - 20)     # now it loads...
    turn_motor_to(w, "m1", -m.launcher_load_deg - 60)     # ...and going further does not load again
    assert actions(w) == ["loaded"]
    assert w.balls_left == 2


def test_balls_land_at_the_range_along_the_heading():
    n = 60
    w = world(**EXACT, balls=n)
    start = Pose(60.0, 60.0, 45.0)
    w.place(start)
    for _ in range(n):
        launch_cycle(w)
    shots = w.shots
    assert len(shots) == n
    landed = np.array([s["landed"] for s in shots]) - [start.x_cm, start.y_cm]
    t = math.radians(45.0)
    along = landed @ [math.sin(t), math.cos(t)]
    across = landed @ [math.cos(t), -math.sin(t)]
    r = w.model.launcher_range_cm
    assert abs(along.mean() - r) < 2.0
    assert abs(across.mean()) < 2.0
    assert 1.5 < along.std() < 5.0                          # σ 3 cm
    lateral_sigma = r * math.radians(w.model.launcher_angle_sigma_deg)
    assert 0.5 * lateral_sigma < across.std() < 1.8 * lateral_sigma
    assert all(s["from"] == [start.x_cm, start.y_cm] and not s["hit"] for s in shots)   # no target


def test_a_ball_landing_on_the_target_is_a_hit(tmp_path):
    start = Pose(60.0, 60.0, 45.0)
    r = 150.0
    aim = (60.0 + r * math.sin(math.radians(45)), 60.0 + r * math.cos(math.radians(45)))
    w = world(field_with_target(tmp_path, aim), **EXACT, balls=5, launcher_range_cm=r)
    w.place(start)
    for _ in range(5):
        launch_cycle(w)
    assert w.stats() == {"shots": 5, "hits": 5, "collisions": 0}
    assert all(s["target"] == 0 and s["miss_cm"] < 15.0 for s in w.shots)

    # the same target 40 cm further on: every ball falls short
    far = (aim[0] + 40 * math.sin(math.radians(45)), aim[1] + 40 * math.cos(math.radians(45)))
    w = world(field_with_target(tmp_path, far), **EXACT, balls=3, launcher_range_cm=r)
    w.place(start)
    for _ in range(3):
        launch_cycle(w)
    assert w.stats()["hits"] == 0 and all(s["nearest_target"] == 0 and s["miss_cm"] > 25 for s in w.shots)


def test_an_obstacle_on_the_way_stops_the_ball(tmp_path):
    start = Pose(60.0, 60.0, 90.0)                         # east
    box = "    - box: {center: [%f, %f], size_cm: [5, 40]}\n" % (120.0 / T, 60.0 / T)
    w = world(field_with_target(tmp_path, (210.0, 60.0), obstacles=box), **EXACT, balls=1)
    w.place(start)
    launch_cycle(w)
    shot = w.shots[0]
    assert shot["blocked"] == "box 0" and not shot["hit"]
    assert abs(shot["landed"][0] - 117.5) < 0.5             # the box's west face
