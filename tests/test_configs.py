"""Robot configs are checked like missions: FILE:LINE:COL, every problem at once."""
import glob
import os

import pytest

from executive.cli import main
from test_validate_bad_files import expectation

BAD = sorted(glob.glob(os.path.join(os.path.dirname(__file__), "bad", "configs", "[0-9]*.yaml")))
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.mark.parametrize("path", BAD, ids=[os.path.basename(p) for p in BAD])
def test_bad_config_reports_place_and_reason(path, capsys):
    file_name, line, col, text = expectation(path)
    assert main(["validate", "-q", path]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert f"{file_name}:{line}:{col}: {text}" in err, err


def test_shipped_files_are_valid(capsys):
    files = sorted(glob.glob(os.path.join(ROOT, "missions", "**", "*.yaml"), recursive=True))
    assert files
    assert main(["validate", "-q", *files]) == 0, capsys.readouterr().err


def test_switching_an_implementation_is_one_line(tmp_path, istallion_registry):
    from executive.config import load_robot_config

    p = tmp_path / "r.yaml"
    p.write_text("modules:\n  driver: {use: sim}\n  odometer: {use: midpoint}\n")
    a = load_robot_config(str(p), istallion_registry)
    p.write_text("modules:\n  driver: {use: sim}\n  odometer: {use: end_of_step}\n")
    b = load_robot_config(str(p), istallion_registry)
    assert a.modules["odometer"].cls.NAME == "midpoint" and b.modules["odometer"].cls.NAME == "end_of_step"


def test_include_replaces_role_by_role_and_key_by_key(tmp_path, istallion_registry):
    from executive.config import load_robot_config

    (tmp_path / "base.yaml").write_text("robot: base\ngeometry: {wheelbase_cm: 16.0}\n"
                                        "modules:\n  driver: {use: sim}\n  odometer: {use: midpoint}\n")
    (tmp_path / "variant.yaml").write_text("include: base.yaml\ngeometry: {wheel_diameter_cm: 5.5}\n"
                                           "modules:\n  odometer: {use: end_of_step}\n")
    v = load_robot_config(str(tmp_path / "variant.yaml"), istallion_registry)
    assert v.name == "base" and v.modules["odometer"].use == "end_of_step" and v.modules["driver"].use == "sim"
    assert v.geometry.wheelbase_cm == 16.0 and v.geometry.wheel_diameter_cm == 5.5
    (tmp_path / "drop.yaml").write_text("include: base.yaml\nmodules:\n  odometer: null\n")
    assert "odometer" not in load_robot_config(str(tmp_path / "drop.yaml"), istallion_registry).modules


def test_include_errors(tmp_path, capsys):
    (tmp_path / "a.yaml").write_text("include: b.yaml\nrobot: a\n")
    (tmp_path / "b.yaml").write_text("include: a.yaml\nrobot: b\n")
    (tmp_path / "c.yaml").write_text("include: nope.yaml\nrobot: c\n")
    (tmp_path / "d.yaml").write_text("include: e.yaml\n")
    (tmp_path / "e.yaml").write_text("modules:\n  driver: {use: sim}\n  odometr: {use: midpoint}\n")
    assert main(["validate", "-q", str(tmp_path / "a.yaml"), str(tmp_path / "c.yaml"), str(tmp_path / "d.yaml")]) == 2
    err = capsys.readouterr().err
    assert "b.yaml:1:10: include cycle: a.yaml → b.yaml → a.yaml" in err
    assert "c.yaml:1:10: included robot config 'nope.yaml' does not exist" in err
    assert "e.yaml:3:3: unknown role 'odometr'" in err   # a problem in the included file, at its place


def test_include_outside_the_repository_finds_the_shipped_configs(tmp_path, monkeypatch, capsys,
                                                                  istallion_registry):
    from executive.config import load_robot_config

    monkeypatch.chdir(tmp_path)
    (tmp_path / "myrobot.yaml").write_text("robot: mine\ninclude: sim.yaml\nmodules:\n  pathfinder: {use: astar}\n")
    mine = load_robot_config(str(tmp_path / "myrobot.yaml"), istallion_registry)
    assert mine.name == "mine" and mine.modules["pathfinder"].use == "astar"
    assert mine.modules["navigator"].use == "heading_hold"  # from missions/robots/sim.yaml
    assert main(["validate", "myrobot.yaml"]) == 0, capsys.readouterr().err
    # a name found neither beside the file nor among the shipped configs says where it looked
    (tmp_path / "other.yaml").write_text("include: sim2.yaml\nmodules:\n  pathfinder: {use: astar}\n")
    assert main(["validate", "-q", "other.yaml"]) == 2
    err = capsys.readouterr().err
    assert "other.yaml:1:10: included robot config 'sim2.yaml' does not exist (looked beside the file and in " \
           f"{os.path.join(ROOT, 'missions', 'robots')})" in err, err


def test_a_file_beside_wins_over_a_shipped_one(tmp_path, istallion_registry):
    from executive.config import load_robot_config

    (tmp_path / "sim.yaml").write_text("robot: local-sim\nmodules:\n  driver: {use: sim}\n")
    (tmp_path / "mine.yaml").write_text("include: sim.yaml\n")
    mine = load_robot_config(str(tmp_path / "mine.yaml"), istallion_registry)
    assert mine.name == "local-sim" and "navigator" not in mine.modules


def test_one_search_path_for_the_shipped_files():
    from executive import cli_files, cli_run, includes

    assert includes.REPO == ROOT and cli_files.REPO is includes.REPO and "REPO" not in vars(cli_run)
    assert includes.shipped("robot config") == (os.path.join(ROOT, "missions", "robots"),)


@pytest.mark.parametrize("control, ok", [
    ("{period_s: 0.02, tick_hz: 25}", True), ("{period_s: 0.02, tick_hz: 10}", True),
    ("{period_s: 0.02, tick_hz: 50}", True), ("{period_s: 0.02, tick_hz: 30}", False),
    ("{period_s: 0.02, tick_hz: 100}", False), ("{period_s: 0.03}", False)])
def test_tick_hz_must_divide_the_control_rate(tmp_path, capsys, control, ok):
    from executive.cli import main

    robot = tmp_path / "robot.yaml"
    robot.write_text(f"robot: t\ninclude: sim.yaml\ncontrol: {control}\n")
    assert main(["validate", str(robot)]) == (0 if ok else 2)
    err = capsys.readouterr().err
    if not ok:
        assert err.startswith(f"{robot}:3:") and "does not divide the control rate" in err and err.count("\n") == 1
