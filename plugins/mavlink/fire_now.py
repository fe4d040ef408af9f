"""Fire now: a ground station's fire command (MAV_CMD_USER_1 / DO_SET_SERVO).

The balls asked for queue up and the launcher fires them one after another
on m1/m2 while the tree goes on, each through the launcher's salvo (the one
implementation of loading, firing and counting the magazine).  Each ball is
a salvo of one: the blackboard's `balls` reloads the magazine before each,
since a ground station may set BALLS, or ask for more, between two balls.
"""
from __future__ import annotations

from typing import Optional

from executive import Salvo

SOURCE = "ground station"
UNSIGNED_FIRE = ("the link is not signed: set the signing key (ISTALLION_MAVLINK_KEY or key_file), "
                 "or pass --allow-unsigned-fire")


def fire_refusal(signed: bool, allow_unsigned: bool, simulated: bool) -> str | None:
    """Why fire over the link is refused, or None: a real robot (`istallion run`, no
    simulator) needs a signed link or the explicit allow_unsigned_fire; a simulation
    (the robot has a simulator, whatever its clock) always may fire."""
    if signed or allow_unsigned or simulated:
        return None
    return UNSIGNED_FIRE


class GroundFire:
    """The balls a ground station asked for and the salvo under way.

    blackboard: the link's LinkBlackboard (the mission's ball count)."""

    def __init__(self, robot, blackboard):
        self._robot = robot
        self._bb = blackboard
        self.queue = 0                  # balls asked for and not fired yet (the one under way too)
        self._salvo: Optional[Salvo] = None
        self._fired = 0                 # over the run

    def check(self, count: int, waiting_for_start: bool) -> str | None:
        """Why `count` more balls cannot be fired now, or None."""
        robot = self._robot
        if not robot.has("ball_launcher"):
            return "this robot has no ball launcher"
        if waiting_for_start:
            return "the mission has not started"
        if robot.paused:
            return "the robot is paused"
        balls = self._bb.balls()
        left = balls if balls is not None else robot.module("ball_launcher").magazine.count
        left -= self.queue
        if left < count:
            return "the magazine is empty" if left < 1 else f"only {left} ball{'s' if left != 1 else ''} left"
        return None

    def step(self, frame, now: float) -> None:
        """One control cycle: start the next ball, or step the one under way."""
        robot = self._robot
        if self._salvo is None:
            if not self.queue or robot.paused:
                return
            self._salvo = robot.module("ball_launcher").salvo(1, self._bb.balls())
            if self._salvo.empty:
                self._give_up("the magazine is empty", stop_motors=False)
                return
        if robot.paused:                # the loop holds every motor still: give the shot up
            self._salvo.abandon()
            self._give_up("interrupted by a pause")
            return
        speeds, left = self._salvo.step(frame.tacho_deg, now)
        robot.set_speeds(**speeds)
        if self._salvo.error:
            self._give_up(self._salvo.error)
        elif left is not None:
            self._salvo = None
            self.queue -= 1
            self._bb.count_balls(left)
            self._fired += 1
            robot.event("fired", ball=self._fired, balls_left=left, source=SOURCE)

    def _give_up(self, reason: str, stop_motors: bool = True) -> None:
        """The rest of the queue is dropped."""
        self._salvo, self.queue = None, 0
        if stop_motors:
            self._robot.set_speeds(m1=0.0, m2=0.0)
        self._robot.event("fire_failed", reason=reason, source=SOURCE)
