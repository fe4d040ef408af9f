"""UMBmark (Borenstein & Feng 1996): the odometry's return-position error of
square runs, clockwise and counter-clockwise.

Per run, the robot starts at a known pose and drives a square back to it;
the return error is ε = (true end) − (odometry's end), both taken relative
to the run's start (so runs can follow one another without re-placing the
robot). The cluster of the clockwise runs' errors and that of the
counter-clockwise runs' each have a centre of gravity; the measure of
systematic odometry error is E_max,syst = max(|c.g. cw|, |c.g. ccw|).

Behaviours: `umbmark_start` notes the start (true and estimated pose) on
the blackboard; `umbmark_return` computes the run's error from it and
records it as an `umbmark_return` event. The true pose comes from the
driver (a simulator knows it); without it the event says so.
"""
from __future__ import annotations

import math

from py_trees.common import Access

from executive import Behaviour, Pose, Port, Status

START_KEY = "umbmark_start"


def in_start_frame(start: Pose, end: Pose) -> tuple[float, float]:
    """End position relative to the start, as (forward, right) of the start heading."""
    t = math.radians(start.theta_deg)
    dx, dy = end.x_cm - start.x_cm, end.y_cm - start.y_cm
    return dx * math.sin(t) + dy * math.cos(t), dx * math.cos(t) - dy * math.sin(t)


def from_start_frame(start: Pose, forward: float, right: float) -> tuple[float, float]:
    """A (forward, right) vector of the start heading as a field (dx, dy)."""
    t = math.radians(start.theta_deg)
    return forward * math.sin(t) + right * math.cos(t), forward * math.cos(t) - right * math.sin(t)


def return_error(true_start: Pose, true_end: Pose, est_start: Pose, est_end: Pose) -> tuple[float, float]:
    """ε = true − estimated return position, each relative to its own start (field axes of the
    estimated start heading). With est_start == true_start it is true_end − est_end."""
    tf, tr = in_start_frame(true_start, true_end)
    ef, er = in_start_frame(est_start, est_end)
    return from_start_frame(est_start, tf - ef, tr - er)


def centre_of_gravity(errors) -> tuple[float, float]:
    errors = list(errors)
    if not errors:
        raise ValueError("no runs")
    return (sum(e[0] for e in errors) / len(errors), sum(e[1] for e in errors) / len(errors))


def emax_syst(errors_cw, errors_ccw) -> float:
    """Borenstein & Feng's E_max,syst: the larger distance of the two clusters' centres from 0."""
    return max(math.hypot(*centre_of_gravity(errors_cw)), math.hypot(*centre_of_gravity(errors_ccw)))


def _pose_list(p: Pose | None):
    return None if p is None else [p.x_cm, p.y_cm, p.theta_deg]


class UmbmarkStart(Behaviour):
    TYPE = "umbmark_start"
    DESCRIPTION = "UMBmark: note the start of a run (estimated and, in simulation, true pose)"
    REQUIRES = ("odometer",)
    WRITES = (START_KEY,)

    def __init__(self, name="", params=None, refs=None):
        super().__init__(name, params, refs)
        self.out = self.attach_blackboard_client(name=f"{self.name} out")
        self.out.register_key(key=START_KEY, access=Access.WRITE)

    def update(self) -> Status:
        self.out.set(START_KEY, {"est": _pose_list(self.robot.pose),
                                 "true": _pose_list(self.robot.driver.true_pose())})
        return Status.SUCCESS


class UmbmarkReturn(Behaviour):
    TYPE = "umbmark_return"
    DESCRIPTION = "UMBmark: the run's return-position error (true − odometry), as an umbmark_return event"
    PORTS = (Port("direction", "str", description="the run's direction", choices=("cw", "ccw")),)
    REQUIRES = ("odometer",)

    def __init__(self, name="", params=None, refs=None):
        super().__init__(name, params, refs)
        self.read = self.attach_blackboard_client(name=f"{self.name} in")
        self.read.register_key(key=START_KEY, access=Access.READ)

    def update(self) -> Status:
        if not self.read.exists(START_KEY):
            self.feedback_message = "no umbmark_start before this umbmark_return"
            return Status.FAILURE
        start = self.read.get(START_KEY)
        est_end = self.robot.pose
        true_end = self.robot.driver.true_pose()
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
