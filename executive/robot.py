"""The robot as behaviours see it: its driver, its modules, its clock.

Behaviours receive the Robot in `setup(robot=...)`; nothing is global, so two
runs (or two tests) never share state.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import Any, Callable

from .clock import Clock
from .errors import IStallionError
from .frame import MOTORS, SensorFrame
from .geometry import Pose
from .modules import Module
from .roles import Driver, SimulatedDriver


@dataclass(frozen=True)
class Geometry:
    """Nominal robot geometry (what the software believes), centimetres."""

    wheel_diameter_cm: float = 5.6
    wheelbase_cm: float = 15.0
    ultrasonic_offset_cm: float = 8.0       # ahead of the axle centre
    colour_behind_cm: float = 5.0           # colour sensors behind the axle
    colour_separation_cm: float = 12.0      # lateral distance between the two
    max_motor_dps: float = 1050.0


def _print_warning(message: str) -> None:
    print(f"istallion: warning: {message}", file=sys.stderr)


class MissingModule(IStallionError):
    pass


class Robot:
    """The robot as behaviours and modules see it, for one run.

    It holds the driver, one module per role of the config, the executive
    clock and the nominal geometry. Behaviours set motor speeds on it
    (`drive`, `set_speeds`); the control loop applies them once per cycle.
    `pause`, `resume`, `stop` and `emergency_stop` are how a link or a
    behaviour asks the loop to hold or end the run; the loop polls
    `estop_reason` and `stop_request` every cycle. `event` writes a line to
    the trace and tells the listeners (a link forwards events as STATUSTEXT).
    """

    def __init__(self, driver: Driver, modules: dict[str, Module], clock: Clock,
                 geometry: Geometry | None = None, emit: Callable[..., None] | None = None,
                 warn: Callable[[str], None] | None = None):
        self.driver = driver
        # the simulator behind the driver, where there is one: ground truth
        self.simulator: SimulatedDriver | None = driver if isinstance(driver, SimulatedDriver) else None
        self.modules = dict(modules)
        self.modules["driver"] = driver
        self.clock = clock
        self.geometry = geometry or Geometry()
        self.frame = SensorFrame()
        self.commands: dict[str, float] = {}
        self.localization: dict | None = None
        self.results: dict[str, Any] = {}  # name -> a result for the summary (`report`)
        self.paused = False
        self.estop_reason: str | None = None
        self.stop_request: str | None = None
        self._emit = emit or (lambda kind, **data: None)
        self._warn = warn or _print_warning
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
        odometer = self.modules.get("odometer")   # every tick: the short way first
        return (odometer if odometer is not None else self.module("odometer")).pose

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
        if self.stop_request is None:
            self.stop_request = reason

    def pause(self) -> None:
        """Hold still: the tree is not ticked and the motors stay stopped until resume()."""
        if not self.paused:
            self.paused = True
            self.event("paused")

    def resume(self) -> None:
        if self.paused:
            self.paused = False
            self.event("resumed")

    def true_pose(self) -> Pose | None:
        """Ground truth where a simulator knows it, else None."""
        return self.simulator.true_pose() if self.simulator is not None else None

    # events -----------------------------------------------------------------
    def event(self, kind: str, **data: Any) -> None:
        """Something worth a line in the trace (and a STATUSTEXT on a link)."""
        self._emit(kind, **data)
        for listener in self.listeners:
            listener(kind, **data)

    def warn(self, message: str, **data: Any) -> None:
        """Something the operator should know at once: a `warning` line in the trace
        (with the data) and one line on stderr."""
        self.event("warning", message=message, **data)
        self._warn(message)

    def report(self, name: str, value: Any) -> None:
        """A result for the run's summary (summary.json `results`, e.g. a benchmark's
        figures); the last value reported under a name wins. Plain JSON data only."""
        self.results[name] = value

    def record_localization(self, pose_est: Pose, corner: int) -> None:
        """Called by a localizer when it has set the field pose."""
        truth = self.true_pose()
        self.localization = {"pose_est": pose_est.as_dict(), "corner": corner,
                             "pose_true": truth.as_dict() if truth else None,
                             "t": round(self.clock.now(), 6)}
        self.event("localized", **self.localization)
