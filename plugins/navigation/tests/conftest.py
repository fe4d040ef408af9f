"""Behaviour tests of navigation against the simulator.

The robot is the default one (missions/robots/sim.yaml: every module, the
odometry corrector included). A scene is a field written for the test with
a known start pose, and the odometer starts at that same pose, so the
tests need no localization.
"""
from __future__ import annotations

import json
from pathlib import Path

import pytest

from executive import TILE_CM, load_file
from executive.config import robot_config_from_dict
from executive.testkit import BehaviourHarness
from executive.yamlsrc import plain

REPO = Path(__file__).resolve().parents[3]
SIM_ROBOT = REPO / "missions" / "robots" / "sim.yaml"
FIELDS = REPO / "missions" / "fields"

# every systematic and random error of the simulator off: a clean floor
CLEAN = dict(slip_sigma=0.0, left_diameter_factor=1.0, right_diameter_factor=1.0, wheelbase_factor=1.0)


def sim_robot_dict(**modules) -> dict:
    """missions/robots/sim.yaml as a dict, with some modules replaced ({role: {use: ..., ...}})."""
    data = plain(load_file(str(SIM_ROBOT)))
    data["modules"].update(modules)
    return data


def field_text(start, obstacles=(), targets=((9.5, 9.5),), size=(12, 12)) -> str:
    """A field file with the start pose [x, y, theta] (tiles, deg) and no placement error."""
    lines = ["field:", f"  size_tiles: [{size[0]}, {size[1]}]",
             f"  start: {{pose: [{start[0]}, {start[1]}, {start[2]}], error_cm: 0}}", "  obstacles:"]
    lines += [f"    - {json.dumps(ob)}" for ob in obstacles] or ["    []"]
    lines += ["  targets:"] + [f"    - {{center: [{t[0]}, {t[1]}], radius_cm: 15}}" for t in targets]
    return "\n".join(lines) + "\n"


class Scene:
    """Runs one behaviour (YAML) from a known pose on a field written for the test.

    The field starts the robot exactly at `start` ([x, y] tiles, theta deg) and the
    odometer starts there too. `field_yaml` replaces the field (its start line is
    rewritten to `start`).
    """

    def __init__(self, tmp_path, registry):
        self.tmp_path = tmp_path
        self.registry = registry
        self.count = 0

    def __call__(self, node_yaml: str, start=(1.0, 1.0, 0.0), obstacles=(), field_yaml: str | None = None,
                 modules: dict | None = None, max_s: float = 120.0, seed: int = 1, blackboard=None, **driver):
        self.count += 1
        path = self.tmp_path / f"field_{self.count}.yaml"
        if field_yaml is None:
            path.write_text(field_text(start, obstacles))
        else:
            path.write_text(_with_start(field_yaml, start))
        x, y = tiles(start)
        modules = {"odometer": {"use": "midpoint", "start_pose": [x, y, float(start[2])]}, **(modules or {})}
        config = robot_config_from_dict(sim_robot_dict(**modules), self.registry)
        harness = BehaviourHarness(self.tmp_path / f"run_{self.count}", config, self.registry)
        harness.tmp_path.mkdir()
        period = config.control.period_s * config.control.tick_every
        return harness(node_yaml, blackboard=blackboard, max_ticks=int(max_s / period), seed=seed,
                       field=str(path), **driver)


def _with_start(text: str, start) -> str:
    lines = [line for line in text.splitlines() if not line.strip().startswith("start:")]
    k = next(i for i, line in enumerate(lines) if line.strip().startswith("field:"))
    lines.insert(k + 1, f"  start: {{pose: [{start[0]}, {start[1]}, {start[2]}], error_cm: 0}}")
    return "\n".join(lines) + "\n"


@pytest.fixture
def scene(tmp_path, istallion_registry, clean_blackboard) -> Scene:
    return Scene(tmp_path, istallion_registry)


def tiles(point) -> tuple[float, float]:
    return point[0] * TILE_CM, point[1] * TILE_CM


def events(result, kind: str) -> list[dict]:
    return [e for e in result.events if e.get("kind") == kind]


@pytest.fixture
def robot_config(istallion_registry):
    """run_behaviour's robot: the default sim robot with every module."""
    return robot_config_from_dict(sim_robot_dict(), istallion_registry)
