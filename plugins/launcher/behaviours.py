"""fire: load and fire balls with the ball launcher, optionally aiming first."""
from __future__ import annotations

from py_trees.common import Access

from executive import Behaviour, Port, PortError, Status, tiles_to_cm

from .launcher_math import MagazineEmpty

BALLS_KEY = "balls"


class Fire(Behaviour):
    TYPE = "fire"
    DESCRIPTION = ("fire balls: the launcher's load-and-fire sequence once per ball; the magazine count "
                   "comes from the blackboard's 'balls' (written back after each shot) or the launcher")
    REQUIRES = ("ball_launcher",)
    WRITES = (BALLS_KEY,)
    PORTS = (
        Port("count", "int", -1, "balls", "how many to fire; -1: every ball in the magazine", min=-1),
        Port("target", "point", None, "tiles", "turn to face this point first (needs a navigator); "
             "null: fire where the robot faces"),
        Port("use_blackboard", "bool", True, "", "take the magazine count from the blackboard's 'balls' "
             "when it is set, and write the count left back after each shot"),
    )

    def __init__(self, name="", params=None, refs=None):
        super().__init__(name, params, refs)
        self.balls_bb = self.attach_blackboard_client(name=f"{self.name} balls")
        self.balls_bb.register_key(key=BALLS_KEY, access=Access.WRITE)

    def initialise(self) -> None:
        self.launcher = self.robot.module("ball_launcher")
        self.refused, self.shot, self.turn, self.fired = "", None, None, 0
        if self.param("use_blackboard") and self.balls_bb.exists(BALLS_KEY):
            try:
                self.launcher.load_magazine(int(self.balls_bb.get(BALLS_KEY)))
            except (TypeError, ValueError) as exc:
                self.refused = f"blackboard 'balls' is not a ball count: {exc}"
                return
        count = self.param("count")
        self.count = self.launcher.magazine.count if count < 0 else count
        try:
            target = self.param("target")
        except PortError as exc:
            self.refused = str(exc)
            return
        if target is not None:
            if not self.robot.has("navigator"):
                self.refused = "aiming at a target needs a navigator module"
                return
            target_cm = tiles_to_cm(target)
            heading = self.launcher.aim_heading(self.robot.pose, target_cm)
            self.turn = self.robot.module("navigator").turn(heading)
            pose = self.robot.pose
            self.robot.event("aim", target=list(target), heading=round(heading, 2),
                             distance_cm=round(pose.distance_to(type(pose)(*target_cm)), 1),
                             range_cm=self.launcher.settings["range_cm"])

    def update(self) -> Status:
        if self.refused:
            self.feedback_message = self.refused
            return Status.FAILURE
        if self.turn is not None:
            left, right, done = self.turn.step(self.robot.pose)
            self.robot.drive(left, right)
            if not done:
                self.feedback_message = "aiming"
                return Status.RUNNING
            self.turn = None
        if self.shot is None:
            if self.fired >= self.count:
                self.feedback_message = f"fired {self.fired}"
                return Status.SUCCESS
            if self.launcher.magazine.empty:
                self.feedback_message = (f"the magazine is empty after {self.fired} of {self.count} "
                                         f"ball{'s' if self.count != 1 else ''}")
                return Status.FAILURE
            self.shot = self.launcher.shot(self.robot.frame.tacho_deg, self.clock.now())
        speeds, done, error = self.shot.step(self.robot.frame.tacho_deg, self.clock.now())
        self.robot.set_speeds(**speeds)
        if error:
            self.feedback_message = error
            return Status.FAILURE
        if done:
            self.shot = None
            try:
                left = self.launcher.magazine.take()
            except MagazineEmpty:  # pragma: no cover - checked before the shot started
                left = 0
            self.fired += 1
            if self.param("use_blackboard"):
                self.balls_bb.set(BALLS_KEY, left)
            pose = self.robot.pose
            self.robot.event("fired", ball=self.fired, balls_left=left,
                             pose=[round(pose.x_cm, 2), round(pose.y_cm, 2), round(pose.theta_deg, 2)])
            if self.fired >= self.count:
                self.feedback_message = f"fired {self.fired}"
                return Status.SUCCESS
        self.feedback_message = f"ball {self.fired + 1} of {self.count}"
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if self.robot is not None:
            self.robot.set_speeds(m1=0.0, m2=0.0)
            if self.turn is not None:
                self.robot.drive(0.0, 0.0)
