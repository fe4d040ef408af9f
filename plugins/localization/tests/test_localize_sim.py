"""Localization behaviours against the simulator (robot: missions/robots/sim.yaml)."""
import os

import pytest

from executive import TILE_CM, Pose

FIELDS = ["missions/fields/default.yaml", "missions/fields/corner1.yaml",
          "missions/fields/corner2.yaml", "missions/fields/corner3.yaml"]


def field_file(tmp_path, name, size, pose):
    path = os.path.join(str(tmp_path), name)
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(f"field:\n  size_tiles: [{size}, {size}]\n  start_corner: 0\n"
                 f"  start: {{pose: [{pose[0]}, {pose[1]}, {pose[2]}], error_cm: 0}}\n"
                 f"  obstacles: []\n  targets: []\n")
    return path


def localization_error(result):
    loc = result.robot.localization
    assert loc is not None, "no localization was recorded"
    est, true = Pose(**loc["pose_est"]), Pose(**loc["pose_true"])
    return est.distance_to(true), abs(est.heading_error_to(true))


def still_after(result, t0):
    """The true pose did not change from t0 on (the wheels had stopped)."""
    samples = [s for s in result.run.history["true"] if s[0] >= t0]
    assert len(samples) > 10
    first = samples[0]
    return all(abs(s[1] - first[1]) < 0.05 and abs(s[2] - first[2]) < 0.05 and abs(s[3] - first[3]) < 0.05
               for s in samples)


def failure_event(result):
    failed = [e for e in result.events if e.get("kind") == "localization_failed"]
    assert failed, "no localization_failed event"
    return failed[-1]


@pytest.mark.parametrize("corner", [0, 1, 2, 3])
def test_localize_in_every_corner(run_behaviour, corner):
    result = run_behaviour(f"localize: {{corner: {corner}}}", field=FIELDS[corner], seed=11 + corner,
                           max_ticks=2500)
    assert result.status == "SUCCESS", result.reason
    pos, head = localization_error(result)
    assert pos < 0.5 and head < 1.0
    assert result.robot.localization["corner"] == corner
    # the estimate is in the field frame, in the corner's first-crossing tile
    est = result.pose_est
    cx = TILE_CM if corner in (0, 3) else 11 * TILE_CM
    cy = TILE_CM if corner in (0, 1) else 11 * TILE_CM
    assert abs(est.x_cm - cx) < 3.0 and abs(est.y_cm - cy) < 3.0


def test_ultrasonic_rising_edge_gives_a_rough_pose(run_behaviour):
    result = run_behaviour("localize_ultrasonic: {edge: rising}", field=FIELDS[0], seed=5, max_ticks=1500)
    assert result.status == "SUCCESS", result.reason
    pos, head = localization_error(result)
    assert pos < 3.0 and head < 6.0


def test_a_robot_that_never_sees_a_wall_fails_clearly_and_stops(run_behaviour, tmp_path):
    # the middle of a 20 x 20 tile field: every wall is beyond the sensor's 255 cm
    field = field_file(tmp_path, "open.yaml", 20, (10.5, 10.5, 30))
    result = run_behaviour("selector: {children: [localize_ultrasonic: {edge: falling}, wait: {seconds: 1}]}",
                           field=field, max_ticks=1500)
    event = failure_event(result)
    assert "no wall nearer than 45 cm" in event["reason"]
    assert still_after(result, event["t"] + 0.1)


def test_fewer_than_four_lines_fails_clearly_and_stops(run_behaviour, tmp_path):
    # a tile centre: the colour sensors (7.8 cm from the centre) never reach a line
    field = field_file(tmp_path, "centre.yaml", 12, (1.5, 1.5, 30))
    result = run_behaviour("selector: {children: [localize_light: {move: false}, wait: {seconds: 1}]}",
                           field=field, max_ticks=1500)
    event = failure_event(result)
    assert "four gridline crossings" in event["reason"] and "saw 0 line crossings" in event["reason"]
    assert still_after(result, event["t"] + 0.1)


def test_localize_light_fixes_a_rough_estimate(run_behaviour, tmp_path):
    field = field_file(tmp_path, "near.yaml", 12, (1.1, 0.95, 20))
    result = run_behaviour("sequence: {children: [set_pose: {x: 1.05, y: 1.0, theta: 26}, localize_light]}",
                           field=field, max_ticks=1500)
    assert result.status == "SUCCESS", result.reason
    pos, head = localization_error(result)
    assert pos < 0.3 and head < 1.0


def test_preempted_localization_stops_the_wheels(run_behaviour):
    result = run_behaviour("selector: {children: [timeout: {seconds: 3, child: localize}, wait: {seconds: 1}]}",
                           field=FIELDS[0], max_ticks=1500)
    assert result.status == "SUCCESS"
    assert still_after(result, 3.1)
    assert result.robot.module("odometry_corrector").active   # the localization resumed it


def test_set_pose_in_tiles_and_degrees(run_behaviour):
    result = run_behaviour("set_pose: {x: 2, y: 3.5, theta: 370}")
    assert result.status == "SUCCESS"
    assert result.pose_est.x_cm == pytest.approx(2 * TILE_CM)
    assert result.pose_est.y_cm == pytest.approx(3.5 * TILE_CM)
    assert result.pose_est.theta_deg == pytest.approx(10.0)


def test_a_single_wall_is_not_taken_for_a_corner(run_behaviour, tmp_path):
    # beside the middle of the south wall: one wall, so the open arc is far wider than a corner's
    field = field_file(tmp_path, "wall.yaml", 12, (6.0, 0.6, 90))
    result = run_behaviour("localize_ultrasonic: {retries: 0}", field=field, max_ticks=3000)
    assert result.status == "FAILURE"
    event = failure_event(result)
    assert "open arc between the walls measured" in event["reason"] and "3 tries" in event["reason"]
    assert len([e for e in result.events if e.get("step") == "retry"]) == 3
