"""missions/robots/sim-design.yaml: the design document's choices on the default simulated
robot, loadable and runnable as it ships."""
import os

import pytest

from executive import TILE_CM, default_registry, load_robot_config
from executive.cli import main

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DESIGN = os.path.join(REPO, "missions", "robots", "sim-design.yaml")
SIM = os.path.join(REPO, "missions", "robots", "sim.yaml")
EMPTY = os.path.join(REPO, "missions", "fields", "empty.yaml")

MISSION = """mission: design_check
blackboard: {start_corner: 0, field_size: [12, 12]}
root:
  sequence:
    children:
      - localize: {corner: "${start_corner}", field_size: "${field_size}"}
      - go_to: {target: [3, 4], field_tiles: "${field_size}"}
"""


def test_sim_design_validates_and_differs_from_sim_only_in_the_design_choices(capsys):
    assert main(["validate", DESIGN]) == 0
    registry = default_registry()
    design, ours = load_robot_config(DESIGN, registry), load_robot_config(SIM, registry)
    chosen = {role: (m.use, {k: v for k, v in m.settings.items() if k in ("mode", "order")})
              for role, m in design.modules.items()}
    assert chosen["odometer"] == ("end_of_step", {})
    assert chosen["ultrasonic_filter"] == ("median", {"mode": "batch"})
    assert chosen["colour_filter"] == ("mean", {"mode": "batch"})
    assert chosen["pathfinder"] == ("segmented", {"order": "yx"})
    assert chosen["obstacle_avoider"] == ("swap_axes", {})
    swapped = {"odometer", "ultrasonic_filter", "colour_filter", "pathfinder", "obstacle_avoider"}
    for role in set(ours.modules) - swapped:
        assert (design.modules[role].use, design.modules[role].settings) == \
               (ours.modules[role].use, ours.modules[role].settings), role
    assert design.geometry == ours.geometry and design.control == ours.control


def test_sim_design_runs_a_short_mission_y_first(tmp_path):
    import json

    mission = tmp_path / "design_check.yaml"
    mission.write_text(MISSION)
    out = tmp_path / "out"
    assert main(["sim", str(mission), "--robot", DESIGN, "--field", EMPTY, "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["robot"] == "ev3-sim-design" and summary["success"]
    assert summary["error"]["position_cm"] < 3.0
    # from the corner's crossing (1, 1) to (3, 4): y first, so the robot is north of the
    # crossing before it is east of it
    poses = [json.loads(line)["est"] for line in (out / "trace.jsonl").read_text().splitlines()
             if '"est"' in line and '"tick"' in line]
    after = [p for p in poses if p[1] > 2.5 * TILE_CM]
    assert after and after[0][0] == pytest.approx(TILE_CM, abs=3.0)
