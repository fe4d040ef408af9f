"""The per-tick shortcuts of navigation (issue 17) against the general code they replace,
on seeded random cases: the results must be the same floats, not merely close."""
import math
import random

from executive import Pose, SensorFrame, SimClock, Status
from plugins.navigation.behaviours import FAILURE, RUNNING, GoTo
from plugins.navigation.common import fmt_point
from plugins.navigation.navigator import HeadingHoldNavigator
from plugins.navigation.navigator_math import NavigatorParams, drive_speeds, heading_to, turn_angle
from plugins.navigation.pathfinder import SegmentedPathfinder
from plugins.navigation.pilot import EchoFilter, WatchfulPilot
from plugins.navigation.recovery import wall_range_cm
from plugins.navigation.tests.test_modules import DT, FakeRobot
from plugins.navigation.tests.unicycle import step

T = 30.48


def drive_speeds_before(pose, start, target, cruise_dps, params=NavigatorParams()):
    """drive_speeds as it was before the leg's line was worked out once per leg (the reference)."""
    tx, ty = target
    sx, sy = start
    leg_x, leg_y = tx - sx, ty - sy
    length = math.hypot(leg_x, leg_y)
    if length < 1e-9:
        sx, sy = pose.x_cm, pose.y_cm
        leg_x, leg_y = tx - sx, ty - sy
        length = math.hypot(leg_x, leg_y)
        if length <= params.tolerance_cm:
            return 0.0, 0.0, True
    ux, uy = leg_x / length, leg_y / length
    along = (pose.x_cm - sx) * ux + (pose.y_cm - sy) * uy
    remaining = length - along
    if remaining <= params.tolerance_cm:
        return 0.0, 0.0, True
    look = along + params.lookahead_cm
    aim = heading_to(pose.x_cm, pose.y_cm, sx + look * ux, sy + look * uy)
    error = turn_angle(pose.theta_deg, aim)
    cap = params.max_turn_rate_dps
    turn_rate = max(-cap, min(cap, params.heading_gain_per_s * error))
    turn_dps = turn_rate * params.wheelbase_cm / params.wheel_diameter_cm
    slowed = max(params.min_drive_dps, cruise_dps * remaining / params.slow_radius_cm)
    forward = min(cruise_dps, slowed) * max(0.0, math.cos(math.radians(error)))
    left, right = forward + turn_dps, forward - turn_dps
    peak = max(abs(left), abs(right))
    if peak > params.max_wheel_dps:
        scale = params.max_wheel_dps / peak
        left, right = left * scale, right * scale
    return left, right, False


def wall_range_before(x, y, theta_deg, size_cm):
    w, h = size_cm
    if not (0.0 <= x <= w and 0.0 <= y <= h):
        return 0.0
    t = math.radians(theta_deg)
    ux, uy = math.sin(t), math.cos(t)
    reach = []
    if abs(ux) > 1e-12:
        reach.append(((w - x) if ux > 0.0 else -x) / ux)
    if abs(uy) > 1e-12:
        reach.append(((h - y) if uy > 0.0 else -y) / uy)
    return min(reach)


def random_pose(rng, span=400.0):
    return Pose(rng.uniform(-20.0, span), rng.uniform(-20.0, span), rng.choice([rng.uniform(0.0, 360.0),
                                                                               rng.choice([0.0, 90.0, 180.0])]))


def test_drive_speeds_and_a_legs_precomputed_line_give_the_same_floats_as_before():
    rng = random.Random(17)
    params = NavigatorParams(tolerance_cm=0.25, max_wheel_dps=400.0)
    for _ in range(3000):
        start = (rng.uniform(0.0, 360.0), rng.uniform(0.0, 360.0))
        target = rng.choice([(rng.uniform(0.0, 360.0), rng.uniform(0.0, 360.0)),
                             (start[0], start[1] + rng.uniform(-90.0, 90.0)), start])   # axis legs, empty legs
        pose, cruise = random_pose(rng), rng.choice([60.0, 300.0, 900.0])
        expected = drive_speeds_before(pose, start, target, cruise, params)
        assert drive_speeds(pose, start, target, cruise, params) == expected
    # a leg driven from start to end, every step against the reference
    nav = HeadingHoldNavigator(tolerance_cm=0.25)
    for _ in range(40):
        start = (rng.uniform(30.0, 300.0), rng.uniform(30.0, 300.0))
        target = (rng.uniform(30.0, 300.0), rng.uniform(30.0, 300.0))
        leg, pose = nav.leg(start, target), Pose(start[0] + rng.uniform(-3, 3), start[1], rng.uniform(0.0, 360.0))
        for _ in range(3000):
            driving = leg.driving
            left, right, done = leg.step(pose)
            if driving:
                assert (left, right, done) == drive_speeds_before(pose, leg.start, leg.target, 300.0, nav.params)
            if done:
                break
            pose = step(pose, left, right, DT)
        assert done


def test_wall_range_gives_the_same_floats_as_before():
    rng = random.Random(3)
    size = (12 * T, 12 * T)
    for _ in range(5000):
        x, y = rng.uniform(-5.0, size[0] + 5.0), rng.uniform(-5.0, size[1] + 5.0)
        theta = rng.choice([rng.uniform(0.0, 360.0), rng.choice([0.0, 90.0, 180.0, 270.0, 45.0])])
        assert wall_range_cm(x, y, theta, size) == wall_range_before(x, y, theta, size)


def test_echo_filter_add_keeps_the_window_push_keeps():
    rng = random.Random(5)
    a, b = EchoFilter(window=5), EchoFilter(window=5)
    for _ in range(500):
        r = rng.choice([None, 255.0, 0.0, rng.uniform(1.0, 300.0)])
        a.add(r)
        b.push(r)
        assert a.echoes == b.echoes


def test_a_trip_keeps_its_goal_and_field_up_to_date():
    """trip.goal and the field the wall check uses are kept between ticks: they must follow the plan
    (goals reached, a detour) and the pathfinder's field (set_field mid-trip)."""
    nav, pf, pilot = HeadingHoldNavigator(), SegmentedPathfinder(field_tiles=[12, 12]), WatchfulPilot()
    FakeRobot(navigator=nav, pathfinder=pf, pilot=pilot)
    plan = [((2 * T, T), False), ((3 * T, T), True), ((3 * T, 2 * T), False), ((3 * T, 3 * T), True)]
    trip = pilot.trip(plan)
    pose, now, goals = Pose(T, T, 90.0), 0.0, []
    while trip.status == Status.RUNNING and now < 60.0:
        assert trip.goal == next((p for p, g in trip.plan if g), None)
        if not goals or goals[-1] != trip.goal:
            goals.append(trip.goal)
        if now > 1.0 and pf.field_tiles == (12, 12):
            pf.set_field((5, 6))
        assert trip._field_cm() == (pf.field_tiles[0] * T, pf.field_tiles[1] * T)
        left, right = trip.step(pose, SensorFrame(ultrasonic_cm=255.0), now)
        pose = step(pose, left, right, DT)
        now += DT
    assert trip.status == Status.SUCCESS, trip.reason
    assert goals == [(3 * T, T), (3 * T, 3 * T)] and trip.goal is None
    trip = pilot.trip([((T, T), True)])
    trip._replace_to_goal([(2 * T, 2 * T), (2 * T, T)])   # a detour to a new goal
    assert trip.goal == (2 * T, T)


class _StubTrip:
    def __init__(self):
        self.status, self.reason, self.goal = RUNNING, "", None

    def step(self, pose, frame, now):
        return 1.0, 2.0


class _StubRobot:
    """What _Travel.update touches: pose, frame, clock, drive, and the pilot giving the stub trip."""

    def __init__(self, trip):
        self.pose, self.frame, self.clock, self._trip, self.drives = Pose(), SensorFrame(), SimClock(), trip, []

    def module(self, role):
        assert role == "pilot"
        return self

    def trip(self, plan, avoid):
        return self._trip

    def drive(self, left, right):
        self.drives.append((left, right))


class _FixedGoTo(GoTo):
    def plan(self):
        return [((T, T), True)]


def test_travel_feedback_follows_the_trips_goal():
    """The feedback is formatted only when the goal changes: it must still say the goal of the moment."""
    trip = _StubTrip()
    node = _FixedGoTo.build(target=[1, 1])
    node.robot = _StubRobot(trip)
    node.initialise()
    rng = random.Random(11)
    goals = [None, (T, T), (T, T), (2 * T, 0.5 * T), None, (0.0, 3 * T)]
    for k in range(60):
        goal = rng.choice(goals)
        trip.goal = None if goal is None else (goal[0], goal[1])   # a new tuple, equal or not
        assert node.update() is RUNNING
        assert node.feedback_message == (f"to {fmt_point(goal)}" if goal else "")
    trip.status, trip.reason = FAILURE, "blocked"
    assert node.update() is FAILURE and node.feedback_message == "blocked"
    assert node.robot.drives[-1] == (1.0, 2.0)
