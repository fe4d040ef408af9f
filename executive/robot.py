"""The robot as behaviours see it: its driver, its modules, its clock.

Behaviours receive the Robot in `setup(robot=...)`; nothing is global, so two
runs (or two tests) never share state.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable

from .errors import IStallionError
from .geometry import Pose

if TYPE_CHECKING:  # pragma: no cover
    from .clock import Clock
    from .driver import Driver
    from .modules import Module


# the motors every driver offers: drive wheels, then the launcher (m1 loads/fires, m2 cocks)
MOTORS = ("left", "right", "m1", "m2")


@dataclass
class SensorFrame:
    """One reading of every sensor, taken at the start of a control cycle."""

    t: float = 0.0
    tacho_deg: dict[str, int] = field(default_factory=dict)
    ultrasonic_cm: float | None = None
    colour: dict[str, float] = field(default_factory=dict)  # "left" / "right" reflected light


@dataclass(frozen=True)
class Geometry:
    """Nominal robot geometry (what the software believes), centimetres."""

    wheel_diameter_cm: float = 5.6
    wheelbase_cm: float = 15.0
    ultrasonic_offset_cm: float = 8.0       # ahead of the axle centre
    colour_behind_cm: float = 5.0           # colour sensors behind the axle
    colour_separation_cm: float = 12.0      # lateral distance between the two
    max_motor_dps: float = 1050.0


class MissingModule(IStallionError):
    pass


class Robot:
    def __init__(self, driver: "Driver", modules: dict[str, "Module"], clock: "Clock",
                 geometry: Geometry | None = None, emit: Callable[..., None] | None = None):
        self.driver = driver
        self.modules = dict(modules)
        self.modules["driver"] = driver
        self.clock = clock
        self.geometry = geometry or Geometry()
        self.frame = SensorFrame()
        self.commands: dict[str, float] = {}
        self.localization: dict | None = None
        self.paused = False
        self.estop_reason: str | None = None
        self._emit = emit or (lambda kind, **data: None)
        self.listeners: list[Callable[..., None]] = []  # e.g. a link forwarding events as STATUSTEXT

    # modules -------------------------------------------------------------
    def module(self, role: str) -> Any:
        try:
            return self.modules[role]
        except KeyError:
            raise MissingModule(f"this robot config has no '{role}' module; add "
                                f"'{role}: {{use: ...}}' under modules") from None

    def has(self, role: str) -> bool:
        return role in self.modules

    @property
    def pose(self) -> Pose:
        """The pose estimate (the odometer's)."""
        return self.module("odometer").pose

    def set_pose(self, pose: Pose) -> None:
        self.module("odometer").set_pose(pose)

    # motors ----------------------------------------------------------------
    def set_speeds(self, **speeds: float) -> None:
        """Motor speeds in °/s, applied by the control loop this cycle."""
        self.commands.update(speeds)

    def drive(self, left_dps: float, right_dps: float) -> None:
        self.commands["left"] = left_dps
        self.commands["right"] = right_dps

    def stop_motors(self) -> None:
        for m in MOTORS:
            self.commands[m] = 0.0

    def emergency_stop(self, reason: str) -> None:
        """Halt the tree and stop every motor within this control cycle."""
        if self.estop_reason is None:
            self.estop_reason = reason
            self.stop_motors()
            self.driver.stop_all()
            self.event("estop", reason=reason)

    def stop(self, reason: str) -> None:
        """End the run at the next cycle (a ground station's stop): motors stop, status FAILURE."""
        self.stop_motors()
        runner = getattr(self, "runner", None)
        if runner is not None:
            runner.request_stop(reason)
        else:
            self.emergency_stop(reason)

    def pause(self) -> None:
        """Hold still: the tree is not ticked and the motors stay stopped until resume()."""
        if not self.paused:
            self.paused = True
            self.event("paused")

    def resume(self) -> None:
        if self.paused:
            self.paused = False
            self.event("resumed")

    # events -----------------------------------------------------------------
    def event(self, kind: str, **data: Any) -> None:
        """Something worth a line in the trace (and a STATUSTEXT on a link)."""
        self._emit(kind, **data)
        for listener in self.listeners:
            listener(kind, **data)

    def record_localization(self, pose_est: Pose, corner: int) -> None:
        """Called by a localizer when it has set the field pose."""
        truth = self.driver.true_pose()
        self.localization = {"pose_est": pose_est.as_dict(), "corner": corner,
                             "pose_true": truth.as_dict() if truth else None,
                             "t": round(self.clock.now(), 6)}
        self.event("localized", **self.localization)
