"""Flight modes: the vehicle's mission states as MAVLink modes. Pure, no I/O.

The vehicle is MAV_AUTOPILOT_GENERIC; ground stations (MAVSDK, QGroundControl)
read a generic autopilot's HEARTBEAT.custom_mode in PX4's layout (main mode in
bits 16-23, sub mode in bits 24-31) and set modes with MAV_CMD_DO_SET_MODE
param2 = main mode, param3 = sub mode.  So the modes use that layout:

    mode     state(s)                  custom_mode               standard mode   selectable
    READY    idle (before the start)   AUTO/READY    0x01040000  -               no
    MISSION  running                   AUTO/MISSION  0x04040000  MISSION         yes
    HOLD     paused                    AUTO/LOITER   0x03040000  POSITION_HOLD   yes
    MANUAL   done, failed, estopped    MANUAL        0x00010000  -               no

Asking for MISSION starts the mission (idle) or carries on (paused); HOLD
pauses it.  READY and MANUAL are what the vehicle is in, never chosen: the
mission is stopped with a disarm, not a mode.  README "Flight modes".
"""
from __future__ import annotations

from dataclasses import dataclass

# MAVLink ids (common.xml / development.xml), spelled out so this module needs no pymavlink
CUSTOM_MODE_ENABLED = 1                 # MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
STANDARD_NONE, STANDARD_HOLD, STANDARD_MISSION = 0, 1, 6   # MAV_STANDARD_MODE_*
NOT_USER_SELECTABLE = 2                 # MAV_MODE_PROPERTY_NOT_USER_SELECTABLE
PX4_MAIN_MANUAL, PX4_MAIN_AUTO = 1, 4
PX4_SUB_READY, PX4_SUB_LOITER, PX4_SUB_MISSION = 1, 3, 4
ROVER_MANUAL, ROVER_HOLD, ROVER_AUTO = 0, 4, 10     # ArduPilot Rover numbers (MAVProxy's `mode`)


def px4_custom_mode(main: int, sub: int = 0) -> int:
    return (int(main) & 0xFF) << 16 | (int(sub) & 0xFF) << 24


@dataclass(frozen=True)
class Mode:
    name: str
    states: tuple
    custom_mode: int
    standard_mode: int
    selectable: bool

    @property
    def properties(self) -> int:
        return 0 if self.selectable else NOT_USER_SELECTABLE


MODES = (
    Mode("READY", ("idle",), px4_custom_mode(PX4_MAIN_AUTO, PX4_SUB_READY), STANDARD_NONE, False),
    Mode("MISSION", ("running",), px4_custom_mode(PX4_MAIN_AUTO, PX4_SUB_MISSION), STANDARD_MISSION, True),
    Mode("HOLD", ("paused",), px4_custom_mode(PX4_MAIN_AUTO, PX4_SUB_LOITER), STANDARD_HOLD, True),
    Mode("MANUAL", ("done", "failed", "estopped"), px4_custom_mode(PX4_MAIN_MANUAL), STANDARD_NONE, False),
)
BY_NAME = {m.name: m for m in MODES}
BY_CUSTOM = {m.custom_mode: m for m in MODES}
BY_STANDARD = {m.standard_mode: m for m in MODES if m.standard_mode != STANDARD_NONE}
BY_STATE = {state: m for m in MODES for state in m.states}
ROVER = {ROVER_AUTO: "MISSION", ROVER_HOLD: "HOLD", ROVER_MANUAL: "MANUAL", PX4_MAIN_MANUAL: "MANUAL"}


def mode_of_state(state: str) -> Mode:
    mode = BY_STATE.get(state)
    if mode is None:
        raise ValueError(f"no mode for mission state {state!r}")
    return mode


def state_of(custom_mode: int, system_status: int) -> str | None:
    """The mission state a HEARTBEAT tells (the ground-station side); MANUAL's three
    states differ in system_status (MAV_STATE STANDBY 3, CRITICAL 5, FLIGHT_TERMINATION 8)."""
    mode = BY_CUSTOM.get(custom_mode)
    if mode is None:
        return None
    if len(mode.states) == 1:
        return mode.states[0]
    return {5: "failed", 8: "estopped"}.get(system_status, "done")


def requested_mode(base_mode: float, custom: float, sub: float = 0.0) -> Mode | None:
    """The mode a MAV_CMD_DO_SET_MODE (param1 base_mode, param2, param3) or a SET_MODE
    (base_mode, custom_mode) asks for, or None.  param2 may be a whole custom_mode (as
    AVAILABLE_MODES lists it), a PX4 main mode with param3 its sub mode (MAVSDK), or an
    ArduPilot Rover mode number (MAVProxy's `mode AUTO` / `mode HOLD`)."""
    if not int(base_mode) & CUSTOM_MODE_ENABLED or custom != int(custom) or sub != int(sub):
        return None
    custom, sub = int(custom), int(sub)
    if custom >= 1 << 16:
        return BY_CUSTOM.get(custom)
    if sub:
        return BY_CUSTOM.get(px4_custom_mode(custom, sub))
    name = ROVER.get(custom)
    return BY_NAME[name] if name else None
