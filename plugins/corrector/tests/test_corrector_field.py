"""The corrector takes the field's size from the mission's field (the blackboard's
field_size, which the simulated field or the instructions fill), not from a setting
of its own: on a 16 x 8 field it corrects on the lines beyond 12 tiles."""
import os

import pytest

from executive import TILE_CM, load_robot_config, wrap180
from executive.cli import main

HERE = os.path.dirname(os.path.abspath(__file__))
WIDE = os.path.join(HERE, "fields", "wide_16x8.yaml")
REPO = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))
# east from x = 11.5 tiles over the lines x = 12 .. 15
EAST = "sequence: {children: [set_pose: {x: 11.5, y: 4.5, theta: 90}, drive: {distance_cm: 120}]}"


def x_lines_corrected(result):
    return sorted({round(e["line_cm"] / TILE_CM) for e in result.events
                   if e.get("kind") == "odometry_correction" and e["axis"] == "x"})


def test_corrections_on_lines_beyond_12_tiles_from_the_missions_field(run_behaviour):
    # the mission says 12 x 12 (as competition.yaml does); the simulated field's 16 x 8 replaces it
    result = run_behaviour(EAST, field=WIDE, blackboard={"field_size": [12, 12]}, max_ticks=1000)
    assert result.status == "SUCCESS", result.reason
    assert result.blackboard["field_size"] == [16, 8]
    assert x_lines_corrected(result) == [12, 13, 14, 15]
    assert abs(wrap180(result.pose_est.theta_deg - result.pose_true.theta_deg)) < 0.7
    assert abs(result.pose_est.x_cm - result.pose_true.x_cm) < 0.5


def test_without_a_field_size_on_the_blackboard_the_simulated_field_gives_it(run_behaviour):
    result = run_behaviour(EAST, field=WIDE, max_ticks=1000)
    assert result.status == "SUCCESS", result.reason
    assert x_lines_corrected(result) == [12, 13, 14, 15]


def test_a_robot_config_that_still_sets_field_size_is_told_where_and_why(tmp_path, capsys, istallion_registry):
    robot = tmp_path / "robot.yaml"
    robot.write_text(f"include: {os.path.join(REPO, 'missions', 'robots', 'sim.yaml')}\nmodules:\n"
                     "  odometry_corrector: {use: two_sensor, field_size: [16, 8]}\n")
    code = main(["validate", str(robot)])
    err = capsys.readouterr().err
    assert code == 2
    assert f"{robot}:3:" in err and "field_size" in err and "mission" in err
    assert "Traceback" not in err
    with pytest.raises(Exception, match="field_size"):
        load_robot_config(str(robot), istallion_registry)


def test_set_field_size_on_the_command_line_is_refused_with_the_reason(tmp_path, capsys):
    code = main(["sim", os.path.join(REPO, "missions", "square.yaml"), "--out", str(tmp_path / "out"),
                 "--set", "odometry_corrector.field_size=[16, 8]"])
    err = capsys.readouterr().err
    assert code == 2 and "field_size" in err and "mission" in err and "Traceback" not in err
