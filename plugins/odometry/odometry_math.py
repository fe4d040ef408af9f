"""Dead-reckoning step of a differential-drive robot (docs/conventions.md, Formulas).

Conventions (docs/conventions.md): centimetres; heading in degrees, 0 = +y (north),
clockwise positive, in [0, 360). d_left / d_right are the distances the
left / right wheel rolled during the step (forward positive), so a robot
whose left wheel rolls further turns clockwise.
"""
from __future__ import annotations

import math

from executive import advance, wrap360


def _travel_and_turn(d_left: float, d_right: float, wheelbase: float) -> tuple[float, float]:
    """Centre travel d (cm) and heading change (degrees, clockwise positive)."""
    if wheelbase <= 0.0:
        raise ValueError(f"wheelbase must be > 0 cm, got {wheelbase}")
    d = 0.5 * (d_left + d_right)
    # (dL - dR)/b is an angle in radians; the design's sin() around it is wrong.
    dtheta_deg = math.degrees((d_left - d_right) / wheelbase)
    return d, dtheta_deg


def midpoint_step(x: float, y: float, theta_deg: float,
                  d_left: float, d_right: float, wheelbase: float) -> tuple[float, float, float]:
    """One odometry step with the midpoint rule (docs/conventions.md, Formulas).

    d = (dL+dR)/2, dtheta = (dL-dR)/b; the centre moves d along the mean
    heading theta + dtheta/2 and the heading becomes theta + dtheta.
    For a constant-curvature step the position error is d*(1 - sinc(dtheta/2)),
    second order in dtheta. Returns (x, y, theta) with theta in [0, 360).
    """
    d, dtheta = _travel_and_turn(d_left, d_right, wheelbase)
    nx, ny = advance(x, y, theta_deg + 0.5 * dtheta, d)
    return nx, ny, wrap360(theta_deg + dtheta)


def end_of_step_step(x: float, y: float, theta_deg: float,
                     d_left: float, d_right: float, wheelbase: float) -> tuple[float, float, float]:
    """One odometry step in the original design's form, kept for comparison.

    theta_new = theta + dtheta first, then the centre moves d along theta_new
    (the design's end-of-step heading, without its sin() around dtheta).
    Its position error is first order in dtheta: prefer midpoint_step.
    """
    d, dtheta = _travel_and_turn(d_left, d_right, wheelbase)
    theta_new = theta_deg + dtheta
    nx, ny = advance(x, y, theta_new, d)
    return nx, ny, wrap360(theta_new)


def tacho_to_cm(delta_deg: float, wheel_diameter_cm: float) -> float:
    """Distance rolled by a wheel that turned delta_deg degrees (signed)."""
    if wheel_diameter_cm <= 0.0:
        raise ValueError(f"wheel diameter must be > 0 cm, got {wheel_diameter_cm}")
    return delta_deg / 360.0 * math.pi * wheel_diameter_cm
