"""Wheel-angle targets for primitive motions (pure)."""
from __future__ import annotations

import math


def wheel_deg_for_distance(distance_cm: float, wheel_diameter_cm: float) -> float:
    """Wheel rotation (degrees) that rolls the wheel `distance_cm`."""
    return distance_cm / (math.pi * wheel_diameter_cm) * 360.0


def wheel_deg_for_rotation(angle_deg: float, wheelbase_cm: float, wheel_diameter_cm: float) -> float:
    """Each wheel's rotation (degrees, left forward for clockwise) to turn in place by angle_deg."""
    arc = math.radians(angle_deg) * wheelbase_cm / 2.0
    return wheel_deg_for_distance(arc, wheel_diameter_cm)


def ramp_speed(remaining_deg: float, cruise_dps: float, min_dps: float = 40.0, gain: float = 4.0) -> float:
    """Speed that slows down near the goal: proportional to what is left, within [min, cruise]."""
    return max(min_dps, min(cruise_dps, gain * abs(remaining_deg)))
