"""Light localization at a gridline crossing (SPEC §3), with both colour sensors.

The robot stands near a crossing and turns a little more than a full
circle. Each colour sensor crosses the two lines four times per turn; the
colour filter times each crossing (its centre, the filter delay taken out)
and this module, a service, records the odometer heading every cycle, so a
crossing's heading is interpolated at its time. Each sensor gives one
light_fix (light_math.py); the module averages them.

Slip makes the wheels turn a little more than the body: the odometer
over-counts a rotation by a fraction (about slip_sigma·√(2/π) in the
simulator). The turn is long enough that each sensor sees its first line
again one revolution later; that pair measures the odometer's scale
(odometer degrees per true degree) and the headings are rescaled before the
fix, so the heading at the end of the turn is right too.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from executive import Module, Pose, Port
from executive.geometry import bearing_deg, wrap180, wrap360

from .light_math import light_fix
from .moves import LocalizationError, Mover, Routine
from .tracking import HeadingTrack

SIDES = ("left", "right")
REPEAT_TOLERANCE_DEG = 25.0   # a line seen again "one revolution later" within this


def sensor_placement(behind_cm: float, separation_cm: float) -> dict[str, tuple[float, float]]:
    """Each colour sensor's (distance from the rotation centre, bearing on the robot).

    Bearing as in light_math: 0 ahead, clockwise positive; the left sensor is
    behind and to the left, so its bearing is between 180 and 270.
    """
    half = 0.5 * separation_cm
    return {"left": (math.hypot(behind_cm, half), bearing_deg(-half, -behind_cm)),
            "right": (math.hypot(behind_cm, half), bearing_deg(half, -behind_cm))}


def rotation_scale(headings_by_side: dict[str, list[float]], tolerance_deg: float = REPEAT_TOLERANCE_DEG) -> float:
    """Odometer degrees per true degree, from lines seen again one revolution later.

    With four crossings per revolution, crossing i and i+4 of one sensor are
    the same line. Returns the mean of (h[i+4] - h[i]) / 360 over every such
    pair within tolerance of 360, or 1.0 when there is none.
    """
    ratios = []
    for hs in headings_by_side.values():
        for i in range(len(hs) - 4):
            span = hs[i + 4] - hs[i]
            if abs(abs(span) - 360.0) <= tolerance_deg:
                ratios.append(abs(span) / 360.0)
    return sum(ratios) / len(ratios) if ratios else 1.0


@dataclass(frozen=True)
class CrossingFix:
    """Where the rotation centre is relative to the crossing, and the heading.

    x_cm, y_cm: centre minus crossing (the frame of the odometer); the true
    heading at odometer heading h (unwrapped, as recorded) is
    h_ref + (h - h_ref) / scale + dtheta_deg.
    """
    x_cm: float
    y_cm: float
    dtheta_deg: float
    scale: float
    h_ref: float
    per_side: dict = field(default_factory=dict)
    counts: dict = field(default_factory=dict)

    def true_heading(self, odometer_unwrapped_deg: float) -> float:
        return wrap360(self.h_ref + (odometer_unwrapped_deg - self.h_ref) / self.scale + self.dtheta_deg)


def fix_from_crossings(headings_by_side: dict[str, list[float]], placement: dict[str, tuple[float, float]],
                       h_ref: float, max_pair_mismatch_deg: float = 20.0) -> CrossingFix:
    """Combine the crossings of both sensors into one CrossingFix.

    headings_by_side: each sensor's crossing headings (unwrapped odometer, in
    time order). Every run of four consecutive crossings spanning less than a
    revolution gives a light_fix; a sensor's fixes are averaged, then the
    sensors'. Raises LocalizationError when no sensor gives a fix.
    """
    scale = rotation_scale(headings_by_side)
    per_side, problems = {}, []
    counts = {side: len(hs) for side, hs in headings_by_side.items()}
    for side, hs in headings_by_side.items():
        if len(hs) < 4:
            problems.append(f"{side} sensor saw {len(hs)} line crossing{'s' if len(hs) != 1 else ''}")
            continue
        d, bearing = placement[side]
        rescaled = [h_ref + (h - h_ref) / scale for h in hs]
        fixes = []
        for i in range(len(rescaled) - 3):
            window = rescaled[i:i + 4]
            if abs(window[-1] - window[0]) >= 360.0:
                continue
            try:
                fixes.append(light_fix(window, d, bearing, max_pair_mismatch_deg))
            except ValueError as exc:
                problems.append(f"{side} sensor: {exc}")
        if fixes:
            ref = fixes[0].dtheta_deg
            per_side[side] = (sum(f.x_cm for f in fixes) / len(fixes), sum(f.y_cm for f in fixes) / len(fixes),
                              ref + sum(wrap180(f.dtheta_deg - ref) for f in fixes) / len(fixes))
    if not per_side:
        raise LocalizationError("light localization needs four gridline crossings per sensor: "
                                + "; ".join(problems))
    xs, ys, ts = zip(*per_side.values())
    ref = ts[0]
    dtheta = ref + sum(wrap180(t - ref) for t in ts) / len(ts)
    return CrossingFix(sum(xs) / len(xs), sum(ys) / len(ys), dtheta, scale, h_ref,
                       {k: tuple(round(v, 3) for v in val) for k, val in per_side.items()}, counts)


class LightLocalizer(Module):
    ROLE = "light_localizer"
    NAME = "crossing"
    DESCRIPTION = ("position and heading from one turn at a gridline crossing, both colour sensors, "
                   "the odometer's rotation scale measured on the way")
    SERVICE = True
    PORTS = (
        Port("turn_rate_dps", "float", 40.0, "deg/s", "body turn rate of the measuring turn",
             min=5.0, max=360.0, allow_ref=False),
        Port("sweep_deg", "float", 470.0, "deg", "how far the measuring turn goes (a full turn plus enough "
             "to see each sensor's first line again)", min=360.0, max=1080.0, allow_ref=False),
        Port("drive_speed_cms", "float", 10.0, "cm/s", "speed when driving to the crossing",
             min=1.0, max=50.0, allow_ref=False),
        Port("approach_turn_rate_dps", "float", 90.0, "deg/s", "body turn rate when facing the crossing",
             min=5.0, max=360.0, allow_ref=False),
        Port("max_pair_mismatch_deg", "float", 15.0, "deg", "the two lines' heading fixes must agree "
             "within this", min=0.5, max=45.0, allow_ref=False),
        Port("timeout_s", "float", 60.0, "s", "the routine fails after this long (executive clock)",
             min=1.0, allow_ref=False),
    )

    def __init__(self, **settings):
        super().__init__(**settings)
        self.track = HeadingTrack()
        self.recording = False

    def update(self, frame, now: float) -> None:
        if self.recording:
            self.track.push(now, self.robot.pose.theta_deg)

    def reset(self) -> None:
        self.recording = False
        self.track.clear()

    def fix_routine(self, robot) -> Routine:
        """Turn at the crossing and return a CrossingFix (the odometer is not changed)."""
        s = self.settings
        colour = robot.module("colour_filter")
        g = robot.geometry
        placement = sensor_placement(g.colour_behind_cm, g.colour_separation_cm)
        mover = Mover(robot, turn_rate_dps=s["turn_rate_dps"])
        yield from mover.wait(0.1)           # the filters settle on the floor where we stopped
        serial = colour.line_count
        self.track.clear()
        self.recording = True
        try:
            sweep = s["sweep_deg"]
            yield from mover.spin_until(s["turn_rate_dps"],
                                        lambda: True if self.track.turned_deg >= sweep else None,
                                        lambda: self.track.turned_deg, sweep + 90.0,
                                        f"the {sweep:g}° measuring turn")
            # a crossing still being timed by the filter finishes while we stand
            until = colour.count + getattr(colour, "window", 1) + 2
            deadline = robot.clock.now() + 1.0
            while colour.count < until and robot.clock.now() < deadline:
                yield
        finally:
            self.recording = False
        if len(self.track) < 2:
            raise LocalizationError("the measuring turn recorded no headings")
        t0, t1 = self.track.t[0], self.track.t[-1]
        by_side: dict[str, list[float]] = {side: [] for side in SIDES}
        for _, side, c in colour.crossings_since(serial):
            if t0 <= c.t_centre <= t1:
                by_side[side].append(self.track.heading_at(c.t_centre))
        fix = fix_from_crossings(by_side, placement, self.track.h[0], s["max_pair_mismatch_deg"])
        return fix

    def now_unwrapped(self, robot) -> float:
        """The odometer heading now, continuous with the last recorded turn."""
        last = self.track.latest
        h = robot.pose.theta_deg
        return h if last is None else last + wrap180(h - last)

    def localize_routine(self, robot, crossing_cm: tuple[float, float], move: bool = True) -> Routine:
        """Drive to the crossing (odometer frame), turn, set the odometer; returns the Pose."""
        cx, cy = crossing_cm
        if move:
            mover = Mover(robot, turn_rate_dps=self.settings["approach_turn_rate_dps"],
                          drive_speed_cms=self.settings["drive_speed_cms"])
            yield from mover.drive_to(cx, cy)
        fix = yield from self.fix_routine(robot)
        pose = Pose(cx + fix.x_cm, cy + fix.y_cm, fix.true_heading(self.now_unwrapped(robot)))
        robot.set_pose(pose)
        robot.event("localize_light", crossing_cm=[round(cx, 2), round(cy, 2)], x_cm=round(fix.x_cm, 3),
                    y_cm=round(fix.y_cm, 3), dtheta_deg=round(fix.dtheta_deg, 3), scale=round(fix.scale, 5),
                    crossings=fix.counts, per_side=fix.per_side)
        return pose
