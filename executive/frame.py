"""What the control loop passes between the driver and the modules each cycle."""
from __future__ import annotations

from dataclasses import dataclass, field

# the motors every driver offers: drive wheels, then the launcher (m1 loads/fires, m2 cocks)
MOTORS = ("left", "right", "m1", "m2")


@dataclass
class SensorFrame:
    """One reading of every sensor, taken at the start of a control cycle."""

    t: float = 0.0
    tacho_deg: dict[str, int] = field(default_factory=dict)
    ultrasonic_cm: float | None = None
    colour: dict[str, float] = field(default_factory=dict)  # "left" / "right" reflected light
