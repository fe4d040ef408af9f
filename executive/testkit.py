"""Behaviour test kit: a pytest plugin (entry point `pytest11`).

    def test_drive(run_behaviour):
        result = run_behaviour("drive: {distance_cm: 30}")
        assert result.status == "SUCCESS"
        assert abs(result.travel_cm() - 30) < 1.0

    def test_mission_reaches_the_fire_node(run_mission):
        result = run_mission("missions/competition.yaml", seed=3)
        result.coverage.assert_succeeded("fire")
        result.coverage.assert_never_ticked("recover")

Each test starts with a clean blackboard. The robot is the `robot_config`
fixture (override it in a conftest.py to test against another driver).
`pytest --istallion-coverage` prints, at the end of the session, each mission's
node coverage over every run the tests made with these fixtures.

`NullDriver` (wall clock) and `NullSimulatedDriver` (simulated time) are
do-nothing drivers, for a test that needs a robot but no world.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

import pytest
from py_trees.blackboard import Blackboard

from .config import RobotConfig, load_robot_config, robot_config_from_dict
from .coverage import CoverageReport, merge, summarize, table
from .faults import load_faults
from .frame import SensorFrame
from .geometry import Pose
from .mission import load_mission
from .registry import default_registry
from .roles import Driver, SimulatedDriver
from .runtime import Runner, RunResult
from .trace import dumps

DEFAULT_TEST_ROBOT = {"robot": "test-sim",
                      "modules": {"driver": {"use": "sim"}, "odometer": {"use": "midpoint"}}}


@dataclass
class BehaviourResult:
    """What a behaviour test sees of its run."""

    status: str
    reason: str
    ticks: int
    sim_time_s: float
    feedback: str
    blackboard: dict
    start_true: Pose | None
    pose_true: Pose | None
    pose_est: Pose | None
    stats: dict
    events: list
    run: RunResult
    robot: Any
    coverage: CoverageReport

    def travel_cm(self) -> float:
        """How far the robot really moved from where it started."""
        return self.start_true.distance_to(self.pose_true)


class BehaviourHarness:
    """The `run_behaviour` fixture: builds a one-node mission from YAML and runs it."""

    def __init__(self, tmp_path, config: RobotConfig, registry):
        self.tmp_path = tmp_path
        self.config = config
        self.registry = registry
        self.count = 0

    def __call__(self, node_yaml: str, *, blackboard: dict | None = None, max_ticks: int = 2000,
                 seed: int = 1, subtrees: str = "", **driver_settings) -> BehaviourResult:
        """Tick one behaviour (YAML form, e.g. "wait: {seconds: 1}") until it ends or max_ticks."""
        self.count += 1
        path = os.path.join(str(self.tmp_path), f"behaviour_{self.count}.yaml")
        lines = []
        if blackboard:
            lines.append("blackboard: " + dumps(blackboard))
        if subtrees:
            lines.append(subtrees)
        lines.append("root:")
        lines += ["  " + line for line in node_yaml.strip().splitlines()]
        with open(path, "w", encoding="utf-8") as fh:
            fh.write("\n".join(lines) + "\n")
        mission = load_mission(path, self.registry)
        overrides = {"driver": {"seed": seed, **driver_settings}} if self._has_seed() else {}
        period = self.config.control.period_s * self.config.control.tick_every
        trace_path = path.replace(".yaml", ".trace.jsonl")
        Blackboard.clear()
        runner = Runner(mission, self.config, trace_path=trace_path, overrides=overrides,
                        seed=seed, max_time_s=max_ticks * period)
        result = runner.run()
        events = _read_events(trace_path)
        start = next((e for e in _read_lines(trace_path) if e.get("type") == "tick" and "true" in e), None)
        root = runner.robot  # robot kept for assertions on the world
        storage = {k.lstrip("/"): v for k, v in Blackboard.storage.items()}
        fb = _last_feedback(trace_path)
        return BehaviourResult(
            status=result.status, reason=result.reason, ticks=result.ticks, sim_time_s=result.sim_time_s,
            feedback=fb, blackboard=storage,
            start_true=Pose(*start["true"]) if start else None,
            pose_true=Pose(**result.pose_true) if result.pose_true else None,
            pose_est=Pose(**result.pose_est) if result.pose_est else None,
            stats=result.stats, events=events, run=result, robot=root,
            coverage=_covered(mission.name, result))

    def _has_seed(self) -> bool:
        return any(p.name == "seed" for p in self.config.modules["driver"].cls.SETTINGS)


_SESSION_COVERAGE: dict[str, list] = {}  # mission name: every run's per-node counts (--istallion-coverage)


def _covered(mission_name: str, result: RunResult) -> CoverageReport:
    _SESSION_COVERAGE.setdefault(mission_name, []).append(result.coverage)
    return CoverageReport(result.coverage)


def _read_lines(path):
    import json

    with open(path, encoding="utf-8") as fh:
        return [json.loads(line) for line in fh if line.strip()]


def _read_events(path):
    return [e for e in _read_lines(path) if e.get("type") == "event"]


def _last_feedback(path) -> str:
    end = [e for e in _read_lines(path) if e.get("type") == "end"]
    return end[-1]["reason"] if end else ""


@pytest.fixture
def istallion_registry():
    return default_registry()


@pytest.fixture
def robot_config(istallion_registry) -> RobotConfig:
    """The robot behaviours are tested on; override to use another config."""
    path = os.environ.get("ISTALLION_TEST_ROBOT")
    if path:
        return load_robot_config(path, istallion_registry)
    return robot_config_from_dict(DEFAULT_TEST_ROBOT, istallion_registry)


@pytest.fixture
def clean_blackboard():
    Blackboard.clear()
    yield Blackboard
    Blackboard.clear()


@pytest.fixture
def run_behaviour(tmp_path, robot_config, istallion_registry, clean_blackboard) -> BehaviourHarness:
    """Build a behaviour from its YAML form and tick it against the robot."""
    return BehaviourHarness(tmp_path, robot_config, istallion_registry)


@pytest.fixture
def run_mission(tmp_path, istallion_registry, clean_blackboard):
    """Run a whole mission file in the simulator: `run_mission(path, robot=None, seed=1,
    field=None, substitute=RULES_FILE, faults=FAULTS_FILE, overrides={role: {setting: value}},
    blackboard={key: value})` returns the RunResult with `coverage` as a CoverageReport (and
    `faults`: what struck). The robot is the default simulated one unless named."""
    def run(path: str, *, robot: str | None = None, seed: int = 1, field: str | None = None,
            substitute: str | None = None, faults: str | None = None, overrides: dict | None = None,
            blackboard: dict | None = None):
        from .cli_files import default_robot
        from .substitute import substitutions_file

        mission = substitutions_file(substitute, load_mission(path, istallion_registry), istallion_registry)
        config = load_robot_config(robot or default_robot(), istallion_registry)
        overrides = {role: dict(v) for role, v in (overrides or {}).items()}
        overrides.setdefault("driver", {}).setdefault("seed", seed)
        if field is not None:
            overrides["driver"]["field"] = field
        Blackboard.clear()
        runner = Runner(mission, config, trace_path=str(tmp_path / f"{mission.name}-{seed}.trace.jsonl"),
                        overrides=overrides, initial=blackboard, seed=seed,
                        faults=load_faults(faults) if faults else None)
        result = runner.run()
        result.coverage = _covered(mission.name, result)
        return result

    return run


def pytest_addoption(parser):
    parser.getgroup("istallion").addoption(
        "--istallion-coverage", action="store_true",
        help="print each mission's node coverage over the runs the tests made (run_behaviour, run_mission)")


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    if not config.getoption("--istallion-coverage", default=False):
        return
    terminalreporter.section("istallion node coverage")
    for name, runs in sorted(_SESSION_COVERAGE.items()):
        try:
            cov = summarize(merge(runs), len(runs))
        except Exception as exc:  # one name for two trees: say so, show the rest
            terminalreporter.write_line(f"{name}: {exc}")
            continue
        terminalreporter.write_line(f"mission {name}:")
        for line in table(cov):
            terminalreporter.write_line("  " + line)


class NullDriver(Driver):
    """A robot with no devices, for a behaviour's or a module's unit test that needs a driver but no world:
    it reads an empty `SensorFrame` and ignores every motor command. It does not simulate, so a run on it
    keeps the wall clock, as on a real robot (subclass it for a fake robot: override `read`, `stats`).
    Register it (`registry.add_module(NullDriver)`) and name it in a robot config: `driver: {use: "null"}`."""

    NAME = "null"

    def read(self) -> SensorFrame:
        return SensorFrame()

    def command(self, speeds: dict[str, float]) -> None:
        pass

    def stop_all(self) -> None:
        pass


class NullSimulatedDriver(NullDriver, SimulatedDriver):
    """`NullDriver` on simulated time (`use: "null-sim"`): the loop advances the clock, so 10 simulated
    seconds take milliseconds, but nothing moves and there is no ground truth (`true_pose()` is None, so
    the trace has no true pose). What is left to measure is the loop's own cost."""

    NAME = "null-sim"

    def advance(self, dt: float) -> None:
        pass

    def true_pose(self) -> Pose | None:
        return None
