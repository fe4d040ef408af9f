"""Module implementations for the robot's named roles.

A robot config picks one implementation per role, e.g.
`pathfinder: {use: segmented}`. The engine knows implementations only
through the registry; each declares its settings as ports.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, ClassVar

from .ports import Port

if TYPE_CHECKING:  # pragma: no cover
    from .robot import Robot, SensorFrame

# role -> what it is for. Services (updated every control cycle) are marked.
ROLES: dict[str, str] = {
    "driver": "the robot's hardware or the simulator: motors and sensors",
    "link": "the ground-station link (MAVLink)",
    "odometer": "pose estimate from wheel travel (service)",
    "odometry_corrector": "corrects the odometer from gridlines while driving (service)",
    "ultrasonic_filter": "filters the ultrasonic distance (service)",
    "colour_filter": "filters the two colour sensors (service)",
    "navigator": "drives to a point / turns to a heading",
    "pathfinder": "turns a target into a list of waypoints",
    "pilot": "follows a path, watching for obstacles",
    "obstacle_avoider": "plans around a detected obstacle",
    "ultrasonic_localizer": "heading (and rough position) from the walls",
    "light_localizer": "position and heading from a gridline crossing",
    "ball_launcher": "cock, load and fire",
}

# The order services run in within one cycle: filters before the odometer's
# consumers, the corrector after the odometer it corrects.
SERVICE_ORDER = ("ultrasonic_filter", "colour_filter", "odometer", "odometry_corrector", "link")


class Module:
    """Base of every module implementation.

    `__init__` takes the validated settings only; `bind(robot)` is called
    once every module of the robot exists, so modules may look each other up.
    A service module also overrides `update(frame, now)`, called every
    `every` control cycles.
    """

    ROLE: ClassVar[str] = ""
    NAME: ClassVar[str] = ""
    DESCRIPTION: ClassVar[str] = ""
    PORTS: ClassVar[tuple[Port, ...]] = ()
    SERVICE: ClassVar[bool] = False

    def __init__(self, **settings):
        # a module made from Python (a test, a script) gets the same defaults a config gives
        defaults = {p.name: p.default for p in self.PORTS if not p.required}
        self.settings = {**defaults, **settings}
        self.robot: "Robot | None" = None

    def bind(self, robot: "Robot") -> None:
        self.robot = robot

    def update(self, frame: "SensorFrame", now: float) -> None:  # pragma: no cover - services override
        pass

    def reset(self) -> None:
        """Forget run state (a new run or test starts)."""

    def finish(self, status: str, reason: str) -> None:
        """The run ended (SUCCESS / FAILURE / …, with why); called before the trace closes."""

    def close(self) -> None:
        """Release anything held (files, sockets)."""


class Link(Module):
    """A ground-station link (role `link`), serviced every control cycle.

    It lands parameters on the blackboard, turns commands into
    robot.pause()/resume()/emergency_stop(), and reports the pose.
    """

    ROLE: ClassVar[str] = "link"
    SERVICE: ClassVar[bool] = True

    def deliver(self, instructions) -> None:
        """Send an instructions file through the link as a ground station would
        (`istallion sim --instructions` with a link in the robot config)."""
        raise NotImplementedError

    def started(self) -> bool:
        """True once the ground station has said start (MISSION_START)."""
        return True
