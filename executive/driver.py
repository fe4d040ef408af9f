"""Running a hardware driver against a simulated world (`istallion sim --fake-sysfs`).

The driver contracts themselves are in `executive.roles` (`Driver`,
`SimulatedDriver`, `RunsOnSimulatedWorld`).
"""
from __future__ import annotations

from .errors import DriverError
from .frame import SensorFrame
from .geometry import Pose
from .roles import Driver, RunsOnSimulatedWorld, SimulatedDriver


class OnSimulatedWorld(SimulatedDriver):
    """A hardware driver run against a simulator's world.

    The hardware driver talks to its devices as on the robot (for the EV3: the
    real ev3dev2 classes reading and writing a sysfs tree); the simulator's
    world moves the motors and feeds the sensors behind those devices. Ground
    truth, events, stats and pictures come from the simulator.
    """

    NAME = "on-simulated-world"

    def __init__(self, hardware: Driver, world_driver: SimulatedDriver):
        super().__init__()
        if not isinstance(hardware, RunsOnSimulatedWorld):
            raise DriverError(f"the '{hardware.NAME}' driver cannot run against a simulated world")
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

    def true_pose(self) -> Pose:
        return self.world_driver.true_pose()

    def drain_events(self) -> list[dict]:
        return self.world_driver.drain_events()

    def stats(self) -> dict:
        return {**self.world_driver.stats(), **self.hardware.stats()}

    def map_hints(self) -> dict:
        return self.world_driver.map_hints()

    def start_pose(self) -> Pose | None:
        return self.world_driver.start_pose()

    def layout(self) -> dict:
        return self.world_driver.layout()

    def write_outputs(self, out_dir: str, history: dict) -> list[str]:
        return self.world_driver.write_outputs(out_dir, history)

    def close(self) -> None:
        try:
            self.hardware.close()
        finally:
            self.world_driver.close()
