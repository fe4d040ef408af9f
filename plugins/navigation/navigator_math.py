"""Navigator control law (seed design: Navigator), as pure functions.

Conventions (docs/conventions.md): centimetres; heading in degrees, 0 = +y (north),
clockwise positive. Wheel speeds are degrees per second of the wheel,
forward positive; the left wheel faster than the right turns the robot
clockwise (heading increases), as in the odometry Δθ = (dL − dR)/b.

The seed design steered on atan((b−y)/(a−x)), which jumps between ±90° when
the robot drives along the x axis ("bouncing"). Here the heading comes from
atan2(dx, dy) (executive.geometry.bearing_deg) and the steering aims at a
look-ahead point on the start→target line, so the aim moves smoothly with
the cross-track error and stays bounded right up to the target.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from executive import Pose, bearing_deg, wrap180

# A leg shorter than this is treated as having no direction.
MIN_LEG_CM = 1e-9


def heading_to(x: float, y: float, tx: float, ty: float) -> float:
    """Heading in [0, 360) that points from (x, y) at (tx, ty)."""
    return bearing_deg(tx - x, ty - y)


def turn_angle(current_deg: float, target_deg: float) -> float:
    """Minimal signed turn from current to target heading, in (−180, 180].

    Positive turns clockwise. An exact half turn is +180 (clockwise).
    """
    return wrap180(target_deg - current_deg)


@dataclass(frozen=True)
class NavigatorParams:
    """Settings of the drive and rotate laws (all configurable).

    Steering: while driving, the body turn rate is heading_gain_per_s times
    the heading error to a look-ahead point lookahead_cm ahead on the line.
    Linearised, the cross-track error c obeys c'' + k c' + (k v / L) c = 0,
    damping ratio sqrt(k L / v) / 2: k = 4 /s, L = 15 cm is critically
    damped near v = 15 cm/s (≈ 300 °/s of a 5.6 cm wheel) and overdamped
    below, so there is no need for a derivative term.
    """

    wheel_diameter_cm: float = 5.6
    wheelbase_cm: float = 15.0
    max_wheel_dps: float = 1050.0
    # drive
    tolerance_cm: float = 0.5
    lookahead_cm: float = 15.0
    heading_gain_per_s: float = 4.0
    max_turn_rate_dps: float = 120.0  # body turn rate cap while driving
    slow_radius_cm: float = 10.0      # linear slow-down over the last part of a leg
    min_drive_dps: float = 60.0       # floor of the slowed-down wheel speed
    # rotate in place
    rotate_tolerance_deg: float = 0.5
    rotate_gain_per_s: float = 3.0    # wheel speed = gain × wheel degrees still to turn
    min_rotate_dps: float = 40.0


def _body_to_wheel_deg(body_deg: float, params: NavigatorParams) -> float:
    """Wheel rotation (each side, opposite senses) for a body rotation.

    An in-place turn of Δθ moves each wheel Δθ·b/2 along its arc, which is
    Δθ·b/D degrees of a wheel of diameter D; the same ratio turns a body
    turn rate (°/s) into a wheel speed difference (°/s).
    """
    return body_deg * params.wheelbase_cm / params.wheel_diameter_cm


def _limit(left: float, right: float, max_dps: float) -> tuple[float, float]:
    """Scale both wheels down together so neither exceeds max_dps (keeps the curvature)."""
    a, b = abs(left), abs(right)
    peak = b if b > a else a   # max(a, b) (see drive_on_line)
    if peak <= max_dps:
        return left, right
    scale = max_dps / peak
    return left * scale, right * scale


def drive_speeds(pose: Pose, start: tuple[float, float], target: tuple[float, float],
                 cruise_dps: float, params: NavigatorParams = NavigatorParams()
                 ) -> tuple[float, float, bool]:
    """Wheel speeds (left_dps, right_dps, done) to drive the start→target leg.

    The robot steers at a point lookahead_cm ahead of its projection on the
    line (the line extended past the target, so the aim stays smooth at the
    end); the forward speed falls linearly within slow_radius_cm of the
    target (not below min_drive_dps) and by cos(heading error), reaching zero
    — a turn on the spot — at 90° or more. done (with zero speeds) once the
    remaining distance along the leg is ≤ tolerance_cm, which includes having
    passed the target. A leg with start == target is driven from the pose.
    """
    tx, ty = target
    sx, sy = start
    leg_x, leg_y = tx - sx, ty - sy
    length = math.hypot(leg_x, leg_y)
    if length < MIN_LEG_CM:
        sx, sy = pose.x_cm, pose.y_cm
        leg_x, leg_y = tx - sx, ty - sy
        length = math.hypot(leg_x, leg_y)
        if length <= params.tolerance_cm:
            return 0.0, 0.0, True
    return drive_on_line(pose, sx, sy, leg_x / length, leg_y / length, length, cruise_dps, params)


def drive_on_line(pose: Pose, sx: float, sy: float, ux: float, uy: float, length: float, cruise_dps: float,
                  params: NavigatorParams) -> tuple[float, float, bool]:
    """drive_speeds on a leg given by its start, unit direction and length (length >= MIN_LEG_CM):
    a controller driving one leg works these out once (navigator.StraightLeg)."""
    along = (pose.x_cm - sx) * ux + (pose.y_cm - sy) * uy
    remaining = length - along
    if remaining <= params.tolerance_cm:
        return 0.0, 0.0, True

    look = along + params.lookahead_cm
    # heading_to the look-ahead point and turn_angle to it, a call level less each (this runs every tick)
    aim = bearing_deg(sx + look * ux - pose.x_cm, sy + look * uy - pose.y_cm)
    error = wrap180(aim - pose.theta_deg)

    # This runs every tick, and the builtins min() and max() cost more than the rest of it: they are
    # written out as `b if b < a else a` (min(a, b)) and `b if b > a else a` (max(a, b)), which give
    # the builtins' result exactly (a on a tie, as they do).
    cap = params.max_turn_rate_dps
    turn_rate = params.heading_gain_per_s * error
    turn_rate = turn_rate if turn_rate < cap else cap          # min(cap, rate)
    turn_rate = turn_rate if turn_rate > -cap else -cap        # max(-cap, that)
    turn_dps = _body_to_wheel_deg(turn_rate, params)

    slowed = cruise_dps * remaining / params.slow_radius_cm
    slowed = slowed if slowed > params.min_drive_dps else params.min_drive_dps   # max(min_drive_dps, slowed)
    alignment = math.cos(math.radians(error))
    forward = ((slowed if slowed < cruise_dps else cruise_dps)                   # min(cruise_dps, slowed)
               * (alignment if alignment > 0.0 else 0.0))                          # max(0.0, alignment)

    left, right = _limit(forward + turn_dps, forward - turn_dps, params.max_wheel_dps)
    return left, right, False


def rotate_speeds(current_deg: float, target_deg: float, max_dps: float,
                  params: NavigatorParams = NavigatorParams()) -> tuple[float, float, bool]:
    """Wheel speeds (left_dps, right_dps, done) to turn on the spot to a heading.

    Turns the minimal way (clockwise: left forward, right backward). Each
    wheel's speed is rotate_gain_per_s × the wheel degrees still to go,
    clamped to [min_rotate_dps, max_dps], so the turn slows exponentially
    into the target. done (with zero speeds) within rotate_tolerance_deg.
    """
    error = turn_angle(current_deg, target_deg)
    if abs(error) <= params.rotate_tolerance_deg:
        return 0.0, 0.0, True
    wheel_to_go = _body_to_wheel_deg(abs(error), params)
    speed = min(max_dps, max(params.min_rotate_dps, params.rotate_gain_per_s * wheel_to_go))
    speed = min(speed, params.max_wheel_dps)
    sign = 1.0 if error > 0.0 else -1.0
    return sign * speed, -sign * speed, False
