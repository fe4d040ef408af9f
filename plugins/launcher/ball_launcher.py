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
in one step is not carried into the next.
"""
from __future__ import annotations

from typing import Optional

from executive import BallLauncher, Magazine, Pose, Setting, ShotRun

from .launcher_math import Step, aim_heading, fire_sequence, with_return_to_rest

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

    speeds is a {motor: °/s} dict to apply; error is "" or why the shot
    failed (a step not done within step_timeout_s: a jammed mechanism).
    """

    def __init__(self, steps: list[Step], rest: dict, now: float, approach_deg: float, min_dps: float,
                 step_timeout_s: float):
        self.steps = steps
        self.goals = []
        position = dict(rest)
        for s in steps:  # goals from the rest angles, step after step
            position[s.motor] = position[s.motor] + s.target_deg_delta
            self.goals.append(position[s.motor])
        self.index = 0
        self._others = [{m: 0.0 for m in ("m1", "m2") if m != s.motor} for s in steps]   # stopped while s runs
        self.approach_deg, self.min_dps, self.step_timeout_s = approach_deg, min_dps, step_timeout_s
        self.started = now
        self.start_angle: Optional[float] = None

    @property
    def done(self) -> bool:
        return self.index >= len(self.steps)

    def step(self, tacho: dict, now: float) -> tuple[dict, bool, str]:
        while not self.done:
            s, goal = self.steps[self.index], self.goals[self.index]
            angle = tacho.get(s.motor)
            if angle is None:
                return {}, False, f"no tachometer reading for launcher motor {s.motor}"
            if self.start_angle is None:
                self.start_angle = angle
            sign = 1.0 if s.target_deg_delta > 0 else -1.0
            to_go = (goal - angle) * sign
            if to_go <= REACHED_DEG:
                self.index += 1
                self.started, self.start_angle = now, None
                continue
            if now - self.started > self.step_timeout_s:
                turned = abs(angle - self.start_angle)
                return ({s.motor: 0.0}, False,
                        f"launcher motor {s.motor} turned {turned:.0f}° of {abs(s.target_deg_delta):.0f}° in "
                        f"{self.step_timeout_s:g} s (step {self.index + 1} of {len(self.steps)}): jammed?")
            speed = max(self.min_dps, min(s.speed_dps, s.speed_dps * to_go / self.approach_deg))
            return {s.motor: sign * speed, **self._others[self.index]}, False, ""
        return {"m1": 0.0, "m2": 0.0}, True, ""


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
        Setting("step_timeout_s", "float", 3.0, "s", "a step not done by then fails the shot", min=0.1),
        Setting("range_cm", "float", 150.0, "cm", "how far a ball flies (for the aim check)", min=0.0),
    )

    def __init__(self, **settings):
        super().__init__(**settings)
        self._magazine = CrossbowMagazine(self.settings["balls"])
        self.rest: Optional[dict] = None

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
                            st["step_timeout_s"])

    def aim_heading(self, pose: Pose, target_cm: tuple[float, float]) -> float:
        return aim_heading(pose.x_cm, pose.y_cm, *target_cm)
