"""Utility leaves every behaviour-tree library has.

They register through the `istallion.plugins` entry point `core`, exactly as
any plugin does.
"""
from __future__ import annotations

from py_trees.common import Access, Status

from .behaviour import Behaviour
from .conditions import OPS, compare
from .ports import Output, Port


class Success(Behaviour):
    TYPE = "success"
    DESCRIPTION = "always succeeds"

    def update(self) -> Status:
        return Status.SUCCESS


class Failure(Behaviour):
    TYPE = "failure"
    DESCRIPTION = "always fails"

    def update(self) -> Status:
        return Status.FAILURE


class Running(Behaviour):
    TYPE = "running"
    DESCRIPTION = "always running (a placeholder or an idle branch)"

    def update(self) -> Status:
        return Status.RUNNING


class Wait(Behaviour):
    TYPE = "wait"
    DESCRIPTION = "running for `seconds` of executive-clock time, then success"
    PORTS = (Port("seconds", "float", description="how long", unit="s", min=0.0),)

    def initialise(self) -> None:
        self.until = self.clock.now() + self.param("seconds")

    def update(self) -> Status:
        left = self.until - self.clock.now()
        if left > 1e-9:
            self.feedback_message = f"{left:.2f} s left"
            return Status.RUNNING
        return Status.SUCCESS


class Set(Behaviour):
    TYPE = "set"
    DESCRIPTION = "write a value to a blackboard key"
    PORTS = (Output("key", "any", description="the blackboard key written"),
             Port("value", "any", description="value to write (a ${key} copies another key)"))

    def update(self) -> Status:
        self.write("key", self.param("value"))
        return Status.SUCCESS


class Check(Behaviour):
    TYPE = "check"
    DESCRIPTION = "a condition on a blackboard value: success when `key op value` holds"
    PORTS = (Port("key", "str", description="blackboard key", allow_ref=False),
             Port("op", "str", "==", choices=tuple(OPS), description="comparison"),
             Port("value", "any", None, description="value to compare with"))

    def __init__(self, name="", params=None, refs=None):
        super().__init__(name, params, refs)
        self.read = self.attach_blackboard_client(name=f"{self.name} in")
        self.read.register_key(key=self.params["key"], access=Access.READ)

    def update(self) -> Status:
        key = self.params["key"]
        try:  # one blackboard read: a missing key raises KeyError
            actual = self.read.get(key)
        except KeyError:
            self.feedback_message = f"'{key}' is not set"
            return Status.FAILURE
        op = self.param("op")
        expected = self.param("value")
        ok = op == "exists" or compare(actual, op, expected)
        self.feedback_message = f"{key} exists" if op == "exists" else f"{key}={actual!r} {op} {expected!r}"
        return Status.SUCCESS if ok else Status.FAILURE


class Log(Behaviour):
    TYPE = "log"
    DESCRIPTION = "write a message to the trace (and the ground station), then succeed"
    PORTS = (Port("message", "str", description="text; {key} is replaced by a blackboard value",
                  allow_ref=False),
             Port("level", "str", "info", choices=("debug", "info", "warning", "error"),
                  description="severity", allow_ref=False))

    def update(self) -> Status:
        from py_trees.blackboard import Blackboard

        message = self.params["message"]
        try:
            message = message.format(**{k.lstrip("/"): v for k, v in Blackboard.storage.items()})
        except (KeyError, IndexError, ValueError):
            pass  # leave the text as written when a placeholder is unknown
        self.robot.event("log", message=message, level=self.params["level"], node=self.name)
        return Status.SUCCESS


LEAVES = (Success, Failure, Running, Wait, Set, Check, Log)


def register(registry) -> None:
    for cls in LEAVES:
        registry.add_behaviour(cls)
