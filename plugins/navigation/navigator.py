"""Navigator module `heading_hold`: turn on the spot by the minimal angle, then
drive to the point holding the heading (navigator_math.rotate_speeds /
drive_speeds).

The module is a factory of small controllers: `leg(start, target)` drives
one straight leg (a StraightLeg, executive.Leg), `turn(heading)` turns on the
spot (a SpotTurn, executive.Motion). Each controller keeps
its own state, so a behaviour that is preempted simply drops it.
Conventions (docs/conventions.md): cm, heading 0 = north, clockwise positive; wheel
speeds in °/s of the wheel, forward positive.
"""
from __future__ import annotations

import math

from executive import Leg, Motion, Navigator, Pose, Setting

from .navigator_math import (MIN_LEG_CM, NavigatorParams, drive_on_line, drive_speeds, heading_to, rotate_speeds,
                             turn_angle)
from .pathfinding_math import Point

TURN, DRIVE, DONE = "turn", "drive", "done"


class StraightLeg(Leg):
    """One straight leg: turn towards the target, then drive with heading hold.

    step(pose) -> (left_dps, right_dps, done). The leg starts with an
    on-the-spot turn only when the heading is off the leg by more than
    align_deg; once driving, drive_speeds holds the line (and turns on the
    spot by itself should the error ever exceed 90°).
    """

    def __init__(self, start: Point, target: Point, params: NavigatorParams, cruise_dps: float,
                 turn_dps: float, align_deg: float):
        self.start = (float(start[0]), float(start[1]))
        self.target = (float(target[0]), float(target[1]))
        self.params = params
        self.cruise_dps = cruise_dps
        self.turn_dps = turn_dps
        self.align_deg = align_deg
        self.phase: str | None = None  # decided at the first step, from the pose then
        self.heading = heading_to(*self.start, *self.target)
        # the line drive_speeds works out from start and target, once (None: a leg too short to have one)
        leg_x, leg_y = self.target[0] - self.start[0], self.target[1] - self.start[1]
        length = math.hypot(leg_x, leg_y)
        self._line = (leg_x / length, leg_y / length, length) if length >= MIN_LEG_CM else None

    @property
    def driving(self) -> bool:
        return self.phase == DRIVE

    def remaining_cm(self, pose: Pose) -> float:
        return math.hypot(self.target[0] - pose.x_cm, self.target[1] - pose.y_cm)

    def step(self, pose: Pose) -> tuple[float, float, bool]:
        if self.phase == DONE:
            return 0.0, 0.0, True
        if self.phase is None:
            close = self.remaining_cm(pose) <= self.params.tolerance_cm
            off = abs(turn_angle(pose.theta_deg, self.heading)) > self.align_deg
            self.phase = DONE if close else TURN if off else DRIVE
            if close:
                return 0.0, 0.0, True
        if self.phase == TURN:
            left, right, done = rotate_speeds(pose.theta_deg, self.heading, self.turn_dps, self.params)
            if not done:
                return left, right, False
            self.phase = DRIVE
        if self._line is None:
            left, right, done = drive_speeds(pose, self.start, self.target, self.cruise_dps, self.params)
        else:
            left, right, done = drive_on_line(pose, *self.start, *self._line, self.cruise_dps, self.params)
        if done:
            self.phase = DONE
        return left, right, done


class SpotTurn(Motion):
    """Turn on the spot to a heading: step(pose) -> (left_dps, right_dps, done)."""

    def __init__(self, heading_deg: float, params: NavigatorParams, turn_dps: float):
        self.heading = heading_deg
        self.params = params
        self.turn_dps = turn_dps

    def step(self, pose: Pose) -> tuple[float, float, bool]:
        return rotate_speeds(pose.theta_deg, self.heading, self.turn_dps, self.params)


class HeadingHoldNavigator(Navigator):
    NAME = "heading_hold"
    DESCRIPTION = ("turn on the spot by the minimal angle, then drive to the point steering at a "
                   "look-ahead point on the line (no atan bouncing)")
    _D = NavigatorParams()
    SETTINGS = (
        Setting("cruise_dps", "float", 300.0, "deg/s", "wheel speed on a straight leg", min=10.0, max=1050.0),
        Setting("turn_dps", "float", 200.0, "deg/s", "top wheel speed of an on-the-spot turn",
                min=10.0, max=1050.0),
        Setting("align_deg", "float", 5.0, "deg", "turn on the spot first when the heading is off the leg by "
                "more than this", min=0.0, max=90.0),
        Setting("tolerance_cm", "float", 0.25, "cm", "a leg is done this close to its end",
                min=0.01, max=10.0),
        Setting("lookahead_cm", "float", _D.lookahead_cm, "cm", "steer at a point this far ahead on the line",
                min=1.0, max=100.0),
        Setting("heading_gain_per_s", "float", _D.heading_gain_per_s, "1/s",
                "body turn rate per degree of heading error while driving", min=0.1, max=50.0),
        Setting("max_turn_rate_dps", "float", _D.max_turn_rate_dps, "deg/s", "body turn rate cap while driving",
                min=1.0, max=720.0),
        Setting("slow_radius_cm", "float", _D.slow_radius_cm, "cm",
                "slow down linearly over the last part of a leg",
                min=0.0, max=100.0),
        Setting("min_drive_dps", "float", _D.min_drive_dps, "deg/s", "floor of the slowed-down wheel speed",
                min=1.0, max=1050.0),
        Setting("rotate_tolerance_deg", "float", _D.rotate_tolerance_deg, "deg", "a turn is done this close",
                min=0.05, max=10.0),
        Setting("rotate_gain_per_s", "float", _D.rotate_gain_per_s, "1/s",
                "turn wheel speed per wheel degree still to turn", min=0.1, max=50.0),
        Setting("min_rotate_dps", "float", _D.min_rotate_dps, "deg/s", "floor of the turn wheel speed",
                min=1.0, max=1050.0),
    )
    _PARAM_NAMES = ("tolerance_cm", "lookahead_cm", "heading_gain_per_s", "max_turn_rate_dps",
                    "slow_radius_cm", "min_drive_dps", "rotate_tolerance_deg", "rotate_gain_per_s",
                    "min_rotate_dps")

    def __init__(self, **settings):
        super().__init__(**settings)
        self.params = NavigatorParams(**{k: self.settings[k] for k in self._PARAM_NAMES})

    def bind(self, robot) -> None:
        super().bind(robot)
        g = robot.geometry
        self.params = NavigatorParams(wheel_diameter_cm=g.wheel_diameter_cm, wheelbase_cm=g.wheelbase_cm,
                                      max_wheel_dps=g.max_motor_dps,
                                      **{k: self.settings[k] for k in self._PARAM_NAMES})

    def leg(self, start: Point, target: Point) -> StraightLeg:
        return StraightLeg(start, target, self.params, self.settings["cruise_dps"], self.settings["turn_dps"],
                   self.settings["align_deg"])

    def turn(self, heading_deg: float) -> SpotTurn:
        return SpotTurn(heading_deg, self.params, self.settings["turn_dps"])
