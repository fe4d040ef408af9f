"""UMBmark behaviours (umbmark_math.py): `umbmark_start` notes the start of a run
(true and estimated pose, and the odometer's own) on the blackboard;
`umbmark_return` computes the run's error from it, records it as an
`umbmark_return` event, adds the run to the blackboard's list of runs and
reports E_max,syst over them for the summary (summary.json `results.umbmark`).

Each run gives two errors from the same drive: the estimate's (the odometry
with the corrector's gridline corrections: "corrector on") and the odometer
alone's (the same estimate with every correction undone, `uncorrected`:
"corrector off"). The square's moves are on the wheel tachometers, so the
robot drives the same whether or not the corrections are applied: the
odometer alone holds what it would hold with the corrector switched off. The
true pose comes from the robot's simulator (`robot.true_pose()`); without one
the event says so.
"""
from __future__ import annotations

import math

from py_trees.common import Access

from executive import Behaviour, Output, Pose, Port, Status

from .umbmark_math import centre_of_gravity, emax_syst, field_return_error, return_error

START_KEY = "umbmark_start"
RUNS_KEY = "umbmark_runs"


def _pose_list(p: Pose | None):
    return None if p is None else [round(p.x_cm, 4), round(p.y_cm, 4), round(p.theta_deg, 4)]


def _odometer_alone(robot, pose: Pose) -> Pose:
    """The estimate without the corrector's corrections (the estimate itself without a corrector)."""
    return robot.module("odometry_corrector").uncorrected(pose) if robot.has("odometry_corrector") else pose


class UmbmarkStart(Behaviour):
    TYPE = "umbmark_start"
    DESCRIPTION = ("UMBmark: note the start of a run (estimated pose, the odometer's own without the "
                   "corrections and, in simulation, the true pose) as an umbmark_start event")
    PORTS = (Output("start", "dict", START_KEY, "", "the run's start: estimated, odometer-alone and true pose "
                    "[x, y, theta] (true: null without a simulator)"),)
    REQUIRES = ("odometer",)

    def update(self) -> Status:
        est = self.robot.pose
        start = {"est": _pose_list(est), "odo": _pose_list(_odometer_alone(self.robot, est)),
                 "true": _pose_list(self.robot.true_pose())}
        self.write("start", start)
        self.robot.event("umbmark_start", **start)
        return Status.SUCCESS


def _figures(runs: list[dict], error_key: str) -> dict:
    """c.g. of each direction's errors and E_max,syst (null until both directions have a run)."""
    out: dict = {}
    errors = {d: [r[error_key] for r in runs if r["direction"] == d and r[error_key] is not None]
              for d in ("cw", "ccw")}
    for d, errs in errors.items():
        out[f"cg_{d}_cm"] = [round(v, 4) for v in centre_of_gravity(errs)] if errs else None
    out["emax_syst_cm"] = round(emax_syst(errors["cw"], errors["ccw"]), 4) if all(errors.values()) else None
    return out


def umbmark_results(runs: list[dict], corrector: str) -> dict:
    """What the summary shows (results.umbmark): both figures, the improvement, the runs."""
    on, off = _figures(runs, "error"), _figures(runs, "odometer_error")
    improvement = None
    if on["emax_syst_cm"] and off["emax_syst_cm"] is not None:
        improvement = round(off["emax_syst_cm"] / on["emax_syst_cm"], 2)
    return {"runs": {d: sum(r["direction"] == d for r in runs) for d in ("cw", "ccw")},
            "corrector": corrector,
            "corrector_on": {"what": "the estimate, with the gridline corrections", **on},
            "corrector_off": {"what": "the odometer alone (the corrections undone)", **off},
            "improvement": improvement,
            "errors_cm": [{"direction": r["direction"], "on": r["error"], "off": r["odometer_error"]}
                          for r in runs]}


class UmbmarkReturn(Behaviour):
    TYPE = "umbmark_return"
    DESCRIPTION = ("UMBmark: the run's return-position error (true − odometry, with and without the "
                   "corrections) as an umbmark_return event; E_max,syst over the runs so far in the summary")
    PORTS = (Port("direction", "str", description="the run's direction", choices=("cw", "ccw")),
             Port("start", "str", START_KEY, "", "the blackboard key the run's umbmark_start wrote "
                  "(its `start` output)", allow_ref=False),
             Output("runs", "list", RUNS_KEY, "", "every run's errors so far (this run appended): direction, "
                    "error and odometer_error [x, y] cm (null without ground truth)"))
    REQUIRES = ("odometer",)

    def __init__(self, name="", params=None, refs=None):
        super().__init__(name, params, refs)
        self.read = self.attach_blackboard_client(name=f"{self.name} in")
        self.read.register_key(key=self.params["start"], access=Access.READ)
        self.read.register_key(key=self.params["runs"], access=Access.READ)

    def update(self) -> Status:
        key = self.params["start"]
        if not self.read.exists(key):
            self.feedback_message = "no umbmark_start before this umbmark_return"
            return Status.FAILURE
        data = self._errors(self.read.get(key))
        self.robot.event("umbmark_return", **data)
        runs = list(self.read.get(self.params["runs"])) if self.read.exists(self.params["runs"]) else []
        runs.append({"direction": data["direction"], "error": data.get("error_xy_cm"),
                     "odometer_error": data.get("odometer_error_xy_cm")})
        self.write("runs", runs)
        corrector = "none"
        if self.robot.has("odometry_corrector"):
            corrector = "on" if self.robot.module("odometry_corrector").active else "off"
        self.robot.report("umbmark", umbmark_results(runs, corrector))
        self.feedback_message = f"return error {data['error_cm']} cm"
        return Status.SUCCESS

    def _errors(self, start: dict) -> dict:
        est_end = self.robot.pose
        odo_end = _odometer_alone(self.robot, est_end)
        true_end = self.robot.true_pose()
        data = {"direction": self.param("direction"), "est_end": _pose_list(est_end),
                "odometer_end": _pose_list(odo_end)}
        if true_end is None or start.get("true") is None:
            data["error_cm"] = None
            data["note"] = "no ground truth on this driver: measure the end position by hand"
            return data
        true_start, est_start = Pose(*start["true"]), Pose(*start["est"])
        # the estimate is corrected in the field frame; the odometer alone dead-reckons from its start
        ex, ey = field_return_error(true_start, true_end, est_start, est_end)
        # the odometer alone in its own start frame; the error on the same axes as the estimate's
        ox, oy = return_error(true_start, true_end, Pose(*(start.get("odo") or start["est"])), odo_end,
                              axes=est_start)
        data.update(error_x_cm=round(ex, 4), error_y_cm=round(ey, 4), error_cm=round(math.hypot(ex, ey), 4),
                    odometer_error_x_cm=round(ox, 4), odometer_error_y_cm=round(oy, 4),
                    odometer_error_cm=round(math.hypot(ox, oy), 4), true_end=_pose_list(true_end),
                    error_xy_cm=[round(ex, 4), round(ey, 4)], odometer_error_xy_cm=[round(ox, 4), round(oy, 4)])
        return data
