"""The corrector and the UMBmark behaviours against the simulator."""
import os

import pytest

from executive import Pose
from executive import wrap180
from executive.testkit import BehaviourHarness


def field_file(tmp_path, pose):
    path = os.path.join(str(tmp_path), "start.yaml")
    with open(path, "w", encoding="utf-8") as fh:
        fh.write("field:\n  size_tiles: [12, 12]\n  start_corner: 0\n"
                 f"  start: {{pose: [{pose[0]}, {pose[1]}, {pose[2]}], error_cm: 0}}\n"
                 "  obstacles: []\n  targets: []\n")
    return path


# the truth heads 4 deg east of north; the estimate starts at north
STRAIGHT = "sequence: {children: [set_pose: {x: 1.5, y: 0.5, theta: 0}, drive: {distance_cm: 150}]}"


def heading_error(result):
    return abs(wrap180(result.pose_est.theta_deg - result.pose_true.theta_deg))


def test_corrector_removes_a_heading_error_on_a_straight_run(run_behaviour, tmp_path):
    result = run_behaviour(STRAIGHT, field=field_file(tmp_path, (1.5, 0.5, 4.0)), max_ticks=1000)
    assert result.status == "SUCCESS"
    fixes = [e for e in result.events if e.get("kind") == "odometry_correction"]
    assert len(fixes) >= 4      # lines at 1..5 tiles, 150 cm from y = 0.5 T
    assert heading_error(result) < 0.7
    # driving north the lines fix y (along the track); x only drifted before the first line
    assert abs(result.pose_est.y_cm - result.pose_true.y_cm) < 0.5
    assert abs(result.pose_est.x_cm - result.pose_true.x_cm) < 2.0


def test_without_the_corrector_the_error_stays(robot_config, istallion_registry, tmp_path, clean_blackboard):
    config = robot_config.with_settings("odometry_corrector", enabled=False)
    run = BehaviourHarness(tmp_path, config, istallion_registry)
    result = run(STRAIGHT, field=field_file(tmp_path, (1.5, 0.5, 4.0)), max_ticks=1000)
    assert result.status == "SUCCESS"
    assert not [e for e in result.events if e.get("kind") == "odometry_correction"]
    assert heading_error(result) > 3.0
    # 150 cm at 4 deg off: about 10 cm sideways the odometer does not know of
    assert result.pose_est.distance_to(result.pose_true) > 8.0


def test_umbmark_behaviours_record_the_return_error(run_behaviour, tmp_path):
    node = ("sequence: {children: [set_pose: {x: 5.5, y: 3.5, theta: 0}, umbmark_start, "
            "drive: {distance_cm: 30}, umbmark_return: {direction: cw}]}")
    result = run_behaviour(node, field=field_file(tmp_path, (5.5, 3.5, 0.0)), max_ticks=500)
    assert result.status == "SUCCESS"
    ev = [e for e in result.events if e.get("kind") == "umbmark_return"][-1]
    assert ev["direction"] == "cw"
    # the estimate knows the truth's start; the error is the truth minus the estimate
    true_end, est_end = Pose(*ev["true_end"]), Pose(*ev["est_end"])
    assert ev["error_x_cm"] == pytest.approx(true_end.x_cm - est_end.x_cm, abs=1e-3)
    assert ev["error_y_cm"] == pytest.approx(true_end.y_cm - est_end.y_cm, abs=1e-3)
    assert ev["error_cm"] < 1.0


def test_umbmark_return_without_a_start_fails(run_behaviour):
    result = run_behaviour("umbmark_return: {direction: ccw}")
    assert result.status == "FAILURE"
    assert "umbmark_start" in result.reason


def test_umbmark_start_key_can_be_remapped(run_behaviour, tmp_path):
    node = ("sequence: {children: [set_pose: {x: 5.5, y: 3.5, theta: 0}, umbmark_start: {start: run_1}, "
            "drive: {distance_cm: 30}, umbmark_return: {direction: ccw, start: run_1}]}")
    result = run_behaviour(node, field=field_file(tmp_path, (5.5, 3.5, 0.0)), max_ticks=500)
    assert result.status == "SUCCESS", result.reason
    ev = [e for e in result.events if e.get("kind") == "umbmark_return"][-1]
    assert ev["direction"] == "ccw" and ev["error_cm"] < 1.0
