"""Ball launcher module `crossbow` (executive.BallLauncher): the seed design's
four steps on m1/m2, the magazine, and the aim. Fire through the role's
`salvo()`.

One shot (launcher_math.fire_sequence, then back to rest):
  1. m2 +cock_deg   winds the elastic and cocks the bow
  2. m2 −unwind_deg unwinds the string so the elastic moves freely
  3. m1 −load_deg   (counter-clockwise) pushes a ball into the bow
  4. m1 +fire_deg   (clockwise) releases the firing pin; fire_deg is measured
                    from the loaded position, so it must carry m1 past the trigger
  5. m1 back to rest, so every shot starts from the same shaft angles.
Each step runs its motor at the step's speed (slowing over the last
approach_deg) until the tachometer reaches the step's goal. Goals are
angles from the rest position recorded at the first shot, so an overshoot
in one step is not carried into the next. A step not done within
step_timeout_s has jammed: its motor backs off jam_backoff_deg and the step
is tried again, at most jam_retries times in a shot (a `launcher_jam` event
each time); a jam after that fails the shot, naming the motor and the step.
"""
from __future__ import annotations

from typing import Callable, Optional

from executive import BallLauncher, Magazine, Pose, Setting, ShotRun

from .launcher_math import (JamRetry, Step, aim_heading, backoff_goal, fire_sequence, jam_text, jam_verdict,
                            with_return_to_rest)

REACHED_DEG = 1.0   # one tachometer count


class MagazineEmpty(RuntimeError):
    """take() on an empty magazine."""


class CrossbowMagazine(Magazine):
    """The balls the robot carries. take() removes one and raises when none is left."""

    def __init__(self, count: int):
        if int(count) != count or count < 0:
            raise ValueError(f"ball count must be a whole number >= 0, got {count}")
        self._count = int(count)

    @property
    def count(self) -> int:
        return self._count

    def take(self) -> int:
        """Remove one ball; returns how many are left."""
        if self._count == 0:
            raise MagazineEmpty("the magazine is empty")
        self._count -= 1
        return self._count


class CrossbowShot(ShotRun):
    """Runs the steps of one shot: step(tacho, now) -> (speeds, done, error).

    speeds is a {motor: °/s} dict to apply; error is "" or why the shot failed. A step not
    done within step_timeout_s has jammed: the motor backs off (jam.backoff_deg, for at most
    jam.backoff_s) and the step is tried again, up to jam.retries times in the shot; `note`
    says so while it happens, and on_jam(info) is called at each jam. A jam after the last
    retry fails the shot.
    """

    def __init__(self, steps: list[Step], rest: dict, now: float, approach_deg: float, min_dps: float,
                 step_timeout_s: float, jam: JamRetry = JamRetry(0), on_jam: Optional[Callable] = None):
        self.steps = steps
        self.goals = []
        position = dict(rest)
        for s in steps:  # goals from the rest angles, step after step
            position[s.motor] = position[s.motor] + s.target_deg_delta
            self.goals.append(position[s.motor])
        self.index = 0
        self._others = [{m: 0.0 for m in ("m1", "m2") if m != s.motor} for s in steps]   # stopped while s runs
        self.approach_deg, self.min_dps, self.step_timeout_s = approach_deg, min_dps, step_timeout_s
        self.jam, self.on_jam = jam, on_jam
        self.jams = 0                            # in this shot
        self.backoff: Optional[float] = None     # the angle the jammed motor backs off to
        self._note = ""
        self.started = now
        self.start_angle: Optional[float] = None

    @property
    def done(self) -> bool:
        return self.index >= len(self.steps)

    @property
    def note(self) -> str:
        """The jam being retried, while it is; else ''."""
        return self._note

    def step(self, tacho: dict, now: float) -> tuple[dict, bool, str]:
        while not self.done:
            s, goal = self.steps[self.index], self.goals[self.index]
            angle = tacho.get(s.motor)
            if angle is None:
                return {}, False, f"no tachometer reading for launcher motor {s.motor}"
            if self.backoff is not None:
                backing = self._back_off(s, angle, now)
                if backing is not None:
                    return backing, False, ""
            if self.start_angle is None:
                self.start_angle = angle
            sign = 1.0 if s.target_deg_delta > 0 else -1.0
            to_go = (goal - angle) * sign
            if to_go <= REACHED_DEG:
                self.index += 1
                self.started, self.start_angle, self._note = now, None, ""
                continue
            if now - self.started > self.step_timeout_s:
                return self._jammed(s, angle, now)
            speed = max(self.min_dps, min(s.speed_dps, s.speed_dps * to_go / self.approach_deg))
            return {s.motor: sign * speed, **self._others[self.index]}, False, ""
        return {"m1": 0.0, "m2": 0.0}, True, ""

    def _jammed(self, s: Step, angle: float, now: float) -> tuple[dict, bool, str]:
        """The step timed out: back off and retry it, or fail the shot."""
        self.jams += 1
        text = jam_text(s, self.index, len(self.steps), abs(angle - self.start_angle), self.step_timeout_s)
        retry, said = jam_verdict(text, self.jams, self.jam)
        if self.on_jam is not None:
            self.on_jam({"motor": s.motor, "step": self.index + 1, "of": len(self.steps),
                         "turned_deg": round(abs(angle - self.start_angle), 1),
                         "retry": min(self.jams, self.jam.retries), "retries": self.jam.retries,
                         "gave_up": not retry, "message": said})
        stop = {"m1": 0.0, "m2": 0.0}
        if not retry:
            return stop, False, said
        self._note, self.started = said, now
        self.backoff = backoff_goal(angle, s, self.jam.backoff_deg)
        return stop, False, ""

    def _back_off(self, s: Step, angle: float, now: float) -> Optional[dict]:
        """The jammed motor's speeds while it backs off; None once it is back (or out of time):
        then the step starts again, with its whole time."""
        sign = -1.0 if s.target_deg_delta > 0 else 1.0       # against the step
        if (self.backoff - angle) * sign <= REACHED_DEG or now - self.started > self.jam.backoff_s:
            self.backoff, self.started, self.start_angle = None, now, None
            return None
        return {s.motor: sign * self.min_dps, **self._others[self.index]}


class Crossbow(BallLauncher):
    NAME = "crossbow"
    DESCRIPTION = ("two-motor crossbow: m2 cocks and unwinds, m1 loads (counter-clockwise) and fires "
                   "(clockwise); counts the balls in the magazine")
    SETTINGS = (
        Setting("balls", "int", 5, "", "balls in the magazine at the start (fire takes the blackboard's "
                "'balls' instead when the mission has it)", min=0),
        Setting("cock_deg", "float", 380.0, "deg", "m2 rotation that winds the elastic and cocks the bow",
                min=1.0),
        Setting("unwind_deg", "float", 0.0, "deg", "m2 reverse rotation that frees the string (0: cock_deg)",
                min=0.0),
        Setting("load_deg", "float", 135.0, "deg", "m1 counter-clockwise rotation that loads a ball", min=1.0),
        Setting("fire_deg", "float", 230.0, "deg", "m1 clockwise rotation from the loaded position that "
                "releases the pin", min=1.0),
        Setting("cock_dps", "float", 600.0, "deg/s", "m2 speed", min=1.0, max=1560.0),
        Setting("load_dps", "float", 400.0, "deg/s", "m1 speed while loading", min=1.0, max=1560.0),
        Setting("fire_dps", "float", 800.0, "deg/s", "m1 speed while firing", min=1.0, max=1560.0),
        Setting("return_dps", "float", 400.0, "deg/s", "speed back to the rest angles", min=1.0, max=1560.0),
        Setting("approach_deg", "float", 30.0, "deg", "slow down over the last part of each step", min=0.1),
        Setting("min_dps", "float", 100.0, "deg/s", "floor of the slowed-down speed", min=1.0),
        Setting("step_timeout_s", "float", 3.0, "s", "a step not done by then has jammed: it is backed off and "
                "retried (jam_retries), then fails the shot", min=0.1),
        Setting("jam_retries", "int", 2, "", "how many times one shot backs a jammed motor off and tries the "
                "step again before the shot fails (0: fail at the first jam)", min=0, max=10),
        Setting("jam_backoff_deg", "float", 15.0, "deg", "how far a jammed motor turns back from where it "
                "stuck before the step is tried again", min=0.0, max=90.0),
        Setting("jam_backoff_s", "float", 0.5, "s", "the longest a back-off takes (a motor that cannot turn "
                "back either is tried again then)", min=0.0, max=10.0),
        Setting("range_cm", "float", 150.0, "cm", "how far a ball flies (for the aim check)", min=0.0),
    )

    def __init__(self, **settings):
        super().__init__(**settings)
        self._magazine = CrossbowMagazine(self.settings["balls"])
        self.rest: Optional[dict] = None
        self.on_jam: Optional[Callable] = self._jam_event

    def _jam_event(self, info: dict) -> None:
        """A shot's step jammed: a `launcher_jam` event in the trace (retried or given up)."""
        if self.robot is not None:
            self.robot.event("launcher_jam", **info)

    def reset(self) -> None:
        self._magazine = CrossbowMagazine(self.settings["balls"])
        self.rest = None

    @property
    def magazine(self) -> CrossbowMagazine:
        return self._magazine

    def load_magazine(self, count: int) -> None:
        """The robot carries this many balls (map information, the blackboard)."""
        self._magazine = CrossbowMagazine(count)

    @property
    def range_cm(self) -> float:
        return self.settings["range_cm"]

    def sequence(self) -> list[Step]:
        st = self.settings
        steps = fire_sequence(st["cock_deg"], st["load_deg"], st["fire_deg"],
                              unwind_deg=st["unwind_deg"] or None, cock_dps=st["cock_dps"],
                              load_dps=st["load_dps"], fire_dps=st["fire_dps"])
        return with_return_to_rest(steps, st["return_dps"])

    def shot(self, tacho: dict, now: float) -> CrossbowShot:
        if self.rest is None:
            self.rest = {m: tacho.get(m, 0) for m in ("m1", "m2")}
        st = self.settings
        return CrossbowShot(self.sequence(), self.rest, now, st["approach_deg"], st["min_dps"],
                            st["step_timeout_s"],
                            JamRetry(st["jam_retries"], st["jam_backoff_deg"], st["jam_backoff_s"]), self.on_jam)

    def aim_heading(self, pose: Pose, target_cm: tuple[float, float]) -> float:
        return aim_heading(pose.x_cm, pose.y_cm, *target_cm)
