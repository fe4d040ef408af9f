"""Per-tick cost of the executive vs bare py_trees on the same 30-node tree.

The executive side is the whole control loop (driver read, services, tick,
change tracking, a trace line written to disk) with a do-nothing driver; the
bare side is py_trees' BehaviourTree.tick() on hand-built py_trees nodes.
Prints a table, then one JSON line: {"executive_us", "bare_us", "ratio"}.
"""
from __future__ import annotations

import json
import os
import tempfile
import time

import py_trees
from py_trees.blackboard import Blackboard
from py_trees.common import ComparisonExpression

from executive import Registry
from executive.config import robot_config_from_dict
from executive.leaves import register as register_core
from executive.mission import load_mission
from executive.runtime import Runner
from executive.testkit import NullSimulatedDriver  # simulated time, no world: the loop's own cost only

SELECTORS = 9
TICKS = 20000


def mission_yaml() -> str:
    lines = ["mission: bench", "blackboard: {level: 1}", "root:", "  sequence:", "    memory: false",
             "    children:"]
    for i in range(SELECTORS):
        lines += [f"      - selector:", f"          memory: false", f"          name: sel{i}",
                  f"          children:", f"            - check: {{key: level, op: '>', value: 5}}",
                  f"            - success"]
    lines += ["      - success", "      - running"]
    return "\n".join(lines) + "\n"


def bare_tree():
    Blackboard.clear()
    Blackboard.set("/level", 1)
    import operator

    children = []
    for i in range(SELECTORS):
        check = py_trees.behaviours.CheckBlackboardVariableValue(
            name=f"check{i}", check=ComparisonExpression(variable="level", value=5, operator=operator.gt))
        children.append(py_trees.composites.Selector(name=f"sel{i}", memory=False,
                                                     children=[check, py_trees.behaviours.Success(f"ok{i}")]))
    children += [py_trees.behaviours.Success("last"), py_trees.behaviours.Running("run")]
    root = py_trees.composites.Sequence(name="root", memory=False, children=children)
    return py_trees.trees.BehaviourTree(root)


def time_bare(ticks: int) -> float:
    tree = bare_tree()
    assert sum(1 for _ in tree.root.iterate()) == 30
    tree.setup()
    root = tree.root
    for _ in range(200):
        root.tick_once()
    t0 = time.perf_counter()
    for _ in range(ticks):  # py_trees' cheapest tick, as the executive's loop does it
        root.tick_once()
    return (time.perf_counter() - t0) / ticks


def time_executive(ticks: int) -> tuple[float, int]:
    reg = Registry()
    register_core(reg)
    reg.add_module(NullSimulatedDriver)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "bench.yaml")
        with open(path, "w") as fh:
            fh.write(mission_yaml())
        mission = load_mission(path, reg)
        nodes = mission.node_count()
        period = 0.01
        cfg = robot_config_from_dict({"control": {"period_s": period, "tick_hz": 1 / period},
                                      "modules": {"driver": {"use": "null-sim"}}}, reg)
        runner = Runner(mission, cfg, trace_path=os.path.join(tmp, "trace.jsonl"),
                        max_time_s=(ticks - 1) * period)
        t0 = time.perf_counter()
        result = runner.run()
        elapsed = time.perf_counter() - t0
        assert result.ticks == ticks, result
    return elapsed / ticks, nodes


def main() -> None:
    runs = []
    for _ in range(5):  # interleave, keep the best of each: least disturbed by the machine
        bare = time_bare(TICKS)
        execu, nodes = time_executive(TICKS)
        runs.append((execu, bare))
    execu = min(r[0] for r in runs)
    bare = min(r[1] for r in runs)
    ratio = execu / bare
    print(f"{'tree':<28}{'nodes':>6}{'per tick (us)':>16}")
    print(f"{'bare py_trees':<28}{30:>6}{bare * 1e6:>16.1f}")
    print(f"{'executive (YAML, full loop)':<28}{nodes:>6}{execu * 1e6:>16.1f}")
    print(f"ratio executive/bare: {ratio:.3f} (target <= 1.15); best of 5 runs of {TICKS} ticks")
    print(json.dumps({"executive_us": round(execu * 1e6, 2), "bare_us": round(bare * 1e6, 2),
                      "ratio": round(ratio, 4)}))


if __name__ == "__main__":
    main()
