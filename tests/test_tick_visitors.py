"""The control loop ticks the tree without BehaviourTree.tick's second, whole-tree pass when
every visitor is a non-full one (the coverage counter): what the visitors see is the same."""
from __future__ import annotations

import os

import py_trees

import executive.runtime as runtime
from executive.config import load_robot_config
from executive.mission import load_mission
from executive.registry import default_registry

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _run(monkeypatch, handler: bool):
    reg = default_registry()
    mission = load_mission(os.path.join(ROOT, "missions", "square.yaml"), reg)
    config = load_robot_config(os.path.join(ROOT, "tests", "robots", "sim-minimal.yaml"), reg)
    full_ticks = []
    original_tick, original_start = py_trees.trees.BehaviourTree.tick, runtime.Runner._start

    def counted_tick(tree, *args, **kwargs):
        full_ticks.append(1)
        return original_tick(tree, *args, **kwargs)

    def start(self):
        original_start(self)
        if handler:  # a tick handler needs BehaviourTree.tick
            self.tree.add_post_tick_handler(lambda tree: None)
    monkeypatch.setattr(py_trees.trees.BehaviourTree, "tick", counted_tick)
    monkeypatch.setattr(runtime.Runner, "_start", start)
    result = runtime.Runner(mission, config, max_time_s=8.0).run()
    return result, len(full_ticks)


def test_coverage_counts_without_the_whole_tree_pass(monkeypatch):
    fast, fast_full = _run(monkeypatch, handler=False)
    reference, ref_full = _run(monkeypatch, handler=True)
    assert ref_full == reference.ticks > 0 and fast_full == 0
    assert fast.coverage == reference.coverage and fast.ticks == reference.ticks
