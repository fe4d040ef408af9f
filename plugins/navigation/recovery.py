"""Noticing a collision the ultrasonic never saw, and recovering from it.

An obstacle that clips the robot's side (outside the ultrasonic cone) holds
or turns the robot while the wheels keep turning: the pose estimate, made
from the tachometers, runs on. The ultrasonic then disagrees with the
estimate: it reads farther than the field's walls allow from the pose the
robot believes (an unknown obstacle can only make an echo shorter, never
longer). WallCheck notices that; the pilot then runs a Recovery: back off,
re-localize on two gridlines (the colour sensors' crossing times), mark the
obstacle where the corrected pose says it was, and re-plan.

Pure functions and small state machines; the pilot feeds them.
"""
from __future__ import annotations

import math
from typing import Optional

from executive import (LocalizationError, Pose, advance, centre_across_line, colour_sensor_position, turn_about,
                       wrap180)



def wall_range_cm(x: float, y: float, theta_deg: float, size_cm: tuple[float, float]) -> float:
    """Distance from (x, y) along the heading to the field's walls; 0 off the field."""
    w, h = size_cm
    if not (0.0 <= x <= w and 0.0 <= y <= h):
        return 0.0
    t = math.radians(theta_deg)
    ux, uy = math.sin(t), math.cos(t)
    reach = math.inf   # one of ux, uy is at least 0.7 in size
    if abs(ux) > 1e-12:
        reach = ((w - x) if ux > 0.0 else -x) / ux
    if abs(uy) > 1e-12:
        along_y = ((h - y) if uy > 0.0 else -y) / uy
        if along_y < reach:
            reach = along_y
    return reach


class WallCheck:
    """Echoes farther than the walls allow from the estimated pose: the estimate is wrong.

    push(pose, echo_cm, size_cm) with each valid echo while driving; True
    once `count` echoes in a row read more than margin_cm beyond the wall
    straight ahead of the sensor (sensor_offset_cm ahead of the axle). The
    nearest echo across the cone can never be farther than the wall on its
    axis, so a correct estimate never trips it; an echo within the margin
    clears the run.
    """

    def __init__(self, margin_cm: float = 8.0, count: int = 3, sensor_offset_cm: float = 8.0):
        self.margin_cm, self.count, self.sensor_offset_cm = margin_cm, count, sensor_offset_cm
        self.run = 0
        self.last: Optional[tuple[float, float]] = None   # (echo, wall) of the last push

    def reset(self) -> None:
        self.run, self.last = 0, None

    def push(self, pose: Pose, echo_cm: Optional[float], size_cm: tuple[float, float]) -> bool:
        if echo_cm is None or self.margin_cm <= 0.0:
            return False
        sx, sy = advance(pose.x_cm, pose.y_cm, pose.theta_deg, self.sensor_offset_cm)
        wall = wall_range_cm(sx, sy, pose.theta_deg, size_cm)
        self.last = (echo_cm, wall)
        self.run = self.run + 1 if echo_cm > wall + self.margin_cm else 0
        return self.run >= self.count


def corrected(pose: Pose, before: Pose, after: Pose) -> Pose:
    """Where `pose` (an estimate in the frame the odometer had before a re-localization)
    truly was: the correction that took `before` to `after`, applied to it."""
    x, y = turn_about(pose.x_cm, pose.y_cm, before.x_cm, before.y_cm, after.theta_deg - before.theta_deg)
    return Pose(x + (after.x_cm - before.x_cm), y + (after.y_cm - before.y_cm),
                (pose.theta_deg + after.theta_deg - before.theta_deg) % 360.0)


def line_heading(ds_cm: float, separation_cm: float, theta_est_deg: float, line_axis: str) -> float:
    """The true heading from one gridline crossed driving backwards: ds_cm is the travel from
    the left colour sensor's crossing to the right one's; line_axis "x" for a line x = const,
    "y" for y = const; theta_est_deg (the estimate) only picks the side of the line normal.

    Sensors at c − b·f ∓ (s/2)·r (f forward, r to the right): backing along −f, the right
    sensor crosses x = X after s·cot θ more travel than the left one (y = Y: −s·tan θ).
    """
    t = math.radians(theta_est_deg)
    if line_axis == "x":
        sgn = 1.0 if math.sin(t) >= 0.0 else -1.0
        return math.degrees(math.atan2(separation_cm * sgn, ds_cm * sgn)) % 360.0
    sgn = 1.0 if math.cos(t) >= 0.0 else -1.0
    return math.degrees(math.atan2(-ds_cm * sgn, separation_cm * sgn)) % 360.0


def same_line(left: list[float], right: list[float], separation_cm: float) -> Optional[tuple[float, float]]:
    """The first (left, right) pair of crossing travels close enough to be one line: the sensors
    separation_cm apart cross one line within that much travel while the heading is within 45°."""
    for sl in left:
        for sr in right:
            if abs(sr - sl) <= separation_cm:
                return sl, sr
    return None


def _interpolate(track: list[tuple[float, float]], t: float) -> float:
    """The travel at time t from (time, travel) samples."""
    for (t0, s0), (t1, s1) in zip(track, track[1:]):
        if t0 <= t <= t1:
            return s0 if t1 == t0 else s0 + (s1 - s0) * (t - t0) / (t1 - t0)
    return track[0][1] if t < track[0][0] else track[-1][1]


PAUSE_OWNER = "recovery"


def release_corrector(robot) -> None:
    """Resume the odometry corrector a recovery paused (also one whose trip was dropped mid-way)."""
    if robot is not None and robot.has("odometry_corrector"):
        robot.module("odometry_corrector").resume(PAUSE_OWNER)


class _Wheels:
    """The robot as a routine sees it, its wheel commands kept for the trip to return."""

    def __init__(self, robot):
        self._robot = robot
        self.speeds = (0.0, 0.0)
        self.set_poses: list[tuple[Pose, Pose]] = []   # (before, after) of each set_pose

    def set_pose(self, pose: Pose) -> None:
        self.set_poses.append((self._robot.pose, pose))
        self._robot.set_pose(pose)

    def drive(self, left_dps: float, right_dps: float) -> None:
        self.speeds = (left_dps, right_dps)


class Recovery:
    """Back off, re-localize on the gridlines, and say where the obstacle was.

    Re-localizing: back slowly over the nearest gridline across the robot's
    heading (the two colour sensors' crossing times give the true heading and
    one coordinate), turn a quarter, and back over a line of the other family
    (the other coordinate). The robot's own pose error, up to half a tile and
    45°, does not matter: it only picks which line was crossed.

    step() -> (left, right, done) once per tick. When done, `error` is '' or
    why it failed, and `obstacle` the pose (corrected) from which the obstacle
    lies ahead, at about `ahead_cm`.
    """

    def __init__(self, robot, navigator, tile_cm: float, backoff_cm: float = 10.0,
                 backoff_dps: float = 200.0, pass_dps: float = 150.0, max_pass_cm: float = 60.0,
                 timeout_s: float = 20.0):
        self.robot, self.navigator, self.tile_cm = robot, navigator, tile_cm
        self.wheels = _Wheels(robot)
        self.backoff_cm, self.backoff_dps, self.pass_dps = backoff_cm, backoff_dps, pass_dps
        self.max_pass_cm = max_pass_cm
        self.deadline = robot.clock.now() + timeout_s
        self.error = ""
        self.obstacle: Optional[Pose] = None
        self.ahead_cm = backoff_cm
        self._routine = self._run()

    def step(self) -> tuple[float, float, bool]:
        try:
            if self.robot.clock.now() > self.deadline:
                raise LocalizationError("it took too long")
            next(self._routine)
        except StopIteration:
            self._corrector(resume=True)
            return 0.0, 0.0, True
        except LocalizationError as exc:
            self.error = f"re-localization failed: {exc}"
            self._corrector(resume=True)
            return 0.0, 0.0, True
        return self.wheels.speeds[0], self.wheels.speeds[1], False

    def _corrector(self, resume: bool) -> None:
        """The odometry corrector stands aside: its gridline corrections assume a good heading."""
        if resume:
            release_corrector(self.robot)
        elif self.robot.has("odometry_corrector"):
            self.robot.module("odometry_corrector").pause(PAUSE_OWNER)

    def _run(self):
        robot = self.robot
        self._corrector(resume=False)
        start = robot.pose
        while start.distance_to(robot.pose) < self.backoff_cm:
            self.wheels.drive(-self.backoff_dps, -self.backoff_dps)
            yield
        self.wheels.drive(0.0, 0.0)
        backed = robot.pose
        self.ahead_cm = start.distance_to(backed)
        if not robot.has("colour_filter"):
            raise LocalizationError("the robot has no colour sensors to find the gridlines")
        first = "x" if abs(math.sin(math.radians(backed.theta_deg))) >= abs(math.cos(math.radians(backed.theta_deg))) else "y"
        yield from self._line_pass(first)
        b1, a1 = self.wheels.set_poses[-1]
        quarter = 0.0 if first == "x" else 90.0
        if math.cos(math.radians(robot.pose.theta_deg - quarter)) < 0.0:
            quarter += 180.0
        turn = self.navigator.turn(quarter)
        while True:
            left, right, done = turn.step(robot.pose)
            if done:
                break
            self.wheels.drive(left, right)
            yield
        yield from self._line_pass("y" if first == "x" else "x")
        b2, a2 = self.wheels.set_poses[-1]
        self.obstacle = corrected(corrected(backed, b1, a1), b2, a2)

    def _line_pass(self, axis: str):
        """Back over one gridline (x = const for axis "x"), then set the heading and that coordinate."""
        robot, g = self.robot, self.robot.geometry
        colour = robot.module("colour_filter")
        serial, start = colour.line_count, robot.pose
        track = [(robot.clock.now(), 0.0)]
        valid: dict = {"left": [], "right": []}
        # a sensor crossing a 1 cm line squarely at the pass speed is on it a fraction of a second;
        # one running along a line of the other family (near a crossing) is on it far longer
        longest_s = 2.5 * 2.0 / (self.pass_dps * math.pi * g.wheel_diameter_cm / 360.0)
        pair = None
        while pair is None:
            if track[-1][1] > self.max_pass_cm:
                raise LocalizationError(f"no gridline crossed squarely by both colour sensors within "
                                        f"{self.max_pass_cm:g} cm behind the robot")
            self.wheels.drive(-self.pass_dps, -self.pass_dps)
            yield
            track.append((robot.clock.now(), start.distance_to(robot.pose)))
            for serial, side, crossing in colour.crossings_since(serial):
                if crossing.duration <= longest_s:
                    valid[side].append(_interpolate(track, crossing.t_centre))
            pair = same_line(valid["left"], valid["right"], g.colour_separation_cm)
        self.wheels.drive(0.0, 0.0)
        s_left, s_right = pair
        theta = line_heading(s_right - s_left, g.colour_separation_cm, start.theta_deg, axis)
        # which line: the one nearest where the estimate put the left sensor
        est = colour_sensor_position(*advance(start.x_cm, start.y_cm, start.theta_deg, -s_left), start.theta_deg,
                                     g.colour_behind_cm, g.colour_separation_cm, "left")
        line = round((est[0] if axis == "x" else est[1]) / self.tile_cm) * self.tile_cm
        centre = centre_across_line(line, axis, theta, g.colour_behind_cm, g.colour_separation_cm, "left")
        now = robot.pose
        back = start.distance_to(now) - s_left          # travelled since the left crossing
        t = math.radians(theta)
        fixed = centre - back * (math.sin(t) if axis == "x" else math.cos(t))
        # the other coordinate: the pass itself drifted by the heading error; turn it about the start
        turned = corrected(now, start, Pose(start.x_cm, start.y_cm, start.theta_deg + wrap180(theta - now.theta_deg)))
        x, y = (fixed, turned.y_cm) if axis == "x" else (turned.x_cm, fixed)
        self.wheels.set_pose(Pose(x, y, theta))
        robot.event("relocalized", axis=axis, line_cm=round(line, 2), heading=round(theta, 2),
                    crossed_at_cm=[round(s_left, 2), round(s_right, 2)],
                    coordinate_cm=round(fixed, 2), was=[round(now.x_cm, 2), round(now.y_cm, 2), round(now.theta_deg, 2)])
