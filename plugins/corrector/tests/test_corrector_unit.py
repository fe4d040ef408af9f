"""The corrector module against synthetic crossings (a stub robot, no simulator)."""
import math
from types import SimpleNamespace

import pytest

from executive import Geometry, LineCrossing, Pose, SensorFrame, colour_sensor_position, wrap180
from plugins.corrector.corrector_math import OdoState, interpolate_state
from plugins.corrector.odometry_corrector import TwoSensorCorrector

T = 30.48


def test_interpolate_state():
    states = [OdoState(0.0, 0.0, 0.0, 0.0, 0.0), OdoState(1.0, 2.0, 4.0, 10.0, 5.0)]
    mid = interpolate_state(states, [0.0, 1.0], 0.25)
    assert (mid.x, mid.y, mid.h, mid.travel) == pytest.approx((0.5, 1.0, 2.5, 1.25))
    assert interpolate_state(states, [0.0, 1.0], 1.5) is None


class StubOdometer:
    def __init__(self, pose):
        self.pose = pose
        self.travel_cm = 0.0

    def set_pose(self, pose):
        self.pose = pose


class StubColour:
    def __init__(self):
        self.line_count = 0
        self.events = []

    def add(self, side, crossing):
        self.line_count += 1
        self.events.append((self.line_count, side, crossing))

    def crossings_since(self, serial):
        return [e for e in self.events if e[0] > serial]


def drive_north(true_heading, est_start, speed=15.0, dt=0.02, seconds=3.0, **settings):
    """A robot truly heading `true_heading` from (45.72, 15.24) crosses the line y = T.

    The odometer integrates the same travel along its own (wrong) heading. The
    crossings are the true times each sensor's point is on y = T (forward geometry),
    with a 1 cm pass centred on them.
    """
    g = Geometry()
    odo = StubOdometer(est_start)
    colour = StubColour()
    events = []
    robot = SimpleNamespace(geometry=g, modules={}, event=lambda kind, **d: events.append((kind, d)),
                            simulator=None, has=lambda role: False)
    robot.module = lambda role: {"odometer": odo, "colour_filter": colour}[role]
    c = TwoSensorCorrector(**settings)
    c.bind(robot)
    tx0, ty0 = 45.72, 15.24
    th = math.radians(true_heading)
    # time at which each sensor's y reaches T: sensor y = ty0 + v t cos(th) + offset_y
    pending = {}
    for side in ("left", "right"):
        sx, sy = colour_sensor_position(tx0, ty0, true_heading, g.colour_behind_cm, g.colour_separation_cm, side)
        t_c = (T - sy) / (speed * math.cos(th))
        half = 0.5 / (speed * math.cos(th))
        pending[side] = LineCrossing(t_c - half, t_c + half, 17.0)
    report_at = {side: cr.t_exit + 0.05 for side, cr in pending.items()}
    n = int(seconds / dt)
    for i in range(n + 1):
        t = i * dt
        d = speed * t
        if i:
            # the odometer: the same travel along its own heading (no turn)
            odo.travel_cm = d
            new = Pose(odo.pose.x_cm + speed * dt * math.sin(math.radians(odo.pose.theta_deg)),
                       odo.pose.y_cm + speed * dt * math.cos(math.radians(odo.pose.theta_deg)),
                       odo.pose.theta_deg)
            odo.pose = new
        for side in list(report_at):
            if t >= report_at[side]:
                colour.add(side, pending[side])
                del report_at[side]
        c.update(SensorFrame(t=t), t)
    true_end = (tx0 + speed * n * dt * math.sin(th), ty0 + speed * n * dt * math.cos(th))
    return c, odo.pose, true_end, events


def test_a_heading_error_is_corrected_at_the_line():
    c, est, true_end, events = drive_north(4.0, Pose(45.72, 15.24, 0.0))
    assert c.corrections == 1
    assert wrap180(est.theta_deg - 4.0) == pytest.approx(0.0, abs=0.1)
    # the coordinate across the line (y) is right at the line and stays right after
    assert est.y_cm == pytest.approx(true_end[1], abs=0.1)
    assert events[0][0] == "odometry_correction" and events[0][1]["first"] == "left"


def test_the_along_track_coordinate_is_corrected():
    # the heading is right but the odometer thinks it is 2 cm further north
    c, est, true_end, _ = drive_north(0.0, Pose(45.72, 17.24, 0.0))
    assert c.corrections == 1
    assert est.y_cm == pytest.approx(true_end[1], abs=0.05)
    assert est.theta_deg == pytest.approx(0.0, abs=0.05) or est.theta_deg == pytest.approx(360.0, abs=0.05)


def test_disabled_or_paused_corrector_does_nothing():
    c, est, _, _ = drive_north(4.0, Pose(45.72, 15.24, 0.0), enabled=False)
    assert c.corrections == 0 and est.theta_deg == 0.0


def test_off_axis_heading_is_ignored():
    c, est, _, _ = drive_north(40.0, Pose(45.72, 15.24, 40.0), max_axis_error_deg=30.0)
    assert c.corrections == 0 and c.rejected.get("off axis", 0) >= 1


def test_the_corrector_registers_under_its_role():
    from executive import OdometryCorrector, Registry
    from plugins.corrector import register

    registry = Registry()
    register(registry)   # the registry refuses a module that breaks its role's contract
    assert issubclass(registry.module_class("odometry_corrector", "two_sensor"), OdometryCorrector)
    assert {"umbmark_start", "umbmark_return"} <= set(registry.behaviours)


def test_pausing_owners_and_enabled():
    c = TwoSensorCorrector()
    assert c.active
    c.pause("a")
    c.pause("b")
    c.resume("a")
    assert not c.active
    c.resume("b")
    assert c.active
    assert not TwoSensorCorrector(enabled=False).active


def test_uncorrected_is_the_odometer_as_if_the_corrector_were_off():
    # a heading and a position fix; the odometer then integrates on from the corrected pose
    c, est, _, _ = drive_north(4.0, Pose(45.72, 17.24, 0.0))
    _, alone, _, _ = drive_north(4.0, Pose(45.72, 17.24, 0.0), enabled=False)
    assert c.corrections == 1 and est.distance_to(alone) > 1.0
    raw = c.uncorrected(est)
    assert (raw.x_cm, raw.y_cm) == pytest.approx((alone.x_cm, alone.y_cm), abs=1e-6)
    assert wrap180(raw.theta_deg - alone.theta_deg) == pytest.approx(0.0, abs=1e-6)
    c.reset()                         # a new run: nothing to undo
    assert c.uncorrected(est) == est


def test_the_record_keeps_exactly_the_history_whatever_the_time_steps():
    """The per-cycle pruning (mostly one state a cycle, no search) keeps what a search of the whole
    record keeps: every state at or after now - history_s, on irregular steps (random, and jumps)."""
    import bisect
    import random

    rng = random.Random(3)
    odo, colour = StubOdometer(Pose(10.0, 10.0, 0.0)), StubColour()
    robot = SimpleNamespace(geometry=Geometry(), modules={}, event=lambda kind, **d: None,
                            simulator=None, has=lambda role: False)
    robot.module = lambda role: {"odometer": odo, "colour_filter": colour}[role]
    c = TwoSensorCorrector(history_s=0.5)
    c.bind(robot)
    t, seen = 0.0, []
    for _ in range(2000):
        t += rng.choice([0.02, 0.02, 0.02, rng.uniform(0.001, 0.1), rng.uniform(0.3, 1.2)])
        seen.append(t)
        c.update(SensorFrame(t=t), t)
        expected = seen[bisect.bisect_left(seen, t - 0.5):]
        assert c._times == expected and [s.t for s in c._states] == expected


def test_a_paused_corrector_forgets_the_record_and_its_corrections():
    c, est, _, _ = drive_north(4.0, Pose(45.72, 17.24, 0.0))
    assert c.corrections == 1 and c.uncorrected(est) != est
    for i in range(3):   # paused: nothing recorded, nothing to undo (every paused cycle)
        c.pause("test")
        c.update(SensorFrame(t=10.0 + i), 10.0 + i)
        assert c._states == [] and c._pending == {} and c.uncorrected(est) == est
        c.resume("test")
