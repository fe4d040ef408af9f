"""The simulator's model settings (defaults as in docs/conventions.md), apart from the physics
so that reading the driver's ports does not load pymunk."""
from __future__ import annotations

from dataclasses import dataclass, field as dc_field


def _setting(default, unit: str = "", description: str = "", min=None, max=None):
    return dc_field(default=default, metadata={"unit": unit, "description": description,
                                               "min": min, "max": max})


@dataclass(frozen=True)
class SimModel:
    """Every setting of the simulated robot and its sensors (defaults as in docs/conventions.md)."""

    physics_hz: float = _setting(100.0, "Hz", "physics sub-steps per second", min=20.0, max=10000.0)
    body_length_cm: float = _setting(18.0, "cm", "robot body along its heading (centred on the axle)", min=1.0)
    body_width_cm: float = _setting(16.0, "cm", "robot body across", min=1.0)
    mass_kg: float = _setting(0.7, "kg", "robot mass", min=0.01)
    wheel_friction: float = _setting(0.8, "", "tyre/floor friction coefficient μ (grip limit μ·m·g/2 per wheel)",
                                     min=0.0)
    left_diameter_factor: float = _setting(1.0, "", "true left wheel diameter / nominal", min=0.5, max=1.5)
    right_diameter_factor: float = _setting(1.0, "", "true right wheel diameter / nominal", min=0.5, max=1.5)
    wheelbase_factor: float = _setting(1.0, "", "true wheelbase / nominal", min=0.5, max=1.5)
    slip_sigma: float = _setting(0.005, "", "σ of the random fraction of wheel travel lost to slip "
                                 "(loss = abs(N(0, σ)))", min=0.0, max=0.5)
    slip_period_s: float = _setting(0.1, "s", "how often the slip of each wheel is drawn anew "
                                    "(0: every sub-step)", min=0.0)
    drive_max_dps: float = _setting(1050.0, "deg/s", "drive (EV3 large) motor speed limit", min=1.0)
    drive_accel_dps2: float = _setting(10000.0, "deg/s^2", "drive motor acceleration limit", min=1.0)
    launcher_max_dps: float = _setting(1560.0, "deg/s", "launcher (EV3 medium) motor speed limit", min=1.0)
    launcher_accel_dps2: float = _setting(20000.0, "deg/s^2", "launcher motor acceleration limit", min=1.0)
    us_cone_deg: float = _setting(15.0, "deg", "ultrasonic cone half-angle", min=0.0, max=89.0)
    us_rays: int = _setting(7, "", "rays cast across the ultrasonic cone", min=1, max=101)
    us_min_cm: float = _setting(3.0, "cm", "ultrasonic minimum reading", min=0.0)
    us_max_cm: float = _setting(255.0, "cm", "ultrasonic maximum reading (also the no-echo value)", min=1.0)
    us_sigma_cm: float = _setting(0.5, "cm", "σ of a true ultrasonic reading", min=0.0)
    us_valid_fraction: float = _setting(2.0 / 3.0, "", "fraction of readings that see the true distance "
                                        "(the rest read us_max_cm)", min=0.0, max=1.0)
    us_period_s: float = _setting(0.02, "s", "ultrasonic sample period", min=0.0)
    colour_floor: float = _setting(50.0, "%", "reflected light of the floor", min=0.0, max=100.0)
    colour_line: float = _setting(15.0, "%", "reflected light of a gridline", min=0.0, max=100.0)
    colour_sigma: float = _setting(3.0, "%", "σ of the reflected light noise", min=0.0)
    colour_footprint_cm: float = _setting(0.4, "cm", "radius of the patch a colour sensor sees", min=0.0)
    colour_period_s: float = _setting(0.01, "s", "colour sensor sample period", min=0.0)
    balls: int = _setting(5, "", "balls in the magazine at the start", min=0)
    launcher_cock_deg: float = _setting(360.0, "deg", "m2 rotation that cocks the bow", min=1.0)
    launcher_load_deg: float = _setting(120.0, "deg", "m1 counter-clockwise rotation that loads a ball", min=1.0)
    launcher_fire_deg: float = _setting(90.0, "deg", "m1 clockwise rotation that trips the trigger", min=1.0)
    launcher_range_cm: float = _setting(150.0, "cm", "mean distance a ball flies", min=0.0)
    launcher_range_sigma_cm: float = _setting(3.0, "cm", "σ of the flight distance", min=0.0)
    launcher_angle_sigma_deg: float = _setting(1.0, "deg", "σ of the flight direction about the heading", min=0.0)
    launcher_blocked: bool = _setting(True, "", "a ball stops at the first wall or obstacle on its way")
    collision_debounce_s: float = _setting(0.1, "s", "a new touch of the same shape within this time "
                                           "after letting go is not a new collision", min=0.0)
