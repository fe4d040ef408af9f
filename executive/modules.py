"""The base of every module implementation (a robot config's `use:`).

A robot config picks one implementation per role, e.g.
`pathfinder: {use: segmented}`. Each role's contract is its abstract class
in `executive.roles`; the engine knows implementations only through the
registry. An implementation declares its settings next to its code.
"""
from __future__ import annotations

from typing import Any, ClassVar

from .ports import Setting


class Module:
    """Base of every module implementation.

    `__init__` takes the validated settings only (a module made from Python,
    in a test or a script, gets the same defaults a config gives);
    `bind(robot)` is called once every module of the robot exists, so modules
    may look each other up. A service module (`SERVICE = True`) also
    overrides `update(frame, now)`, called every control cycle or at the
    config's `rate_hz`.
    """

    ROLE: ClassVar[str] = ""
    NAME: ClassVar[str] = ""
    DESCRIPTION: ClassVar[str] = ""
    SETTINGS: ClassVar[tuple[Setting, ...]] = ()
    SERVICE: ClassVar[bool] = False

    def __init__(self, **settings: Any):
        defaults = {s.name: s.default for s in self.SETTINGS if not s.required}
        self.settings = {**defaults, **settings}
        self.robot: Any = None

    def bind(self, robot: Any) -> None:
        """The Robot this module belongs to (executive.robot.Robot)."""
        self.robot = robot

    def update(self, frame: Any, now: float) -> None:  # pragma: no cover - services override
        """One service cycle: the cycle's SensorFrame and the executive clock's time."""

    def reset(self) -> None:
        """Forget run state (a new run or test starts)."""

    def finish(self, status: str, reason: str) -> None:
        """The run ended (SUCCESS / FAILURE / …, with why); called before the trace closes."""

    def close(self) -> None:
        """Release anything held (files, sockets)."""
