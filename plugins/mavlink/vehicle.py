"""The vehicle side of the iStallion MAVLink 2 link (plugins/mavlink/README.md).

`Vehicle` knows nothing of py_trees.  The executive calls `service(now)` once
per control cycle with its own clock; every timer here (mission re-requests,
telemetry rates, link loss, command de-duplication) reads that `now`.  What
the ground station asks for comes back to the executive as events
(`drain_events()`); what the executive knows (pose, mission state) it hands
in with `set_pose()` / `set_mission_state()`.

The protocol's pieces, one module each: transport.py (the connection),
signing.py, param_protocol.py, mission_protocol.py, commands.py (the
command table), ftp.py, telemetry.py, statustext.py.  See
plugins/mavlink/README.md for the message mapping and MAVProxy notes.
"""
from __future__ import annotations

import copy
import logging
from dataclasses import dataclass

from executive import TILE_CM

from .commands import Commands
from .ftp import ftp_answer
from .mission_protocol import MissionProtocol
from .param_protocol import ParamProtocol
from .params import ParamTable, map_params
from .signing import Signing
from .statustext import StatusTextSender
from .telemetry import Telemetry
from .transport import PARTIAL, Transport
from .wire import mavlink

log = logging.getLogger("istallion.mavlink")

# messages that change the vehicle: refused in a MAVLink 1 frame (it cannot be signed) unless
# mavlink2_only is off; every other MAVLink 1 message (HEARTBEAT, reads) is handled
WRITES = frozenset(("PARAM_SET", "MISSION_COUNT", "MISSION_ITEM", "MISSION_ITEM_INT", "MISSION_CLEAR_ALL",
                    "MISSION_SET_CURRENT", "COMMAND_LONG", "COMMAND_INT", "SET_MODE"))

STATS = ("messages_in", "bad_data", "bad_bytes", "unknown_messages", "not_for_us",
         "param_sets", "param_set_rejected", "param_unknown",
         "signing_rejected", "signing_bad_signature", "signing_replayed", "signing_unsigned_rejected",
         "uploads_ok", "uploads_failed", "upload_retries", "upload_duplicates", "items_unexpected",
         "downloads", "commands", "commands_unsupported", "commands_duplicate",
         "ftp_naks", "setup_signing_ignored", "mavlink1_refused", "ground_stations_refused",
         "handler_errors", "service_calls", "service_capped")


@dataclass
class VehicleOptions:
    telemetry_hz: float = 5.0          # LOCAL_POSITION_NED + ATTITUDE
    heartbeat_hz: float = 1.0          # HEARTBEAT + SYS_STATUS (+ MISSION_CURRENT while running)
    link_timeout_s: float = 3.0        # no GCS HEARTBEAT for this long: link lost
    mission_timeout_s: float = 0.25    # re-request a mission item after this
    mission_retries: int = 5           # re-requests per item before the upload fails
    max_mission_items: int = 255
    xy_scale: str = "auto"             # MISSION_ITEM_INT local x/y: "auto", "1e4" or "1e7"
    field_params: tuple = ("FIELD_X", "FIELD_Y")   # tiles; waypoints outside are rejected
    tile_cm: float = TILE_CM
    max_messages_per_service: int = 64  # a flood cannot stall one control cycle
    param_burst: int = 16              # PARAM_VALUEs per service() while streaming a list
    param_types: str = "real32"        # "declared": int parameters as INT32, bytewise (MAVSDK, QGC)
    origin: object = None              # geo.Origin: the field on the Earth (global frames, GLOBAL_POSITION_INT)
    statustext_max_chunks: int = 4     # longer texts are truncated with "..."
    command_dedupe_s: float = 3.0      # a re-sent COMMAND_LONG (confirmation>0) within this: ACK only
    allow_unsigned_ids: frozenset = frozenset()   # with a key: message ids still taken unsigned
    mavlink2_only: bool = True         # refuse MAVLink 1 frames that change something (WRITES)
    max_ground_stations: int = 4       # listening UDP: HEARTBEAT senders sent telemetry at once
    ground_station_timeout_s: float = 5.0   # ... each dropped after this long without a HEARTBEAT


class Vehicle:
    """A MAVLink 2 ground-rover vehicle on one connection (udpin:HOST:PORT, tcp:…, serial)."""

    def __init__(self, url: str, system_id: int = 1, component_id: int = mavlink.MAV_COMP_ID_AUTOPILOT1,
                 params=None, signing_key: bytes | None = None, options: VehicleOptions | None = None):
        self.url = url
        self.system_id = system_id
        self.component_id = component_id
        self.options = options = options or VehicleOptions()
        if params is None:
            params = map_params()
        self.params = params if isinstance(params, ParamTable) else ParamTable(params)
        self._stats = dict.fromkeys(STATS, 0)
        self._transport = Transport(url, system_id, component_id, self._stats)
        self._conn = conn = self._transport.conn
        self._signed = signing_key is not None
        if signing_key is not None:
            if not isinstance(signing_key, (bytes, bytearray)) or len(signing_key) != 32:
                raise ValueError("the signing key must be 32 bytes")
            Signing(conn, signing_key, self._stats, options.allow_unsigned_ids)
        self._events: list[dict] = []
        self._ground_stations: list[dict] = []    # each ground station heard, in order
        self._last_gcs_heartbeat = None
        self._was_lost = False
        # fire over the link: fire_refusal (a reason, or None) refuses fire commands and
        # uploaded fire items alike; fire_check(count) -> reason | None is asked per command
        self.fire_refusal: str | None = None
        self.fire_check = None
        self._statustext = StatusTextSender(conn, options.statustext_max_chunks)
        self._telemetry = Telemetry(conn, options, self._stats)
        self._param_protocol = ParamProtocol(conn, self.params, options.param_burst, self._stats,
                                             self._event, self.statustext, options.param_types)
        self._missions = MissionProtocol(conn, options, self.params, self._stats, self._event, self.statustext,
                                         lambda: self.fire_refusal, lambda: self._telemetry.state)
        self._commands = Commands(conn, options, self._stats, self._event, self.statustext, self._missions,
                                  self._telemetry, lambda: self.fire_refusal, self._ask_fire_check)
        self._handlers = self._message_table()

    def _message_table(self) -> dict:
        params, missions = self._param_protocol, self._missions
        return {
            "HEARTBEAT": self._on_heartbeat,
            "PARAM_REQUEST_LIST": params.on_request_list,
            "PARAM_REQUEST_READ": params.on_request_read,
            "PARAM_SET": params.on_set,
            "MISSION_COUNT": missions.on_count,
            "MISSION_ITEM_INT": missions.on_item,
            "MISSION_ITEM": missions.on_item,
            "MISSION_REQUEST_LIST": missions.on_request_list,
            "MISSION_REQUEST_INT": missions.on_request,
            "MISSION_REQUEST": missions.on_request,
            "MISSION_CLEAR_ALL": missions.on_clear_all,
            "MISSION_SET_CURRENT": missions.on_set_current,
            "MISSION_ACK": missions.on_ack,
            "COMMAND_LONG": self._commands.on_command,
            "COMMAND_INT": self._commands.on_command,
            "SET_MODE": self._commands.on_set_mode,
            "FILE_TRANSFER_PROTOCOL": self._on_ftp,
            "SETUP_SIGNING": self._on_setup_signing,
        }

    def __repr__(self) -> str:
        return (f"Vehicle(url={self.url!r}, system_id={self.system_id}, component_id={self.component_id}, "
                f"signing={'on' if self._signed else 'off'}, state={self._telemetry.state!r})")

    # ---- the executive's side -------------------------------------------------

    def service(self, now: float) -> int:
        """Handle pending messages (bounded) and send what is due. Returns messages read."""
        telemetry = self._telemetry
        if telemetry.t0 is None:
            telemetry.t0 = now
        self._stats["service_calls"] += 1
        self._transport.set_time(now)
        self._transport.expire(now, self.options.ground_station_timeout_s)
        handled = self._read_messages(now)
        self._missions.poll(now)
        self._param_protocol.stream()
        telemetry.periodic(now, self._missions.send_current)
        lost = self.link_lost(now)
        if lost != self._was_lost:
            self._was_lost = lost
            self._event({"kind": "link_lost" if lost else "link_regained"})
        return handled

    def _read_messages(self, now: float) -> int:
        handled = 0
        while handled < self.options.max_messages_per_service:
            msg = self._transport.read()
            if msg is None:
                break
            handled += 1
            if msg is PARTIAL:
                continue
            self._transport.reply_to(True)     # an answer goes to the sender, ground station or not
            try:
                self._dispatch(msg, now)
            except Exception as exc:   # a bad link message must never stop the mission
                self._stats["handler_errors"] += 1
                log.warning("error handling %s: %s: %s", msg.get_type(), type(exc).__name__, exc)
                log.debug("error handling %s", msg.get_type(), exc_info=True)
            finally:
                self._transport.reply_to(False)
        else:
            self._stats["service_capped"] += 1
        return handled

    def drain_events(self) -> list[dict]:
        """Events since the last call, oldest first (see README for the kinds)."""
        events, self._events = self._events, []
        return events

    def set_pose(self, x_cm: float, y_cm: float, theta_deg: float, vx: float = 0.0, vy: float = 0.0,
                 yaw_rate_dps: float = 0.0, t: float | None = None) -> None:
        """The pose estimate in the field frame; vx (east), vy (north) in cm/s.  t: when it
        was taken (s, the executive clock): the telemetry is then stamped (time_boot_ms) and
        paced (telemetry_hz) on that time, so a fast simulation reports every sample of its
        own time; None: on the `now` of service()."""
        self._telemetry.set_pose((float(x_cm), float(y_cm), float(theta_deg), float(vx), float(vy),
                                  float(yaw_rate_dps)), t)

    def set_mission_state(self, state: str) -> None:
        self._telemetry.set_state(state)

    def param(self, name: str):
        return self.params.get(name)

    def set_param(self, name: str, value: float):
        """The executive changes a parameter (e.g. from an instructions file): stored and
        broadcast as PARAM_VALUE, as MAVLink asks of a vehicle; no event.  Raises
        KeyError / ParamError like ParamTable.set."""
        return self._param_protocol.set(name, value)

    def mission_items(self) -> list[dict]:
        """The committed mission as plain records (copies)."""
        return self._missions.items()

    def no_go(self) -> list[dict]:
        """The zones of the committed fence (fence.py; blackboard no_go's form, field cm), copies."""
        return copy.deepcopy(self._missions.no_go)

    @property
    def current(self) -> int:
        return self._missions.current

    def set_current(self, seq: int) -> None:
        """The mission item now being run; tells the ground station (MISSION_CURRENT)."""
        self._missions.set_current(seq)

    def item_reached(self, seq: int) -> None:
        self._missions.item_reached(seq)

    def statustext(self, severity, text: str) -> None:
        """Tell the ground station; severity is a MAV_SEVERITY int or a name ('info', 'warning', …)."""
        self._statustext.send(severity, text)

    def link_lost(self, now: float) -> bool:
        """True when a ground station was heard and then stayed silent for link_timeout_s."""
        last = self._last_gcs_heartbeat
        return last is not None and now - last > self.options.link_timeout_s

    def link_age(self, now: float) -> float | None:
        """Seconds since the last ground-station HEARTBEAT, None if never heard."""
        return None if self._last_gcs_heartbeat is None else now - self._last_gcs_heartbeat

    def stats(self) -> dict:
        out = dict(self._stats)
        out["messages_out"] = self._conn.mav.total_packets_sent
        out["signed_ok"] = self._conn.mav.signing.goodsig_count
        return out

    def ground_stations(self) -> list[dict]:
        """Every ground station taken so far (a system, component and address not heard
        before; on UDP only those given a place: README "Ground stations on UDP"), first
        first: {"system", "component", "address" (HOST:PORT on UDP, else None)}."""
        return [dict(g) for g in self._ground_stations]

    def send_status(self) -> None:
        """The pose, HEARTBEAT, SYS_STATUS and MISSION_CURRENT now (e.g. the mission just
        ended): the pose first, so a ground station that stops at the final state has it."""
        self._telemetry.send_pose_now()
        self._telemetry.send_heartbeat()
        self._telemetry.send_sys_status()
        self._missions.send_current()

    def bound_address(self) -> tuple[str, int] | None:
        """(host, port) a UDP vehicle listens on (udpin:HOST:0 picks a free port), else None."""
        return self._transport.bound_address()

    def impair(self, lost: bool, delay_s: float) -> None:
        """A link fault (executive/faults.py) on the connection, from now on."""
        self._transport.impair(lost, delay_s)

    def close(self) -> None:
        self._transport.close()

    # ---- receiving ------------------------------------------------------------

    def _dispatch(self, msg, now: float) -> None:
        kind = msg.get_type()
        if kind == "BAD_DATA":
            if "signature" in str(getattr(msg, "reason", "")).lower():
                self._stats["signing_rejected"] += 1
            else:
                self._transport.count_bad(len(getattr(msg, "data", b"")))
            return
        if kind.startswith("UNKNOWN"):
            self._stats["unknown_messages"] += 1
            return
        src = (msg.get_srcSystem(), msg.get_srcComponent())
        if src == (self.system_id, self.component_id):
            return          # our own frame looped back
        self._stats["messages_in"] += 1
        if not self._addressed_to_us(msg):
            self._stats["not_for_us"] += 1
            return
        if kind in WRITES and self.options.mavlink2_only and msg.get_msgbuf()[0] == mavlink.PROTOCOL_MARKER_V1:
            self._refuse_mavlink1(msg, kind, src)
            return
        handler = self._handlers.get(kind)
        if handler is not None:
            handler(msg, src, now)

    def _refuse_mavlink1(self, msg, kind: str, src) -> None:
        """A MAVLink 1 write: refused with the answer its protocol expects (the kept value,
        DENIED), after a STATUSTEXT saying why."""
        self._stats["mavlink1_refused"] += 1
        self.statustext("warning", f"MAVLink 1 {kind} refused: send changes in MAVLink 2")
        mav = self._conn.mav
        if kind == "PARAM_SET":
            name = msg.param_id.upper()
            if name in self.params:
                self._param_protocol.send(name)
        elif kind.startswith("COMMAND"):
            mav.command_ack_send(msg.command, mavlink.MAV_RESULT_DENIED, 0, 0, src[0], src[1])
        elif kind == "SET_MODE":
            mav.command_ack_send(mavlink.MAVLINK_MSG_ID_SET_MODE, mavlink.MAV_RESULT_DENIED, 0, 0, src[0], src[1])
        elif kind != "MISSION_SET_CURRENT":
            mav.mission_ack_send(src[0], src[1], mavlink.MAV_MISSION_DENIED, mavlink.MAV_MISSION_TYPE_MISSION)

    def _addressed_to_us(self, msg) -> bool:
        ts = getattr(msg, "target_system", None)
        if ts is not None and ts not in (0, self.system_id):
            return False
        tc = getattr(msg, "target_component", None)
        return tc is None or tc in (0, self.component_id)

    def _on_heartbeat(self, msg, src, now) -> None:
        """A ground station: a telemetry destination (on a signed link only if it signed),
        while there is room for it (max_ground_stations); only those count for link loss."""
        if msg.type != mavlink.MAV_TYPE_GCS or (self._signed and not msg.get_signed()):
            return
        if not self._transport.admit(now, self.options.max_ground_stations):
            self._stats["ground_stations_refused"] += 1
            return
        self._last_gcs_heartbeat = now
        heard = {"system": src[0], "component": src[1], "address": self._transport.peer()}
        if heard not in self._ground_stations:
            self._ground_stations.append(heard)
            self._telemetry.next_heartbeat = now      # answer a new ground station at once

    def _on_ftp(self, msg, src, now) -> None:
        body, nak = ftp_answer(bytes(msg.payload))
        if nak:
            self._stats["ftp_naks"] += 1
        self._conn.mav.file_transfer_protocol_send(0, src[0], src[1], body)

    def _on_setup_signing(self, msg, src, now) -> None:
        # keys come from the vehicle's environment or key file, never over the air
        self._stats["setup_signing_ignored"] += 1
        self.statustext("warning", "SETUP_SIGNING ignored: the key is set on the vehicle")

    def _ask_fire_check(self, count: int) -> str | None:
        return self.fire_check(count) if self.fire_check is not None else None

    def _event(self, event: dict) -> None:
        self._events.append(event)
