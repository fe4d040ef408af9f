"""Motions of the localization routines, as generators that yield once per tick.

A routine is a generator: it sets the motor speeds, yields (the tree
ticks on), and looks again when resumed. `yield from mover.turn_to(90)`
reads like a blocking call but never blocks. Every motion has a deadline on
the executive clock and raises LocalizationError when it passes, so a
routine never hangs. Headings and positions are the odometer's, in whatever
frame it is in (the routines work in the corner-local frame).
"""
from __future__ import annotations

import math
from typing import Callable, Optional

from executive import LocalizationError, Routine, bearing_deg, wrap180


def body_rate_to_wheel_dps(rate_dps: float, wheelbase_cm: float, wheel_diameter_cm: float) -> float:
    """Wheel speed that turns the robot in place at rate_dps (each wheel rolls rate*b/2)."""
    return rate_dps * wheelbase_cm / wheel_diameter_cm


def speed_to_wheel_dps(speed_cms: float, wheel_diameter_cm: float) -> float:
    """Wheel speed that rolls the robot at speed_cms."""
    return speed_cms * 360.0 / (math.pi * wheel_diameter_cm)


def along_track_remaining(x: float, y: float, tx: float, ty: float, ux: float, uy: float) -> float:
    """How far the target still is along the unit direction (ux, uy)."""
    return (tx - x) * ux + (ty - y) * uy


class Mover:
    """Turning and driving on the odometer for one robot."""

    TURN_GAIN_PER_S = 3.0     # body turn rate per degree of heading error
    DRIVE_GAIN_PER_S = 2.0    # speed per cm of distance left
    STEER_GAIN_PER_S = 3.0
    MIN_TURN_DPS = 4.0        # slowest body turn rate (the last degree)
    MIN_SPEED_CMS = 1.5

    def __init__(self, robot, turn_rate_dps: float = 90.0, drive_speed_cms: float = 10.0):
        self.robot = robot
        self.turn_rate_dps = turn_rate_dps
        self.drive_speed_cms = drive_speed_cms
        g = robot.geometry
        self._b, self._d = g.wheelbase_cm, g.wheel_diameter_cm
        self._max_wheel = g.max_motor_dps

    # -- motor commands ----------------------------------------------------
    def spin(self, rate_dps: float) -> None:
        """Turn in place at rate_dps (clockwise positive)."""
        w = body_rate_to_wheel_dps(rate_dps, self._b, self._d)
        w = max(-self._max_wheel, min(self._max_wheel, w))
        self.robot.drive(w, -w)

    def stop(self) -> None:
        self.robot.drive(0.0, 0.0)

    def _deadline(self, seconds: float) -> float:
        return self.robot.clock.now() + seconds

    def _check(self, deadline: float, what: str) -> None:
        if self.robot.clock.now() > deadline:
            self.stop()
            raise LocalizationError(f"{what} did not finish in time (executive clock)")

    # -- motions -----------------------------------------------------------
    def wait(self, seconds: float) -> Routine:
        until = self.robot.clock.now() + seconds
        while self.robot.clock.now() < until - 1e-9:
            yield

    def spin_until(self, rate_dps: float, found: Callable[[], Optional[object]],
                   turned: Callable[[], float], max_deg: float, what: str) -> Routine:
        """Spin at rate_dps until found() gives a result; fail after max_deg of turn.

        found() and turned() read the per-cycle records of the caller.
        """
        deadline = self._deadline(2.0 * max_deg / abs(rate_dps) + 3.0)
        while True:
            result = found()
            if result is not None:
                self.stop()
                return result
            if abs(turned()) > max_deg:
                self.stop()
                raise LocalizationError(what)
            self._check(deadline, what)
            self.spin(rate_dps)
            yield

    def turn_to(self, target_deg: float, tolerance_deg: float = 0.5) -> Routine:
        """Turn in place to the odometer heading target_deg (the short way)."""
        limit = max(3.0, 4.0 * 180.0 / self.turn_rate_dps + 2.0)
        deadline = self._deadline(limit)
        settled = 0
        while True:
            error = wrap180(target_deg - self.robot.pose.theta_deg)
            if abs(error) <= tolerance_deg:
                self.stop()
                settled += 1
                if settled >= 2:   # still there once the wheels have stopped
                    return error
            else:
                settled = 0
                rate = max(self.MIN_TURN_DPS, min(self.turn_rate_dps, self.TURN_GAIN_PER_S * abs(error)))
                self.spin(math.copysign(rate, error))
            self._check(deadline, f"turn to {target_deg:.1f}°")
            yield

    def drive_to(self, tx: float, ty: float, tolerance_cm: float = 0.3) -> Routine:
        """Turn toward (tx, ty), then drive there straight, steering on the odometer."""
        p = self.robot.pose
        dist = math.hypot(tx - p.x_cm, ty - p.y_cm)
        if dist <= tolerance_cm:
            return 0.0
        heading = bearing_deg(tx - p.x_cm, ty - p.y_cm)
        yield from self.turn_to(heading, tolerance_deg=1.0)
        rad = math.radians(heading)
        ux, uy = math.sin(rad), math.cos(rad)
        deadline = self._deadline(3.0 * dist / self.drive_speed_cms + 3.0)
        while True:
            p = self.robot.pose
            left = along_track_remaining(p.x_cm, p.y_cm, tx, ty, ux, uy)
            if left <= tolerance_cm:
                self.stop()
                return left
            speed = max(self.MIN_SPEED_CMS, min(self.drive_speed_cms, self.DRIVE_GAIN_PER_S * left))
            aim = bearing_deg(tx - p.x_cm, ty - p.y_cm) if left > 2.0 else heading
            turn = self.STEER_GAIN_PER_S * wrap180(aim - p.theta_deg)
            w = speed_to_wheel_dps(speed, self._d)
            dw = body_rate_to_wheel_dps(turn, self._b, self._d)
            self.robot.drive(w + dw, w - dw)
            self._check(deadline, f"drive to ({tx:.1f}, {ty:.1f}) cm")
            yield
