"""Pilot module `watchful`: follows a path with the navigator, watching the
ultrasonic for obstacles and for a robot that is jammed.

pilot.trip(plan, avoid) gives a Trip (WatchfulTrip); the behaviour calls
trip.step(pose, frame, now) once per tick and applies the wheel speeds it
returns, until trip.status is SUCCESS or FAILURE (trip.reason says why).

On each leg, once the navigator drives (not while it turns on the spot):
- an echo closer than obstacle_cm that is also short of where the robot
  will stop (see in_the_way) is an obstacle: the robot stops, waits
  settle_s, and asks the obstacle_avoider for a detour (avoid: true) or
  fails (avoid: false). By default one such echo among the last few
  readings is enough (detect_on: glimpse): the cone (±15°) is narrower than
  the robot, so what is about to clip its side shows only for a moment at
  the cone's edge, and a median would throw that away;
- the pose estimate advancing jam_travel_cm while every echo stays within
  jam_band_cm (closer than jam_range_cm) means the robot pushes against
  something it cannot pass: the wheels turn, the estimate moves, the world
  does not. The trip fails "jammed";
- more than max_detections obstacles on one trip fails it too (the way
  stays blocked: walled in, or jammed against what it keeps seeing);
- a pose estimate that does not change for stall_s while the wheels are
  driven fails it (a motor or odometer fault);
- echoes farther than the field's walls allow from the pose estimate
  (wall_margin_cm, wall_count in a row) mean the robot is not where it
  believes: something it did not see holds or turns it (recovery.py). The
  robot backs off, re-localizes on two gridlines, marks the obstacle on the
  pathfinder's grid and re-plans (recover; at most max_recoveries times),
  or fails saying so.

Obstacles seen ahead count as in the way up to where the robot stops, not
the end of the current leg: a segmented path has a waypoint every tile, and
what stands on the next, collinear legs is in the way all the same.
"""
from __future__ import annotations

import math
import statistics
from collections import deque
from typing import Callable, Optional

from executive import (TILE_CM, Leg, Maneuver, Navigator, ObstacleAvoider, Pathfinder, Pilot, Pose, SensorFrame,
                       Setting, Situation, Status, Trip, UltrasonicFilter)

from .common import fmt_point
from .pathfinding_math import Point
from .recovery import Recovery, WallCheck, release_corrector

# the Status members, looked up once: Status.X goes through the enum machinery (~0.5 us) each time,
# and several of these run every tick (issue 17)
RUNNING, SUCCESS, FAILURE = Status.RUNNING, Status.SUCCESS, Status.FAILURE

LEG, SETTLE, MANEUVER, RECOVER = "leg", "settle", "maneuver", "recover"


class EchoFilter:
    """Median of the valid echoes among the last `window` readings.

    A reading at or beyond no_echo_cm (the ultrasonic's 255: a third of all
    readings on the original robot) or missing carries no distance and is
    dropped; push() returns None while the window holds no valid echo.
    """

    def __init__(self, window: int = 5, no_echo_cm: float = 255.0):
        self.no_echo_cm = no_echo_cm
        self._readings: deque = deque(maxlen=max(1, int(window)))

    def clear(self) -> None:
        self._readings.clear()

    def valid(self, reading: Optional[float]) -> bool:
        return reading is not None and 0.0 < reading < self.no_echo_cm

    def add(self, reading: Optional[float]) -> None:
        """Record a reading (push() without the median)."""
        self._readings.append(reading if self.valid(reading) else None)

    def push(self, reading: Optional[float]) -> Optional[float]:
        self.add(reading)
        echoes = self.echoes
        return statistics.median(echoes) if echoes else None

    @property
    def echoes(self) -> list[float]:
        """The valid echoes in the window, oldest first."""
        return [r for r in self._readings if r is not None]


def glimpse(echoes: list[float], threshold_cm: float, confirm: int) -> Optional[float]:
    """The nearest of the echoes closer than threshold_cm, when there are at least `confirm` of them.

    A face beside the robot's path is seen only at the edge of the cone and
    only for a moment; a median of the readings would drop that glimpse.
    """
    close = [e for e in echoes if e < threshold_cm]
    return min(close) if close and len(close) >= confirm else None


def in_the_way(distance_cm: float, remaining_cm: float, threshold_cm: float, sensor_offset_cm: float,
               clearance_cm: float) -> bool:
    """Whether an echo distance_cm ahead of the sensor is an obstacle on this leg.

    Closer than threshold_cm, and nearer the robot's centre than the leg's
    end plus the clearance the body needs there: a wall or an object just
    beyond the end of the leg is not in the way.
    """
    return distance_cm < threshold_cm and distance_cm + sensor_offset_cm < remaining_cm + clearance_cm


def straight_on_cm(leg_start: Point, plan: list[tuple[Point, bool]], tolerance_deg: float = 1.0) -> float:
    """How far the robot will drive straight on past the end of the leg it is on.

    plan[0] is the leg's end; the waypoints after it that continue in the
    leg's direction (within tolerance_deg) add their length, up to the first
    goal (where the robot stops). A segmented path has a waypoint every
    tile: an obstacle beyond the leg's end but on the next, collinear legs
    is in the way all the same.
    """
    if not plan or plan[0][1]:
        return 0.0
    (ex, ey), _ = plan[0]
    heading = math.atan2(ex - leg_start[0], ey - leg_start[1])
    extra, previous = 0.0, (ex, ey)
    for (x, y), is_goal in plan[1:]:
        length = math.hypot(x - previous[0], y - previous[1])
        turn = math.degrees(abs(math.remainder(math.atan2(x - previous[0], y - previous[1]) - heading, math.tau)))
        if length > 0.0 and turn > tolerance_deg:
            break
        extra += length
        previous = (x, y)
        if is_goal:
            break
    return extra


class JamDetector:
    """The pose estimate advances, the ultrasonic distance does not.

    push(travel_cm, echo_cm) with the estimate's total travel so far and
    the latest valid echo (None when there is none). Jammed once the
    echoes closer than range_cm have stayed within band_cm of each other
    while the estimate travelled travel_cm. A far echo clears the record;
    a missing echo is skipped (the ultrasonic misses some).
    """

    def __init__(self, travel_cm: float = 15.0, band_cm: float = 2.0, range_cm: float = 28.0):
        self.travel_cm, self.band_cm, self.range_cm = travel_cm, band_cm, range_cm
        self._samples: deque = deque()

    def reset(self) -> None:
        self._samples.clear()

    def push(self, travel_cm: float, echo_cm: Optional[float]) -> bool:
        if echo_cm is None:
            return False
        if echo_cm >= self.range_cm:
            self._samples.clear()
            return False
        self._samples.append((travel_cm, echo_cm))
        # keep the longest recent run of echoes within the band
        while (max(e for _, e in self._samples) - min(e for _, e in self._samples)) > self.band_cm:
            self._samples.popleft()
        return self._samples[-1][0] - self._samples[0][0] >= self.travel_cm

    @property
    def echo_cm(self) -> Optional[float]:
        return self._samples[-1][1] if self._samples else None


class WatchfulTrip(Trip):
    """Following one plan: a list of (point_cm, is_goal) to visit in order.

    A goal is a point the caller asked for (the target, a path point);
    the others are the pathfinder's waypoints, which a detour replaces.
    """

    def __init__(self, pilot: "WatchfulPilot", plan: list[tuple[Point, bool]], avoid: bool,
                 emit: Callable[..., None]):
        if plan and not plan[-1][1]:
            raise ValueError("a plan ends with a goal")
        self.pilot = pilot
        self.st = pilot.settings
        self.plan = list(plan)
        self.avoid = avoid
        self.emit = emit
        self.status = RUNNING
        self.reason = ""
        self.state = LEG
        self.leg: Optional[Leg] = None
        self.straight_on = 0.0  # how far the plan goes on straight past this leg (set with the leg)
        self.detections = 0
        self.echo = EchoFilter(self.st["echo_window"], self.st["no_echo_cm"])
        self.jam = JamDetector(self.st["jam_travel_cm"], self.st["jam_band_cm"], self.st["jam_range_cm"])
        self.walls = WallCheck(self.st["wall_margin_cm"], self.st["wall_count"], pilot.sensor_offset_cm)
        self.recoveries = 0
        self._recovery: Optional[Recovery] = None
        self._bump = ""
        self.travel_cm = 0.0
        self._last_pos: Optional[tuple[float, float]] = None
        self._still_since: Optional[float] = None
        self._still_pose: Optional[Pose] = None
        self._settle_until = 0.0
        self._maneuver: Optional[Maneuver] = None
        self._maneuver_until = 0.0
        self._last_distance: Optional[float] = None
        self._field: tuple = (None, (0.0, 0.0))   # (the pathfinder's field_tiles, that field in cm)
        self._goal: Optional[Point] = None
        self._tell_plan()

    # -- helpers -------------------------------------------------------------
    @property
    def goal(self) -> Optional[Point]:
        """The next goal of the plan (kept by _plan_changed: the plan changes only where it is called)."""
        return self._goal

    def _plan_changed(self) -> None:
        self._goal = next((p for p, is_goal in self.plan if is_goal), None)

    def _fail(self, reason: str) -> tuple[float, float]:
        self.status, self.reason = FAILURE, reason
        self.emit("pilot_failed", reason=reason)
        return 0.0, 0.0

    def _replace_to_goal(self, path: list[Point]) -> None:
        """The plan with everything up to the next goal replaced by path (which ends at it)."""
        k = next(i for i, (_, is_goal) in enumerate(self.plan) if is_goal)
        rest = self.plan[k + 1:]
        self.plan = [(p, False) for p in path[:-1]] + [(path[-1], True)] + rest if path else rest
        self.leg = None
        self._tell_plan()

    def _tell_plan(self) -> None:
        """The waypoints still to drive, for the trace (a viewer draws the planned path)."""
        self._plan_changed()
        goal = self.goal
        self.emit("plan", points=[[round(x, 2), round(y, 2)] for (x, y), _ in self.plan],
                  goal=[round(goal[0], 2), round(goal[1], 2)] if goal is not None else None)

    def _stalled(self, pose: Pose, left: float, right: float, now: float) -> bool:
        """The wheels are driven but the pose estimate has not changed for stall_s."""
        if left == 0.0 and right == 0.0:
            self._still_since = None
            return False
        ref = self._still_pose
        moved = (ref is None or pose.distance_to(ref) > 0.5 or abs(pose.heading_error_to(ref)) > 1.0)
        if moved or self._still_since is None:
            self._still_since, self._still_pose = now, pose
            return False
        return now - self._still_since >= self.st["stall_s"]

    # -- the step ------------------------------------------------------------
    def step(self, pose: Pose, frame: SensorFrame, now: float) -> tuple[float, float]:
        if self.status is not RUNNING:
            return 0.0, 0.0
        raw = frame.ultrasonic_cm
        distance = self.pilot.filtered_distance(self.echo, raw)
        if distance is not None:
            self._last_distance = distance
        if self.state == SETTLE:
            return self._settle(pose, distance, now)
        if self.state == MANEUVER:
            return self._maneuver_step(pose, raw, now)
        if self.state == RECOVER:
            return self._recover_step(pose)
        if self.st["detect_on"] == "glimpse":
            distance = glimpse(self.echo.echoes, self.st["obstacle_cm"], self.st["confirm"])
        return self._leg_step(pose, raw, distance, now)

    def _leg_step(self, pose: Pose, raw, distance, now) -> tuple[float, float]:
        while True:
            if self.leg is None:
                if not self.plan:
                    self.status = SUCCESS
                    return 0.0, 0.0
                point = self.plan[0][0]
                start = (pose.x_cm, pose.y_cm)
                self.leg = self.pilot.navigator.leg(start, point)
                self.straight_on = straight_on_cm(start, self.plan)  # the plan changes only with a new leg
                self._last_pos = None
            left, right, done = self.leg.step(pose)
            if not done:
                break
            point, is_goal = self.plan.pop(0)
            self.leg = None
            if is_goal:
                self._plan_changed()
                self.emit("goal_reached", point=[round(point[0], 2), round(point[1], 2)],
                          pose=[round(pose.x_cm, 2), round(pose.y_cm, 2), round(pose.theta_deg, 2)])
        if self._stalled(pose, left, right, now):
            return self._fail(f"no progress: the pose estimate has not changed for {self.st['stall_s']:g} s "
                              "while the wheels are driven (motor or odometer fault?)")
        if not self.leg.driving:
            # turning on the spot: the echoes before and after are of different things
            self._last_pos = None
            self.jam.reset()
            self.echo.clear()
            return left, right
        if self._last_pos is not None:
            self.travel_cm += math.hypot(pose.x_cm - self._last_pos[0], pose.y_cm - self._last_pos[1])
        self._last_pos = (pose.x_cm, pose.y_cm)
        echo = raw if self.echo.valid(raw) else None
        if self.jam.push(self.travel_cm, echo):
            self.emit("jammed", echo_cm=self.jam.echo_cm, pose=_pose_list(pose))
            return self._fail(f"jammed at {fmt_point((pose.x_cm, pose.y_cm))}: the pose estimate advanced "
                              f"{self.st['jam_travel_cm']:g} cm but the ultrasonic stayed at "
                              f"{self.jam.echo_cm:g} cm (pushing against something)")
        if self.walls.push(pose, echo, self._field_cm()):
            return self._bumped(pose)
        remaining = self.leg.remaining_cm(pose) + self.straight_on
        if distance is not None and in_the_way(distance, remaining, self.st["obstacle_cm"],
                                               self.pilot.sensor_offset_cm, self.st["clearance_cm"]):
            return self._detected(pose, distance, now)
        return left, right

    def _detected(self, pose: Pose, distance: float, now: float) -> tuple[float, float]:
        self.detections += 1
        self.emit("obstacle", distance_cm=distance, pose=_pose_list(pose), detections=self.detections)
        where = f"{distance:g} cm ahead at {fmt_point((pose.x_cm, pose.y_cm))}"
        if not self.avoid:
            return self._fail(f"obstacle {where} (avoid is off)")
        if self.detections > self.st["max_detections"]:
            return self._fail(f"gave up after {self.detections} obstacle detections on the way to "
                              f"{fmt_point(self.goal)}: the way stays blocked (last: {where})")
        self.state = SETTLE
        self._settle_until = now + self.st["settle_s"]
        self.leg = None
        self._still_since = None
        return 0.0, 0.0

    def _settle(self, pose: Pose, distance, now) -> tuple[float, float]:
        if now < self._settle_until:
            return 0.0, 0.0
        seen = distance if distance is not None else self._last_distance
        goal = self.goal
        detour = self.pilot.avoider.detour(Situation(pose, goal, seen, self.pilot.pathfinder,
                                                     self.pilot.sensor_offset_cm))
        if not detour.possible:
            return self._fail(f"no way round the obstacle {seen:g} cm ahead at "
                              f"{fmt_point((pose.x_cm, pose.y_cm))} to {fmt_point(goal)}: {detour.reason}")
        if detour.maneuver is not None:
            self.emit("detour", avoider=self.pilot.avoider.NAME, maneuver=type(detour.maneuver).__name__)
            self.state, self._maneuver = MANEUVER, detour.maneuver
            self._maneuver_until = now + self.st["maneuver_timeout_s"]
            return 0.0, 0.0
        self.emit("detour", avoider=self.pilot.avoider.NAME,
                  path=[[round(x, 2), round(y, 2)] for x, y in detour.path])
        self._replace_to_goal(detour.path)
        self.state = LEG
        return 0.0, 0.0

    def _field_cm(self) -> tuple[float, float]:
        tiles = self.pilot.pathfinder.field_tiles
        if tiles is not self._field[0]:   # set_field() gives a new tuple
            nx, ny = tiles
            self._field = (tiles, (nx * TILE_CM, ny * TILE_CM))
        return self._field[1]

    def _bumped(self, pose: Pose) -> tuple[float, float]:
        """The ultrasonic reads past the walls: the robot is not where it believes (held or turned by
        something it did not see). Recover, or fail saying so."""
        echo, wall = self.walls.last
        self.recoveries += 1
        self._bump = (f"collision suspected at {fmt_point((pose.x_cm, pose.y_cm))}: the ultrasonic reads "
                      f"{echo:g} cm where the wall is {wall:.0f} cm ahead of the pose estimate (held or turned "
                      "by something the sensor did not see)")
        self.emit("bumped", pose=_pose_list(pose), echo_cm=echo, wall_cm=round(wall, 1), recovery=self.recoveries)
        if not self.st["recover"] or self.recoveries > self.st["max_recoveries"]:
            return self._fail(self._bump + (f"; {self.recoveries - 1} recoveries already" if self.st["recover"]
                                            else ""))
        self.state, self.leg = RECOVER, None
        self._recovery = Recovery(self.pilot.robot, self.pilot.navigator, TILE_CM, backoff_cm=self.st["backoff_cm"])
        return 0.0, 0.0

    def _recover_step(self, pose: Pose) -> tuple[float, float]:
        """Back off, re-localize, mark the obstacle, re-plan to the goal."""
        left, right, done = self._recovery.step()
        if not done:
            return left, right
        rec, pathfinder = self._recovery, self.pilot.pathfinder
        if rec.error:
            return self._fail(f"{self._bump}; {rec.error}")
        if pathfinder.grid is not None:
            pathfinder.grid.mark_obstacle_ahead(rec.obstacle, rec.ahead_cm + 9.0, radius_cm=10.0,
                                                cone_half_angle_deg=30.0)
        pose = self.pilot.robot.pose
        path = pathfinder.plan((pose.x_cm, pose.y_cm), self.goal)
        if path is None:
            return self._fail(f"{self._bump}; after re-localizing, no way on to {fmt_point(self.goal)}: "
                              f"{pathfinder.last_reason}")
        self.emit("recovered", pose=_pose_list(pose), obstacle_from=_pose_list(rec.obstacle),
                  path=[[round(x, 2), round(y, 2)] for x, y in path])
        self._replace_to_goal(path)
        self.state = LEG
        self.jam.reset()
        self.walls.reset()
        self.echo.clear()
        self._still_since = None
        return 0.0, 0.0

    def _maneuver_step(self, pose: Pose, raw, now) -> tuple[float, float]:
        if now > self._maneuver_until:
            return self._fail(f"{self.pilot.avoider.NAME} found no clear way to {fmt_point(self.goal)} within "
                              f"{self.st['maneuver_timeout_s']:g} s (walled in?)")
        reading = raw if raw is not None else self.st["no_echo_cm"]
        left, right, done = self._maneuver.step(pose, reading)
        if not done:
            return left, right
        if self._maneuver.gave_up:
            return self._fail(f"went round the obstacle without finding a clear way to {fmt_point(self.goal)}")
        self._replace_to_goal([self.goal])   # the manoeuvre ends pointing at the goal, the way clear
        self.state = LEG
        return 0.0, 0.0


def _pose_list(pose: Pose) -> list[float]:
    return [round(pose.x_cm, 2), round(pose.y_cm, 2), round(pose.theta_deg, 2)]


class WatchfulPilot(Pilot):
    NAME = "watchful"
    DESCRIPTION = ("follows a path with the navigator; stops for an obstacle ahead and asks the "
                   "obstacle_avoider for a detour; fails a trip that is jammed or stays blocked")
    SETTINGS = (
        Setting("obstacle_cm", "float", 32.0, "cm", "an echo closer than this (from the sensor) is an obstacle; "
                "0 turns obstacle detection off. At least half the robot's width / sin(cone half-angle) "
                "(8 / sin 15° = 31 cm): a face alongside the robot's path is seen at the cone's edge only "
                "that far", min=0.0, max=255.0),
        Setting("clearance_cm", "float", 12.0, "cm", "room the body needs beyond a leg's end (an echo "
                "farther than that is not in the way)", min=0.0, max=100.0),
        Setting("detect_on", "str", "glimpse", "", "glimpse: `confirm` valid echoes closer than obstacle_cm "
                "among the last echo_window readings (a face beside the path shows only briefly at the cone's "
                "edge); filtered: the filtered distance (the ultrasonic_filter's, else a median of the window)",
                choices=("glimpse", "filtered")),
        Setting("confirm", "int", 1, "echoes", "close echoes in the window that make an obstacle (more on a "
                "sensor with spurious short echoes)", min=1, max=50),
        Setting("echo_window", "int", 5, "readings", "the pilot's window of readings: for glimpses, and its own "
                "median when the robot has no ultrasonic_filter", min=1, max=50),
        Setting("no_echo_cm", "float", 255.0, "cm", "a reading at or beyond this is no echo", min=1.0),
        Setting("settle_s", "float", 0.3, "s", "stand still this long before planning the detour", min=0.0),
        Setting("max_detections", "int", 8, "", "a trip fails after more obstacle detections than this", min=0),
        Setting("jam_travel_cm", "float", 15.0, "cm", "estimate travel with a still ultrasonic that means jammed",
                min=1.0),
        Setting("jam_band_cm", "float", 2.0, "cm", "echoes within this of each other count as still", min=0.0),
        Setting("jam_range_cm", "float", 28.0, "cm", "only echoes closer than this can mean jammed: a face "
                "parallel to the path reads a steady p / sin(cone half-angle), under 28 cm only when it is "
                "closer than 7.2 cm to the centre line, i.e. rubbing the body", min=1.0, max=255.0),
        Setting("wall_margin_cm", "float", 8.0, "cm", "an echo this much farther than the wall straight ahead "
                "of the pose estimate means the robot is not where it believes (a collision the cone did not "
                "see); 0 turns the check off", min=0.0, max=100.0),
        Setting("wall_count", "int", 3, "echoes", "such echoes in a row that make a collision", min=1, max=50),
        Setting("recover", "bool", True, "", "after a collision: back off, re-localize on the gridlines (colour "
                "sensors), mark the obstacle, re-plan; false: fail the trip"),
        Setting("max_recoveries", "int", 2, "", "recoveries per trip before it fails", min=0, max=20),
        Setting("backoff_cm", "float", 10.0, "cm", "how far the robot backs off after a collision",
                min=0.0, max=100.0),
        Setting("stall_s", "float", 3.0, "s", "fail when the estimate has not changed this long while driving",
                min=0.1),
        Setting("maneuver_timeout_s", "float", 60.0, "s", "a detour manoeuvre (wall following) must end by then",
                min=1.0),
    )

    # modules looked up when used, so a config without an avoider still loads
    @property
    def navigator(self) -> Navigator:
        return self.robot.module("navigator")

    @property
    def pathfinder(self) -> Pathfinder:
        return self.robot.module("pathfinder")

    @property
    def avoider(self) -> ObstacleAvoider:
        return self.robot.module("obstacle_avoider")

    @property
    def sensor_offset_cm(self) -> float:
        return self.robot.geometry.ultrasonic_offset_cm

    def filtered_distance(self, own: EchoFilter, raw: Optional[float]) -> Optional[float]:
        """The distance ahead: the robot's ultrasonic_filter when it has one, else the trip's median."""
        if self.robot is not None and self.robot.has("ultrasonic_filter"):
            own.add(raw)   # the window is still needed for glimpses; its median is not
            ultrasonic: UltrasonicFilter = self.robot.module("ultrasonic_filter")
            value = ultrasonic.distance_cm
            return value if own.valid(value) else None
        return own.push(raw)

    def trip(self, plan: list[tuple[Point, bool]], avoid: bool = True) -> WatchfulTrip:
        release_corrector(self.robot)   # a trip dropped while it recovered left the corrector paused
        emit = self.robot.event if self.robot is not None else (lambda kind, **data: None)
        return WatchfulTrip(self, plan, avoid, emit)
