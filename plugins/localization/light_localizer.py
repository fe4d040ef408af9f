"""Light localization at a gridline crossing (docs/conventions.md, Formulas), with both colour sensors.

The robot stands near a crossing and turns a little more than a full
circle. Each colour sensor crosses the two lines four times per turn; the
colour filter times each crossing (its centre, the filter delay taken out)
and this module, a service, records the odometer heading every cycle, so a
crossing's heading is interpolated at its time. Each sensor's crossings give
light fixes, which fix_from_crossings (light_math.py) averages.

Slip makes the wheels turn a little more than the body: the odometer
over-counts a rotation by a fraction (about slip_sigma·√(2/π) in the
simulator). The turn is long enough that each sensor sees its first line
again one revolution later; that pair measures the odometer's scale
(odometer degrees per true degree) and the headings are rescaled before the
fix, so the heading at the end of the turn is right too.
"""
from __future__ import annotations

from executive import LightLocalizer, LocalizationError, Pose, Routine, Setting, wrap180

from .light_math import fix_from_crossings, sensor_placement
from .moves import Mover
from .recording import RecordsHeading


class CrossingLocalizer(RecordsHeading, LightLocalizer):
    NAME = "crossing"
    DESCRIPTION = ("position and heading from one turn at a gridline crossing, both colour sensors, "
                   "the odometer's rotation scale measured on the way")
    SERVICE = True
    SETTINGS = (
        Setting("turn_rate_dps", "float", 40.0, "deg/s", "body turn rate of the measuring turn",
                min=5.0, max=360.0),
        Setting("sweep_deg", "float", 470.0, "deg", "how far the measuring turn goes (a full turn plus enough "
                "to see each sensor's first line again)", min=360.0, max=1080.0),
        Setting("drive_speed_cms", "float", 10.0, "cm/s", "speed when driving to the crossing",
                min=1.0, max=50.0),
        Setting("approach_turn_rate_dps", "float", 90.0, "deg/s", "body turn rate when facing the crossing",
                min=5.0, max=360.0),
        Setting("max_pair_mismatch_deg", "float", 15.0, "deg", "the two lines' heading fixes must agree "
                "within this", min=0.5, max=45.0),
        Setting("timeout_s", "float", 60.0, "s", "the routine fails after this long (executive clock)",
                min=1.0),
    )

    @property
    def timeout_s(self) -> float:
        return self.settings["timeout_s"]

    def fix_routine(self, robot) -> Routine:
        """Turn at the crossing and return a CrossingFix (the odometer is not changed)."""
        s = self.settings
        colour = robot.module("colour_filter")
        g = robot.geometry
        placement = sensor_placement(g.colour_behind_cm, g.colour_separation_cm)
        mover = Mover(robot, turn_rate_dps=s["turn_rate_dps"])
        yield from mover.wait(0.1)           # the filters settle on the floor where we stopped
        serial = colour.line_count
        with self.recorded():
            sweep = s["sweep_deg"]
            yield from mover.spin_until(s["turn_rate_dps"],
                                        lambda: True if self.track.turned_deg >= sweep else None,
                                        lambda: self.track.turned_deg, sweep + 90.0,
                                        f"the {sweep:g}° measuring turn")
            # a crossing still being timed by the filter finishes while we stand
            until = colour.count + colour.window + 2
            deadline = robot.clock.now() + 1.0
            while colour.count < until and robot.clock.now() < deadline:
                yield
        if len(self.track) < 2:
            raise LocalizationError("the measuring turn recorded no headings")
        t0, t1 = self.track.t[0], self.track.t[-1]
        by_side: dict[str, list[float]] = {side: [] for side in colour.SIDES}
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
