"""Ultrasonic corner localization: heading from the wall edges, then a rough
position from the distances to the two corner walls (docs/conventions.md, Formulas).

The module is a service: while a routine runs it records, every control
cycle, the odometer heading and the filtered distance, so an edge is timed
to the cycle. The routines are generators (executive.Routine) a behaviour
steps once per tick. The measurements are made in the corner-local frame of
ultrasonic_math.py (the corner's walls are x = 0 and y = 0); the odometer is
set in the field frame through executive.corner_transform, so traces and
pictures show the robot where it is all along.
"""
from __future__ import annotations

import statistics
from dataclasses import dataclass

from executive import LocalizationError, Pose, Routine, Setting, UltrasonicLocalizer, corner_transform, wrap360

from .moves import Mover
from .retry import PermanentLocalizationError
from .recording import RecordsHeading
from .tracking import EdgeFinder, WallState
from .ultrasonic_math import heading_correction, local_heading_to_field, position_from_walls, swept_arc_midpoint

FACING = {"west": 270.0, "south": 180.0}   # corner-local headings that face the corner's walls


@dataclass(frozen=True)
class HeadingFix:
    alpha_deg: float        # odometer heading at the first sweep's edge
    beta_deg: float         # odometer heading at the reverse sweep's edge
    dtheta_deg: float       # correction applied: true = odometer + dtheta
    edge: str


class WallEdgeLocalizer(RecordsHeading, UltrasonicLocalizer):
    NAME = "wall_edges"
    DESCRIPTION = ("heading from the two edges of the corner walls (falling or rising edge), then the "
                   "distances to the two walls; uses the filtered ultrasonic distance")
    SERVICE = True
    SETTINGS = (
        Setting("turn_rate_dps", "float", 60.0, "deg/s", "body turn rate while sweeping for the edges",
                min=5.0, max=360.0),
        Setting("wall_threshold_cm", "float", 45.0, "cm", "a filtered distance below this is a wall",
                min=3.0, max=255.0),
        Setting("wall_hysteresis_cm", "float", 3.0, "cm", "the wall is gone only above threshold + this",
                min=0.0, max=100.0),
        Setting("min_arc_deg", "float", 30.0, "deg", "an edge counts only after the opposite state held "
                "over this much turn: a start facing the wall (falling edge) first turns until open field "
                "held this long, and a no-echo burst cannot pass for open field", min=0.0, max=90.0),
        Setting("confirm_open_deg", "float", 40.0, "deg", "a wall-to-open edge (rising) counts only when open "
                "field then holds over this much turn (shorter open runs are no-echo bursts); its heading "
                "is where the open run began", min=0.0, max=90.0),
        Setting("min_open_arc_deg", "float", 70.0, "deg", "a measured open arc (between the two walls' "
                "edges) below this is measured again", min=1.0, max=359.0),
        Setting("max_open_arc_deg", "float", 165.0, "deg", "and above this", min=1.0, max=359.0),
        Setting("retries", "int", 2, "", "how many times an implausible arc is measured again", min=0, max=10),
        Setting("max_sweep_deg", "float", 480.0, "deg", "a sweep that finds no edge within this much turn fails",
                min=90.0, max=1080.0),
        Setting("distance_samples", "int", 15, "values", "filtered distances whose median is one wall distance "
                "(no-echo values left out)", min=1, max=99),
        Setting("no_echo_cm", "float", 255.0, "cm", "the sensor's no-echo reading: a filtered value at or above "
                "it is not a wall distance", min=1.0, max=1000.0),
        Setting("timeout_s", "float", 90.0, "s", "the routine fails after this long (executive clock)",
                min=1.0),
    )

    def __init__(self, **settings):
        super().__init__(**settings)
        self.distances: list = []      # filtered distance of each recorded cycle

    @property
    def timeout_s(self) -> float:
        return self.settings["timeout_s"]

    # -- the service: record every cycle while a routine runs ----------------
    def record(self, frame, now: float) -> None:
        self.distances.append(self.robot.module("ultrasonic_filter").distance_cm)

    def clear_records(self) -> None:
        super().clear_records()
        self.distances.clear()

    # -- routines ----------------------------------------------------------
    def mover(self, robot) -> Mover:
        return Mover(robot, turn_rate_dps=self.settings["turn_rate_dps"])

    def _sweep(self, robot, rate: float, finder, what: str) -> Routine:
        """Spin until the EdgeFinder answers on the per-cycle records; returns its heading."""
        s = self.settings
        state = WallState(s["wall_threshold_cm"], s["wall_hysteresis_cm"])
        seen = [0]

        def found():
            while seen[0] < len(self.distances):
                i = seen[0]
                seen[0] += 1
                hit = finder.push(self.track.h[i], state.push(self.distances[i]))
                if hit is not None:
                    return hit
            return None

        with self.recorded():
            return (yield from self.mover(robot).spin_until(rate, found, lambda: self.track.turned_deg,
                                                             s["max_sweep_deg"], what))

    def _wait_for_filter(self, robot) -> Routine:
        f = robot.module("ultrasonic_filter")
        deadline = robot.clock.now() + 2.0
        while f.distance_cm is None:
            if robot.clock.now() > deadline:
                raise PermanentLocalizationError("the ultrasonic filter gave no distance within 2 s "
                                        "(is the sensor connected?)")
            yield

    def _facing_wall(self, robot) -> Routine:
        """Is a wall in front now? The median over a few cycles standing still."""
        with self.recorded():
            yield from Mover(robot).wait(0.3)
        known = [d for d in self.distances if d is not None]
        return WallState(self.settings["wall_threshold_cm"], 0.0).push(
            statistics.median(known) if known else None)

    def _measure_edges(self, robot, edge: str) -> Routine:
        """Sweep clockwise, then back, for the edges; returns (alpha, beta, arc swept between them).

        A measured open arc outside [min_open_arc_deg, max_open_arc_deg] (a
        long run of no-echo readings taken for open field, say) is measured
        again, up to `retries` times.
        """
        s = self.settings
        rate = s["turn_rate_dps"]
        thr = s["wall_threshold_cm"]
        # falling: the sweeps start facing open field; rising: facing the wall
        start_wall = edge == "rising"
        never_wall = (f"no wall nearer than {thr:g} cm seen in a full turn: is the robot in a corner? "
                      f"(wall_threshold_cm {thr:g})")
        always_wall = (f"a wall nearer than {thr:g} cm is seen in every direction: the wall threshold "
                       f"is too large for this corner")
        # the edge state: a wall (falling) needs no confirmation, open field (rising) does
        confirm = s["confirm_open_deg"] if start_wall else 0.0
        lo, hi = s["min_open_arc_deg"], s["max_open_arc_deg"]
        for attempt in range(s["retries"] + 1):
            initial = yield from self._facing_wall(robot)
            if initial != start_wall:
                # the first sweep turns until the start state has held min_arc_deg, then finds the edge
                robot.event("localize_ultrasonic", step="starting", edge=edge,
                            facing="wall" if initial else "open field",
                            note="turning away first" if initial else "turning to the wall first")
            alpha = yield from self._sweep(robot, rate, EdgeFinder(not start_wall, s["min_arc_deg"], confirm),
                                           always_wall if start_wall else never_wall)
            beta = yield from self._sweep(robot, -rate, EdgeFinder(not start_wall, s["min_arc_deg"], confirm),
                                          (always_wall if start_wall else never_wall) + " (reverse sweep)")
            arc = wrap360(alpha - beta)   # swept counter-clockwise from alpha to beta
            open_arc = arc if edge == "falling" else 360.0 - arc
            if lo <= open_arc <= hi:
                return alpha, beta, arc
            robot.event("localize_ultrasonic", step="retry", edge=edge, attempt=attempt + 1,
                        open_arc_deg=round(open_arc, 2))
        raise LocalizationError(f"the open arc between the walls measured {open_arc:.0f}° "
                                f"(expected {lo:g}–{hi:g}°) in {s['retries'] + 1} tries: "
                                f"the walls are not a corner, or the echo is missing too often")

    def heading_routine(self, robot, edge: str = "falling", corner: int = 0) -> Routine:
        """Find the heading; sets the odometer's field heading for the corner, returns a HeadingFix."""
        if edge not in ("falling", "rising"):
            raise PermanentLocalizationError(f"edge must be 'falling' or 'rising', got {edge!r}")
        yield from self._wait_for_filter(robot)
        alpha, beta, arc = yield from self._measure_edges(robot, edge)
        try:
            dtheta = heading_correction(alpha, beta, edge, "cw")
        except ValueError as exc:
            raise LocalizationError(f"ultrasonic edges unusable: {exc}") from None
        p = robot.pose   # corner-local true heading = odometer + dtheta
        robot.set_pose(Pose(p.x_cm, p.y_cm, local_heading_to_field(p.theta_deg + dtheta, corner)))
        fix = HeadingFix(wrap360(alpha), wrap360(beta), dtheta, edge)
        robot.event("localize_ultrasonic", step="heading", edge=edge, alpha_deg=round(fix.alpha_deg, 2),
                    beta_deg=round(fix.beta_deg, 2), arc_deg=round(arc, 2),
                    bisector_deg=round(swept_arc_midpoint(alpha, beta, "ccw"), 2),
                    dtheta_deg=round(dtheta, 2))
        return fix

    def read_distance(self, robot) -> Routine:
        """Median of `distance_samples` fresh filtered distances (every cycle's, no-echo
        values left out), the robot standing still; None when every one was no-echo."""
        f = robot.module("ultrasonic_filter")
        need = self.settings["distance_samples"]
        no_echo = self.settings["no_echo_cm"]
        # let the window fill with samples taken after the turn stopped
        flush_until = f.count + f.window + 1
        deadline = robot.clock.now() + 2.0
        while f.count < flush_until:
            if robot.clock.now() > deadline:
                raise PermanentLocalizationError("the ultrasonic filter stopped giving distances")
            yield
        with self.recorded():
            deadline = robot.clock.now() + 2.0 + 0.1 * need
            while len(self.distances) < need:
                if robot.clock.now() > deadline:
                    raise PermanentLocalizationError("the ultrasonic filter stopped giving distances")
                yield
        values = [d for d in self.distances if d is not None and d < no_echo]
        return statistics.median(values) if values else None

    def position_routine(self, robot, corner: int = 0, field_size=(12, 12)) -> Routine:
        """Face the corner's two walls; set the odometer's field position. Returns
        the corner-local (x, y)."""
        mover = self.mover(robot)
        readings = {}
        for wall in ("west", "south"):
            yield from mover.turn_to(local_heading_to_field(FACING[wall], corner))
            d = yield from self.read_distance(robot)
            if d is None or d >= self.settings["wall_threshold_cm"] * 2:
                got = "no echo" if d is None else f"{d:g} cm"
                raise LocalizationError(f"facing the {wall} wall the ultrasonic reads {got}: "
                                        f"no wall there (wrong corner or heading?)")
            readings[wall] = d
        x, y = position_from_walls(readings["west"], readings["south"], robot.geometry.ultrasonic_offset_cm)
        size = (int(round(field_size[0])), int(round(field_size[1])))
        field = corner_transform(corner, size)(Pose(x, y, 0.0))
        robot.set_pose(Pose(field.x_cm, field.y_cm, robot.pose.theta_deg))
        robot.event("localize_ultrasonic", step="position", west_cm=readings["west"],
                    south_cm=readings["south"], x_cm=round(x, 2), y_cm=round(y, 2))
        return x, y
