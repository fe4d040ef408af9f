from types import SimpleNamespace

import pytest

from executive import Geometry, Odometer, Pose, Registry, SensorFrame
from plugins.odometry import register
from plugins.odometry.odometer import MidpointOdometer


def test_the_odometers_register_under_their_role():
    registry = Registry()
    register(registry)   # the registry refuses a module that breaks its role's contract
    for name in ("midpoint", "end_of_step"):
        assert issubclass(registry.module_class("odometer", name), Odometer)


def test_pose_and_travel_follow_the_wheels_and_set_pose():
    odo = MidpointOdometer(start_pose=[10.0, 20.0, 0.0])
    odo.bind(SimpleNamespace(geometry=Geometry()))
    assert odo.pose == Pose(10.0, 20.0, 0.0) and odo.travel_cm == 0.0
    one_turn_cm = 5.6 * 3.141592653589793
    for deg in (0.0, 360.0):   # the first frame only sets the reference
        odo.update(SensorFrame(tacho_deg={"left": deg, "right": deg}), 0.0)
    assert odo.pose.y_cm == pytest.approx(20.0 + one_turn_cm) and odo.travel_cm == pytest.approx(one_turn_cm)
    odo.set_pose(Pose(1.0, 2.0, 90.0))
    assert odo.pose == Pose(1.0, 2.0, 90.0)
    assert odo.travel_cm == pytest.approx(one_turn_cm)   # travel is not a pose: set_pose keeps it


@pytest.mark.parametrize("pose", ["[1, 2]", "[1, 2, 3, 4]", "[1, 2, x]", "[.nan, 1, 2]", "[]", "[true, 1, 2]"])
def test_a_start_pose_that_is_not_three_numbers_is_refused_with_the_config(tmp_path, capsys, pose):
    from executive.cli import main

    robot = tmp_path / "robot.yaml"
    robot.write_text(f"robot: t\ninclude: sim.yaml\nmodules:\n  odometer: {{use: midpoint, start_pose: {pose}}}\n")
    mission = tmp_path / "m.yaml"
    mission.write_text("root: {drive: {distance_cm: 5}}\n")
    for argv in (["validate", str(robot)], ["sim", str(mission), "--robot", str(robot), "--out", str(tmp_path / "o")]):
        assert main(argv) == 2
        err = capsys.readouterr().err
        assert err.startswith(f"{robot}:4:41: odometer 'midpoint': 'start_pose' must be [x_cm, y_cm, theta_deg]"), err
        assert "internal error" not in err and err.count("\n") == 1
    assert main(["validate", str(mission), "--robot", str(robot)]) == 2
