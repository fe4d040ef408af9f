"""The control loop ticks the tree without BehaviourTree.tick's second, whole-tree pass when
every visitor is a non-full one (the coverage counter), tick handlers or not: what the
visitors and the handlers see is the same as BehaviourTree.tick shows them."""
from __future__ import annotations

import os

import py_trees

import executive.runtime as runtime
from executive.config import load_robot_config
from executive.mission import load_mission
from executive.registry import default_registry

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


class _Full(py_trees.visitors.VisitorBase):
    """A full visitor: only BehaviourTree.tick's whole-tree pass shows it every node."""

    def __init__(self):
        super().__init__(full=True)


def _run(monkeypatch, full: bool):
    reg = default_registry()
    mission = load_mission(os.path.join(ROOT, "missions", "square.yaml"), reg)
    config = load_robot_config(os.path.join(ROOT, "tests", "robots", "sim-minimal.yaml"), reg)
    full_ticks, handled = [], []
    original_tick, original_start = py_trees.trees.BehaviourTree.tick, runtime.Runner._start

    def counted_tick(tree, *args, **kwargs):
        full_ticks.append(1)
        return original_tick(tree, *args, **kwargs)

    def start(self):
        original_start(self)
        self.tree.add_pre_tick_handler(lambda tree: handled.append(("pre", tree.count)))
        self.tree.add_post_tick_handler(lambda tree: handled.append(("post", tree.count)))
        if full:  # a full visitor needs BehaviourTree.tick
            self.tree.visitors.append(_Full())
    with monkeypatch.context() as patch:  # each run patches the originals, not the last run's
        patch.setattr(py_trees.trees.BehaviourTree, "tick", counted_tick)
        patch.setattr(runtime.Runner, "_start", start)
        result = runtime.Runner(mission, config, max_time_s=8.0).run()
    return result, len(full_ticks), handled


def test_coverage_and_handlers_without_the_whole_tree_pass(monkeypatch):
    fast, fast_full, fast_handled = _run(monkeypatch, full=False)
    reference, ref_full, ref_handled = _run(monkeypatch, full=True)
    assert ref_full == reference.ticks > 0 and fast_full == 0
    assert fast.coverage == reference.coverage and fast.ticks == reference.ticks
    assert fast_handled == ref_handled and len(fast_handled) == 2 * fast.ticks
