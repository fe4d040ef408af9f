"""Navigation behaviours: go_to, follow_path, face, return_to_start.

Points are in tiles in the mission ([x, y], T = 30.48 cm), centimetres
inside. Each behaviour refuses, at once and with the reason, a point off
the field: off every field or the mission's field_size when it loads (Port within), off this
field when it starts (field_tiles, else the pathfinder's setting).
Motors stop whenever a behaviour ends, including when it is preempted.
"""
from __future__ import annotations

from py_trees.common import Access

from executive import (NO_GO_KEY, TILE_CM, Behaviour, Pathfinder, Pose, Port, PortError, Status, Zone,
                       corner_transform, parse_field_size, parse_zones, tiles_to_cm)

from .common import FIELD_TILES_PORT, field_point, fmt_point, off_field
from .navigator_math import heading_to
from .pathfinder import AStarPathfinder, AxisPathfinder, SegmentedPathfinder
from .zones import path_conflict, zone_at

# the Status members, looked up once: Status.X goes through the enum machinery (~0.5 us) each time,
# and several of these run every tick (issue 17)
RUNNING, SUCCESS, FAILURE = Status.RUNNING, Status.SUCCESS, Status.FAILURE

BODY_HALF_WIDTH_CM = 8.0     # a straight leg the behaviour draws itself keeps this from every zone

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

    def __init__(self, name="", params=None, refs=None):
        super().__init__(name, params, refs)
        self._zones_bb = self.attach_blackboard_client(name=f"{self.name} no_go")
        self._zones_bb.register_key(key=NO_GO_KEY, access=Access.READ)

    def plan(self) -> list[tuple[tuple[float, float], bool]]:
        raise NotImplementedError

    def no_go(self) -> tuple[list, list[Zone]]:
        """The blackboard's no-go zones, as written and parsed; refused when malformed."""
        try:
            raw = self._zones_bb.get(NO_GO_KEY)
        except KeyError:
            raw = None
        try:
            zones = parse_zones(raw, f"blackboard '{NO_GO_KEY}'")
        except ValueError as exc:
            raise Refused(str(exc)) from None
        return list(raw or []), zones

    def planned(self, planner: Pathfinder, start, target, zones: list[Zone]) -> list:
        """The planner's path from start to target, refused with its reason, or when it enters a zone."""
        path = planner.plan(start, target)
        if path is None:
            raise Refused(f"no path to {fmt_point(target)}: {planner.last_reason}")
        self.check_clear(start, path, zones, 0.0, f"the {planner.NAME} path to {fmt_point(target)}")
        return path

    @staticmethod
    def check_clear(start, path, zones: list[Zone], clearance_cm: float, what: str) -> None:
        conflict = path_conflict(start, path, zones, clearance_cm)
        if conflict is not None:
            k, z = conflict
            near = f"within {clearance_cm:g} cm of" if clearance_cm > 0.0 else "into"
            raise Refused(f"{what} runs {near} no-go zone {z} ({zones[z].describe()}) on its leg {k + 1}")

    def field_tiles(self) -> tuple[int, int]:
        pathfinder = self.robot.module("pathfinder")
        given = self.param("field_tiles")
        if given is None:
            return tuple(pathfinder.field_tiles)
        try:
            tiles = parse_field_size(given, "field_tiles")
        except ValueError as exc:
            raise Refused(str(exc)) from None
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
        self._shown_goal, self._to_goal = None, ""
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
            return FAILURE
        trip, robot = self.trip, self.robot
        left, right = trip.step(robot.pose, robot.frame, robot.clock.now())
        robot.drive(left, right)
        if trip.status is FAILURE:
            self.feedback_message = trip.reason
        elif trip.status is RUNNING:
            goal = trip.goal
            if goal is not self._shown_goal:   # the goal changes a few times a trip: format it then
                self._shown_goal, self._to_goal = goal, f"to {fmt_point(goal)}" if goal else ""
            self.feedback_message = self._to_goal
        return trip.status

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
        raw, zones = self.no_go()
        pose = self.robot.pose
        start = (pose.x_cm, pose.y_cm)
        if self.param("path") == "direct":
            why = zone_at(target, zones, BODY_HALF_WIDTH_CM)
            if why:
                raise Refused(f"the target {fmt_point(target)} {why}")
            self.check_clear(start, [target], zones, BODY_HALF_WIDTH_CM, f"the straight line to {fmt_point(target)}")
            return [(target, True)]
        planner = self.planner()
        planner.set_no_go(raw)
        path = self.planned(planner, start, target, zones)
        return [(p, False) for p in path[:-1]] + [(target, True)]


class FollowPath(_Travel):
    TYPE = "follow_path"
    DESCRIPTION = "visit points in order, in straight legs, watching for obstacles and planning round them"
    PORTS = (field_point("points", "the points to visit, in order", points=True), AVOID_PORT, FIELD_TILES_PORT)

    def plan(self):
        points = self.param("points")
        if not points:
            raise Refused("no points to follow")
        raw, zones = self.no_go()
        pose = self.robot.pose
        previous = (pose.x_cm, pose.y_cm)
        planner: Pathfinder = self.robot.module("pathfinder")
        planner.set_no_go(raw)
        plan = []
        for k, p in enumerate(points):
            point = self.on_field(f"points[{k}]", p)
            why = zone_at(point, zones, BODY_HALF_WIDTH_CM)
            if why:
                raise Refused(f"points[{k}] {fmt_point(point)} {why}")
            if path_conflict(previous, [point], zones, BODY_HALF_WIDTH_CM) is not None:
                # the straight leg would touch a zone: the pathfinder's way round it
                plan += [(q, False) for q in self.planned(planner, previous, point, zones)[:-1]]
            plan.append((point, True))
            previous = point
        return plan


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
            return FAILURE
        left, right, done = self.turn.step(self.robot.pose)
        self.robot.drive(left, right)
        self.feedback_message = f"to heading {self.heading:.1f}°"
        return SUCCESS if done else RUNNING

    def terminate(self, new_status: Status) -> None:
        if self.robot is not None:
            self.robot.drive(0.0, 0.0)
