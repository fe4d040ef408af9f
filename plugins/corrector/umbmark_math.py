"""UMBmark (Borenstein & Feng 1996): the odometry's return-position error of
square runs, clockwise and counter-clockwise.

Per run, the robot starts at a known pose and drives a square back to it;
the return error is ε = (true end) − (odometry's end), both taken relative
to the run's start (so runs can follow one another without re-placing the
robot). The cluster of the clockwise runs' errors and that of the
counter-clockwise runs' each have a centre of gravity; the measure of
systematic odometry error is E_max,syst = max(|c.g. cw|, |c.g. ccw|).
"""
from __future__ import annotations

import math

from executive import Pose


def in_start_frame(start: Pose, end: Pose) -> tuple[float, float]:
    """End position relative to the start, as (forward, right) of the start heading."""
    t = math.radians(start.theta_deg)
    dx, dy = end.x_cm - start.x_cm, end.y_cm - start.y_cm
    return dx * math.sin(t) + dy * math.cos(t), dx * math.cos(t) - dy * math.sin(t)


def from_start_frame(start: Pose, forward: float, right: float) -> tuple[float, float]:
    """A (forward, right) vector of the start heading as a field (dx, dy)."""
    t = math.radians(start.theta_deg)
    return forward * math.sin(t) + right * math.cos(t), forward * math.cos(t) - right * math.sin(t)


def return_error(true_start: Pose, true_end: Pose, est_start: Pose, est_end: Pose,
                 axes: Pose | None = None) -> tuple[float, float]:
    """ε = true − estimated return position, each relative to its own start, on the field axes
    of the estimated start heading (or of `axes`' heading). With est_start == true_start it is
    true_end − est_end."""
    tf, tr = in_start_frame(true_start, true_end)
    ef, er = in_start_frame(est_start, est_end)
    return from_start_frame(axes or est_start, tf - ef, tr - er)


def field_return_error(true_start: Pose, true_end: Pose, est_start: Pose, est_end: Pose) -> tuple[float, float]:
    """ε for an estimate held in the field frame (corrected from gridlines): how much more the
    estimate is off at the end than at the start, (true − est)_end − (true − est)_start, field
    axes. A start heading error then costs nothing (it would turn the whole displacement in
    `return_error`); with est_start == true_start both are true_end − est_end."""
    return ((true_end.x_cm - est_end.x_cm) - (true_start.x_cm - est_start.x_cm),
            (true_end.y_cm - est_end.y_cm) - (true_start.y_cm - est_start.y_cm))


def centre_of_gravity(errors) -> tuple[float, float]:
    errors = list(errors)
    if not errors:
        raise ValueError("no runs")
    return (sum(e[0] for e in errors) / len(errors), sum(e[1] for e in errors) / len(errors))


def emax_syst(errors_cw, errors_ccw) -> float:
    """Borenstein & Feng's E_max,syst: the larger distance of the two clusters' centres from 0."""
    return max(math.hypot(*centre_of_gravity(errors_cw)), math.hypot(*centre_of_gravity(errors_ccw)))
