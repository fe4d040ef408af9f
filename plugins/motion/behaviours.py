"""drive / rotate / stop: open-loop on the wheel tachometers, any driver."""
from __future__ import annotations

from executive import Behaviour, Port, Status

from .motion_math import ramp_speed, wheel_deg_for_distance, wheel_deg_for_rotation

# the Status members, looked up once: Status.X goes through the enum machinery (~0.5 us) each time,
# and several of these run every tick (issue 17)
RUNNING, SUCCESS = Status.RUNNING, Status.SUCCESS

TOLERANCE_DEG = 1.0  # one tachometer count


class _WheelMove(Behaviour):
    """Turns both wheels by given angles (signs per wheel), then stops."""

    def targets(self) -> tuple[float, float]:
        raise NotImplementedError

    def initialise(self) -> None:
        tacho = self.robot.frame.tacho_deg
        self.start = (tacho.get("left", 0), tacho.get("right", 0))
        self.goal = self.targets()

    def update(self) -> Status:
        tacho = self.robot.frame.tacho_deg
        done_l = tacho.get("left", 0) - self.start[0]
        done_r = tacho.get("right", 0) - self.start[1]
        rem_l, rem_r = self.goal[0] - done_l, self.goal[1] - done_r
        if abs(rem_l) <= TOLERANCE_DEG and abs(rem_r) <= TOLERANCE_DEG:
            self.robot.drive(0.0, 0.0)
            return SUCCESS
        cruise = self.param("speed_dps")
        # both wheels share one speed so the motion stays straight (or in place)
        speed = ramp_speed(max(abs(rem_l), abs(rem_r)), cruise)
        self.robot.drive(_toward(rem_l, speed), _toward(rem_r, speed))
        self.feedback_message = f"{max(abs(rem_l), abs(rem_r)):.0f}° of wheel left"
        return RUNNING

    def terminate(self, new_status: Status) -> None:
        if self.robot is not None:
            self.robot.drive(0.0, 0.0)


def _toward(remaining: float, speed: float) -> float:
    if abs(remaining) <= TOLERANCE_DEG:
        return 0.0
    return speed if remaining > 0 else -speed


SPEED = Port("speed_dps", "float", 360.0, "deg/s", "wheel speed", min=1.0, max=1050.0)


class Drive(_WheelMove):
    TYPE = "drive"
    DESCRIPTION = "drive straight by a distance (negative: backwards), by the wheel tachometers"
    PORTS = (Port("distance_cm", "float", description="distance to drive", unit="cm"), SPEED)

    def targets(self):
        deg = wheel_deg_for_distance(self.param("distance_cm"), self.robot.geometry.wheel_diameter_cm)
        return deg, deg


class Rotate(_WheelMove):
    TYPE = "rotate"
    DESCRIPTION = "turn in place by an angle (clockwise positive), by the wheel tachometers"
    PORTS = (Port("angle_deg", "float", description="angle to turn, clockwise positive", unit="deg"),
             Port("speed_dps", "float", 180.0, "deg/s", "wheel speed", min=1.0, max=1050.0))

    def targets(self):
        g = self.robot.geometry
        deg = wheel_deg_for_rotation(self.param("angle_deg"), g.wheelbase_cm, g.wheel_diameter_cm)
        return deg, -deg


class Stop(Behaviour):
    TYPE = "stop"
    DESCRIPTION = "stop every motor; succeeds at once"

    def update(self) -> Status:
        self.robot.stop_motors()
        return SUCCESS
