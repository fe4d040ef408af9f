"""A tiny stand-in for the simulator's world, for tests and measurements
without pymunk: motors integrate their speed, sensors return values the
caller sets. It offers what a fake sysfs tree and the ev3 driver use of a
world (`fakesys.SimulatedWorld`)."""
from __future__ import annotations

import math

MOTORS = ("left", "right", "m1", "m2")


class FakeWorld:
    def __init__(self, ultrasonic_cm: int = 100, colour=None, tacho=None):
        self.speed = {m: 0.0 for m in MOTORS}
        self.angle = {m: float((tacho or {}).get(m, 0)) for m in MOTORS}
        self.us = ultrasonic_cm
        self.colours = dict(colour or {"left": 50.0, "right": 50.0})
        self.time = 0.0

    def set_motor_speed(self, motor: str, dps: float) -> None:
        self.speed[motor] = dps

    def step(self, dt: float) -> None:
        self.time += dt
        for m in MOTORS:
            self.angle[m] += self.speed[m] * dt

    def tacho_deg(self, motor: str) -> int:
        return math.floor(self.angle[motor] + 0.5)

    def ultrasonic_cm(self) -> int:
        return self.us

    def colour(self, side: str) -> float:
        return self.colours[side]
