"""The navigation modules' logic without the simulator: navigator legs on an exact
kinematic model, pathfinder settings, the pilot's echo filter, obstacle test and
jam detector, the avoiders' detours, and a whole trip against a ray-cast sensor."""
import math

import pytest

from executive import Geometry, Port, Pose, PortError, SensorFrame, Situation, SourceErrors, Status, parse_field_size
from executive.config import robot_config_from_dict
from plugins.navigation.common import off_field
from plugins.navigation.navigator import HeadingHoldNavigator
from plugins.navigation.obstacle_avoider import (AStarAvoider, SwapAxesAvoider, WallFollowAvoider,
                                                 travelled_axis_order)
from plugins.navigation.pathfinder import AStarPathfinder, AxisPathfinder, SegmentedPathfinder
from plugins.navigation.pathfinding_math import box_corners_cm
from plugins.navigation.pilot import EchoFilter, JamDetector, WatchfulPilot, glimpse, in_the_way, straight_on_cm
from plugins.navigation.tests.rangefinder import reading
from plugins.navigation.tests.unicycle import step

T = 30.48
DT = 0.04  # one tick at 25 Hz


class FakeRobot:
    """What the modules look up: geometry, other modules, events."""

    def __init__(self, **modules):
        self.geometry = Geometry()
        self.modules = modules
        self.events = []
        for m in modules.values():
            m.bind(self)

    def module(self, role):
        return self.modules[role]

    def has(self, role):
        return role in self.modules

    def event(self, kind, **data):
        self.events.append((kind, data))


def navigator(**settings) -> HeadingHoldNavigator:
    nav = HeadingHoldNavigator(**settings)
    FakeRobot(navigator=nav)
    return nav


def drive_leg(controller, pose, max_steps=5000):
    """Step a controller on the exact unicycle until done; returns the final pose and the poses."""
    poses = [pose]
    for _ in range(max_steps):
        left, right, done = controller.step(pose)
        if done:
            return pose, poses
        pose = step(pose, left, right, DT)
        poses.append(pose)
    raise AssertionError("the controller never finished")


# --- navigator ----------------------------------------------------------------

def test_leg_turns_the_short_way_first_then_drives_to_the_point():
    nav = navigator()
    start = Pose(50.0, 50.0, 10.0)
    target = (50.0 - 60.0, 50.0)          # due west: 280° of turn clockwise, 80° counter-clockwise
    pose, poses = drive_leg(nav.leg((start.x_cm, start.y_cm), target), start)
    assert math.hypot(pose.x_cm - target[0], pose.y_cm - target[1]) <= nav.settings["tolerance_cm"] + 0.05
    turning = [p for p in poses if p.distance_to(start) < 0.01]
    assert len(turning) > 5
    # every heading on the way round stays on the counter-clockwise side: 10° down to 270°
    assert all(p.theta_deg <= 10.0 + 1e-6 or p.theta_deg >= 270.0 - 1.0 for p in turning)
    # the robot then drives along the line: never more than a few mm off it
    assert max(abs(p.y_cm - 50.0) for p in poses) < 0.3


def test_leg_within_align_deg_drives_without_turning_on_the_spot():
    nav = navigator(align_deg=5.0)
    start = Pose(0.0, 0.0, 4.0)
    leg = nav.leg((0.0, 0.0), (0.0, 100.0))
    left, right, done = leg.step(start)
    assert leg.driving and left > 0.0 and right > 0.0 and not done
    pose, _ = drive_leg(leg, start)
    assert abs(pose.x_cm) < 0.3 and abs(pose.y_cm - 100.0) <= 0.3


def test_turn_reaches_the_heading_the_short_way():
    nav = navigator()
    pose, poses = drive_leg(nav.turn(300.0), Pose(10.0, 10.0, 20.0))
    assert abs(pose.theta_deg - 300.0) <= nav.settings["rotate_tolerance_deg"] + 0.05
    assert all(p.distance_to(Pose(10.0, 10.0)) < 1e-6 for p in poses)
    assert all(p.theta_deg <= 20.0 + 1e-6 or p.theta_deg >= 299.0 for p in poses)


def test_navigator_settings_reach_the_control_law():
    nav = navigator(tolerance_cm=2.0, lookahead_cm=20.0)
    assert nav.params.tolerance_cm == 2.0 and nav.params.lookahead_cm == 20.0
    assert nav.params.wheel_diameter_cm == Geometry().wheel_diameter_cm
    left, right, done = nav.leg((0.0, 0.0), (0.0, 1.5)).step(Pose(0.0, 0.0, 0.0))
    assert done  # 1.5 cm to go, within a 2 cm tolerance


# --- pathfinders ----------------------------------------------------------------

def test_axis_and_segmented_orders():
    assert AxisPathfinder(order="xy").plan((0.0, 0.0), (60.0, 90.0)) == [(60.0, 0.0), (60.0, 90.0)]
    assert AxisPathfinder(order="yx").plan((0.0, 0.0), (60.0, 90.0)) == [(0.0, 90.0), (60.0, 90.0)]
    path = SegmentedPathfinder(order="yx").plan((0.0, 0.0), (2 * T, 2.5 * T))
    assert path == [(0.0, T), (0.0, 2 * T), (0.0, 2.5 * T), (T, 2.5 * T), (2 * T, 2.5 * T)]


def test_with_order_gives_the_planner_with_the_other_axis_first():
    seg = SegmentedPathfinder(order="xy", min_segment_cm=5.0)
    seg.set_field((8, 6))
    assert seg.with_order("xy") is seg
    other = seg.with_order("yx")
    assert isinstance(other, SegmentedPathfinder) and other.order == "yx"
    assert other.settings["min_segment_cm"] == 5.0 and other.field_tiles == (8, 6)
    assert other.plan((0.0, 0.0), (T, T)) == [(0.0, T), (T, T)]
    # A* has no axis order: the same planner; the axis planners keep a grid too (no-go zones and
    # detected obstacles), shared with the planner of the other order
    astar = AStarPathfinder()
    assert astar.order is None and astar.with_order("yx") is astar and astar.tile_step_cm is None
    assert other.grid is seg.grid and seg.tile_step_cm == T and AxisPathfinder().tile_step_cm is None


def test_astar_blocks_the_known_obstacles():
    pf = AStarPathfinder(known_obstacles=[{"box": {"center": [2.5, 1.5], "size_cm": [20, 20]}},
                                          {"cylinder": {"center": [4.0, 4.0], "radius_cm": 5}}],
                         field_tiles=[6, 6])
    # the box sits inside tile (2, 1); the cylinder on the corner of four tiles
    assert pf.grid.blocked == {(2, 1), (3, 3), (3, 4), (4, 3), (4, 4)}
    path = pf.plan(pf.grid.center(0, 1), pf.grid.center(5, 1))
    assert path[-1] == pf.grid.center(5, 1)
    assert all(pf.grid.cell_of(*p) != (2, 1) for p in path)
    assert pf.plan(pf.grid.center(0, 0), pf.grid.center(4, 4)) is None
    assert "the target's tile [4, 4] is blocked" in pf.last_reason


def test_a_turned_box_blocks_its_bounding_box():
    # a 20 x 20 box turned 45° reaches 14.1 cm from its centre along the axes
    corners = box_corners_cm((0.0, 0.0), (20.0, 20.0), 45.0)
    assert max(x for x, _ in corners) == pytest.approx(10.0 * math.sqrt(2.0))
    assert all(math.hypot(x, y) == pytest.approx(10.0 * math.sqrt(2.0)) for x, y in corners)
    # centred 12.2 cm from a tile edge: only the turned box crosses into the next tile
    straight = AStarPathfinder(known_obstacles=[{"box": {"center": [1.4, 0.5], "size_cm": [20, 20]}}],
                               field_tiles=[4, 2])
    assert straight.grid.blocked == {(1, 0)}
    turned = AStarPathfinder(known_obstacles=[{"box": {"center": [1.4, 0.5], "size_cm": [20, 20],
                                                       "angle_deg": 45}}], field_tiles=[4, 2])
    assert turned.grid.blocked == {(0, 0), (1, 0)}


def test_bad_known_obstacles_are_rejected_when_the_config_loads(istallion_registry):
    base = {"driver": {"use": "sim"}}
    for bad, needle in (([{"box": {"center": [1, 1]}}], "needs 'size_cm"),
                        ([{"cone": {"center": [1, 1]}}], "must be 'box:"),
                        ([{"cylinder": {"center": [1, "a"], "radius_cm": 3}}], "center[1]' must be a number")):
        with pytest.raises(SourceErrors) as err:
            robot_config_from_dict({"modules": {**base, "pathfinder": {"use": "astar", "known_obstacles": bad}}},
                                   istallion_registry)
        assert needle in str(err.value)


def test_a_bad_field_tiles_setting_is_rejected_when_the_config_loads(istallion_registry):
    for bad in ([100, 12], [0, 12], [12.5, 12], "12"):
        with pytest.raises(SourceErrors) as err:
            robot_config_from_dict({"modules": {"driver": {"use": "sim"},
                                                "pathfinder": {"use": "segmented", "field_tiles": bad}}},
                                   istallion_registry)
        assert "field_tiles" in str(err.value)


def test_set_field_keeps_the_detected_obstacles():
    pf = AStarPathfinder(field_tiles=[6, 6])
    pf.grid.block_cell(2, 2)
    pf.set_field((8, 8))
    assert (pf.grid.nx, pf.grid.ny) == (8, 8) and pf.grid.blocked == {(2, 2)}


# --- field checks ----------------------------------------------------------------

def test_field_point_checks_each_coordinate():
    port = Port("target", "point", unit="tiles", min=0.0, max=12.0)
    assert port.coerce([3, 4.5]) == (3.0, 4.5)
    with pytest.raises(PortError, match="'target' y = 12.5 tiles is off the field"):
        port.coerce([3, 12.5])
    pts = Port("points", "points", unit="tiles", min=0.0, max=12.0)
    with pytest.raises(PortError, match=r"'points\[1\]' x = -1 tiles"):
        pts.coerce([[1, 1], [-1, 2]])


def test_off_field_and_field_size():
    assert off_field((0.0, 12 * T), (12, 12)) is None          # the wall itself is on the field
    assert "outside the 12 x 8 tile field" in off_field((3 * T, 8.5 * T), (12, 8))
    assert parse_field_size([8, 6.0], "field_tiles") == (8, 6)
    for bad in ([8], [8, 0], [8, 2.5], "8x8", [True, 3], [65, 3]):
        with pytest.raises(ValueError, match="field_tiles"):
            parse_field_size(bad, "field_tiles")


# --- pilot pieces ------------------------------------------------------------------

def test_echo_filter_ignores_no_echo_readings():
    f = EchoFilter(window=5, no_echo_cm=255.0)
    assert f.push(255.0) is None and f.push(None) is None
    assert f.push(40.0) == 40.0
    assert f.push(255.0) == 40.0
    assert f.push(42.0) == 41.0
    # the window holds the last five readings: 40 and 42 leave it in turn
    assert [f.push(255.0) for _ in range(4)] == [41.0, 41.0, 42.0, 42.0]
    assert f.push(255.0) is None   # the last five readings hold no echo


def test_glimpse_takes_the_nearest_close_echo():
    assert glimpse([200.0, 31.0, 180.0], threshold_cm=32.0, confirm=1) == 31.0
    assert glimpse([200.0, 31.0, 180.0], threshold_cm=32.0, confirm=2) is None
    assert glimpse([20.0, 31.0, 180.0], threshold_cm=32.0, confirm=2) == 20.0
    assert glimpse([], threshold_cm=32.0, confirm=1) is None


@pytest.mark.parametrize("distance, remaining, expected", [
    (20.0, 100.0, True),    # close, and well before the end of the leg
    (30.0, 100.0, False),   # beyond the threshold
    (20.0, 15.0, False),    # 28 cm from the centre, the leg ends at 15 + 12 of room: a wall behind the end
    (20.0, 17.0, True),     # 28 < 17 + 12: the body would reach it
])
def test_in_the_way(distance, remaining, expected):
    assert in_the_way(distance, remaining, threshold_cm=25.0, sensor_offset_cm=8.0,
                      clearance_cm=12.0) is expected


def test_straight_on_counts_the_collinear_legs_up_to_the_first_goal():
    # a segmented path: a waypoint per tile, then a turn
    plan = [((30.0, 0.0), False), ((60.0, 0.0), False), ((75.0, 0.0), False), ((75.0, 30.0), True)]
    assert straight_on_cm((0.0, 0.0), plan) == pytest.approx(45.0)
    assert straight_on_cm((0.0, 0.0), [((30.0, 0.0), False), ((60.0, 0.0), True), ((90.0, 0.0), True)]) == 30.0
    assert straight_on_cm((0.0, 0.0), [((30.0, 0.0), True), ((60.0, 0.0), True)]) == 0.0   # stops at a goal
    assert straight_on_cm((0.0, 0.0), [((30.0, 0.0), False), ((30.0, 30.0), True)]) == 0.0  # turns
    assert straight_on_cm((0.0, 0.0), [((30.0, 0.0), False), ((0.0, 0.0), True)]) == 0.0    # turns back
    assert straight_on_cm((0.0, 0.0), []) == 0.0
    # heading north (0°), a hair off the line still counts
    assert straight_on_cm((5.0, 0.0), [((5.0, 30.0), False), ((5.1, 60.0), True)]) == pytest.approx(30.0, abs=0.01)


def test_jam_detector():
    jam = JamDetector(travel_cm=15.0, band_cm=2.0, range_cm=30.0)
    # approaching an obstacle: the echo shrinks with the travel, never a jam
    assert not any(jam.push(t, 29.0 - t) for t in range(0, 26))
    jam.reset()
    # pushing against it: 16 cm of estimated travel, the echo stuck at 3-4 cm (and missing echoes)
    results = [jam.push(t, None if t % 3 == 0 else 3.0 + (t % 2)) for t in range(0, 17)]
    assert not any(results[:15]) and results[-1]
    assert jam.echo_cm in (3.0, 4.0)
    # a far echo clears the record
    jam.reset()
    for t in range(10):
        jam.push(t, 5.0)
    jam.push(10, 200.0)
    assert not jam.push(20, 5.0)


# --- avoiders ----------------------------------------------------------------

def situation(pose, goal, distance=20.0, pathfinder=None):
    return Situation(pose, goal, distance, pathfinder or SegmentedPathfinder(), 8.0)


def test_travelled_axis_order():
    assert [travelled_axis_order(h) for h in (0.0, 44.0, 46.0, 90.0, 180.0, 269.0, 330.0)] == \
        ["yx", "yx", "xy", "xy", "yx", "xy", "yx"]


def test_swap_axes_detour():
    av = SwapAxesAvoider()
    # driving east on the x leg, blocked: the detour goes north first (per tile, segmented)
    detour = av.detour(situation(Pose(2 * T, T, 90.0), (5 * T, 3 * T)))
    assert detour.path[0] == (2 * T, 2 * T) and detour.path[-1] == (5 * T, 3 * T)
    # on the last leg, blocked: no way round
    detour = av.detour(situation(Pose(5 * T, T, 0.0), (5 * T, 3 * T)))
    assert not detour.possible and "other axis order" in detour.reason


def test_astar_detour_remembers_the_obstacle_on_the_pathfinders_map():
    pf = AStarPathfinder(field_tiles=[6, 6])
    av = AStarAvoider(cone_half_angle_deg=0.0)
    pose = Pose(*pf.grid.center(1, 0), 0.0)
    goal = pf.grid.center(1, 4)
    detour = av.detour(situation(pose, goal, distance=12.0, pathfinder=pf))
    # the echo 12 cm ahead of a sensor 8 cm ahead of (1, 0)'s centre: a disc in tile (1, 1)
    assert (1, 1) in pf.grid.blocked
    assert detour.path[-1] == goal and all(pf.grid.cell_of(*p) != (1, 1) for p in detour.path)
    # the axis planners keep the obstacle on their grid too, and plan round it next time
    seg = SegmentedPathfinder(field_tiles=[6, 6])
    av.detour(situation(pose, goal, distance=12.0, pathfinder=seg))
    assert (1, 1) in seg.grid.blocked and av.grid is None
    path = seg.plan(pose_xy := (pose.x_cm, pose.y_cm), goal)
    assert path[-1] == goal and all(seg.grid.cell_of(*p) != (1, 1) for p in path)
    assert seg.clear(pose_xy, path) and not seg.clear(pose_xy, [goal])


def test_wall_follow_detour_is_a_manoeuvre():
    av = WallFollowAvoider(side="left")
    FakeRobot(obstacle_avoider=av)
    detour = av.detour(situation(Pose(0.0, 0.0, 0.0), (0.0, 100.0)))
    assert detour.path is None and detour.maneuver.side == "left"
    assert detour.maneuver.params.sensor_offset_cm == 8.0


# --- a whole trip: exact kinematics, a ray-cast ultrasonic --------------------------

def run_trip(avoider, discs, start: Pose, goal, max_s=120.0):
    nav, pf, pilot = HeadingHoldNavigator(), AStarPathfinder(field_tiles=[12, 12]), WatchfulPilot()
    robot = FakeRobot(navigator=nav, pathfinder=pf, pilot=pilot, obstacle_avoider=avoider)
    path = pf.plan((start.x_cm, start.y_cm), goal)
    trip = pilot.trip([(p, False) for p in path[:-1]] + [(goal, True)])
    pose, now = start, 0.0
    closest = math.inf
    while trip.status == Status.RUNNING and now < max_s:
        us = reading(pose, discs=discs, offset_cm=8.0)
        left, right = trip.step(pose, SensorFrame(t=now, ultrasonic_cm=us), now)
        pose = step(pose, left, right, DT)
        now += DT
        closest = min(closest, min(math.hypot(pose.x_cm - cx, pose.y_cm - cy) - r for cx, cy, r in discs))
    return trip, pose, closest, robot.events


def test_trip_goes_round_an_obstacle_it_did_not_know():
    disc = (3.5 * T, 1.5 * T, 8.0)   # in the middle of the straight path along row 1
    trip, pose, closest, events = run_trip(AStarAvoider(), [disc], Pose(0.5 * T, 1.5 * T, 90.0),
                                           (6.5 * T, 1.5 * T))
    assert trip.status == Status.SUCCESS, trip.reason
    assert math.hypot(pose.x_cm - 6.5 * T, pose.y_cm - 1.5 * T) < 0.5
    assert closest > 8.0          # never closer than the body's half-width to the obstacle
    kinds = [k for k, _ in events]
    assert kinds.count("obstacle") >= 1 and kinds.count("detour") >= 1


def test_trip_fails_when_avoid_is_off():
    nav, pf, pilot = HeadingHoldNavigator(), AxisPathfinder(), WatchfulPilot()
    FakeRobot(navigator=nav, pathfinder=pf, pilot=pilot)
    trip = pilot.trip([((100.0, 0.0), True)], avoid=False)
    pose, now = Pose(0.0, 0.0, 90.0), 0.0
    while trip.status == Status.RUNNING and now < 30.0:
        us = reading(pose, discs=[(60.0, 0.0, 5.0)], offset_cm=8.0)
        left, right = trip.step(pose, SensorFrame(ultrasonic_cm=us), now)
        pose = step(pose, left, right, DT)
        now += DT
    assert trip.status == Status.FAILURE and "(avoid is off)" in trip.reason
    assert pose.x_cm < 60.0 - 5.0 - 9.0   # stopped with the body short of the obstacle


def test_trip_with_stuck_wheels_fails_on_no_progress():
    nav, pf, pilot = HeadingHoldNavigator(), AxisPathfinder(), WatchfulPilot(stall_s=2.0)
    FakeRobot(navigator=nav, pathfinder=pf, pilot=pilot)
    trip = pilot.trip([((100.0, 0.0), True)])
    now = 0.0
    while trip.status == Status.RUNNING and now < 10.0:
        trip.step(Pose(0.0, 0.0, 90.0), SensorFrame(ultrasonic_cm=255.0), now)   # the pose never changes
        now += DT
    assert trip.status == Status.FAILURE and "no progress" in trip.reason
    assert 2.0 <= now < 2.2


def test_a_plan_must_end_with_a_goal():
    pilot = WatchfulPilot()
    FakeRobot(pilot=pilot)
    with pytest.raises(ValueError):
        pilot.trip([((1.0, 1.0), False)])


@pytest.mark.parametrize("lateral_cm, rubs", [(6.5, True), (9.5, False)])
def test_a_face_beside_the_path_is_an_obstacle_only_when_the_body_would_rub_it(lateral_cm, rubs):
    # a wall parallel to the leg: the cone's edge reads it at lateral / sin 15° (25.1 or 36.7 cm),
    # steady while the robot drives; the body is 16 cm wide
    nav, pf, pilot = HeadingHoldNavigator(), AxisPathfinder(), WatchfulPilot()
    FakeRobot(navigator=nav, pathfinder=pf, pilot=pilot)
    wall = ((60.0, lateral_cm), (200.0, lateral_cm))
    trip = pilot.trip([((250.0, 0.0), True)], avoid=False)
    pose, now = Pose(0.0, 0.0, 90.0), 0.0
    while trip.status == Status.RUNNING and now < 40.0:
        us = reading(pose, segments=[wall], offset_cm=8.0)
        left, right = trip.step(pose, SensorFrame(ultrasonic_cm=us), now)
        pose = step(pose, left, right, DT)
        now += DT
    if rubs:
        assert trip.status == Status.FAILURE and "(avoid is off)" in trip.reason   # not "jammed"
        assert pose.x_cm < 60.0 - 9.0                                              # stopped before it
    else:
        assert trip.status == Status.SUCCESS, trip.reason
