import math
import random

import pytest

from executive import Pose
from plugins.navigation.avoidance_math import (DONE, STEER, TURN_AWAY, WallFollow, WallFollowParams,
                                               astar_replan, swap_axes_replan)
from plugins.navigation.pathfinding_math import TileGrid, astar_path, swap_order
from plugins.navigation.tests.rangefinder import distance_to_segment, reading
from plugins.navigation.tests.unicycle import step

T = 30.48


# --- swap_axes_replan ----------------------------------------------------------

def test_swap_order():
    assert swap_order("xy") == "yx" and swap_order("yx") == "xy"
    with pytest.raises(ValueError):
        swap_order("x")


def test_swap_on_the_first_leg_goes_the_other_way_round():
    # xy path from (0, 0) to (90, 60): east first. Blocked 30 cm along, facing east.
    pose = Pose(30.0, 0.0, 90.0)
    path = swap_axes_replan(pose, (90.0, 60.0), "xy")
    assert path == [(30.0, 60.0), (90.0, 60.0)]  # north first now


def test_swap_segmented():
    pose = Pose(30.0, 0.0, 90.0)
    path = swap_axes_replan(pose, (90.0, 60.0), "xy", tile_cm=T)
    assert path[0] == (30.0, T) and path[-1] == (90.0, 60.0)
    assert all(a[0] == b[0] or a[1] == b[1] for a, b in zip([(30.0, 0.0)] + path, path))


def test_swap_on_the_last_leg_cannot_avoid():
    # already on the y leg of an xy path, facing north at the obstacle: the swapped
    # path starts north again, into the obstacle
    pose = Pose(90.0, 20.0, 0.0)
    assert swap_axes_replan(pose, (90.0, 60.0), "xy") is None
    # with a heading well off the leg (e.g. after turning away) the path is returned
    assert swap_axes_replan(Pose(90.0, 20.0, 90.0), (90.0, 60.0), "xy") == [(90.0, 60.0)]


def test_swap_ignores_a_hairline_first_leg():
    # driving north on a y-first path 0.05 cm off the target's x: the swapped (x-first) path's
    # x leg is no leg at all, and its sideways direction must not pass for a way round
    pose = Pose(90.05, 20.0, 0.0)
    assert swap_axes_replan(pose, (90.0, 60.0), "yx") is None
    assert swap_axes_replan(pose, (90.0, 60.0), "yx", min_leg_cm=0.01) == [(90.0, 20.0), (90.0, 60.0)]


def test_swap_at_the_target_is_empty():
    assert swap_axes_replan(Pose(90.0, 60.0, 0.0), (90.0, 60.0), "yx") == []


# --- astar_replan --------------------------------------------------------------

def test_astar_replan_goes_round_the_detected_obstacle_and_leaves_the_input_grid_alone():
    grid = TileGrid(6, 6)
    start = grid.center(1, 0)
    target = grid.center(1, 4)
    pose = Pose(start[0], start[1], 0.0)
    assert astar_path(grid, start, target) == [target]  # straight north when the map is empty

    replan = astar_replan(grid, pose, target, obstacle_distance_cm=20.0, radius_cm=8.0)
    # disc centre 28 cm north of (1, 0)'s centre: y = 43.24, inside row 1, 8 cm either side
    assert replan.grid.blocked == {(1, 1)}
    assert grid.blocked == frozenset()
    path = replan.path
    assert path[-1] == target
    # up 4 tiles plus the 2 sideways steps round the blocked cell
    length = sum(math.dist(a, b) for a, b in zip([start] + path, path))
    assert length == pytest.approx(6 * T)
    for a, b in zip([start] + path, path):
        for k in range(101):
            x, y = a[0] + (b[0] - a[0]) * k / 100, a[1] + (b[1] - a[1]) * k / 100
            assert replan.grid.cell_of(x, y) != (1, 1)


def test_astar_replan_remembers_obstacles_across_calls():
    grid = TileGrid(3, 4)
    target = grid.center(1, 3)
    first = astar_replan(grid, Pose(*grid.center(1, 0), 0.0), target, 20.0, radius_cm=8.0)
    assert first.grid.blocked == {(1, 1)}
    # the robot side-stepped to (0, 1) and now sees a second obstacle ahead in (0, 2)
    second = astar_replan(first.grid, Pose(*grid.center(0, 1), 0.0), target, 20.0, radius_cm=8.0)
    assert second.grid.blocked == {(1, 1), (0, 2)}
    # the only way left: back down to row 0, east to column 2, up, and west to the target
    assert second.path == [grid.center(0, 0), grid.center(2, 0), grid.center(2, 3), target]


def test_astar_replan_unreachable_gives_none_with_the_map():
    grid = TileGrid(3, 3)
    for c in [(0, 1), (2, 1)]:
        grid.block_cell(*c)
    replan = astar_replan(grid, Pose(*grid.center(1, 0), 0.0), grid.center(1, 2), 20.0, radius_cm=8.0)
    assert replan.path is None
    assert (1, 1) in replan.grid.blocked


# --- WallFollow: single steps ----------------------------------------------------

PARAMS = WallFollowParams()


@pytest.mark.parametrize("side, clockwise", [("right", False), ("left", True)])
def test_close_obstacle_ahead_turns_away_on_the_spot(side, clockwise):
    wf = WallFollow((0.0, 200.0), side)
    left, right, done = wf.step(Pose(0.0, 0.0, 0.0), 15.0)
    assert not done and wf.state == TURN_AWAY
    assert left == pytest.approx(-right) and abs(left) == pytest.approx(PARAMS.turn_dps)
    assert (left > 0.0) is clockwise


def test_turning_away_stops_once_the_corridor_is_free_then_arcs_back():
    wf = WallFollow((0.0, 200.0), "right")
    # echo 15 cm from the sensor (5 cm ahead): remembered at (-3.88, 19.49), (0, 20), (3.88, 19.49)
    wf.step(Pose(0.0, 0.0, 0.0), 15.0)
    # 30° left: those lie 6.4, 10 and 13.1 cm right of the heading line, inside
    # clearance + hysteresis = 16 cm: keep turning counter-clockwise
    left, right, _ = wf.step(Pose(0.0, 0.0, 330.0), 255.0)
    assert wf.state == TURN_AWAY and (left, right) == (-PARAMS.turn_dps, PARAMS.turn_dps)
    # 70° left: now 17.0, 18.8 and 19.6 cm off the line: free
    left, right, done = wf.step(Pose(0.0, 0.0, 290.0), 255.0)
    assert wf.state == STEER and not done
    # target is clockwise of the heading: arc clockwise of radius arc_radius_cm
    assert left > right > 0.0
    radius = (left + right) / (left - right) * PARAMS.wheelbase_cm / 2.0
    assert radius == pytest.approx(PARAMS.arc_radius_cm)
    assert (left + right) / 2.0 == pytest.approx(PARAMS.cruise_dps)


def test_lets_go_only_after_enough_clear_readings_and_a_free_corridor():
    wf = WallFollow((0.0, 200.0), "right")
    pose = Pose(30.0, 0.0, 352.0)  # bearing to the target 351.5°: within tolerance
    for _ in range(PARAMS.clear_count - 1):
        left, right, done = wf.step(pose, 255.0)
        assert not done and left == right == PARAMS.cruise_dps  # straight, waiting for clear
    assert wf.step(pose, 255.0) == (0.0, 0.0, True)
    assert wf.state == DONE and not wf.gave_up
    assert wf.step(pose, 10.0) == (0.0, 0.0, True)  # stays done


def test_a_reading_in_between_resets_the_clear_run():
    wf = WallFollow((0.0, 200.0), "right")
    north, east = Pose(0.0, 0.0, 0.0), Pose(0.0, 0.0, 90.0)
    wf.step(north, 255.0)
    wf.step(north, 255.0)
    # facing east, something 50 cm away: not clear; remembered far off the way north
    wf.step(east, 45.0)
    assert wf.state == STEER
    for _ in range(PARAMS.clear_count - 1):
        assert not wf.step(north, 255.0)[2]
    assert wf.step(north, 255.0)[2]  # a full run of clear readings after the reset


def test_does_not_let_go_towards_a_remembered_obstacle():
    wf = WallFollow((0.0, 200.0), "right")
    wf.step(Pose(0.0, 0.0, 0.0), 50.0)  # an obstacle 55 cm ahead, remembered
    for _ in range(10):
        left, right, done = wf.step(Pose(0.0, 0.0, 0.0), 255.0)  # spurious far readings
        assert not done


def test_clear_threshold_shrinks_to_the_target_distance():
    # the target is 30 cm away: a reading of 40 cm means the way to it is clear
    wf = WallFollow((0.0, 30.0), "right")
    done = [wf.step(Pose(0.0, 0.0, 0.0), 40.0)[2] for _ in range(PARAMS.clear_count)]
    assert done == [False] * (PARAMS.clear_count - 1) + [True]


def test_gives_up_after_circling():
    wf = WallFollow((0.0, 200.0), "left")
    heading, done = 0.0, False
    for _ in range(100):
        _, _, done = wf.step(Pose(0.0, 0.0, heading), 15.0)
        if done:
            break
        heading = (heading + 20.0) % 360.0
    assert done and wf.gave_up
    # net turn 460° > 450° after 23 steps of 20°
    assert heading == pytest.approx((23 * 20.0) % 360.0)


def test_memory_is_bounded():
    wf = WallFollow((0.0, 200.0), "right", WallFollowParams(memory_points=10))
    for k in range(20):
        wf.step(Pose(float(k), 0.0, 0.0), 40.0)
    assert len(wf.points) == 10
    # the newest kept: the last reading's points at -15°, 0°, +15° around x = 19
    assert [q[0] for q in wf.points[-3:]] == pytest.approx(
        [19.0 - 40.0 * math.sin(math.radians(15.0)), 19.0, 19.0 + 40.0 * math.sin(math.radians(15.0))])


def test_side_must_be_left_or_right():
    with pytest.raises(ValueError):
        WallFollow((0.0, 0.0), "up")


# --- WallFollow: closed loop on a kinematic model with a ray-cast sensor ------------

ROBOT_HALF_WIDTH_CM = 9.0


def follow(side, pose, target, discs=(), segments=(), dt=0.05, dropout_seed=None, max_steps=4000):
    """Run the follower; returns (final pose, follower, closest approach to any obstacle)."""
    wf = WallFollow(target, side)
    rng = random.Random(dropout_seed) if dropout_seed is not None else None
    closest = math.inf
    for _ in range(max_steps):
        r = reading(pose, discs, segments)
        if rng is not None and rng.random() < 1.0 / 3.0:
            r = 255.0  # the real sensor's spurious far reading
        left, right, done = wf.step(pose, r)
        for cx, cy, rad in discs:
            closest = min(closest, math.hypot(pose.x_cm - cx, pose.y_cm - cy) - rad)
        for s in segments:
            closest = min(closest, distance_to_segment(pose.x_cm, pose.y_cm, s))
        if done:
            return pose, wf, closest
        pose = step(pose, left, right, dt)
    raise AssertionError("wall follow never finished")


def line_clearance(pose, target, discs=(), segments=()):
    """Closest approach of the straight run from the pose to the target to any obstacle."""
    run = ((pose.x_cm, pose.y_cm), target)
    out = math.inf
    for cx, cy, r in discs:
        out = min(out, distance_to_segment(cx, cy, run) - r)
    for (a, b) in segments:
        for k in range(101):  # sample the obstacle segment
            p = (a[0] + (b[0] - a[0]) * k / 100, a[1] + (b[1] - a[1]) * k / 100)
            out = min(out, distance_to_segment(p[0], p[1], run))
    return out


def assert_let_go_well(final, wf, closest, target, discs=(), segments=()):
    assert not wf.gave_up
    bearing = math.degrees(math.atan2(target[0] - final.x_cm, target[1] - final.y_cm))
    assert abs((final.theta_deg - bearing + 180.0) % 360.0 - 180.0) <= PARAMS.exit_tolerance_deg
    assert closest > ROBOT_HALF_WIDTH_CM
    assert line_clearance(final, target, discs, segments) > ROBOT_HALF_WIDTH_CM


@pytest.mark.parametrize("side", ["right", "left"])
@pytest.mark.parametrize("dropout_seed", [None, 1, 2, 3])
def test_round_a_disc_in_the_way(side, dropout_seed):
    discs = [(0.0, 60.0, 15.0)]
    target = (0.0, 150.0)
    final, wf, closest = follow(side, Pose(0.0, 30.0, 0.0), target, discs=discs,
                                dropout_seed=dropout_seed)
    assert_let_go_well(final, wf, closest, target, discs=discs)
    # it went round on the chosen side
    assert (final.x_cm < 0.0) is (side == "right")


@pytest.mark.parametrize("side", ["right", "left"])
def test_along_a_wall_across_the_way(side):
    wall = [((-60.0, 60.0), (60.0, 60.0))]
    target = (0.0, 150.0)
    final, wf, closest = follow(side, Pose(0.0, 35.0, 0.0), target, segments=wall, dropout_seed=7)
    assert_let_go_well(final, wf, closest, target, segments=wall)
    assert abs(final.x_cm) > 60.0  # beyond the wall's end


def test_off_axis_approach_to_a_large_disc():
    discs = [(5.0, 60.0, 20.0)]
    target = (40.0, 150.0)
    final, wf, closest = follow("right", Pose(0.0, 25.0, 10.0), target, discs=discs)
    assert_let_go_well(final, wf, closest, target, discs=discs)


def test_a_trap_gives_up():
    u_shape = [((-30.0, 90.0), (30.0, 90.0)), ((-30.0, 90.0), (-30.0, 20.0)),
               ((30.0, 90.0), (30.0, 20.0))]
    _, wf, closest = follow("right", Pose(0.0, 40.0, 0.0), (0.0, 200.0), segments=u_shape)
    assert wf.gave_up
    assert closest > ROBOT_HALF_WIDTH_CM


@pytest.mark.parametrize("side, disc_x", [("right", 0.0), ("right", 5.0), ("right", 12.0),
                                          ("right", 20.0), ("left", -12.0), ("left", 3.0)])
def test_small_disc_off_the_line_is_not_clipped(side, disc_x):
    # the sensor's cone is narrower than the robot: a disc partly off the line must
    # still be passed with the robot's side clear of it
    discs = [(disc_x, 50.0, 10.0)]
    target = (0.0, 200.0)
    final, wf, closest = follow(side, Pose(0.0, 0.0, 0.0), target, discs=discs, dropout_seed=11)
    assert_let_go_well(final, wf, closest, target, discs=discs)
