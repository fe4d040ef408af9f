"""A tiny exact kinematic model of a differential-drive robot, for tests only.

Independent of the code under test: wheel speeds held constant over a step
move the robot on an exact circular arc (or a straight line).
"""
from __future__ import annotations

import math

from executive import Pose, wrap360


def wheel_dps_to_cm_s(dps: float, wheel_diameter_cm: float) -> float:
    return dps / 360.0 * math.pi * wheel_diameter_cm


def step(pose: Pose, left_dps: float, right_dps: float, dt: float,
         wheel_diameter_cm: float = 5.6, wheelbase_cm: float = 15.0) -> Pose:
    """Pose after dt seconds at constant wheel speeds (exact arc)."""
    v_left = wheel_dps_to_cm_s(left_dps, wheel_diameter_cm)
    v_right = wheel_dps_to_cm_s(right_dps, wheel_diameter_cm)
    v = 0.5 * (v_left + v_right)
    omega = (v_left - v_right) / wheelbase_cm  # rad/s, clockwise positive
    t0 = math.radians(pose.theta_deg)
    t1 = t0 + omega * dt
    if abs(omega) < 1e-12:
        x = pose.x_cm + v * dt * math.sin(t0)
        y = pose.y_cm + v * dt * math.cos(t0)
    else:
        # Heading t moves along (sin t, cos t); integrate over t from t0 to t1.
        radius = v / omega
        x = pose.x_cm + radius * (math.cos(t0) - math.cos(t1))
        y = pose.y_cm + radius * (math.sin(t1) - math.sin(t0))
    return Pose(x, y, wrap360(math.degrees(t1)))
