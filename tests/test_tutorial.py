"""The plugin tutorial (docs/plugins.md), step by step: each example in
examples/tutorial/ registers like a third-party plugin and runs."""
import importlib.util
import json
import pathlib

import pytest

from executive import Registry, load_mission, load_robot_config
from executive.runtime import Runner

ROOT = pathlib.Path(__file__).resolve().parents[1]
TUTORIAL = ROOT / "examples" / "tutorial"


def registry_with(*steps: str) -> Registry:
    reg = Registry().load_entry_points()
    for step in steps:
        spec = importlib.util.spec_from_file_location(f"tutorial_{step}", TUTORIAL / f"{step}.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        reg.load_one(step, lambda module=module: module.register)
    assert not [b for b in reg.broken if "tutorial" in b or "step" in b], reg.broken
    return reg


def run(mission_path, robot_path, reg, tmp_path, seed=1):
    mission = load_mission(str(mission_path), reg)
    config = load_robot_config(str(robot_path), reg)
    trace = tmp_path / "trace.jsonl"
    result = Runner(mission, config, trace_path=str(trace), seed=seed,
                    overrides={"driver": {"seed": seed}}).run()
    return result, [json.loads(line) for line in trace.read_text().splitlines()]


def test_step1_behaviour_reads_its_input_and_writes_its_remapped_output(tmp_path):
    reg = registry_with("step1_behaviour")
    result, lines = run(TUTORIAL / "step1_mission.yaml", ROOT / "tests" / "robots" / "sim-minimal.yaml",
                        reg, tmp_path)
    assert result.status == "SUCCESS", result.reason
    written = [t["bb"]["left"] for t in lines if t["type"] == "tick" and "left" in t.get("bb", {})]
    assert written == [4, 3, 2, 1, 0]           # from the blackboard's `from`, one step per tick
    assert not any("remaining" in t.get("bb", {}) for t in lines if t["type"] == "tick")
    assert "left" in load_mission(str(TUTORIAL / "step1_mission.yaml"), reg).writes


def test_step1_output_must_name_a_key(tmp_path):
    reg = registry_with("step1_behaviour")
    bad = tmp_path / "bad.yaml"
    bad.write_text('root:\n  countdown: {remaining: "${x}"}\n')
    with pytest.raises(Exception, match="'remaining' cannot be a blackboard reference: it is an output"):
        load_mission(str(bad), reg)


def test_step2_module_serves_the_whole_localization(tmp_path):
    reg = registry_with("step2_module")
    result, lines = run(ROOT / "missions" / "localize.yaml", TUTORIAL / "step2_robot.yaml", reg, tmp_path)
    assert result.status == "SUCCESS", result.reason
    est, true = result.localization["pose_est"], result.localization["pose_true"]
    assert abs(est["x_cm"] - true["x_cm"]) < 1.0 and abs(est["y_cm"] - true["y_cm"]) < 1.0
    start = lines[0]
    assert start["type"] == "start"


def test_step3_driver_runs_a_mission_exactly(tmp_path):
    reg = registry_with("step3_driver")
    result, _ = run(ROOT / "missions" / "square.yaml", TUTORIAL / "step3_robot.yaml", reg, tmp_path)
    assert result.status == "SUCCESS", result.reason
    # no slip, no noise: the square closes where it started, and the odometer agrees with the truth
    assert abs(result.pose_true["x_cm"] - 45.72) < 0.5 and abs(result.pose_true["y_cm"] - 45.72) < 0.5
    assert abs(result.pose_est["x_cm"] - result.pose_true["x_cm"]) < 0.5


def test_the_tutorial_page_shows_the_example_files_as_they_are():
    import re

    doc = (ROOT / "docs" / "plugins.md").read_text(encoding="utf-8")
    shown = re.findall(r"<!-- file: (\S+) -->\n```\w+\n(.*?)```\n", doc, flags=re.S)
    assert {name for name, _ in shown} == {f"examples/tutorial/{p.name}" for p in TUTORIAL.iterdir()
                                           if p.suffix in (".py", ".yaml")}
    for name, code in shown:
        assert code == (ROOT / name).read_text(encoding="utf-8"), f"docs/plugins.md is out of date for {name}"


def test_the_role_table_lists_every_required_member():
    from executive.roles import ROLE_CLASSES, missing_members

    doc = (ROOT / "docs" / "plugins.md").read_text(encoding="utf-8")
    for role, cls in ROLE_CLASSES.items():
        row = next(line for line in doc.splitlines() if line.startswith(f"| `{role}` | `{cls.__name__}` |"))
        must = row.split("|")[3]
        assert sorted(m.strip(" `") for m in must.split(",") if m.strip()) == missing_members(cls), role
