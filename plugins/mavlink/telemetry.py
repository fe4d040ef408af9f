"""What the vehicle reports on its own: HEARTBEAT, SYS_STATUS, CURRENT_MODE,
AVAILABLE_MODES_MONITOR and MISSION_CURRENT at heartbeat_hz on the
vehicle's clock, LOCAL_POSITION_NED and ATTITUDE at telemetry_hz on the
pose's own time (the executive clock, simulated in a simulation) when the
executive gives it, so a fast simulation reports every sample it would at
real speed, stamped in its own time."""
from __future__ import annotations

import math

from . import frames, geo, modes
from .wire import mavlink

# Mission state as the executive reports it (HEARTBEAT.custom_mode is its mode's: modes.py).
MISSION_STATES = ("idle", "running", "paused", "done", "failed", "estopped")
ENDED_STATES = ("done", "failed", "estopped")
SYSTEM_STATUS = {"idle": mavlink.MAV_STATE_STANDBY, "running": mavlink.MAV_STATE_ACTIVE,
                 "paused": mavlink.MAV_STATE_ACTIVE, "done": mavlink.MAV_STATE_STANDBY,
                 "failed": mavlink.MAV_STATE_CRITICAL,
                 "estopped": mavlink.MAV_STATE_FLIGHT_TERMINATION}
MISSION_PROGRESS = {"idle": mavlink.MISSION_STATE_NOT_STARTED, "running": mavlink.MISSION_STATE_ACTIVE,
                    "paused": mavlink.MISSION_STATE_PAUSED, "done": mavlink.MISSION_STATE_COMPLETE,
                    "failed": mavlink.MISSION_STATE_UNKNOWN, "estopped": mavlink.MISSION_STATE_UNKNOWN}
ACTIVE_STATES = ("running", "paused")


def next_deadline(deadline: float, now: float, period: float) -> float:
    """The next time a periodic send is due: on its own beat, unless it fell behind."""
    deadline += period
    return deadline if deadline > now else now + period


class Telemetry:
    """The mission state and pose the executive hands in, and their messages."""

    def __init__(self, conn, options, stats: dict):
        self._conn = conn
        self._options = options
        self._stats = stats
        self.state = "idle"
        self.armed = False                 # an arm command before the start (nothing to arm: reported)
        self.pose = None
        self.pose_t = None                 # when the pose was taken (executive clock), if known
        self.t0 = None                     # the vehicle's first service(): boot time
        self.now = None                    # the last service()'s time
        self.next_heartbeat = self.next_telemetry = float("-inf")

    def set_state(self, state: str) -> None:
        if state not in MISSION_STATES:
            raise ValueError(f"mission state is one of {', '.join(MISSION_STATES)}, got {state!r}")
        if state != self.state:
            self.next_heartbeat = float("-inf")     # tell the ground station at the next service()
        self.state = state

    def set_pose(self, pose: tuple, t: float | None) -> None:
        self.pose, self.pose_t = pose, t

    def periodic(self, now: float, send_mission_current) -> None:
        """Send what is due; send_mission_current() adds MISSION_CURRENT to a heartbeat."""
        options = self._options
        self.now = now
        if now >= self.next_heartbeat:
            self.next_heartbeat = next_deadline(self.next_heartbeat, now, 1.0 / options.heartbeat_hz)
            self.send_heartbeat()
            self.send_sys_status()
            self.send_current_mode()
            self._conn.mav.available_modes_monitor_send(0)    # the list of modes never changes
            send_mission_current()
            if options.origin is not None:
                self.send_origin()
                self.send_home()
        if self.pose is None:
            return
        taken = now if self.pose_t is None else self.pose_t     # the pose's own time when known
        if taken >= self.next_telemetry - 1e-9:                  # 1e-9: a simulated clock's rounding
            self.next_telemetry = next_deadline(self.next_telemetry, taken, 1.0 / options.telemetry_hz)
            self._send_pose()

    def send_pose_now(self) -> None:
        """LOCAL_POSITION_NED + ATTITUDE now, if there is a pose (the run's last one)."""
        if self.pose is not None:
            self._send_pose()

    def send_heartbeat(self) -> None:
        """base_mode: custom mode enabled, armed while the mission runs or is paused (or after an
        arm command before the start), auto while it runs; custom_mode: the state's mode (modes.py)."""
        base = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
        if self.state in ACTIVE_STATES or (self.state == "idle" and self.armed):
            base |= mavlink.MAV_MODE_FLAG_SAFETY_ARMED
        if self.state == "running":
            base |= mavlink.MAV_MODE_FLAG_AUTO_ENABLED
        self._conn.mav.heartbeat_send(mavlink.MAV_TYPE_GROUND_ROVER, mavlink.MAV_AUTOPILOT_GENERIC, base,
                                      modes.mode_of_state(self.state).custom_mode, SYSTEM_STATUS[self.state])

    def send_current_mode(self) -> None:
        mode = modes.mode_of_state(self.state)
        self._conn.mav.current_mode_send(mode.standard_mode, mode.custom_mode, 0)

    def send_available_modes(self, index: int) -> None:
        """AVAILABLE_MODES for mode `index` (1-based, checked by the command), or every mode for 0."""
        for i, mode in enumerate(modes.MODES, start=1):
            if index in (0, i):
                self._conn.mav.available_modes_send(len(modes.MODES), i, mode.standard_mode, mode.custom_mode,
                                                    mode.properties, mode.name.encode("ascii"))

    def send_sys_status(self) -> None:
        errors = min(0xFFFF, self._stats["bad_data"] + self._stats["signing_rejected"])
        # no sensors and no battery reported (voltage 0xFFFF, remaining -1: unknown); the
        # geofence health bit is set because there is no fence to breach (MAVProxy's fence
        # module says "fence breach" otherwise)
        healthy = mavlink.MAV_SYS_STATUS_GEOFENCE
        self._conn.mav.sys_status_send(0, 0, healthy, 0, 0xFFFF, -1, -1, 0, errors, 0, 0, 0, 0)

    def _send_pose(self) -> None:
        """Stamped with the pose's own time (the executive's: simulated in a simulation),
        else with the vehicle's time since its first service()."""
        x_cm, y_cm, theta, vx, vy, yaw_rate = self.pose
        north, east = frames.field_to_ned_m(x_cm, y_cm)
        v_north, v_east = frames.field_velocity_to_ned(vx, vy)
        if self.pose_t is not None:
            since_boot = self.pose_t
        else:
            since_boot = (self.now or 0.0) - (self.t0 or 0.0)
        t = round(since_boot * 1000.0) & 0xFFFFFFFF           # ms
        self._conn.mav.local_position_ned_send(t, north, east, 0.0, v_north, v_east, 0.0)
        if self._options.origin is not None:
            self._send_global_position(t)
        self._conn.mav.attitude_send(t, 0.0, 0.0, frames.heading_to_yaw(theta), 0.0, 0.0,
                                     math.radians(yaw_rate))

    # ---- with a geographic origin (geo.py) ------------------------------------------

    def send_origin(self) -> None:
        o = self._options.origin
        self._conn.mav.gps_global_origin_send(round(o.lat_deg * 1e7), round(o.lon_deg * 1e7),
                                              round(o.alt_m * 1000.0), self._usec())

    def send_home(self) -> None:
        """Home is the field's origin, (0, 0) of the field frame (the local frame's origin too)."""
        o = self._options.origin
        self._conn.mav.home_position_send(round(o.lat_deg * 1e7), round(o.lon_deg * 1e7), round(o.alt_m * 1000.0),
                                          0.0, 0.0, 0.0, [1.0, 0.0, 0.0, 0.0], 0.0, 0.0, 0.0, self._usec())

    def _send_global_position(self, t_ms: int) -> None:
        """GLOBAL_POSITION_INT: latitude / longitude of the pose, true NED velocity (cm/s), true heading."""
        o = self._options.origin
        x_cm, y_cm, theta, vx, vy, _ = self.pose
        lat, lon = geo.field_to_geo(o, x_cm, y_cm)
        v_north, v_east = geo.field_velocity_to_ned(o, vx, vy)
        hdg = round(geo.true_heading(o, theta) * 100.0) % 36000
        self._conn.mav.global_position_int_send(t_ms, round(lat * 1e7), round(lon * 1e7), round(o.alt_m * 1000.0),
                                                0, round(v_north * 100.0), round(v_east * 100.0), 0, hdg)

    def _usec(self) -> int:
        return max(0, round(((self.now or 0.0) - (self.t0 or 0.0)) * 1e6))
