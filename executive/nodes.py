"""Composites and decorators a mission file can use, declared like leaves.

They build py_trees' own composites and decorators; only the timeout is our
own, because py_trees' Timeout reads the wall clock.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import py_trees
from py_trees.common import OneShotPolicy, ParallelPolicy, Status

from .conditions import OPS, compare
from .ports import Setting


@dataclass(frozen=True)
class NodeKind:
    type: str
    kind: str  # "composite" or "decorator"
    description: str
    ports: tuple[Setting, ...]
    build: Callable[..., py_trees.behaviour.Behaviour]


class ClockDecorator(py_trees.decorators.Decorator):
    """A decorator that times its child on the executive clock (py_trees' own read the wall
    clock): the robot's clock in a run, a bare `clock=` when the tree is set up without one."""

    def __init__(self, name: str, child):
        super().__init__(name=name, child=child)
        self.robot = None
        self.clock = None

    def setup(self, **kwargs: Any) -> None:
        self.robot = kwargs.get("robot")
        self.clock = self.robot.clock if self.robot is not None else kwargs.get("clock")


class ClockTimeout(ClockDecorator):
    """Fails the child when it runs longer than `duration` executive-clock seconds."""

    def __init__(self, name: str, child, duration: float):
        super().__init__(name=name, child=child)
        self.duration = duration
        self.finish_time = 0.0

    def initialise(self) -> None:
        self.finish_time = self.clock.now() + self.duration
        self.feedback_message = ""

    def update(self) -> Status:
        now = self.clock.now()
        if self.decorated.status == Status.RUNNING and now >= self.finish_time:
            self.feedback_message = f"timed out after {self.duration:g} s"
            self.decorated.stop(Status.INVALID)
            return Status.FAILURE
        return self.decorated.status


def _guard(name: str, child, key: str, op: str, value: Any):
    def condition(blackboard) -> bool:
        if op == "exists":
            return blackboard.exists(key)
        if not blackboard.exists(key):
            return False
        return compare(blackboard.get(key), op, value)

    return py_trees.decorators.EternalGuard(name=name, child=child, condition=condition,
                                            blackboard_keys={key})


def _parallel(name, children, policy, synchronise):
    if policy == "all":
        pol = ParallelPolicy.SuccessOnAll(synchronise=synchronise)
    elif policy == "one":
        pol = ParallelPolicy.SuccessOnOne()
    else:  # "selected": the first child decides (a task with monitors beside it)
        pol = ParallelPolicy.SuccessOnSelected(children=[children[0]], synchronise=synchronise)
    return py_trees.composites.Parallel(name=name, policy=pol, children=children)


MEMORY = Setting("memory", "bool", True, description="remember the running child between ticks "
              "(false: re-evaluate from the first child every tick, i.e. reactive)")

COMPOSITES = {
    "sequence": NodeKind("sequence", "composite", "children in order until one fails",
                         (MEMORY,),
                         lambda name, children, memory: py_trees.composites.Sequence(
                             name=name, memory=memory, children=children)),
    "selector": NodeKind("selector", "composite", "children in order until one succeeds (fallback)",
                         (MEMORY,),
                         lambda name, children, memory: py_trees.composites.Selector(
                             name=name, memory=memory, children=children)),
    "parallel": NodeKind("parallel", "composite", "all children every tick",
                         (Setting("policy", "str", "all", choices=("all", "one", "selected"),
                               description="success when all succeed, when one succeeds, "
                                           "or when the first child succeeds"),
                          Setting("synchronise", "bool", True, description="do not re-tick children "
                               "that already succeeded")),
                         _parallel),
}

DECORATORS = {
    "repeat": NodeKind("repeat", "decorator", "run the child until it has succeeded `count` times "
                       "(-1: forever); fails when the child fails",
                       (Setting("count", "int", -1, description="successes needed; -1 repeats forever",
                             min=-1),),
                       lambda name, child, count: py_trees.decorators.Repeat(
                           name=name, child=child, num_success=count)),
    "retry": NodeKind("retry", "decorator", "re-run a failing child up to `count` failures",
                      (Setting("count", "int", 3, description="failures allowed before failing", min=1),),
                      lambda name, child, count: py_trees.decorators.Retry(
                          name=name, child=child, num_failures=count)),
    "timeout": NodeKind("timeout", "decorator", "fail the child after `seconds` on the executive clock",
                        (Setting("seconds", "float", description="time limit", unit="s", min=0.0),),
                        lambda name, child, seconds: ClockTimeout(name=name, child=child, duration=seconds)),
    "invert": NodeKind("invert", "decorator", "success becomes failure and the other way round", (),
                       lambda name, child: py_trees.decorators.Inverter(name=name, child=child)),
    "force_success": NodeKind("force_success", "decorator", "a failing child counts as success", (),
                              lambda name, child: py_trees.decorators.FailureIsSuccess(name=name, child=child)),
    "force_failure": NodeKind("force_failure", "decorator", "a succeeding child counts as failure", (),
                              lambda name, child: py_trees.decorators.SuccessIsFailure(name=name, child=child)),
    "one_shot": NodeKind("one_shot", "decorator", "run the child once, then keep its result",
                         (Setting("on", "str", "success", choices=("success", "completion"),
                               description="latch on success only, or on any completion"),),
                         lambda name, child, on: py_trees.decorators.OneShot(
                             name=name, child=child,
                             policy=OneShotPolicy.ON_SUCCESSFUL_COMPLETION if on == "success"
                             else OneShotPolicy.ON_COMPLETION)),
    "guard": NodeKind("guard", "decorator", "run the child only while a blackboard condition holds "
                      "(checked every tick; fails and stops the child when it does not)",
                      (Setting("key", "str", description="blackboard key"),
                       Setting("op", "str", "==", choices=tuple(OPS), description="comparison"),
                       Setting("value", "any", None, description="value to compare with")),
                      _guard),
}

ALL = {**COMPOSITES, **DECORATORS}
