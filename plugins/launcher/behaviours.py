"""fire: load and fire balls with the ball launcher, optionally aiming first."""
from __future__ import annotations

from typing import Optional

from executive import (BallLauncher, Behaviour, Motion, Output, Port, PortError, Pose, Salvo, Status,
                       tiles_to_cm)


# a target this much beyond the range still counts as in range (the pose estimate's own error)
RANGE_TOLERANCE_CM = 2.0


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
        if distance > self.launcher.range_cm + RANGE_TOLERANCE_CM:
            self.robot.warn(f"'{self.name}' fires at a target {distance:.0f} cm away, beyond the launcher's "
                            f"range of {self.launcher.range_cm:g} cm", node=self.name,
                            distance_cm=round(distance, 1), range_cm=self.launcher.range_cm)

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
        return self._fire()

    def _fire(self) -> Status:
        """One cycle of the salvo: the next shot's motor speeds, a ball counted when a shot ends."""
        salvo = self.salvo
        if salvo.done:
            self.feedback_message = f"fired {salvo.fired}"
            return Status.SUCCESS
        if salvo.empty:
            self.feedback_message = (f"the magazine is empty after {salvo.fired} of {salvo.count} "
                                     f"ball{'s' if salvo.count != 1 else ''}")
            return Status.FAILURE
        speeds, left = salvo.step(self.robot.frame.tacho_deg, self.clock.now())
        self.robot.set_speeds(**speeds)
        if salvo.error:
            self.feedback_message = salvo.error
            return Status.FAILURE
        if left is not None:
            if self.param("use_blackboard"):
                self.write("balls", left)
            pose = self.robot.pose
            self.robot.event("fired", ball=salvo.fired, balls_left=left,
                             pose=[round(pose.x_cm, 2), round(pose.y_cm, 2), round(pose.theta_deg, 2)])
            if salvo.done:
                self.feedback_message = f"fired {salvo.fired}"
                return Status.SUCCESS
        self.feedback_message = f"ball {salvo.fired + 1} of {salvo.count}"
        return Status.RUNNING

    def terminate(self, new_status: Status) -> None:
        if self.robot is not None:
            if self.salvo is not None:
                self.salvo.abandon()
            self.robot.set_speeds(m1=0.0, m2=0.0)
            if self.turn is not None:
                self.robot.drive(0.0, 0.0)
