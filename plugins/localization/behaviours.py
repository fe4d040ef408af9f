"""Localization behaviours: localize_ultrasonic, localize_light, localize, set_pose.

Each localization behaviour steps a routine of the localizer modules (a
generator, see executive.roles) once per tick. A routine that cannot finish
raises LocalizationError; the behaviour then fails with that reason as its
feedback message and a `localization_failed` event, and stops the wheels.
A step (the ultrasonic heading, the ultrasonic position, the light fix)
that fails for a reason a second try can fix is first tried again, up to
the `retries` parameter, each time with a `localization_retry` event and a
feedback message (retry.py decides). The wheels also stop when the behaviour
is preempted. The odometry corrector (if the robot has one) is paused while
a routine turns the robot.
"""
from __future__ import annotations

from typing import Callable, Optional

from executive import (FIELD_SIZE_KEY, MAX_FIELD_TILES, TILE_CM, Behaviour, LocalizationError, OdometryCorrector,
                       Pose, Port, Routine, Status, corner_transform, wrap360)

from .retry import PermanentLocalizationError, final_reason, retry_note, should_retry

EDGE = Port("edge", "str", "falling", "", "falling: the sweeps start facing open field and stop when the "
            "wall appears; rising: they start facing the wall and stop when it disappears",
            choices=("falling", "rising"))
CORNER = Port("corner", "int", 0, "", "the start corner: 0 lower-left, 1 lower-right, 2 upper-right, "
              "3 upper-left", min=0, max=3)
FIELD_SIZE = Port(FIELD_SIZE_KEY, "point", (12, 12), "tiles", "field size in tiles [nx, ny] (give \"${field_size}\" "
                  "for the blackboard's)", min=1.0, max=float(MAX_FIELD_TILES))
RETRIES = Port("retries", "int", 2, "", "how many times a step that failed for a reason a second try can "
               "fix (no wall edge in the sweep, a gridline missed, a turn not finished in time) is tried "
               "again; a bad parameter or a sensor that gives nothing fails at once", min=0, max=10)


def to_field(local: Pose, corner: int, field_size) -> Pose:
    """A corner-local pose in the field frame."""
    size = (int(round(field_size[0])), int(round(field_size[1])))
    return corner_transform(corner, size)(local)


def corner_start_guess(corner: int, field_size) -> Pose:
    """Where a robot in this corner is before anything is measured: the centre of
    the corner tile, heading north (so the estimate starts in the right corner)."""
    p = to_field(Pose(0.5 * TILE_CM, 0.5 * TILE_CM, 0.0), corner, field_size)
    return Pose(p.x_cm, p.y_cm, 0.0)


class _RoutineBehaviour(Behaviour):
    """Steps self.routine() once per tick; fails cleanly on LocalizationError or time-out."""

    _gen: Optional[Routine] = None

    def routine(self) -> Routine:  # pragma: no cover - every subclass overrides
        raise NotImplementedError

    def time_limit_s(self) -> float:  # pragma: no cover - every subclass overrides
        raise NotImplementedError

    def _corrector(self) -> Optional[OdometryCorrector]:
        return self.robot.module("odometry_corrector") if self.robot.has("odometry_corrector") else None

    def initialise(self) -> None:
        self.feedback_message = ""
        self._failed_tries: list[str] = []   # "step: reason" of each try that was tried again
        self._gen = self.routine()
        self._limit = self.time_limit_s()
        self._deadline = self.clock.now() + self._limit
        corrector = self._corrector()
        if corrector is not None:
            corrector.pause(self.name)

    def update(self) -> Status:
        if self.clock.now() > self._deadline:
            earlier = f"; earlier tries: {'; '.join(self._failed_tries)}" if self._failed_tries else ""
            return self._fail(f"did not finish within {self._limit:g} s (executive clock){earlier}")
        try:
            next(self._gen)
        except StopIteration:
            self.robot.drive(0.0, 0.0)
            self._gen = None
            return Status.SUCCESS
        except LocalizationError as exc:
            self._gen = None
            return self._fail(str(exc))
        return Status.RUNNING

    def attempt(self, step: str, make: Callable[[], Routine]) -> Routine:
        """Run the routine make() gives; on a failure a second try can fix, stop the
        wheels and run a fresh one, up to the `retries` parameter. Returns its result."""
        retries = self.param("retries")
        reasons: list[str] = []
        while True:
            try:
                return (yield from make())
            except LocalizationError as exc:
                reasons.append(str(exc))
                if not should_retry(exc, len(reasons), retries):   # and no enclosing step retries it
                    raise PermanentLocalizationError(final_reason(step, reasons)) from None
            self.robot.drive(0.0, 0.0)
            self._failed_tries.append(f"{step}: {reasons[-1]}")
            self.feedback_message = retry_note(step, len(reasons), retries, reasons[-1])
            self.robot.event("localization_retry", node=self.name, step=step, attempt=len(reasons),
                             tries=retries + 1, reason=reasons[-1])

    def _fail(self, reason: str) -> Status:
        self.robot.drive(0.0, 0.0)
        self.feedback_message = reason
        self.robot.event("localization_failed", node=self.name, reason=reason)
        return Status.FAILURE

    def terminate(self, new_status: Status) -> None:
        if self.robot is None:
            return
        gen, self._gen = self._gen, None
        if gen is not None:
            gen.close()   # runs the routine's clean-up (recorders off)
        self.robot.drive(0.0, 0.0)
        corrector = self._corrector()
        if corrector is not None:
            corrector.resume(self.name)


class LocalizeUltrasonic(_RoutineBehaviour):
    TYPE = "localize_ultrasonic"
    DESCRIPTION = ("heading from the corner walls' edges, then (position: true) the distances to both "
                   "walls; sets the field pose for the corner")
    PORTS = (EDGE,
             Port("position", "bool", True, "", "also measure the distances to the two walls"),
             CORNER, FIELD_SIZE, RETRIES)
    REQUIRES = ("odometer", "ultrasonic_filter", "ultrasonic_localizer")

    def time_limit_s(self) -> float:
        return self.robot.module("ultrasonic_localizer").timeout_s

    def routine(self) -> Routine:
        corner, size, position = self.param("corner"), self.param("field_size"), self.param("position")
        if position:
            self.robot.set_pose(corner_start_guess(corner, size))
        yield from ultrasonic_fix(self, corner, size, position)
        if position:
            self.robot.record_localization(self.robot.pose, corner)


def ultrasonic_fix(b: _RoutineBehaviour, corner: int, size, position: bool = True) -> Routine:
    """The ultrasonic steps of a behaviour with an `edge` port: the heading from the corner's
    walls, then (position) the distances to both, each tried again as its `retries` allows."""
    us = b.robot.module("ultrasonic_localizer")
    yield from b.attempt("ultrasonic heading", lambda: us.heading_routine(b.robot, b.param("edge"), corner))
    if position:
        yield from b.attempt("ultrasonic position", lambda: us.position_routine(b.robot, corner, size))


def nearest_crossing(x_cm: float, y_cm: float, field_size, tile_cm: float = TILE_CM) -> tuple[float, float]:
    """The gridline crossing nearest a point (gridlines k*T, k = 1 .. N-1)."""
    def k(v, n):
        return min(max(round(v / tile_cm), 1), int(round(n)) - 1) * tile_cm
    return k(x_cm, field_size[0]), k(y_cm, field_size[1])


class LocalizeLight(_RoutineBehaviour):
    TYPE = "localize_light"
    DESCRIPTION = ("drive to a gridline crossing (default: the one nearest the pose estimate), turn a "
                   "full circle, fix position and heading from the four lines")
    PORTS = (Port("crossing", "point", None, "tiles", "the crossing [x, y] (field frame); default: "
                  "the crossing nearest the pose estimate"),
             Port("move", "bool", True, "", "drive to the crossing first (false: turn where the robot is)"),
             Port("corner", "int", -1, "", "corner recorded with the localization (-1: the one an earlier "
                  "localization recorded, if any)", min=-1, max=3),
             FIELD_SIZE, RETRIES)
    REQUIRES = ("odometer", "colour_filter", "light_localizer")

    def time_limit_s(self) -> float:
        return self.robot.module("light_localizer").timeout_s

    def routine(self) -> Routine:
        light = self.robot.module("light_localizer")
        crossing = self.param("crossing")
        if crossing is None:
            p = self.robot.pose
            target = nearest_crossing(p.x_cm, p.y_cm, self.param("field_size"))
        else:
            target = (crossing[0] * TILE_CM, crossing[1] * TILE_CM)
        pose = yield from self.attempt("light fix",
                                       lambda: light.localize_routine(self.robot, target, self.param("move")))
        corner = self.param("corner")
        if corner < 0:   # a re-localization keeps the start corner an earlier one recorded
            corner = (self.robot.localization or {}).get("corner", -1)
        self.robot.record_localization(pose, corner)


class Localize(_RoutineBehaviour):
    TYPE = "localize"
    DESCRIPTION = ("the corner routine: ultrasonic heading and rough position, drive to the crossing "
                   "(1, 1) of the corner, light fix; sets the field pose for the start corner")
    PORTS = (EDGE, CORNER, FIELD_SIZE, RETRIES)
    REQUIRES = ("odometer", "ultrasonic_filter", "colour_filter", "ultrasonic_localizer", "light_localizer")

    def time_limit_s(self) -> float:
        return (self.robot.module("ultrasonic_localizer").timeout_s
                + self.robot.module("light_localizer").timeout_s)

    def routine(self) -> Routine:
        light = self.robot.module("light_localizer")
        corner, size = self.param("corner"), self.param("field_size")
        self.robot.set_pose(corner_start_guess(corner, size))
        yield from ultrasonic_fix(self, corner, size)
        # the corner's first crossing: corner-local (T, T)
        crossing = to_field(Pose(TILE_CM, TILE_CM, 0.0), corner, size)
        tries = [0]

        def light_fix() -> Routine:
            if tries[0]:   # a light fix failed: the estimate may be off, measure it again from the walls
                yield from ultrasonic_fix(self, corner, size)
            tries[0] += 1
            return (yield from light.localize_routine(self.robot, (crossing.x_cm, crossing.y_cm), move=True))

        pose = yield from self.attempt("light fix", light_fix)
        self.robot.record_localization(pose, corner)


class SetPose(Behaviour):
    TYPE = "set_pose"
    DESCRIPTION = "set the pose estimate (e.g. a known start pose), then succeed"
    PORTS = (Port("x", "float", description="x in tiles (field frame)", unit="tiles"),
             Port("y", "float", description="y in tiles (field frame)", unit="tiles"),
             Port("theta", "float", 0.0, "deg", "heading: 0 north, clockwise positive"))
    REQUIRES = ("odometer",)

    def update(self) -> Status:
        pose = Pose(self.param("x") * TILE_CM, self.param("y") * TILE_CM, wrap360(self.param("theta")))
        self.robot.set_pose(pose)
        self.robot.event("set_pose", **pose.as_dict())
        return Status.SUCCESS
