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
from .robot import SensorFrame

MOTORS = ("left", "right", "m1", "m2")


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
