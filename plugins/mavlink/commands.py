"""COMMAND_LONG / COMMAND_INT on the vehicle: one handler per MAV_CMD (the
table), COMMAND_ACK to the sender, a re-sent command ACKed without acting
twice (README "Commands")."""
from __future__ import annotations

import logging
import math

from . import modes
from .mission import MAX_BALLS_PER_ITEM
from .telemetry import ENDED_STATES
from .wire import mavlink

log = logging.getLogger("istallion.mavlink")

ARM_FORCE_MAGIC = 21196          # COMPONENT_ARM_DISARM param2: force (here: emergency stop)
# what the vehicle really does (README "Commands"): MISSION_ITEM and MISSION_ITEM_INT, PARAM_* with
# float values, COMMAND_INT, MAVLink 2, DO_FLIGHTTERMINATION, fence uploads (exclusion zones)
CAPABILITIES = (mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_FLOAT | mavlink.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
                | mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_INT | mavlink.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
                | mavlink.MAV_PROTOCOL_CAPABILITY_MAVLINK2 | mavlink.MAV_PROTOCOL_CAPABILITY_FLIGHT_TERMINATION
                | mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_FENCE)


def capabilities(options) -> int:
    """CAPABILITIES, + PARAM_ENCODE_BYTEWISE when int parameters go as INT32 (param_types)."""
    if options.param_types == "declared":
        return CAPABILITIES | mavlink.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE
    return CAPABILITIES
ACCEPTED, DENIED = mavlink.MAV_RESULT_ACCEPTED, mavlink.MAV_RESULT_DENIED
UNSUPPORTED = mavlink.MAV_RESULT_UNSUPPORTED
FAILED = mavlink.MAV_RESULT_FAILED


class Commands:
    """The command table and its de-duplication.

    fire_refusal() and fire_check(count) say why a fire command is refused
    (None: it goes ahead); missions is the vehicle's MissionProtocol."""

    def __init__(self, conn, options, stats: dict, emit, statustext, missions, telemetry, fire_refusal, fire_check):
        self._conn = conn
        self._telemetry = telemetry
        self._after: list = []     # what a handler sends once its COMMAND_ACK is out (REQUEST_MESSAGE)
        self._options = options
        self._stats = stats
        self._emit = emit
        self._statustext = statustext
        self._missions = missions
        self._fire_refusal = fire_refusal
        self._fire_check = fire_check
        self._last = None          # (key, result, time) of the last command, for de-duplication
        self.table = {
            mavlink.MAV_CMD_MISSION_START: self._mission_start,
            mavlink.MAV_CMD_USER_1: self._fire_now,
            mavlink.MAV_CMD_DO_SET_SERVO: self._fire_one,
            mavlink.MAV_CMD_DO_PAUSE_CONTINUE: self._pause_continue,
            mavlink.MAV_CMD_DO_FLIGHTTERMINATION: self._terminate,
            mavlink.MAV_CMD_COMPONENT_ARM_DISARM: self._arm_disarm,
            mavlink.MAV_CMD_DO_SET_MISSION_CURRENT: self._set_mission_current,
            mavlink.MAV_CMD_REQUEST_MESSAGE: self._request_message,
            mavlink.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES: self._autopilot_version,
            mavlink.MAV_CMD_DO_SET_MODE: self._do_set_mode,
            mavlink.MAV_CMD_DO_SET_STANDARD_MODE: self._do_set_standard_mode,
        }
        # REQUEST_MESSAGE: the messages it may ask for, each sent after the ACK (param2 is passed on)
        self.requestable = {
            mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION: lambda p2: self._send_autopilot_version(),
            mavlink.MAVLINK_MSG_ID_AVAILABLE_MODES: lambda p2: None,      # checked in _request_message
            mavlink.MAVLINK_MSG_ID_CURRENT_MODE: lambda p2: telemetry.send_current_mode(),
            mavlink.MAVLINK_MSG_ID_HEARTBEAT: lambda p2: telemetry.send_heartbeat(),
            mavlink.MAVLINK_MSG_ID_SYS_STATUS: lambda p2: telemetry.send_sys_status(),
            mavlink.MAVLINK_MSG_ID_MISSION_CURRENT: lambda p2: missions.send_current(),
            mavlink.MAVLINK_MSG_ID_HOME_POSITION: lambda p2: telemetry.send_home(),
            mavlink.MAVLINK_MSG_ID_GPS_GLOBAL_ORIGIN: lambda p2: telemetry.send_origin(),
        }
        self.needs_origin = (mavlink.MAVLINK_MSG_ID_HOME_POSITION, mavlink.MAVLINK_MSG_ID_GPS_GLOBAL_ORIGIN)
        # the parameters (0-based) each command reads: NaN or infinite there -> DENIED;
        # the others are ignored whatever they hold (MAVLink uses NaN for "unused")
        self.reads = {
            mavlink.MAV_CMD_MISSION_START: (0, 1), mavlink.MAV_CMD_USER_1: (0,),
            mavlink.MAV_CMD_DO_SET_SERVO: (0, 1), mavlink.MAV_CMD_DO_PAUSE_CONTINUE: (0,),
            mavlink.MAV_CMD_DO_FLIGHTTERMINATION: (0,), mavlink.MAV_CMD_COMPONENT_ARM_DISARM: (0,),
            mavlink.MAV_CMD_DO_SET_MISSION_CURRENT: (0,), mavlink.MAV_CMD_REQUEST_MESSAGE: (0,),
            mavlink.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES: (0,), mavlink.MAV_CMD_DO_SET_MODE: (0, 1),
            mavlink.MAV_CMD_DO_SET_STANDARD_MODE: (0,),
        }

    def on_command(self, msg, src, now) -> None:
        if msg.get_type() == "COMMAND_LONG":
            p = (msg.param1, msg.param2, msg.param3, msg.param4, msg.param5, msg.param6, msg.param7)
            confirmation = msg.confirmation
        else:
            p = (msg.param1, msg.param2, msg.param3, msg.param4, msg.x, msg.y, msg.z)
            confirmation = 0
        key = (src, msg.command, p)
        last = self._last
        if confirmation > 0 and last is not None and last[0] == key and now - last[2] <= self._options.command_dedupe_s:
            # a re-send because our ACK was lost: ACK again, act once
            self._stats["commands_duplicate"] += 1
            self._conn.mav.command_ack_send(msg.command, last[1], 0, 0, src[0], src[1])
            return
        self._stats["commands"] += 1
        result = self._run(msg.command, p)
        if result == UNSUPPORTED:
            self._stats["commands_unsupported"] += 1
        self._last = (key, result, now)
        self._conn.mav.command_ack_send(msg.command, result, 0, 0, src[0], src[1])
        self._send_after()

    def on_set_mode(self, msg, src, now) -> None:
        """The SET_MODE message (deprecated for MAV_CMD_DO_SET_MODE): the same modes; answered,
        as ArduPilot does, with a COMMAND_ACK whose command is SET_MODE's message id (11)."""
        self._stats["commands"] += 1
        result = self._set_mode(modes.requested_mode(msg.base_mode, msg.custom_mode))
        self._conn.mav.command_ack_send(mavlink.MAVLINK_MSG_ID_SET_MODE, result, 0, 0, src[0], src[1])

    def _send_after(self) -> None:
        after, self._after = self._after, []
        for send in after:
            send()

    def _run(self, command: int, p) -> int:
        """The command's MAV_RESULT: its handler's, DENIED for a non-finite parameter it reads,
        FAILED when the handler raised (one line logged; the ACK still goes out)."""
        handler = self.table.get(command)
        if handler is None:
            return UNSUPPORTED
        bad = next((i + 1 for i in self.reads[command] if not math.isfinite(p[i])), None)  # every command has reads
        if bad is not None:
            self._statustext("warning", f"cmd {command} refused: param{bad} not finite ({p[bad - 1]})")
            return DENIED
        try:
            return handler(p)
        except Exception as exc:        # a bad command must never stop the mission, nor go unanswered
            self._stats["handler_errors"] += 1
            log.warning("command %d failed: %s: %s", command, type(exc).__name__, exc)
            return FAILED

    # ---- the handlers: params -> MAV_RESULT --------------------------------------

    def _mission_start(self, p) -> int:
        self._emit({"kind": "start", "first": int(p[0]), "last": int(p[1])})
        return ACCEPTED

    def _fire_now(self, p) -> int:
        n = round(p[0])
        if abs(p[0] - n) > 1e-6 or not 0 <= n <= MAX_BALLS_PER_ITEM:
            return DENIED
        return self._fire(max(1, int(n)))

    def _fire_one(self, p) -> int:
        return self._fire(1)            # DO_SET_SERVO: one ball, servo and PWM ignored

    def _fire(self, count: int) -> int:
        why = self._fire_refusal() or self._fire_check(count)
        if why:
            self._statustext("warning", f"fire refused: {why}")
            return DENIED
        self._emit({"kind": "fire", "count": count})
        return ACCEPTED

    def _pause_continue(self, p) -> int:
        if p[0] not in (0.0, 1.0):
            return DENIED
        self._emit({"kind": "continue" if p[0] == 1.0 else "pause"})
        return ACCEPTED

    def _terminate(self, p) -> int:
        if p[0] <= 0.5:
            return mavlink.MAV_RESULT_FAILED     # as common.xml says for "not activated"
        self._emit({"kind": "estop", "source": "DO_FLIGHTTERMINATION"})
        return ACCEPTED

    def _arm_disarm(self, p) -> int:
        # param2: 21196 forces (here: the emergency stop); NaN is "unused" (MAVSDK's arm / disarm);
        # an infinite one is no value at all
        if math.isinf(p[1]):
            self._statustext("warning", f"cmd {mavlink.MAV_CMD_COMPONENT_ARM_DISARM} refused: param2 not finite ({p[1]})")
            return DENIED
        if p[0] == 0.0 and math.isfinite(p[1]) and round(p[1]) == ARM_FORCE_MAGIC:
            self._emit({"kind": "estop", "source": "COMPONENT_ARM_DISARM"})
        elif p[0] in (0.0, 1.0):
            self._telemetry.armed = p[0] == 1.0
            self._emit({"kind": "arm" if p[0] == 1.0 else "disarm"})
        else:
            return DENIED
        return ACCEPTED

    def _set_mission_current(self, p) -> int:
        seq = self._missions.current if round(p[0]) == -1 else round(p[0])
        return ACCEPTED if self._missions.set_current_from_gcs(seq) else DENIED

    def _request_message(self, p) -> int:
        """MAV_CMD_REQUEST_MESSAGE: what requestable has, after the ACK; else UNSUPPORTED."""
        msg_id = round(p[0])
        send = self.requestable.get(msg_id)
        if send is None:
            return UNSUPPORTED
        if msg_id in self.needs_origin and self._options.origin is None:
            self._statustext("warning", f"message {msg_id}: the field has no geographic origin")
            return DENIED
        if msg_id == mavlink.MAVLINK_MSG_ID_AVAILABLE_MODES:
            index = round(p[1]) if math.isfinite(p[1]) else -1
            if not 0 <= index <= len(modes.MODES):
                self._statustext("warning", f"AVAILABLE_MODES: no mode {p[1]:g} (1..{len(modes.MODES)}, 0 all)")
                return DENIED
            self._after.append(lambda: self._telemetry.send_available_modes(index))
            return ACCEPTED
        self._after.append(lambda: send(p[1]))
        return ACCEPTED

    def _autopilot_version(self, p) -> int:
        self._after.append(self._send_autopilot_version)
        return ACCEPTED

    def _send_autopilot_version(self) -> None:
        self._conn.mav.autopilot_version_send(capabilities(self._options), 0, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0, 0, 0)

    # ---- flight modes (modes.py) ----------------------------------------------------

    def _do_set_mode(self, p) -> int:
        sub = p[2] if math.isfinite(p[2]) else 0.0          # param3 (a PX4 sub mode) may be "unused"
        return self._set_mode(modes.requested_mode(p[0], p[1], sub), p)

    def _do_set_standard_mode(self, p) -> int:
        mode = modes.BY_STANDARD.get(round(p[0])) if p[0] == round(p[0]) else None
        return self._set_mode(mode, p, standard=True)

    def _set_mode(self, mode, p=None, standard=False) -> int:
        """MISSION starts (idle) or carries on (paused); HOLD pauses (running); the mode the
        vehicle is in already: accepted, nothing done.  Anything else: DENIED with a STATUSTEXT."""
        state = self._telemetry.state
        if mode is None:
            asked = f"standard mode {p[0]:g}" if standard else (
                "mode " + ", ".join(f"{v:g}" for v in p[:3]) if p is not None else "that mode")
            self._statustext("warning", f"{asked} refused: modes are MISSION and HOLD (README \"Flight modes\")")
            return DENIED
        if state in ENDED_STATES or not mode.selectable:
            why = "the run has ended" if state in ENDED_STATES else "the vehicle is put in it, never asked"
            self._statustext("warning", f"mode {mode.name} refused: {why}")
            return DENIED
        if mode.name == "MISSION" and state == "idle":
            self._emit({"kind": "start", "first": 0, "last": 0})
        elif mode.name == "MISSION" and state == "paused":
            self._emit({"kind": "continue"})
        elif mode.name == "HOLD" and state == "running":
            self._emit({"kind": "pause"})
        return ACCEPTED
