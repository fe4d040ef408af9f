"""go_to / follow_path / face / return_to_start against the simulator."""
import json
import math
import statistics

import pytest

from executive import SourceErrors, wrap180
from plugins.navigation.tests.conftest import CLEAN, FIELDS, events, tiles

BOX_ON_ROW = {"box": {"center": [5.5, 2.5], "size_cm": [20, 20]}}


def miss_cm(pose, point_tiles) -> float:
    x, y = tiles(point_tiles)
    return math.hypot(pose.x_cm - x, pose.y_cm - y)


@pytest.mark.parametrize("start, target", [
    ((1.0, 1.0, 0.0), (4.0, 6.0)),      # two axis legs, the first a turn of 90°
    ((1.5, 10.5, 135.0), (8.25, 3.5)),  # a half-turn first, non-integer target
])
def test_go_to_on_a_clean_floor_stops_within_1_cm(scene, start, target):
    r = scene(f"go_to: {{target: [{target[0]}, {target[1]}]}}", start=start, **CLEAN)
    assert r.status == "SUCCESS", r.reason
    assert miss_cm(r.pose_true, target) < 1.0
    assert miss_cm(r.pose_est, target) < 0.5
    assert r.stats["collisions"] == 0


def straight_leg_heading_errors(result, start, target):
    """True heading minus the leg's heading, on the leg's middle (30 cm in, 20 cm before the end)."""
    sx, sy = tiles(start)
    tx, ty = tiles(target)
    length = math.hypot(tx - sx, ty - sy)
    ux, uy = (tx - sx) / length, (ty - sy) / length
    leg_heading = math.degrees(math.atan2(ux, uy))
    errors, cross = [], []
    for e in result.run.history["true"]:
        _, x, y, theta = e
        along = (x - sx) * ux + (y - sy) * uy
        if 30.0 < along < length - 20.0:
            errors.append(wrap180(theta - leg_heading))
            cross.append((x - sx) * uy - (y - sy) * ux)
    return errors, cross


@pytest.mark.parametrize("corrector, p2p_deg, std_deg", [
    (False, 0.75, 0.15),   # the navigator alone, on the odometer's estimate
    (True, 2.0, 0.5),      # the default robot: the gridline corrector nudges the estimate (±0.6°)
])
def test_heading_hold_does_not_oscillate_on_a_straight_leg(scene, corrector, p2p_deg, std_deg):
    # default floor (random wheel slip 0.5 %), a start heading 3° off the leg: no turn on
    # the spot, heading hold takes the error out and keeps it out
    start, target = (1.0, 1.0, 3.0), (1.0, 10.0)
    r = scene("go_to: {target: [1, 10], path: direct}", start=start,
              modules={"odometry_corrector": {"use": "two_sensor", "enabled": corrector}})
    assert r.status == "SUCCESS", r.reason
    errors, cross = straight_leg_heading_errors(r, start, target)
    assert len(errors) > 300   # 15 s of the leg at the tick rate
    assert max(errors) - min(errors) < p2p_deg      # true heading, peak to peak
    assert statistics.pstdev(errors) < std_deg
    assert max(cross) - min(cross) < 3.0            # cm off the line
    if not corrector:
        # the seed design's "bouncing" would keep flipping the sign of the heading error
        signs = [e > 0 for e in errors if abs(e) > 0.1]
        assert sum(a != b for a, b in zip(signs, signs[1:])) <= 2


@pytest.mark.parametrize("avoider, pathfinder", [
    ("swap_axes", "segmented"), ("astar", "segmented"), ("astar", "astar"), ("wall_follow", "axis"),
])
def test_go_to_round_an_obstacle_with_each_avoider(scene, avoider, pathfinder):
    # the x leg along row 2.5 runs into the box; every avoider finds a way round it
    r = scene("go_to: {target: [10, 4.5]}", start=(1.0, 2.5, 90.0), obstacles=[BOX_ON_ROW],
              modules={"obstacle_avoider": {"use": avoider}, "pathfinder": {"use": pathfinder}})
    assert r.status == "SUCCESS", r.reason
    assert r.stats["collisions"] == 0
    assert len(events(r, "obstacle")) >= 1 and len(events(r, "detour")) >= 1
    assert miss_cm(r.pose_est, (10, 4.5)) < 0.5
    assert miss_cm(r.pose_true, (10, 4.5)) < 5.0


def test_an_obstacle_beside_a_segmented_path_is_seen_on_the_legs_before_it(scene):
    # a cylinder whose edge is 6.8 cm from the path (the body is 16 cm wide): the cone's edge sees
    # it about 30 cm ahead, a tile before the leg it stands on; it is in the way all the same
    beside = {"cylinder": {"center": [5.5, 2.5 + 14.8 / 30.48], "radius_cm": 8}}
    r = scene("go_to: {target: [10, 4.5]}", start=(1.0, 2.5, 90.0), obstacles=[beside])
    assert r.status == "SUCCESS", r.reason
    assert r.stats["collisions"] == 0
    assert len(events(r, "obstacle")) >= 1 and len(events(r, "detour")) >= 1
    assert miss_cm(r.pose_true, (10, 4.5)) < 5.0


def true_path(tmp_path):
    """The true poses [x, y, θ] of a scene's runs, from their traces."""
    return [t["true"] for f in sorted(tmp_path.glob("run_*/*.trace.jsonl"))
            for t in map(json.loads, f.read_text().splitlines()) if t.get("type") == "tick" and "true" in t]


NO_GO_ON_ROW = {"circle": {"center": [5.5 * 30.48, 2.5 * 30.48], "radius_cm": 10}}


@pytest.mark.parametrize("node", ["go_to: {target: [10, 2.5]}", "follow_path: {points: [[10, 2.5]]}",
                                  "go_to: {target: [10, 2.5], path: astar}"])
def test_travel_keeps_clear_of_the_no_go_zones_on_the_blackboard(scene, tmp_path, node):
    # nothing on the floor: the zone is what a fence upload or the mission forbids
    r = scene(node, start=(1.0, 2.5, 90.0), blackboard={"no_go": [NO_GO_ON_ROW]})
    assert r.status == "SUCCESS", r.reason
    assert miss_cm(r.pose_true, (10, 2.5)) < 3.0
    (cx, cy), radius = NO_GO_ON_ROW["circle"]["center"], NO_GO_ON_ROW["circle"]["radius_cm"]
    closest = min(math.hypot(x - cx, y - cy) - radius for x, y, _ in true_path(tmp_path))
    assert closest > 8.0           # the body (16 cm wide) never enters the zone


@pytest.mark.parametrize("node, bb, needle", [
    ("go_to: {target: [5.5, 2.5]}", {"no_go": [NO_GO_ON_ROW]},
     "no path to [5.50, 2.50] tiles (167.6, 76.2 cm): the target [5.50, 2.50] tiles (167.6, 76.2 cm) is inside "
     "no-go zone 0 (circle at (167.6, 76.2) cm, radius 10 cm)"),
    ("go_to: {target: [5.5, 2.5], path: direct}", {"no_go": [NO_GO_ON_ROW]}, "is inside no-go zone 0"),
    ("go_to: {target: [10, 2.5], path: direct}", {"no_go": [NO_GO_ON_ROW]},
     "the straight line to [10.00, 2.50] tiles (304.8, 76.2 cm) runs within 8 cm of no-go zone 0"),
    ("follow_path: {points: [[3, 3], [5.5, 2.5]]}", {"no_go": [NO_GO_ON_ROW]}, "points[1] [5.50, 2.50] tiles"),
    # zones written while the mission runs (a file's are refused at load: below)
    ("sequence: {children: [{set: {key: no_go, value: [{circle: {center: [1, 2]}}]}}, "
     "{go_to: {target: [10, 2.5]}}]}", {"no_go": []},
     "blackboard 'no_go'[0].circle needs exactly 'center' and 'radius_cm'"),
    ("sequence: {children: [{set: {key: no_go, value: here}}, {return_to_start: {corner: 0}}]}", {"no_go": []},
     "blackboard 'no_go' must be a list of zones"),
])
def test_a_target_in_a_no_go_zone_or_a_bad_zone_is_refused_at_once(scene, node, bb, needle):
    r = scene(node, start=(1.0, 2.5, 90.0), blackboard=bb)
    assert r.status == "FAILURE" and needle in r.reason, r.reason
    assert r.sim_time_s < 0.5 and r.travel_cm() < 0.5


def test_a_bad_zone_in_the_mission_file_is_refused_at_load(scene):
    with pytest.raises(SourceErrors, match=r"no_go\[0\]\.circle needs exactly 'center' and 'radius_cm'"):
        scene("go_to: {target: [10, 2.5]}", start=(1.0, 2.5, 90.0), blackboard={"no_go": [{"circle": {"center": [1, 2]}}]})


def test_swap_axes_on_the_last_axis_fails_with_the_reason(scene):
    r = scene("go_to: {target: [10, 2.5]}", start=(1.0, 2.5, 90.0), obstacles=[BOX_ON_ROW],
              modules={"obstacle_avoider": {"use": "swap_axes"}})
    assert r.status == "FAILURE"
    assert "no way round the obstacle" in r.reason and "other axis order" in r.reason
    assert r.stats["collisions"] == 0


@pytest.mark.parametrize("avoider, pathfinder, needle", [
    ("astar", "astar", "the target's tile [8, 8] is blocked"),
    ("astar", "segmented", "the target's tile [8, 8] is blocked"),
    ("swap_axes", "segmented", "no way round the obstacle"),
    ("wall_follow", "axis", "clear way to [8.50, 8.50]"),
])
def test_walled_in_target_fails_with_a_clear_reason_in_bounded_time(scene, avoider, pathfinder, needle):
    r = scene("go_to: {target: [8.5, 8.5]}", start=(1.0, 1.0, 0.0),
              field_yaml=(FIELDS / "walled_target.yaml").read_text(),
              modules={"obstacle_avoider": {"use": avoider}, "pathfinder": {"use": pathfinder}}, max_s=200.0)
    assert r.status == "FAILURE"
    assert "'go_to' failed" in r.reason and needle in r.reason, r.reason
    assert r.sim_time_s < 150.0
    assert r.stats["collisions"] == 0
    assert all(v == 0.0 for v in r.robot.commands.values())


def test_target_off_every_field_is_rejected_at_load(run_behaviour):
    for bad in ("[-1, 3]", "[3, 70]"):
        with pytest.raises(SourceErrors) as err:
            run_behaviour(f"go_to: {{target: {bad}}}")
        assert "is off the field" in str(err.value)
    with pytest.raises(SourceErrors) as err:
        run_behaviour("follow_path: {points: [[1, 1], [2, -0.5]]}")
    assert "'points[1]' y = -0.5 tiles is off the field" in str(err.value)


def test_target_off_this_field_fails_at_once(scene):
    r = scene("go_to: {target: [13, 5]}")
    assert r.status == "FAILURE"
    assert "target [13, 5] tiles is outside the 12 x 12 tile field" in r.reason
    assert r.sim_time_s < 0.5
    # the field size can come from the mission (map information)
    r = scene('go_to: {target: [9, 5], field_tiles: "${map_size}"}', blackboard={"map_size": [8, 8]})
    assert r.status == "FAILURE" and "outside the 8 x 8 tile field" in r.reason
    # one bound for every field size (executive.MAX_FIELD_TILES)
    r = scene('go_to: {target: [9, 5], field_tiles: "${map_size}"}', blackboard={"map_size": [65, 8]})
    assert r.status == "FAILURE" and "field_tiles[0] must be within 1..64 tiles, got 65" in r.reason, r.reason


def test_jammed_robot_stops_and_fails_cleanly(scene):
    # a sensor that does not see the box (obstacle detection off): the robot drives into it,
    # the wheels turn and the estimate advances, the ultrasonic stays at its minimum
    r = scene("go_to: {target: [10, 2.5]}", start=(1.0, 2.5, 90.0), obstacles=[BOX_ON_ROW],
              modules={"pilot": {"use": "watchful", "obstacle_cm": 0}})
    assert r.status == "FAILURE"
    assert "jammed" in r.reason and "ultrasonic stayed at 3 cm" in r.reason
    assert r.stats["collisions"] >= 1
    jam = events(r, "jammed")
    collision = events(r, "collision")
    assert len(jam) == 1 and jam[0]["t"] - collision[0]["t"] < 2.0
    assert all(v == 0.0 for v in r.robot.commands.values())
    # the true robot is stopped at the box, not where the estimate believes
    assert r.pose_true.x_cm < tiles((5.5, 0))[0] - 10.0 - 8.0


def test_avoid_off_stops_in_front_of_the_obstacle(scene):
    r = scene("go_to: {target: [10, 4.5], avoid: false}", start=(1.0, 2.5, 90.0), obstacles=[BOX_ON_ROW])
    assert r.status == "FAILURE" and "(avoid is off)" in r.reason
    assert r.stats["collisions"] == 0


def test_face_turns_to_the_target(scene):
    # from (2, 2) facing north, [5, 5] is at 45°; [1, 3] is at 315° (the short way: counter-clockwise)
    for target, heading in (((5, 5), 45.0), ((1, 3), 315.0), ((2, 0.5), 180.0)):
        r = scene(f"face: {{target: [{target[0]}, {target[1]}]}}", start=(2.0, 2.0, 0.0), **CLEAN)
        assert r.status == "SUCCESS", r.reason
        assert abs(wrap180(r.pose_true.theta_deg - heading)) < 1.0
        assert r.travel_cm() < 0.5
    r = scene("face: {target: [2, 2]}", start=(2.0, 2.0, 0.0))
    assert r.status == "FAILURE" and "no direction to face" in r.reason


def test_follow_path_visits_every_point(scene):
    r = scene("follow_path: {points: [[3, 1], [3, 3], [1.5, 2]]}", start=(1.0, 1.0, 0.0), **CLEAN)
    assert r.status == "SUCCESS", r.reason
    reached = events(r, "goal_reached")
    assert [e["point"] for e in reached] == [[round(x, 2), round(y, 2)] for x, y in
                                             (tiles((3, 1)), tiles((3, 3)), tiles((1.5, 2)))]
    assert miss_cm(r.pose_true, (1.5, 2)) < 1.0


def test_return_to_start_goes_to_the_corner_crossing(scene):
    # corner 2 (upper right) of a 12 x 12 field: its crossing is (11, 11)
    r = scene("return_to_start: {corner: 2}", start=(8.0, 9.0, 0.0), **CLEAN)
    assert r.status == "SUCCESS", r.reason
    assert miss_cm(r.pose_true, (11, 11)) < 1.0
    r = scene("return_to_start: {}", start=(8.0, 9.0, 0.0))
    assert r.status == "FAILURE" and "has not localized" in r.reason
