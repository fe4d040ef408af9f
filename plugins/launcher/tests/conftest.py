"""fire against the simulator: the default robot (missions/robots/sim.yaml)."""
from pathlib import Path

import pytest

from executive import load_file
from executive.config import robot_config_from_dict
from executive.yamlsrc import plain

SIM_ROBOT = Path(__file__).resolve().parents[3] / "missions" / "robots" / "sim.yaml"


@pytest.fixture
def robot_config(istallion_registry):
    data = plain(load_file(str(SIM_ROBOT)))
    # the robot starts at the centre tile's corner, facing north (see range_field)
    data["modules"]["odometer"] = {"use": "midpoint", "start_pose": [6 * 30.48, 4 * 30.48, 0.0]}
    return robot_config_from_dict(data, istallion_registry)


@pytest.fixture
def range_field(tmp_path) -> str:
    """A field with the robot at (6, 4) facing north and a target 150 cm north: the range."""
    path = tmp_path / "range.yaml"
    path.write_text("field:\n  size_tiles: [12, 12]\n  start: {pose: [6, 4, 0], error_cm: 0}\n"
                    "  obstacles: []\n  targets:\n    - {center: [6, 8.9213], radius_cm: 15}\n")
    return str(path)
