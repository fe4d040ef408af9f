"""World driving: tachometers against ground truth, turning, walls, errors, determinism."""
from __future__ import annotations

import math

import numpy as np
import pytest

from executive.geometry import Pose, wrap180
from plugins.sim.tests.helpers import CM_PER_DEG, EXACT, GEOMETRY, drive, wheel_travel_cm, world

B = GEOMETRY.wheelbase_cm


def drive_until(w, done, dt=0.005, limit_s=30.0):
    t_end = w.time + limit_s
    while not done() and w.time < t_end:
        w.step(dt)
    drive(w, 0, 0)
    w.step(0.3)          # let the motors ramp down


@pytest.mark.parametrize("heading", [0.0, 30.0])
def test_straight_100cm_by_tachometer(heading):
    w = world(**EXACT)
    w.place(Pose(100.0, 60.0, heading))
    drive(w, 360, 360)
    drive_until(w, lambda: sum(wheel_travel_cm(w)) / 2 >= 100.0)
    dl, dr = wheel_travel_cm(w)
    travel = (dl + dr) / 2
    assert 100.0 <= travel < 100.5            # stopped promptly, ramp-down counted
    p = w.true_pose()
    t = math.radians(heading)
    along = (p.x_cm - 100.0) * math.sin(t) + (p.y_cm - 60.0) * math.cos(t)
    across = (p.x_cm - 100.0) * math.cos(t) - (p.y_cm - 60.0) * math.sin(t)
    assert abs(along - travel) <= 0.005 * 100.0   # tachometers match the ground within 0.5 %
    assert abs(along - 100.0) <= 1.0
    assert abs(across) < 0.1
    assert abs(wrap180(p.theta_deg - heading)) < 0.05


def test_straight_100cm_by_ground_truth():
    w = world(**EXACT)
    w.place(Pose(60.0, 100.0, 90.0))          # east
    drive(w, 500, 500)
    drive_until(w, lambda: w.true_pose().x_cm >= 160.0)
    moved = w.true_pose().x_cm - 60.0
    dl, dr = wheel_travel_cm(w)
    assert abs(dl - moved) <= 0.005 * moved and abs(dr - moved) <= 0.005 * moved


def test_rotation_360_in_place_by_tachometer():
    w = world(**EXACT)
    w.place(Pose(180.0, 180.0, 10.0))
    drive(w, 250, -250)                       # left forward: clockwise
    quarter_turns = []

    def turned_deg():
        dl, dr = wheel_travel_cm(w)
        return math.degrees((dl - dr) / B)

    def done():
        a = turned_deg()
        if len(quarter_turns) < 1 and a >= 90.0:
            quarter_turns.append(w.true_pose().theta_deg)
        return a >= 360.0
    drive_until(w, done)
    p = w.true_pose()
    assert abs(wrap180(quarter_turns[0] - 100.0)) < 1.0   # clockwise: heading grew by 90
    assert abs(wrap180(p.theta_deg - (10.0 + turned_deg()))) < 0.5
    assert abs(wrap180(p.theta_deg - 10.0)) < 2.0
    assert p.distance_to(Pose(180.0, 180.0)) < 0.2


def test_arc_matches_differential_drive_kinematics():
    # Once both wheels run at constant speed the axle centre follows a circle of
    # radius R = b/2 (dL+dR)/(dL-dR) centred on the robot's right.
    w = world(**EXACT)
    w.place(Pose(150.0, 100.0, 20.0))
    drive(w, 400, 200)
    w.step(0.5)                                   # past the acceleration ramp
    p0 = w.true_pose()
    l0, r0 = w.motor_angle_deg("left"), w.motor_angle_deg("right")
    w.step(2.0)
    dl = (w.motor_angle_deg("left") - l0) * CM_PER_DEG
    dr = (w.motor_angle_deg("right") - r0) * CM_PER_DEG
    dtheta = (dl - dr) / B
    radius = B / 2 * (dl + dr) / (dl - dr)
    t0 = math.radians(p0.theta_deg)
    cx, cy = p0.x_cm + radius * math.cos(t0), p0.y_cm - radius * math.sin(t0)
    ex, ey = cx - radius * math.cos(t0 + dtheta), cy + radius * math.sin(t0 + dtheta)
    p = w.true_pose()
    assert math.degrees(dtheta) > 60.0
    assert math.hypot(p.x_cm - ex, p.y_cm - ey) < 0.01
    assert abs(wrap180(p.theta_deg - p0.theta_deg - math.degrees(dtheta))) < 0.01


def test_ground_follows_the_shafts_under_changing_commands():
    # midpoint odometry (docs/conventions.md) on the (continuous) shaft angles, sampled every
    # physics sub-step, reproduces the true path in free motion: commands change
    # at random times, with ramps, and the robot drives forward, back and turns.
    w = world(**EXACT)
    h = 1.0 / w.model.physics_hz
    w.place(Pose(180.0, 180.0, 0.0))
    rng = np.random.default_rng(4)
    x, y, th = 180.0, 180.0, 0.0
    last = (0.0, 0.0)
    for _ in range(30):
        drive(w, *rng.uniform(-400, 400, 2))
        for _ in range(int(rng.integers(2, 20))):
            w.step(h)
            a = (w.motor_angle_deg("left"), w.motor_angle_deg("right"))
            dl, dr = (a[0] - last[0]) * CM_PER_DEG, (a[1] - last[1]) * CM_PER_DEG
            last = a
            dth = (dl - dr) / B
            x += (dl + dr) / 2 * math.sin(th + dth / 2)
            y += (dl + dr) / 2 * math.cos(th + dth / 2)
            th += dth
    p = w.true_pose()
    assert math.hypot(p.x_cm - x, p.y_cm - y) < 1e-6
    assert abs(wrap180(p.theta_deg - math.degrees(th))) < 1e-6
    assert w.collisions == []


def test_wall_stops_the_robot_while_the_wheels_keep_turning():
    w = world(**EXACT)
    h = w.field.height_cm
    w.place(Pose(100.0, 300.0, 0.0))
    drive(w, 400, 400)
    w.step(3.0)
    before = w.true_pose()
    tacho_before = w.tacho_deg("left")
    w.step(2.0)
    after = w.true_pose()
    front = h - w.model.body_length_cm / 2            # axle centre with the bumper at the wall
    assert front - 0.5 < after.y_cm <= front + 0.2
    assert after.distance_to(before) < 0.05
    assert w.tacho_deg("left") - tacho_before >= 0.9 * 400 * 2.0   # slipping wheels still count
    assert len(w.collisions) == 1
    hit = w.collisions[0]
    assert hit["what"] == "wall" and abs(hit["y"] - h) < 0.5 and abs(hit["x"] - 100.0) < 9.0
    assert w.stats() == {"shots": 0, "hits": 0, "collisions": 1}
    assert [e["kind"] for e in w.drain_events()] == ["collision"]
    assert w.drain_events() == []


def test_backing_off_and_hitting_again_is_a_second_collision():
    w = world(**EXACT)
    w.place(Pose(100.0, 340.0, 0.0))
    drive(w, 300, 300)
    w.step(2.0)                      # pressing on the north wall: chatter is one collision
    assert len(w.collisions) == 1
    drive(w, -300, -300)
    w.step(0.5)
    drive(w, 300, 300)
    w.step(1.5)
    assert len(w.collisions) == 2 and w.collisions[1]["t"] > w.collisions[0]["t"] + 0.5


def test_obstacle_collision_is_named():
    w = world("default.yaml", **EXACT)
    box = w.field.obstacles[0]           # 20 cm box at [5.5, 2.5]
    x, y = box.center_cm
    w.place(Pose(x - 40.0, y, 90.0))     # west of it, heading east
    drive(w, 300, 300)
    w.step(3.0)
    assert w.true_pose().x_cm <= x - 10.0 - 9.0 + 0.2
    assert [c["what"] for c in w.collisions] == ["box 0"]


def test_systematic_errors_on_the_true_robot():
    # a larger left wheel turns the robot clockwise by (dL_true - dR_true) / b
    w = world(**{**EXACT, "left_diameter_factor": 1.02})
    w.place(Pose(180.0, 100.0, 0.0))
    drive(w, 300, 300)
    drive_until(w, lambda: sum(wheel_travel_cm(w)) / 2 >= 50.0)
    dl, dr = wheel_travel_cm(w)
    assert abs(wrap180(w.true_pose().theta_deg) - math.degrees((1.02 * dl - dr) / B)) < 0.1

    # a wider true wheelbase turns less than the nominal software believes
    w = world(**{**EXACT, "wheelbase_factor": 1.1})
    w.place(Pose(180.0, 180.0, 0.0))
    drive(w, 250, -250)
    drive_until(w, lambda: (wheel_travel_cm(w)[0] - wheel_travel_cm(w)[1]) / B >= math.pi)
    dl, dr = wheel_travel_cm(w)
    assert abs(wrap180(w.true_pose().theta_deg - math.degrees((dl - dr) / (1.1 * B)))) < 0.3


def test_random_slip_loses_a_fraction_of_travel():
    sigma = 0.05
    w = world(**{**EXACT, "slip_sigma": sigma}, seed=3)
    w.place(Pose(60.0, 100.0, 90.0))
    drive(w, 400, 400)
    w.step(4.0)
    drive(w, 0, 0)
    w.step(0.3)
    dl, dr = wheel_travel_cm(w)
    moved = w.true_pose().x_cm - 60.0
    loss = 1.0 - moved / ((dl + dr) / 2)
    assert abs(loss - sigma * math.sqrt(2 / math.pi)) < 0.01   # E|N(0, σ)| = σ·√(2/π)


def test_motor_limits_and_tachometer_is_floor():
    w = world(**EXACT)
    w.place(Pose(180.0, 180.0, 0.0))
    drive(w, -5000, -5000)
    w.step(0.05)
    # ramp: 10000 °/s² for 0.05 s -> -500 °/s, angle -12.5° (floor: -13)
    assert w.motor_speed_dps("left") == pytest.approx(-500.0)
    assert w.motor_angle_deg("left") == pytest.approx(-12.5, abs=1e-6)
    assert w.tacho_deg("left") == -13
    w.step(1.0)
    assert w.motor_speed_dps("left") == pytest.approx(-w.model.drive_max_dps)
    assert w.tacho_deg("m1") == 0


def run_script(seed):
    w = world("default.yaml", seed=seed)
    trace = [w.start_pose]
    for k in range(150):
        if k % 50 == 0:
            drive(w, 300 + k, 250 - k)
        w.step(0.02)
        trace.append((w.tacho_deg("left"), w.tacho_deg("right"), w.ultrasonic_cm(),
                      w.colour("left"), w.colour("right"), w.true_pose()))
    return trace


def test_public_pymunk_calls_give_the_same_world(monkeypatch):
    # the world makes a few Chipmunk calls directly for speed; without them
    # (pymunk's public API only) every number must come out the same
    from plugins.sim import world as world_module
    fast = run_script(11)
    monkeypatch.setattr(world_module, "_lib", None)
    slow_world = world("default.yaml")
    assert not slow_world._rays._raw
    assert run_script(11) == fast


def test_deterministic_for_a_seed():
    a, b, c = run_script(11), run_script(11), run_script(12)
    assert a == b
    assert a[0] != c[0]                                     # another start pose
    assert [r[2:5] for r in a[1:]] != [r[2:5] for r in c[1:]]   # other noise
