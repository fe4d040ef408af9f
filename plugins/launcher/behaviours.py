"""fire: load and fire balls with the ball launcher, optionally aiming first (and refusing a
target beyond the launcher's range); choose_launch_point: the launch point given, or one derived
from the target and the launcher's range."""
from __future__ import annotations

from typing import Optional

from py_trees.common import Access

from executive import (MAX_FIELD_TILES, NO_GO_KEY, REQUIRED, TILE_CM, BallLauncher, Behaviour, Motion, Output,
                       Pathfinder, Port, PortError, Pose, Salvo, Status, parse_field_size, tiles_to_cm)

from .launcher_math import beyond_range, launch_crossings

# the Status members, looked up once: Status.X goes through the enum machinery (~0.5 us) each time,
# and several of these run every tick (issue 17)
RUNNING, SUCCESS, FAILURE = Status.RUNNING, Status.SUCCESS, Status.FAILURE


class Fire(Behaviour):
    TYPE = "fire"
    DESCRIPTION = ("fire balls: the launcher's load-and-fire sequence once per ball (its salvo); the "
                   "magazine count comes from the blackboard's 'balls' (written back after each shot) "
                   "or the launcher")
    REQUIRES = ("ball_launcher",)
    PORTS = (
        Port("count", "int", -1, "balls", "how many to fire; -1: every ball in the magazine", min=-1),
        Port("target", "point", None, "tiles", "turn to face this point first (needs a navigator); "
             "null: fire where the robot faces"),
        Port("use_blackboard", "bool", True, "", "take the magazine count from the 'balls' output's key "
             "when it is set, and write the count left back after each shot"),
        Output("balls", "int", "balls", "balls", "the balls the robot carries: read when the node starts "
               "(use_blackboard), the count left written after each shot"),
        Port("allow_out_of_range", "bool", False, "", "fire at a target beyond the launcher's range (a warning) "
             "instead of failing"),
        Port("range_tolerance_cm", "float", 5.0, "cm", "a target this much beyond the range still counts as in "
             "range (the pose estimate's error; a ball hits within the target's radius)", min=0.0),
    )

    def initialise(self) -> None:
        self.launcher: BallLauncher = self.robot.module("ball_launcher")
        self.salvo: Optional[Salvo] = None
        self.turn: Optional[Motion] = None
        self.refused = self._start_salvo()
        if self.refused:
            return
        try:
            target = self.param("target")
        except PortError as exc:
            self.refused = str(exc)
            return
        if target is not None:
            self._aim(target)

    def _start_salvo(self) -> str:
        """The salvo, on the magazine the blackboard's 'balls' says when asked; '' or why not."""
        carried = self.param("use_blackboard") and self.written("balls")
        count = self.param("count")
        try:
            balls = int(self.read_output("balls")) if carried else None
            self.salvo = self.launcher.salvo(count, balls)   # reloads the magazine when balls is given
        except (TypeError, ValueError) as exc:
            return f"blackboard 'balls' is not a ball count: {exc}"
        return ""

    def _aim(self, target) -> None:
        """Turn to face the target before the first shot."""
        if not self.robot.has("navigator"):
            self.refused = "aiming at a target needs a navigator module"
            return
        target_cm = tiles_to_cm(target)
        heading = self.launcher.aim_heading(self.robot.pose, target_cm)
        self.turn = self.robot.module("navigator").turn(heading)
        pose = self.robot.pose
        distance = pose.distance_to(Pose(*target_cm))
        self.robot.event("aim", target=list(target), heading=round(heading, 2),
                         distance_cm=round(distance, 1), range_cm=self.launcher.range_cm)
        if not beyond_range(distance, self.launcher.range_cm, self.param("range_tolerance_cm")):
            return
        if not self.param("allow_out_of_range"):
            self.turn = None
            self.refused = (f"the target is {distance:.0f} cm away, beyond the launcher's range of "
                            f"{self.launcher.range_cm:g} cm (+{self.param('range_tolerance_cm'):g} cm): not firing "
                            "(allow_out_of_range: true fires anyway)")
        else:
            self.robot.warn(f"'{self.name}' fires at a target {distance:.0f} cm away, beyond the launcher's "
                            f"range of {self.launcher.range_cm:g} cm", node=self.name,
                            distance_cm=round(distance, 1), range_cm=self.launcher.range_cm)

    def update(self) -> Status:
        if self.refused:
            self.feedback_message = self.refused
            return FAILURE
        if self.turn is not None:
            left, right, done = self.turn.step(self.robot.pose)
            self.robot.drive(left, right)
            if not done:
                self.feedback_message = "aiming"
                return RUNNING
            self.turn = None
        return self._fire()

    def _fire(self) -> Status:
        """One cycle of the salvo: the next shot's motor speeds, a ball counted when a shot ends."""
        salvo = self.salvo
        if salvo.done:
            self.feedback_message = f"fired {salvo.fired}"
            return SUCCESS
        if salvo.empty:
            self.feedback_message = (f"the magazine is empty after {salvo.fired} of {salvo.count} "
                                     f"ball{'s' if salvo.count != 1 else ''}")
            return FAILURE
        speeds, left = salvo.step(self.robot.frame.tacho_deg, self.clock.now())
        self.robot.set_speeds(**speeds)
        if salvo.error:
            self.feedback_message = f"ball {salvo.fired + 1} of {salvo.count}: {salvo.error}"
            return FAILURE
        if left is not None:
            if self.param("use_blackboard"):
                self.write("balls", left)
            pose = self.robot.pose
            self.robot.event("fired", ball=salvo.fired, balls_left=left,
                             pose=[round(pose.x_cm, 2), round(pose.y_cm, 2), round(pose.theta_deg, 2)])
            if salvo.done:
                self.feedback_message = f"fired {salvo.fired}"
                return SUCCESS
        note = salvo.note
        self.feedback_message = f"ball {salvo.fired + 1} of {salvo.count}" + (f": {note}" if note else "")
        return RUNNING

    def terminate(self, new_status: Status) -> None:
        if self.robot is not None:
            if self.salvo is not None:
                self.salvo.abandon()
            self.robot.set_speeds(m1=0.0, m2=0.0)
            if self.turn is not None:
                self.robot.drive(0.0, 0.0)


class ChooseLaunchPoint(Behaviour):
    TYPE = "choose_launch_point"
    DESCRIPTION = ("the launch point: the one on the blackboard when it is set (the instructions'), else a "
                   "gridline crossing from which the launcher's range reaches the target, free and reachable "
                   "for the pathfinder (no-go zones, obstacles known), the nearest the robot of the best; "
                   "writes it")
    REQUIRES = ("ball_launcher",)
    PORTS = (
        Port("target", "point", REQUIRED, "tiles", "what the balls must hit", min=0.0, max=float(MAX_FIELD_TILES),
             within="field_size"),
        Port("field_tiles", "any", None, "tiles", "field size [nx, ny]; null: the pathfinder's (else 12 x 12). "
             "Give \"${field_size}\" to use the map information"),
        Port("max_miss_cm", "float", 10.0, "cm", "a crossing qualifies when its distance to the target is within "
             "this of the launcher's range", min=0.0, max=100.0),
        Output("launch_point", "point", "launch_point", "tiles", "read when the node starts: kept when set "
               "(not null); else the derived point is written"),
    )

    def __init__(self, name="", params=None, refs=None):
        super().__init__(name, params, refs)
        self._zones = self.attach_blackboard_client(name=f"{self.name} no_go")
        self._zones.register_key(key=NO_GO_KEY, access=Access.READ)

    def initialise(self) -> None:
        self.outcome, self.reason = FAILURE, ""
        try:
            given = self.read_output("launch_point") if self.written("launch_point") else None
            if given is not None:
                self.robot.event("launch_point", point=list(given), derived=False)
                self.outcome, self.reason = SUCCESS, f"given: {list(given)}"
                return
            point = self._derive()
        except (PortError, ValueError) as exc:
            self.reason = str(exc)
            return
        self.write("launch_point", [float(point[0]), float(point[1])])
        self.outcome = SUCCESS

    def _planner(self) -> Optional[Pathfinder]:
        if not self.robot.has("pathfinder"):
            return None
        planner: Pathfinder = self.robot.module("pathfinder")
        try:
            zones = self._zones.get(NO_GO_KEY)
        except KeyError:
            zones = None
        planner.set_no_go(list(zones or []))
        return planner

    def _derive(self) -> tuple[int, int]:
        target_tiles = self.param("target")
        target = tiles_to_cm(target_tiles)
        planner = self._planner()
        given = self.param("field_tiles")
        if given is not None:
            field = parse_field_size(given, "field_tiles")
        else:
            field = tuple(planner.field_tiles) if planner else (12, 12)
        launcher: BallLauncher = self.robot.module("ball_launcher")
        pose = self.robot.pose
        start = (pose.x_cm, pose.y_cm)
        for i, j in launch_crossings(target, launcher.range_cm, field, TILE_CM, self.param("max_miss_cm"), start):
            point = (i * TILE_CM, j * TILE_CM)
            if planner is not None and planner.plan(start, point) is None:
                continue      # in a no-go zone, on a known obstacle, or unreachable
            distance = Pose(*point).distance_to(Pose(*target))
            self.robot.event("launch_point", point=[float(i), float(j)], derived=True,
                             distance_cm=round(distance, 1), range_cm=launcher.range_cm,
                             heading=round(launcher.aim_heading(Pose(*point), target), 2))
            self.reason = f"derived: [{i}, {j}], {distance:.1f} cm from the target"
            return i, j
        raise ValueError(f"no free gridline crossing of the {field[0]} x {field[1]} tile field is within "
                         f"{self.param('max_miss_cm'):g} cm of the launcher's range ({launcher.range_cm:g} cm) of "
                         f"the target [{target_tiles[0]:.2f}, {target_tiles[1]:.2f}] tiles")

    def update(self) -> Status:
        self.feedback_message = self.reason
        return self.outcome
