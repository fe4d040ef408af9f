"""missions/competition.yaml end to end in the simulator, as `istallion sim` runs it."""
import json
import math
import subprocess
import sys

import pytest
from py_trees.blackboard import Blackboard

from executive import TILE_CM, load_robot_config
from executive.instructions import load_instructions
from executive.mission import load_mission
from executive.runtime import Runner
from plugins.navigation.tests.conftest import REPO

MISSION = REPO / "missions" / "competition.yaml"
ROBOT = REPO / "missions" / "robots" / "sim.yaml"
INSTRUCTIONS = REPO / "missions" / "instructions" / "default.yaml"


def run(registry, tmp_path, seed=1, instructions=None, field="missions/fields/default.yaml", robot=ROBOT,
        initial=None, **driver):
    mission = load_mission(str(MISSION), registry)
    config = load_robot_config(str(robot), registry)
    if instructions:
        initial = load_instructions(str(instructions)).blackboard(mission)
    Blackboard.clear()
    runner = Runner(mission, config, trace_path=str(tmp_path / "trace.jsonl"), initial=initial, seed=seed,
                    overrides={"driver": {"seed": seed, "field": field, **driver}})
    result = runner.run()
    with open(tmp_path / "trace.jsonl") as fh:
        lines = [json.loads(line) for line in fh]
    return result, [e for e in lines if e.get("type") == "event"]


def test_competition_with_the_default_instructions(istallion_registry, tmp_path):
    result, events = run(istallion_registry, tmp_path, instructions=INSTRUCTIONS)
    assert result.status == "SUCCESS", result.reason
    assert result.stats["shots"] == 3 and result.stats["hits"] == 3   # balls: 3 in the instructions
    assert result.stats["collisions"] == 0
    assert result.localization["corner"] == 0
    # back at the start corner's crossing (1, 1)
    assert abs(result.pose_true["x_cm"] - TILE_CM) < 3.0 and abs(result.pose_true["y_cm"] - TILE_CM) < 3.0
    reached = [e["point"] for e in events if e["kind"] == "goal_reached"]
    assert reached == [[round(9.5 * TILE_CM, 2), round(4.58 * TILE_CM, 2)], [TILE_CM, TILE_CM]]
    assert result.sim_time_s < 300.0


@pytest.mark.parametrize("field, corner", [("missions/fields/corner2.yaml", 2)])
def test_competition_from_another_corner(istallion_registry, tmp_path, field, corner):
    # the instructions say where: start corner 2, and a launch point reached round the obstacles
    path = tmp_path / "ins.yaml"
    path.write_text(f"parameters: {{start_corner: {corner}, launch_point: [4.58, 9.5], target: [9.5, 9.5], "
                    "balls: 2}\n")
    result, events = run(istallion_registry, tmp_path, instructions=path, field=field, seed=3)
    assert result.status == "SUCCESS", result.reason
    assert result.localization["corner"] == corner
    assert result.stats["shots"] == 2 and result.stats["hits"] == 2
    assert abs(result.pose_true["x_cm"] - 11 * TILE_CM) < 3.0 and abs(result.pose_true["y_cm"] - 11 * TILE_CM) < 3.0


def test_competition_launch_point_off_the_field_fails_at_the_go_to(istallion_registry, tmp_path):
    path = tmp_path / "ins.yaml"
    path.write_text("parameters: {launch_point: [13, 5]}\n")
    result, events = run(istallion_registry, tmp_path, instructions=path)
    assert result.status == "FAILURE"
    assert result.stats["shots"] == 0
    with open(tmp_path / "trace.jsonl") as fh:
        ticks = [json.loads(line) for line in fh if '"tick"' in line]
    failed = [name for t in ticks for name, status in t.get("nodes", {}).items() if status == "FAILURE"]
    # localize succeeded, the go_to refused; then the time-limit wrapper's nodes (the limit did not run out)
    assert failed[:2] == ["to the launch point", "competition"] and "back to start (time is up)" not in failed
    assert result.sim_time_s - ticks[-1]["t"] < 0.1


def test_istallion_sim_runs_the_competition(tmp_path):
    out = tmp_path / "out"
    proc = subprocess.run([sys.executable, "-m", "executive.cli", "sim", str(MISSION), "--seed", "1",
                           "--out", str(out)], cwd=REPO, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    assert summary["success"] and summary["shots"] == summary["hits"] and summary["shots"] >= 1
    assert summary["collisions"] == 0 and summary["error"]["position_cm"] < 1.0
    assert (out / "trajectory.png").exists()
    # the default field's cylinder on the bottom row: the pilot stops for it, the avoider plans
    # round it, and the detour reaches the launch point (what `make sim` shows)
    events = [json.loads(line) for line in (out / "trace.jsonl").read_text().splitlines()]
    kinds = [e.get("kind") for e in events if e.get("type") == "event"]
    assert "obstacle" in kinds and "detour" in kinds, kinds
    detour = next(e for e in events if e.get("kind") == "detour")
    assert detour["avoider"] == "astar" and detour["path"][-1] == [round(9.5 * TILE_CM, 2), round(4.58 * TILE_CM, 2)]
    after = kinds[kinds.index("detour"):]
    assert "goal_reached" in after and "pilot_failed" not in kinds


def test_competition_without_a_launch_point_derives_one_at_the_crossbows_range(istallion_registry, tmp_path):
    # what a mission gets when nothing gives a launch point: a crossing 150 cm from the target
    result, events = run(istallion_registry, tmp_path, initial={"launch_point": None},
                         field="missions/fields/clear.yaml")
    assert result.status == "SUCCESS", result.reason
    chosen = next(e for e in events if e["kind"] == "launch_point")
    assert chosen["derived"] and chosen["point"] == [6.0, 6.0] and abs(chosen["distance_cm"] - 150.0) < 1.0
    reached = [e["point"] for e in events if e["kind"] == "goal_reached"]
    assert reached[0] == [round(6 * TILE_CM, 2), round(6 * TILE_CM, 2)]
    assert result.stats["hits"] == result.stats["shots"] == 5 and result.stats["collisions"] == 0


def test_an_obstacle_just_beside_the_segmented_path_is_gone_round(istallion_registry, tmp_path):
    # the sweep's last failure class (istallion sim ... --set driver.randomize=true --seed 792): a
    # cylinder 6.8 cm from the path, seen only at the cone's edge a tile before the leg it stands
    # on. It was dismissed as beyond the leg's end; the robot clipped it, its estimate ran 20 cm on
    result, events = run(istallion_registry, tmp_path, seed=792, randomize=True)
    assert result.status == "SUCCESS", result.reason
    assert result.stats["collisions"] == 0 and result.stats["hits"] == result.stats["shots"] == 5
    kinds = [e["kind"] for e in events]
    assert "obstacle" in kinds and "detour" in kinds
    assert math.hypot(result.pose_true["x_cm"] - result.pose_est["x_cm"],
                      result.pose_true["y_cm"] - result.pose_est["y_cm"]) < 1.0
