"""Navigation behaviours: go_to, follow_path, face, return_to_start.

Points are in tiles in the mission ([x, y], T = 30.48 cm), centimetres
inside. Each behaviour refuses, at once and with the reason, a point off
the field: off every field or the mission's field_size when it loads (Port within), off this
field when it starts (field_tiles, else the pathfinder's setting).
Motors stop whenever a behaviour ends, including when it is preempted.
"""
from __future__ import annotations

from executive import (TILE_CM, Behaviour, Pathfinder, Pose, Port, PortError, Status, corner_transform,
                       tiles_to_cm)

from .common import FIELD_TILES_PORT, field_point, fmt_point, off_field, parse_field_tiles
from .navigator_math import heading_to
from .pathfinder import AStarPathfinder, AxisPathfinder, SegmentedPathfinder

TRAVEL_REQUIRES = ("navigator", "pathfinder", "pilot", "obstacle_avoider")
PATHS = ("pathfinder", "direct", "axis", "segmented", "astar")

AVOID_PORT = Port("avoid", "bool", True, "", "plan round obstacles seen on the way (false: stop and fail)")
PATH_PORT = Port("path", "str", "pathfinder", "", "how to get there: the robot's pathfinder, a straight "
                 "line (direct), or axis / segmented / astar with their default settings", choices=PATHS)
ORDER_PORT = Port("order", "str", "", "", "axis order for an axis or segmented path (empty: the "
                  "pathfinder's)", choices=("", "xy", "yx"))


class Refused(Exception):
    """A travel cannot start; the message says why."""


class _Travel(Behaviour):
    """Runs a pilot trip; subclasses say what the plan is."""

    REQUIRES = TRAVEL_REQUIRES

    def plan(self) -> list[tuple[tuple[float, float], bool]]:
        raise NotImplementedError

    def field_tiles(self) -> tuple[int, int]:
        pathfinder = self.robot.module("pathfinder")
        given = self.param("field_tiles")
        if given is None:
            return tuple(pathfinder.field_tiles)
        try:
            tiles = parse_field_tiles(given)
        except ValueError as exc:
            raise Refused(f"field_tiles: {exc}") from None
        pathfinder.set_field(tiles)
        return tiles

    def on_field(self, name: str, point_tiles) -> tuple[float, float]:
        point = tiles_to_cm(point_tiles)
        why = off_field(point, self.field_tiles())
        if why:
            raise Refused(f"{name} {why}")
        return point

    def initialise(self) -> None:
        self.trip, self.refused = None, ""
        try:
            plan = self.plan()
        except (Refused, PortError) as exc:
            self.refused = str(exc)
            return
        self.trip = self.robot.module("pilot").trip(plan, avoid=self.param("avoid"))

    def update(self) -> Status:
        if self.trip is None:
            self.feedback_message = self.refused
            self.robot.drive(0.0, 0.0)
            return Status.FAILURE
        left, right = self.trip.step(self.robot.pose, self.robot.frame, self.clock.now())
        self.robot.drive(left, right)
        if self.trip.status == Status.FAILURE:
            self.feedback_message = self.trip.reason
        elif self.trip.status == Status.RUNNING:
            goal = self.trip.goal
            self.feedback_message = f"to {fmt_point(goal)}" if goal else ""
        return self.trip.status

    def terminate(self, new_status: Status) -> None:
        if self.robot is not None:
            self.robot.drive(0.0, 0.0)


class GoTo(_Travel):
    TYPE = "go_to"
    DESCRIPTION = ("go to a point by the pathfinder's path, watching for obstacles and planning round "
                   "them; fails with the reason when it cannot get there")
    PORTS = (field_point("target", "where to go"), PATH_PORT, ORDER_PORT, AVOID_PORT, FIELD_TILES_PORT)

    def target_cm(self) -> tuple[float, float]:
        return self.on_field("target", self.param("target"))

    def planner(self) -> Pathfinder:
        kind, order = self.param("path"), self.param("order")
        configured: Pathfinder = self.robot.module("pathfinder")
        tiles = {"field_tiles": list(configured.field_tiles)}
        if kind == "pathfinder":
            return configured.with_order(order) if order else configured
        if kind == "astar":
            return configured if isinstance(configured, AStarPathfinder) else AStarPathfinder(**tiles)
        cls = AxisPathfinder if kind == "axis" else SegmentedPathfinder
        return cls(order=order or configured.order or "xy", **tiles)

    def plan(self):
        target = self.target_cm()
        pose = self.robot.pose
        if self.param("path") == "direct":
            return [(target, True)]
        planner = self.planner()
        path = planner.plan((pose.x_cm, pose.y_cm), target)
        if path is None:
            raise Refused(f"no path to {fmt_point(target)}: {planner.last_reason}")
        return [(p, False) for p in path[:-1]] + [(target, True)]


class FollowPath(_Travel):
    TYPE = "follow_path"
    DESCRIPTION = "visit points in order, in straight legs, watching for obstacles and planning round them"
    PORTS = (field_point("points", "the points to visit, in order", points=True), AVOID_PORT, FIELD_TILES_PORT)

    def plan(self):
        points = self.param("points")
        if not points:
            raise Refused("no points to follow")
        return [(self.on_field(f"points[{k}]", p), True) for k, p in enumerate(points)]


class ReturnToStart(GoTo):
    TYPE = "return_to_start"
    DESCRIPTION = ("go back to the start corner's gridline crossing (T, T from the corner's walls); the "
                   "corner is the one localization recorded unless given")
    PORTS = (Port("corner", "int", -1, "", "start corner 0..3; -1: the corner of the last localization",
                  min=-1, max=3), PATH_PORT, ORDER_PORT, AVOID_PORT, FIELD_TILES_PORT)

    def target_cm(self) -> tuple[float, float]:
        corner = self.param("corner")
        if corner < 0:
            record = self.robot.localization
            if not record or record.get("corner") is None:
                raise Refused("the robot has not localized, so it does not know its start corner "
                              "(give 'corner')")
            corner = int(record["corner"])
        crossing = corner_transform(corner, self.field_tiles(), TILE_CM)(Pose(TILE_CM, TILE_CM, 0.0))
        return crossing.x_cm, crossing.y_cm


class Face(Behaviour):
    TYPE = "face"
    DESCRIPTION = "turn on the spot, the short way, to face a point"
    REQUIRES = ("navigator",)
    PORTS = (field_point("target", "the point to face"),)

    def initialise(self) -> None:
        self.turn, self.refused = None, ""
        try:
            tx, ty = tiles_to_cm(self.param("target"))
        except PortError as exc:
            self.refused = str(exc)
            return
        pose = self.robot.pose
        if pose.distance_to(Pose(tx, ty)) < 1.0:
            self.refused = f"the robot is at {fmt_point((tx, ty))}: there is no direction to face"
            return
        self.heading = heading_to(pose.x_cm, pose.y_cm, tx, ty)
        self.turn = self.robot.module("navigator").turn(self.heading)

    def update(self) -> Status:
        if self.turn is None:
            self.feedback_message = self.refused
            return Status.FAILURE
        left, right, done = self.turn.step(self.robot.pose)
        self.robot.drive(left, right)
        self.feedback_message = f"to heading {self.heading:.1f}°"
        return Status.SUCCESS if done else Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if self.robot is not None:
            self.robot.drive(0.0, 0.0)
