"""Odometry corrector service: both colour sensors crossing one gridline while
the robot drives along a field axis correct the heading (ε = atan(s/c)) and
the coordinate across the line (corrector_math.py, docs/conventions.md).

Every cycle, after the odometer, the service records the odometer state
(time, pose, unwrapped heading, centre travel). The colour filter reports
each completed line crossing with the time of the line's centre; the
service interpolates the recorded state at that time. When the other
sensor crosses the same line within a plausible travel, the pair gives a
fix, applied to the current pose as a correction (so the time between the
crossing and now costs nothing): the heading changes by the heading error
and the positions since the crossing turn with it, and the coordinate
across the line moves to where the line says.

A crossing is ignored while the robot turns (heading change during the
pass or between the two sensors), when the heading is not near a field
axis, when the pass is too long (driving along a line) or when no gridline
is near where the sensor should be. `enabled: false` switches it off;
behaviours that turn on purpose (localization) pause it.

The gridlines are k·T, k = 1 .. N-1, on the mission's field: N comes from the
blackboard's `field_size` (the mission's, replaced by the simulated field's
and the instructions'), so a field of any size is corrected on every line
(`field_tiles`); the old `field_size` setting is refused with that reason.
`uncorrected(pose)` undoes the corrections made since the pose was last set
from outside: the corrections add up to one rigid motion of the odometer's
frame (the odometer integrates the same wheel increments either way), kept
as `_moved` (UMBmark's "corrector off" figure from the same runs).
"""
from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

from py_trees.blackboard import Blackboard

from executive import (FIELD_SIZE_KEY, MAX_FIELD_TILES, TILE_CM, OdometryCorrector, Pose, PortError, Setting,
                       colour_sensor_position, turn_about, turn_all_about, wrap180, wrap360)

from .corrector_math import (OdoState, interpolate_state, line_axis_for_heading, line_fix, nearest_axis_heading,
                             nearest_gridline)


@dataclass(frozen=True)
class _Removed(Setting):
    """A setting that is gone: a config or --set that still gives it is told why."""

    def coerce(self, value):
        raise PortError(f"'{self.name}' is no longer a setting of the odometry corrector: it takes the "
                        f"field size from the mission's field (the blackboard's {FIELD_SIZE_KEY}, which the "
                        f"simulated field or the instructions fill); drop the setting")


def _tiles(value):
    """A field size [nx, ny] as two ints of at least 2, or None."""
    try:
        nx, ny = (int(round(float(v))) for v in value)
    except (TypeError, ValueError):
        return None
    return (nx, ny) if nx >= 2 and ny >= 2 else None


@dataclass(frozen=True)
class _Hit:
    side: str
    state: OdoState        # at the line's centre
    axis_heading: float


class TwoSensorCorrector(OdometryCorrector):
    NAME = "two_sensor"
    DESCRIPTION = ("corrects heading (atan(s/c)) and the coordinate across a gridline when both colour "
                   "sensors cross it while driving along a field axis")
    SETTINGS = (
        Setting("enabled", "bool", True, "", "false: never correct (the odometer runs alone)"),
        Setting("max_axis_error_deg", "float", 30.0, "deg", "ignore crossings when the heading is further "
                "than this from a field axis", min=1.0, max=44.0),
        Setting("max_turn_deg", "float", 2.0, "deg", "ignore a pair when the heading changed more than this "
                "between the two sensors' crossings (turning)", min=0.1, max=30.0),
        Setting("max_pass_cm", "float", 1.4, "cm", "ignore a pass over a line longer than this, measured "
                "across the line (a 1 cm line passes in about 1 cm; longer: along a line, or another line "
                "darkened the sensor too)", min=0.5, max=30.0),
        Setting("min_pass_cm", "float", 0.8, "cm", "ignore a pass during which the centre travelled less "
                "(a sensor swept over the line by a turn)", min=0.0, max=10.0),
        Setting("crossing_clearance_cm", "float", 1.0, "cm", "ignore a pass this close to a gridline "
                "crossing (the other line darkens the sensor too)", min=0.0, max=15.0),
        Setting("max_line_offset_cm", "float", 8.0, "cm", "a crossing counts only if the odometer puts the "
                "sensor this close to a gridline", min=0.5, max=15.0),
        Setting("heading_gain", "float", 1.0, "", "fraction of each heading fix applied", min=0.0, max=1.0),
        Setting("position_gain", "float", 1.0, "", "fraction of each coordinate fix applied", min=0.0, max=1.0),
        _Removed("field_size", "list", None, "tiles", "removed: the field size comes from the mission's "
                 "field (the blackboard's field_size)"),
        Setting("history_s", "float", 3.0, "s", "how long the odometer record is kept", min=0.5, max=60.0),
    )

    def __init__(self, **settings):
        super().__init__(**settings)
        self.paused_by: set[str] = set()
        self.corrections = 0
        self.rejected: dict[str, int] = {}
        self._colour = self._odometer = None   # looked up at the first update that needs them
        self._clear()

    def bind(self, robot) -> None:
        super().bind(robot)
        self._colour = self._odometer = None

    def _clear(self) -> None:
        # the corrections since the pose was last set from outside, as one rigid motion:
        # estimate = turn by phi about the origin, then shift by t (of the odometer alone)
        self._moved = (0.0, 0.0, 0.0)   # t_x, t_y, phi
        self._states: list[OdoState] = []
        self._times: list[float] = []
        self._pending: dict[str, _Hit] = {}
        self._serial = None

    def reset(self) -> None:
        self.paused_by.clear()
        self.corrections = 0
        self.rejected = {}
        self._clear()

    # -- pausing -----------------------------------------------------------------
    @property
    def active(self) -> bool:
        return bool(self.settings["enabled"]) and not self.paused_by

    def pause(self, owner: str) -> None:
        """Stop correcting until resume(owner) (a behaviour turning on purpose)."""
        self.paused_by.add(owner)

    def resume(self, owner: str) -> None:
        self.paused_by.discard(owner)

    def uncorrected(self, pose: Pose) -> Pose:
        tx, ty, phi = self._moved
        x, y = turn_about(pose.x_cm - tx, pose.y_cm - ty, 0.0, 0.0, -phi)
        return Pose(x, y, wrap360(pose.theta_deg - phi))

    def field_tiles(self) -> tuple[int, int]:
        """The field's size in tiles: the mission's (the blackboard's field_size: the mission's
        value, replaced by the simulated field's and the instructions'), else the simulated
        field's, else the pathfinder's; else gridlines up to MAX_FIELD_TILES."""
        try:
            tiles = _tiles(Blackboard.get("/" + FIELD_SIZE_KEY))
        except KeyError:
            tiles = None
        robot = self.robot
        if tiles is None and robot.simulator is not None:
            tiles = _tiles(robot.simulator.map_hints().get(FIELD_SIZE_KEY))
        if tiles is None and robot.has("pathfinder"):
            tiles = _tiles(robot.module("pathfinder").field_tiles)
        return tiles or (MAX_FIELD_TILES, MAX_FIELD_TILES)

    def _reject(self, why: str) -> None:
        self.rejected[why] = self.rejected.get(why, 0) + 1

    # -- the service -------------------------------------------------------------
    def update(self, frame, now: float) -> None:
        # the robot's modules do not change once bound: looked up once (this runs every cycle)
        colour = self._colour
        if colour is None:
            colour = self._colour = self.robot.module("colour_filter")
        if not self.active:
            if self._states:   # else it is clear already (the record starts again after a clear)
                self._clear()
            self._serial = colour.line_count
            return
        odo = self._odometer
        if odo is None:
            odo = self._odometer = self.robot.module("odometer")
        pose = odo.pose
        travel = float(odo.travel_cm)
        if self._states:
            last = self._states[-1]
            h = last.h + wrap180(pose.theta_deg - last.h)
            jumped = (math.hypot(pose.x_cm - last.x, pose.y_cm - last.y) > abs(travel - last.travel) + 1.0
                      or abs(h - last.h) > 30.0)
            if jumped or now <= last.t:   # someone set the pose: the record no longer fits
                self._clear()
        if not self._states:
            h = pose.theta_deg
        states, times = self._states, self._times
        states.append(OdoState(now, pose.x_cm, pose.y_cm, h, travel))
        times.append(now)
        cutoff = now - self.settings["history_s"]
        if times[0] < cutoff:   # else bisect would say 0: nothing to forget
            # one cycle a time: mostly just the oldest goes (what bisect would say, without its search)
            keep_from = 1 if times[1] >= cutoff else bisect.bisect_left(times, cutoff)
            del states[:keep_from]
            del times[:keep_from]
        if self._serial is None:
            self._serial = colour.line_count
            return
        if self._pending:
            self._prune(self._states[-1])
        if colour.line_count > self._serial:   # else there is no crossing after self._serial
            for serial, side, crossing in colour.crossings_since(self._serial):
                self._serial = serial
                self._on_crossing(side, crossing)

    def _on_crossing(self, side: str, crossing) -> None:
        s = self.settings
        at = interpolate_state(self._states, self._times, crossing.t_centre)
        enter = interpolate_state(self._states, self._times, crossing.t_enter)
        leave = interpolate_state(self._states, self._times, crossing.t_exit)
        if at is None or enter is None or leave is None:
            return self._reject("not recorded")
        passed = abs(leave.travel - enter.travel)
        if passed < s["min_pass_cm"] or abs(leave.h - enter.h) > s["max_turn_deg"]:
            return self._reject("turning")
        axis_heading = nearest_axis_heading(at.h)
        off_axis = wrap180(at.h - axis_heading)
        if abs(off_axis) > s["max_axis_error_deg"]:
            return self._reject("off axis")
        if passed * math.cos(math.radians(off_axis)) > s["max_pass_cm"]:
            return self._reject("pass too long")
        if self._near_other_line(at, side, axis_heading):
            return self._reject("near a crossing")
        hit = _Hit(side, at, axis_heading)
        other = self._pending.get("left" if side == "right" else "right")
        self._pending[side] = hit
        if other is None:
            return None
        g = self.robot.geometry
        max_s = g.colour_separation_cm * math.tan(math.radians(s["max_axis_error_deg"])) + 1.0
        ds = hit.state.travel - other.state.travel
        if other.axis_heading != axis_heading or abs(ds) > max_s:
            return None   # not the same line: keep this hit as the new first one
        if abs(hit.state.h - other.state.h) > s["max_turn_deg"]:
            self._pending.pop(other.side)
            return self._reject("turning")
        self._pending.clear()
        self._correct(other, hit)
        return None

    def _near_other_line(self, at: OdoState, side: str, axis_heading: float) -> bool:
        """Is the sensor near a gridline parallel to the motion (so near a crossing)?"""
        g = self.robot.geometry
        sx, sy = colour_sensor_position(at.x, at.y, at.h, g.colour_behind_cm, g.colour_separation_cm, side)
        # driving north/south crosses y lines; the parallel lines are x = k*T, and vice versa
        k = 0 if line_axis_for_heading(axis_heading) == "y" else 1
        coord = (sx, sy)[k]
        line = nearest_gridline(coord, TILE_CM, self.field_tiles()[k])
        return abs(coord - line) < self.settings["crossing_clearance_cm"]

    def _prune(self, state: OdoState) -> None:
        """Forget a waiting first hit once the robot has turned or gone too far since."""
        s, g = self.settings, self.robot.geometry
        max_s = g.colour_separation_cm * math.tan(math.radians(s["max_axis_error_deg"])) + 1.0
        for side, hit in list(self._pending.items()):
            if abs(state.h - hit.state.h) > s["max_turn_deg"] or abs(state.travel - hit.state.travel) > max_s:
                del self._pending[side]

    def _correct(self, first: _Hit, second: _Hit) -> None:
        s, g = self.settings, self.robot.geometry
        at = second.state
        heading = wrap360(at.h)
        axis = line_axis_for_heading(heading)
        sizes = self.field_tiles()
        k = 0 if axis == "x" else 1
        lines = []
        for hit in (first, second):
            sx, sy = colour_sensor_position(hit.state.x, hit.state.y, hit.state.h, g.colour_behind_cm,
                                            g.colour_separation_cm, hit.side)
            coord = (sx, sy)[k]
            lines.append((coord, nearest_gridline(coord, TILE_CM, int(sizes[k]))))
        if lines[0][1] != lines[1][1] or any(abs(c - ln) > s["max_line_offset_cm"] for c, ln in lines):
            return self._reject("no gridline there")
        line = lines[1][1]
        travel_between = at.travel - first.state.travel
        fix = line_fix(heading, travel_between, first.side, line, g.colour_behind_cm, g.colour_separation_cm)
        dtheta = wrap180(fix.theta_deg - heading) * s["heading_gain"]
        dcoord = (fix.coord_cm - (at.x, at.y)[k]) * s["position_gain"]
        odo = self.robot.module("odometer")
        now = odo.pose
        x, y = turn_about(now.x_cm, now.y_cm, at.x, at.y, dtheta)
        if axis == "x":
            x += dcoord
        else:
            y += dcoord
        odo.set_pose(Pose(x, y, wrap360(now.theta_deg + dtheta)))
        self._shift_record(at, dtheta, dcoord, k)
        tx, ty, phi = self._moved
        tx, ty = turn_about(tx, ty, at.x, at.y, dtheta)
        self._moved = (tx + dcoord * (k == 0), ty + dcoord * (k == 1), phi + dtheta)
        self.corrections += 1
        self.robot.event("odometry_correction", axis=axis, line_cm=round(line, 3), dtheta_deg=round(dtheta, 3),
                         dcoord_cm=round(dcoord, 3), s_cm=round(travel_between, 3), first=first.side)

    def _shift_record(self, at: OdoState, dtheta: float, dcoord: float, k: int) -> None:
        """Apply the same correction to the record, so it stays continuous with the pose."""
        out = []
        turned = turn_all_about([(st.x, st.y) for st in self._states], at.x, at.y, dtheta)
        for st, (x, y) in zip(self._states, turned):
            if k == 0:
                x += dcoord
            else:
                y += dcoord
            out.append(OdoState(st.t, x, y, st.h + dtheta, st.travel))
        self._states = out
