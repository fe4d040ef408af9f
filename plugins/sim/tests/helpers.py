"""Shared scene set-up for the sim tests."""
from __future__ import annotations

import math
from pathlib import Path

from executive.robot import Geometry
from plugins.sim.field import load_field
from plugins.sim.world import SimModel, World

FIELDS = Path(__file__).resolve().parents[3] / "missions" / "fields"
GEOMETRY = Geometry()
CM_PER_DEG = math.pi * GEOMETRY.wheel_diameter_cm / 360.0

# every systematic and random error off
EXACT = dict(slip_sigma=0.0, left_diameter_factor=1.0, right_diameter_factor=1.0, wheelbase_factor=1.0)


def world(field: str = "empty.yaml", seed: int = 1, **model) -> World:
    path = field if Path(field).is_absolute() else str(FIELDS / field)
    return World(load_field(path), GEOMETRY, SimModel(**model), seed=seed)


def drive(w: World, left_dps: float, right_dps: float) -> None:
    w.set_motor_speed("left", left_dps)
    w.set_motor_speed("right", right_dps)


def wheel_travel_cm(w: World) -> tuple[float, float]:
    """What the nominal software would believe the wheels rolled."""
    return w.tacho_deg("left") * CM_PER_DEG, w.tacho_deg("right") * CM_PER_DEG


def turn_motor_to(w: World, motor: str, angle_deg: float, dt: float = 0.005) -> None:
    """Bring a motor's shaft to an angle with a simple P controller, then stop it."""
    for _ in range(5000):
        err = angle_deg - w.motor_angle_deg(motor)
        if abs(err) < 1.0:
            break
        w.set_motor_speed(motor, max(-800.0, min(800.0, 15.0 * err + math.copysign(40.0, err))))
        w.step(dt)
    w.set_motor_speed(motor, 0.0)
    w.step(0.05)


def launch_cycle(w: World) -> None:
    """The design's sequence: cock with m2 and reverse it, load with m1 (ccw), fire (cw)."""
    m = w.model
    turn_motor_to(w, "m2", m.launcher_cock_deg + 5)
    turn_motor_to(w, "m2", 0.0)
    turn_motor_to(w, "m1", -m.launcher_load_deg - 5)
    turn_motor_to(w, "m1", 0.0)
    turn_motor_to(w, "m1", m.launcher_fire_deg + 5)
    turn_motor_to(w, "m1", 0.0)
