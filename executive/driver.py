"""The driver interface: what the control loop needs from a robot or a simulator.

Drivers know nothing of behaviours. Motors are named `left`, `right` (drive)
and `m1`, `m2` (launcher: m1 loads counter-clockwise / fires clockwise,
m2 cocks). Speeds are degrees per second of the motor shaft; positive turns
the wheel forward (for m1, positive is clockwise).
"""
from __future__ import annotations

from typing import ClassVar

from .geometry import Pose
from .modules import Module
from .robot import MOTORS, SensorFrame


class Driver(Module):
    ROLE: ClassVar[str] = "driver"
    # True when the driver owns the clock (a simulator advanced by the loop)
    SIMULATED: ClassVar[bool] = False

    def start(self) -> None:
        """Open the devices; raise DriverError naming the port on a problem."""

    def read(self) -> SensorFrame:
        """Latest sensor values and tachometer counts."""
        raise NotImplementedError

    def command(self, speeds: dict[str, float]) -> None:
        """Set motor speeds (°/s); a motor not named keeps its last command."""
        raise NotImplementedError

    def advance(self, dt: float) -> None:
        """Simulators step the world by dt; real drivers do nothing."""

    def stop_all(self) -> None:
        """Stop every motor now. Must be safe to call at any time, repeatedly."""
        raise NotImplementedError

    def true_pose(self) -> Pose | None:
        """Ground truth where it is known (simulation), else None."""
        return None

    def drain_events(self) -> list[dict]:
        """Events since the last call (collision, shot, hit), for the trace."""
        return []

    def stats(self) -> dict:
        """Counts for the summary: shots, hits, collisions."""
        return {}

    def map_hints(self) -> dict:
        """Blackboard defaults the world knows (a simulator's field): start corner, size…"""
        return {}

    def write_outputs(self, out_dir: str, history: dict) -> list[str]:
        """Write driver-specific outputs (a simulator's trajectory.png); returns paths."""
        return []

    # -- simulated hardware (`istallion sim --fake-sysfs`) -----------------------
    def simulated_world(self):
        """A simulator's world object (set_motor_speed, step, tacho_deg, ultrasonic_cm,
        colour, true_pose), for hardware drivers tested against it; else None."""
        return None

    def attach_simulated_world(self, world) -> None:
        """Hardware drivers that can run against a simulated device tree accept
        the world here before start(); advance(dt) then moves it."""
        raise NotImplementedError(f"the '{self.NAME}' driver cannot run against a simulated world")


class OnSimulatedWorld(Driver):
    """A hardware driver run against a simulated world (`istallion sim --fake-sysfs`).

    The hardware driver talks to its devices as on the robot (for the EV3: the
    real ev3dev2 classes reading and writing a sysfs tree); the simulator's
    world moves the motors and feeds the sensors behind those devices. Ground
    truth, events, stats and pictures come from the simulator.
    """

    NAME = "on-simulated-world"
    SIMULATED = True

    def __init__(self, hardware: Driver, world_driver: Driver):
        super().__init__()
        self.hardware = hardware
        self.world_driver = world_driver

    def bind(self, robot) -> None:
        super().bind(robot)
        self.world_driver.bind(robot)
        self.hardware.bind(robot)

    def start(self) -> None:
        self.world_driver.start()
        self.hardware.attach_simulated_world(self.world_driver.simulated_world())
        self.hardware.start()

    def read(self) -> SensorFrame:
        return self.hardware.read()

    def command(self, speeds: dict[str, float]) -> None:
        self.hardware.command(speeds)

    def advance(self, dt: float) -> None:
        self.hardware.advance(dt)

    def stop_all(self) -> None:
        try:
            self.hardware.stop_all()
        finally:
            self.world_driver.stop_all()

    def true_pose(self) -> Pose | None:
        return self.world_driver.true_pose()

    def drain_events(self) -> list[dict]:
        return self.world_driver.drain_events()

    def stats(self) -> dict:
        return {**self.world_driver.stats(), **self.hardware.stats()}

    def map_hints(self) -> dict:
        return self.world_driver.map_hints()

    def write_outputs(self, out_dir: str, history: dict) -> list[str]:
        return self.world_driver.write_outputs(out_dir, history)

    def close(self) -> None:
        try:
            self.hardware.close()
        finally:
            self.world_driver.close()
