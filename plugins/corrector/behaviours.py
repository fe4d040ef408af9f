"""UMBmark behaviours (umbmark_math.py): `umbmark_start` notes the start of a run
(true and estimated pose) on the blackboard; `umbmark_return` computes the
run's error from it and records it as an `umbmark_return` event. The true
pose comes from the robot's simulator (`robot.true_pose()`); without one the
event says so.
"""
from __future__ import annotations

import math

from py_trees.common import Access

from executive import Behaviour, Output, Pose, Port, Status

from .umbmark_math import return_error

START_KEY = "umbmark_start"


def _pose_list(p: Pose | None):
    return None if p is None else [p.x_cm, p.y_cm, p.theta_deg]


class UmbmarkStart(Behaviour):
    TYPE = "umbmark_start"
    DESCRIPTION = "UMBmark: note the start of a run (estimated and, in simulation, true pose)"
    PORTS = (Output("start", "dict", START_KEY, "", "the run's start: estimated and true pose [x, y, theta] "
                    "(true: null without a simulator)"),)
    REQUIRES = ("odometer",)

    def update(self) -> Status:
        self.write("start", {"est": _pose_list(self.robot.pose), "true": _pose_list(self.robot.true_pose())})
        return Status.SUCCESS


class UmbmarkReturn(Behaviour):
    TYPE = "umbmark_return"
    DESCRIPTION = "UMBmark: the run's return-position error (true − odometry), as an umbmark_return event"
    PORTS = (Port("direction", "str", description="the run's direction", choices=("cw", "ccw")),
             Port("start", "str", START_KEY, "", "the blackboard key the run's umbmark_start wrote "
                  "(its `start` output)", allow_ref=False))
    REQUIRES = ("odometer",)

    def __init__(self, name="", params=None, refs=None):
        super().__init__(name, params, refs)
        self.read = self.attach_blackboard_client(name=f"{self.name} in")
        self.read.register_key(key=self.params["start"], access=Access.READ)

    def update(self) -> Status:
        key = self.params["start"]
        if not self.read.exists(key):
            self.feedback_message = "no umbmark_start before this umbmark_return"
            return Status.FAILURE
        start = self.read.get(key)
        est_end = self.robot.pose
        true_end = self.robot.true_pose()
        data = {"direction": self.param("direction"), "est_end": _pose_list(est_end)}
        if true_end is None or start["true"] is None:
            data["error_cm"] = None
            data["note"] = "no ground truth on this driver: measure the end position by hand"
        else:
            ex, ey = return_error(Pose(*start["true"]), true_end, Pose(*start["est"]), est_end)
            data.update(error_x_cm=round(ex, 4), error_y_cm=round(ey, 4), error_cm=round(math.hypot(ex, ey), 4),
                        true_end=_pose_list(true_end))
        self.robot.event("umbmark_return", **data)
        self.feedback_message = f"return error {data['error_cm']} cm"
        return Status.SUCCESS
