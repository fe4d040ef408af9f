"""Odometer services: the pose estimate from the drive-wheel tachometers."""
from __future__ import annotations

import math

from executive import Odometer, Pose, PortError, Setting

from .odometry_math import end_of_step_step, midpoint_step, tacho_to_cm


class PoseSetting(Setting):
    """A pose [x_cm, y_cm, theta_deg]: three finite numbers, checked with the config (FILE:LINE:COL)."""

    def coerce(self, value):
        value = super().coerce(value)
        if len(value) != 3 or any(isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v)
                                  for v in value):
            raise PortError(f"'{self.name}' must be [x_cm, y_cm, theta_deg], three finite numbers, got {value!r}")
        return [float(v) for v in value]


class MidpointOdometer(Odometer):
    NAME = "midpoint"
    DESCRIPTION = "integrates wheel travel with the midpoint heading (docs/conventions.md, Formulas)"
    SETTINGS = (PoseSetting("start_pose", "list", [0.0, 0.0, 0.0], "cm, cm, deg",
                            "pose before localization sets it"),)
    step = staticmethod(midpoint_step)

    def bind(self, robot) -> None:
        super().bind(robot)
        self.reset()

    def reset(self) -> None:
        x, y, t = (float(v) for v in self.settings["start_pose"])
        self._pose = Pose(x, y, t)
        self._last_left = self._last_right = None   # the previous tachos (two numbers: no tuple a cycle)
        self._travel_cm = 0.0

    @property
    def pose(self) -> Pose:
        return self._pose

    def set_pose(self, pose: Pose) -> None:
        self._pose = pose

    @property
    def travel_cm(self) -> float:
        return self._travel_cm

    def update(self, frame, now: float) -> None:
        tacho = frame.tacho_deg
        left, right = tacho.get("left"), tacho.get("right")
        if left is None or right is None:
            return
        last_left, last_right = self._last_left, self._last_right
        self._last_left, self._last_right = left, right
        if last_left is None:
            return
        dl_deg, dr_deg = left - last_left, right - last_right
        if dl_deg == 0 and dr_deg == 0:
            return
        g = self.robot.geometry
        wheel = g.wheel_diameter_cm
        dl = tacho_to_cm(dl_deg, wheel)
        dr = tacho_to_cm(dr_deg, wheel)
        p = self._pose
        x, y, t = self.step(p.x_cm, p.y_cm, p.theta_deg, dl, dr, g.wheelbase_cm)
        self._pose = Pose(x, y, t)
        self._travel_cm += (dl + dr) / 2.0


class EndOfStepOdometer(MidpointOdometer):
    NAME = "end_of_step"
    DESCRIPTION = "the original design's form: heading first, then move along it (for comparison)"
    step = staticmethod(end_of_step_step)
