"""Ball launcher (seed design: Ball Launcher), as pure functions: the shot's steps and the aim.

Motors (executive.Driver): m2 cocks the crossbow, m1 loads and fires.
Signs are those of the motor shaft as the driver sees them: for m1
positive is clockwise (fires) and negative counter-clockwise (loads); for
m2 positive winds the elastic (cocks) and negative unwinds it.
Field conventions (docs/conventions.md): centimetres, heading 0 = north, clockwise positive.
"""
from __future__ import annotations

import math
from typing import NamedTuple, Optional

from executive import bearing_deg


class Step(NamedTuple):
    motor: str               # "m1" or "m2"
    target_deg_delta: float  # signed shaft rotation from where the motor stands
    speed_dps: float         # speed magnitude, > 0


def _positive(name: str, value: float) -> float:
    if not value > 0.0:
        raise ValueError(f"{name} must be > 0, got {value}")
    return float(value)


def fire_sequence(cock_deg: float, load_deg: float, fire_deg: float,
                  unwind_deg: Optional[float] = None, cock_dps: float = 400.0,
                  load_dps: float = 300.0, fire_dps: float = 600.0) -> list[Step]:
    """The seed design's four steps to load and fire one ball, in order.

    1. m2 winds the elastic and cocks the crossbow (+cock_deg);
    2. m2 reverses to unwind the string so the elastic moves freely
       (−unwind_deg, by default the same as cock_deg);
    3. m1 turns counter-clockwise to push a ball into the crossbow (−load_deg);
    4. m1 turns clockwise to release the firing pin (+fire_deg).
    All angles and speeds are magnitudes (> 0); the steps carry the signs.
    """
    cock = _positive("cock_deg", cock_deg)
    unwind = cock if unwind_deg is None else _positive("unwind_deg", unwind_deg)
    load = _positive("load_deg", load_deg)
    fire = _positive("fire_deg", fire_deg)
    cock_speed = _positive("cock_dps", cock_dps)
    return [
        Step("m2", cock, cock_speed),
        Step("m2", -unwind, cock_speed),
        Step("m1", -load, _positive("load_dps", load_dps)),
        Step("m1", fire, _positive("fire_dps", fire_dps)),
    ]


class JamRetry(NamedTuple):
    """What a shot does when a step jams (its motor is not at the step's goal within the step's
    time): back the motor off backoff_deg (for at most backoff_s) and try the step again, at
    most `retries` times in one shot; a jam after that fails the shot."""
    retries: int = 2
    backoff_deg: float = 15.0
    backoff_s: float = 0.5


def backoff_goal(angle: float, step: Step, backoff_deg: float) -> float:
    """The angle a motor that jammed at `angle` during `step` backs off to: backoff_deg against
    the step's direction."""
    return angle - math.copysign(backoff_deg, step.target_deg_delta)


def jam_text(step: Step, index: int, count: int, turned_deg: float, timeout_s: float) -> str:
    """What jammed: the motor, how far it turned of the step's rotation, the step (index from 0)."""
    return (f"launcher motor {step.motor} jammed (turned {turned_deg:.0f}° of {abs(step.target_deg_delta):.0f}° "
            f"in {timeout_s:g} s, step {index + 1} of {count})")


def jam_verdict(text: str, jams: int, policy: JamRetry) -> tuple[bool, str]:
    """The jams-th jam of a shot (counted from 1): (retry?, the note or the error)."""
    if jams <= policy.retries:
        return True, f"{text}: backing off {policy.backoff_deg:g}°, retry {jams} of {policy.retries}"
    if policy.retries == 0:
        return False, text
    tries = f"{policy.retries} retr{'y' if policy.retries == 1 else 'ies'}"
    return False, f"{text}: still jammed after {tries}, each after backing off {policy.backoff_deg:g}°"


def with_return_to_rest(steps: list[Step], return_dps: float) -> list[Step]:
    """The steps followed by the moves that bring each motor back to where it started."""
    out = list(steps)
    for motor in ("m2", "m1"):
        net = sum(s.target_deg_delta for s in steps if s.motor == motor)
        if abs(net) > 1e-9:
            out.append(Step(motor, -net, return_dps))
    return out


def aim_heading(x: float, y: float, tx: float, ty: float) -> float:
    """Heading in [0, 360) the robot must face at (x, y) to shoot at (tx, ty)."""
    return bearing_deg(tx - x, ty - y)


def beyond_range(distance_cm: float, range_cm: float, tolerance_cm: float) -> bool:
    """Whether a target distance_cm away is out of a launcher's range (tolerance_cm allowed)."""
    return distance_cm > range_cm + tolerance_cm


def launch_crossings(target_cm: tuple[float, float], range_cm: float, field_tiles: tuple[int, int],
                     tile_cm: float, max_miss_cm: float,
                     robot_cm: Optional[tuple[float, float]] = None) -> list[tuple[int, int]]:
    """Gridline crossings (whole tiles, off the walls) from which a ball that flies range_cm
    lands within max_miss_cm of the target, best first: the smallest miss, then the nearest
    the robot (rounded to 0.1 cm, so equal misses tie)."""
    tx, ty = target_cm
    scored = []
    for i in range(1, field_tiles[0]):
        for j in range(1, field_tiles[1]):
            x, y = i * tile_cm, j * tile_cm
            miss = abs(math.hypot(tx - x, ty - y) - range_cm)
            if miss <= max_miss_cm:
                travel = math.hypot(x - robot_cm[0], y - robot_cm[1]) if robot_cm else 0.0
                scored.append((round(miss, 1), travel, (i, j)))
    return [c for _, _, c in sorted(scored)]
