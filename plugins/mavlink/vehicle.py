"""The vehicle side of the iStallion MAVLink 2 link (SPEC §6).

`Vehicle` knows nothing of py_trees.  The executive calls `service(now)` once
per control cycle with its own clock; every timer here (mission re-requests,
telemetry rates, link loss, command de-duplication) reads that `now`.  What
the ground station asks for comes back to the executive as events
(`drain_events()`); what the executive knows (pose, mission state) it hands
in with `set_pose()` / `set_mission_state()`.

See plugins/mavlink/README.md for the message mapping and MAVProxy notes.
"""
from __future__ import annotations

import copy
import hashlib
import hmac
import logging
import math
import os
import struct
from dataclasses import dataclass

# MAVLINK20 must be in the environment before pymavlink picks its dialect:
# mavutil loads pymavlink.dialects.v10 (MAVLink 1) without it.  MAVLink 1
# has no signing, no 24-bit message ids, no extension fields (mission_type,
# STATUSTEXT chunk ids), and mavutil would rebuild `conn.mav` when the first
# MAVLink 2 frame arrives, dropping a signing setup made before it.
os.environ["MAVLINK20"] = "1"

from pymavlink import mavutil  # noqa: E402
from pymavlink.dialects.v20 import common as mavlink  # noqa: E402

from executive.geometry import TILE_CM  # noqa: E402

from . import frames  # noqa: E402
from .mission import ItemRejected, MissionUpload, decode_item, encode_item  # noqa: E402
from .params import ParamError, ParamSpec, ParamTable, map_params  # noqa: E402

log = logging.getLogger("istallion.mavlink")

# Mission state as the executive reports it; its index is HEARTBEAT.custom_mode.
MISSION_STATES = ("idle", "running", "paused", "done", "failed", "estopped")
_SYSTEM_STATUS = {"idle": mavlink.MAV_STATE_STANDBY, "running": mavlink.MAV_STATE_ACTIVE,
                  "paused": mavlink.MAV_STATE_ACTIVE, "done": mavlink.MAV_STATE_STANDBY,
                  "failed": mavlink.MAV_STATE_CRITICAL,
                  "estopped": mavlink.MAV_STATE_FLIGHT_TERMINATION}
_MISSION_STATE = {"idle": mavlink.MISSION_STATE_NOT_STARTED, "running": mavlink.MISSION_STATE_ACTIVE,
                  "paused": mavlink.MISSION_STATE_PAUSED, "done": mavlink.MISSION_STATE_COMPLETE,
                  "failed": mavlink.MISSION_STATE_UNKNOWN, "estopped": mavlink.MISSION_STATE_UNKNOWN}
SEVERITIES = {"emergency": 0, "alert": 1, "critical": 2, "error": 3, "warning": 4,
              "notice": 5, "info": 6, "debug": 7}

ARM_FORCE_MAGIC = 21196          # COMPONENT_ARM_DISARM param2: force (here: emergency stop)
STATUSTEXT_LEN = 50              # STATUSTEXT.text is char[50], no terminator when full
NEW_STREAM_SLACK = 6000 * 1000   # pymavlink's: a new signed stream may be 60 s behind (10 us units)
# MAVLink FTP (FILE_TRANSFER_PROTOCOL payload): we have no FTP server
FTP_OP_TERMINATE, FTP_OP_RESET, FTP_OP_ACK, FTP_OP_NAK = 1, 2, 128, 129
FTP_ERR_UNKNOWN_COMMAND = 7
FTP_PAYLOAD_LEN = 251
CAPABILITIES = (mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_FLOAT | mavlink.MAV_PROTOCOL_CAPABILITY_PARAM_FLOAT
                | mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_INT | mavlink.MAV_PROTOCOL_CAPABILITY_COMMAND_INT
                | mavlink.MAV_PROTOCOL_CAPABILITY_MAVLINK2)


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
    statustext_max_chunks: int = 4     # longer texts are truncated with "..."
    command_dedupe_s: float = 3.0      # a re-sent COMMAND_LONG (confirmation>0) within this: ACK only
    allow_unsigned_ids: frozenset = frozenset()   # with a key: message ids still taken unsigned


def statustext_chunks(text: str, max_chunks: int = 4) -> list[bytes]:
    """STATUSTEXT texts (ASCII, <= 50 bytes each) for one logical message.

    pymavlink decodes STATUSTEXT as ASCII, so other characters become '?'.
    A text longer than max_chunks * 50 is cut, ending in "...".  Receivers
    detect the last chunk by a NUL, so a text whose length is a multiple of
    50 gets an empty closing chunk.
    """
    raw = text.encode("ascii", "replace")
    if len(raw) <= STATUSTEXT_LEN:
        return [raw]
    limit = STATUSTEXT_LEN * max(1, max_chunks)
    if len(raw) > limit:
        raw = raw[:limit - 4] + b"..."
    chunks = [raw[i:i + STATUSTEXT_LEN] for i in range(0, len(raw), STATUSTEXT_LEN)]
    if len(chunks) > 1 and len(chunks[-1]) == STATUSTEXT_LEN:
        chunks.append(b"")
    return chunks


_PARTIAL = object()    # _read_message: a datagram was read that completed no frame


def _next_deadline(deadline: float, now: float, period: float) -> float:
    """The next time a periodic send is due: on its own beat, unless it fell behind."""
    deadline += period
    return deadline if deadline > now else now + period


class Vehicle:
    """A MAVLink 2 ground-rover vehicle on one connection (udpin:HOST:PORT, tcp:…, serial)."""

    def __init__(self, url: str, system_id: int = 1, component_id: int = mavlink.MAV_COMP_ID_AUTOPILOT1,
                 params=None, signing_key: bytes | None = None, options: VehicleOptions | None = None):
        self.url = url
        self.system_id = system_id
        self.component_id = component_id
        self.options = options or VehicleOptions()
        if params is None:
            params = map_params()
        self.params = params if isinstance(params, ParamTable) else ParamTable(params)
        self._conn = mavutil.mavlink_connection(url, source_system=system_id,
                                                source_component=component_id, dialect="common")
        # UDP: one datagram holds whole frames, never part of one (see _read_message)
        self._datagrams = isinstance(self._conn, mavutil.mavudp)
        self._signed = signing_key is not None
        self._sig_failed = False
        if signing_key is not None:
            if not isinstance(signing_key, (bytes, bytearray)) or len(signing_key) != 32:
                raise ValueError("the signing key must be 32 bytes")
            self._conn.setup_signing(bytes(signing_key), sign_outgoing=True,
                                     allow_unsigned_callback=self._allow_unsigned)
            # replace pymavlink's check: it records a stream's timestamp before
            # verifying the signature, so one forged frame with a far-future
            # timestamp would lock the real ground station out
            self._conn.mav.check_signature = self._check_signature
        self._stats = dict.fromkeys((
            "messages_in", "bad_data", "bad_bytes", "unknown_messages", "not_for_us",
            "param_sets", "param_set_rejected", "param_unknown",
            "signing_rejected", "signing_bad_signature", "signing_replayed", "signing_unsigned_rejected",
            "uploads_ok", "uploads_failed", "upload_retries", "upload_duplicates", "items_unexpected",
            "downloads", "commands", "commands_unsupported", "commands_duplicate",
            "ftp_naks", "setup_signing_ignored", "handler_errors", "service_calls", "service_capped"), 0)
        self._events: list[dict] = []
        self._mission: list[dict] = []
        self._current = 0
        self._upload: MissionUpload | None = None
        self._last_uploader = None
        self._param_queue: list[int] = []
        self._state = "idle"
        self._pose = None
        self._battery = (None, None)
        self._t0 = None
        self._next_heartbeat = self._next_telemetry = float("-inf")
        self._last_gcs_heartbeat = None
        self._was_lost = False
        self._last_command = None          # (key, result, time) for de-duplication
        self._statustext_id = 0
        # fire over the link: fire_refusal (a reason, or None) refuses fire commands and
        # uploaded fire items alike; fire_check(count) -> reason | None is asked per command
        self.fire_refusal: str | None = None
        self.fire_check = None
        self._handlers = {
            "HEARTBEAT": self._on_heartbeat,
            "PARAM_REQUEST_LIST": self._on_param_request_list,
            "PARAM_REQUEST_READ": self._on_param_request_read,
            "PARAM_SET": self._on_param_set,
            "MISSION_COUNT": self._on_mission_count,
            "MISSION_ITEM_INT": self._on_mission_item,
            "MISSION_ITEM": self._on_mission_item,
            "MISSION_REQUEST_LIST": self._on_mission_request_list,
            "MISSION_REQUEST_INT": self._on_mission_request,
            "MISSION_REQUEST": self._on_mission_request,
            "MISSION_CLEAR_ALL": self._on_mission_clear_all,
            "MISSION_SET_CURRENT": self._on_mission_set_current,
            "MISSION_ACK": self._on_mission_ack,
            "COMMAND_LONG": self._on_command,
            "COMMAND_INT": self._on_command,
            "FILE_TRANSFER_PROTOCOL": self._on_ftp,
            "SETUP_SIGNING": self._on_setup_signing,
        }

    def __repr__(self) -> str:
        return (f"Vehicle(url={self.url!r}, system_id={self.system_id}, component_id={self.component_id}, "
                f"signing={'on' if self._signed else 'off'}, state={self._state!r})")

    # ---- the executive's side -------------------------------------------------

    def service(self, now: float) -> int:
        """Handle pending messages (bounded) and send what is due. Returns messages read."""
        if self._t0 is None:
            self._t0 = now
        self._stats["service_calls"] += 1
        handled = 0
        while handled < self.options.max_messages_per_service:
            msg = self._read_message()
            if msg is None:
                break
            handled += 1
            if msg is _PARTIAL:
                continue
            try:
                self._dispatch(msg, now)
            except Exception:   # a bad link message must never stop the mission
                self._stats["handler_errors"] += 1
                log.exception("error handling %s", msg.get_type())
        else:
            self._stats["service_capped"] += 1
        if self._upload is not None:
            self._advance_upload(now)
        self._stream_params()
        self._send_periodic(now)
        lost = self.link_lost(now)
        if lost != self._was_lost:
            self._was_lost = lost
            self._event({"kind": "link_lost" if lost else "link_regained"})
        return handled

    def drain_events(self) -> list[dict]:
        """Events since the last call, oldest first (see README for the kinds)."""
        events, self._events = self._events, []
        return events

    def set_pose(self, x_cm: float, y_cm: float, theta_deg: float, vx: float = 0.0, vy: float = 0.0,
                 yaw_rate_dps: float = 0.0) -> None:
        """The pose estimate in the field frame; vx (east), vy (north) in cm/s."""
        self._pose = (float(x_cm), float(y_cm), float(theta_deg), float(vx), float(vy), float(yaw_rate_dps))

    def set_mission_state(self, state: str) -> None:
        if state not in MISSION_STATES:
            raise ValueError(f"mission state is one of {', '.join(MISSION_STATES)}, got {state!r}")
        if state != self._state:
            self._next_heartbeat = float("-inf")     # tell the ground station at the next service()
        self._state = state

    @property
    def mission_state(self) -> str:
        return self._state

    def set_battery(self, voltage_v: float | None = None, remaining_pct: float | None = None) -> None:
        self._battery = (voltage_v, remaining_pct)

    def param(self, name: str):
        return self.params.get(name)

    def set_param(self, name: str, value: float):
        """The executive changes a parameter (e.g. from an instructions file): stored and
        broadcast as PARAM_VALUE, as MAVLink asks of a vehicle; no event.  Raises
        KeyError / ParamError like ParamTable.set."""
        old, new = self.params.set(name, value)
        self._send_param(name)
        return new

    def mission_items(self) -> list[dict]:
        """The committed mission as plain records (copies)."""
        return copy.deepcopy(self._mission)

    @property
    def current(self) -> int:
        return self._current

    def set_current(self, seq: int) -> None:
        """The mission item now being run; tells the ground station (MISSION_CURRENT)."""
        if not 0 <= seq < max(1, len(self._mission)):
            raise ValueError(f"mission item {seq} does not exist ({len(self._mission)} items)")
        self._current = int(seq)
        self._send_mission_current()

    def item_reached(self, seq: int) -> None:
        self._conn.mav.mission_item_reached_send(int(seq))

    def statustext(self, severity, text: str) -> None:
        """Tell the ground station; severity is a MAV_SEVERITY int or a name ('info', 'warning', …)."""
        sev = SEVERITIES[severity] if isinstance(severity, str) else int(severity)
        chunks = statustext_chunks(str(text), self.options.statustext_max_chunks)
        if len(chunks) == 1:
            ident = 0
        else:
            self._statustext_id = self._statustext_id % 0xFFFF + 1
            ident = self._statustext_id
        for i, chunk in enumerate(chunks):
            self._conn.mav.statustext_send(sev, chunk, id=ident, chunk_seq=i)
        log.info("STATUSTEXT %d %s", sev, text)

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

    def send_status(self) -> None:
        """HEARTBEAT, SYS_STATUS and MISSION_CURRENT now (e.g. the mission just ended)."""
        self._send_heartbeat()
        self._send_sys_status()
        self._send_mission_current()

    def bound_address(self) -> tuple[str, int] | None:
        """(host, port) a UDP vehicle listens on (udpin:HOST:0 picks a free port), else None."""
        port = getattr(self._conn, "port", None)
        if not self._datagrams or port is None:
            return None
        return port.getsockname()[:2]

    def close(self) -> None:
        self._conn.close()

    # ---- receiving ------------------------------------------------------------

    def _read_message(self):
        """The next message, a BAD_DATA, _PARTIAL (bytes read, no frame yet) or None
        when nothing is pending.  Never blocks."""
        conn = self._conn
        try:
            if not self._datagrams:
                return conn.recv_match(blocking=False)
            mav = conn.mav
            msg = mav.parse_char(b"")           # frames still buffered from the last datagram
            if msg is None:
                data = conn.recv()
                if not data:
                    return None
                # a frame never spans datagrams: what is left of the last one
                # (garbage that looked like a frame start) would eat this one
                if mav.buf_len():
                    self._count_bad(mav.buf_len())
                    self._reset_parser()
                msg = mav.parse_char(data)
                if msg is None:
                    return _PARTIAL
            if msg is not None:
                conn.post_message(msg)
            return msg
        except Exception as exc:   # pymavlink raises MAVError (and worse) on some garbage
            log.debug("unreadable bytes: %s", exc)
            self._count_bad(0)
            self._reset_parser()
            return None

    def _count_bad(self, nbytes: int) -> None:
        self._stats["bad_data"] += 1
        self._stats["bad_bytes"] += nbytes

    def _reset_parser(self) -> None:
        mav = self._conn.mav
        mav.buf = bytearray()
        mav.buf_index = 0
        mav.expected_length = mavlink.HEADER_LEN_V1 + 2

    def _dispatch(self, msg, now: float) -> None:
        kind = msg.get_type()
        if kind == "BAD_DATA":
            if "signature" in str(getattr(msg, "reason", "")).lower():
                self._stats["signing_rejected"] += 1
            else:
                self._count_bad(len(getattr(msg, "data", b"")))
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
        handler = self._handlers.get(kind)
        if handler is not None:
            handler(msg, src, now)

    def _addressed_to_us(self, msg) -> bool:
        ts = getattr(msg, "target_system", None)
        if ts is not None and ts not in (0, self.system_id):
            return False
        tc = getattr(msg, "target_component", None)
        return tc is None or tc in (0, self.component_id)

    # ---- signing --------------------------------------------------------------

    def _check_signature(self, msgbuf, src_system: int, src_component: int) -> bool:
        """pymavlink's check, signature first: replays and forgeries are both refused."""
        signing = self._conn.mav.signing
        frame = bytes(msgbuf)
        expected = hashlib.sha256(signing.secret_key + frame[:-6]).digest()[:6]
        if not hmac.compare_digest(expected, frame[-6:]):
            self._stats["signing_bad_signature"] += 1
            self._sig_failed = True
            return False
        link_id = frame[-13]
        low, high = struct.unpack("<IH", frame[-12:-6])
        timestamp = low | (high << 32)
        stream = (link_id, src_system, src_component)
        last = signing.stream_timestamps.get(stream)
        if (last is not None and timestamp <= last) or \
                (last is None and timestamp + NEW_STREAM_SLACK < signing.timestamp):
            self._stats["signing_replayed"] += 1
            self._sig_failed = True
            return False
        signing.stream_timestamps[stream] = timestamp
        signing.timestamp = max(signing.timestamp, timestamp)
        return True

    def _allow_unsigned(self, mav, msg_id: int) -> bool:
        """pymavlink asks this for unsigned frames and for frames that failed the check."""
        failed_check, self._sig_failed = self._sig_failed, False
        allowed = msg_id in self.options.allow_unsigned_ids
        if not allowed and not failed_check:
            self._stats["signing_unsigned_rejected"] += 1
        return allowed

    def _on_setup_signing(self, msg, src, now) -> None:
        # keys come from the vehicle's environment or key file, never over the air
        self._stats["setup_signing_ignored"] += 1
        self.statustext("warning", "SETUP_SIGNING ignored: the key is set on the vehicle")

    # ---- heartbeat / link -----------------------------------------------------

    def _on_heartbeat(self, msg, src, now) -> None:
        if msg.type == mavlink.MAV_TYPE_GCS:
            if self._last_gcs_heartbeat is None:
                self._next_heartbeat = now      # answer a new ground station at once
            self._last_gcs_heartbeat = now

    # ---- parameters -----------------------------------------------------------

    def _send_param(self, name: str) -> None:
        self._conn.mav.param_value_send(name.encode("ascii"), float(self.params.get(name)),
                                        mavlink.MAV_PARAM_TYPE_REAL32, len(self.params),
                                        self.params.index(name))

    def _on_param_request_list(self, msg, src, now) -> None:
        self._param_queue = list(range(len(self.params)))   # a repeated request restarts the list

    def _stream_params(self) -> None:
        burst, self._param_queue = (self._param_queue[:self.options.param_burst],
                                    self._param_queue[self.options.param_burst:])
        for i in burst:
            self._send_param(self.params.name_at(i))

    def _on_param_request_read(self, msg, src, now) -> None:
        if msg.param_index >= 0:
            if msg.param_index < len(self.params):
                self._send_param(self.params.name_at(msg.param_index))
                return
        else:
            name = msg.param_id.upper()
            if name in self.params:
                self._send_param(name)
                return
        self._stats["param_unknown"] += 1

    def _on_param_set(self, msg, src, now) -> None:
        self._stats["param_sets"] += 1
        name = msg.param_id.upper()     # MAVProxy upper-cases names; so do we
        if name not in self.params:
            self._stats["param_unknown"] += 1
            self._stats["param_set_rejected"] += 1
            self.statustext("warning", f"PARAM_SET {name}: no such parameter")
            return
        try:
            old, new = self.params.set(name, msg.param_value)
        except ParamError as exc:
            self._stats["param_set_rejected"] += 1
            self.statustext("warning", f"PARAM_SET rejected: {exc}")
        else:
            if new != old:
                self._event({"kind": "param", "name": name, "value": new, "old": old})
        self._send_param(name)          # always echoed: the new value, or the kept old one

    # ---- mission protocol -----------------------------------------------------

    def _field_cm(self):
        fx, fy = self.options.field_params
        if fx in self.params and fy in self.params:
            return self.params.get(fx) * self.options.tile_cm, self.params.get(fy) * self.options.tile_cm
        return None

    def _mission_ack(self, dest, result: int, mission_type: int = mavlink.MAV_MISSION_TYPE_MISSION) -> None:
        self._conn.mav.mission_ack_send(dest[0], dest[1], result, mission_type)

    def _on_mission_count(self, msg, src, now) -> None:
        if msg.mission_type != mavlink.MAV_MISSION_TYPE_MISSION:
            self._mission_ack(src, mavlink.MAV_MISSION_UNSUPPORTED, msg.mission_type)
            return
        if self._upload is not None and self._upload.partner != src:
            self._mission_ack(src, mavlink.MAV_MISSION_DENIED)
            return
        if msg.count > self.options.max_mission_items:
            self._mission_ack(src, mavlink.MAV_MISSION_NO_SPACE)
            self._stats["uploads_failed"] += 1
            return
        # a second MISSION_COUNT from the same partner restarts (its first request was lost)
        self._upload = MissionUpload(msg.count, src, self.options.mission_timeout_s,
                                     self.options.mission_retries)
        self._advance_upload(now)

    def _on_mission_item(self, msg, src, now) -> None:
        if msg.mission_type != mavlink.MAV_MISSION_TYPE_MISSION:
            return
        up = self._upload
        if up is None or up.partner != src:
            if src == self._last_uploader and up is None and msg.seq < len(self._mission):
                self._mission_ack(src, mavlink.MAV_MISSION_ACCEPTED)   # our final ACK was lost
            else:
                self._stats["items_unexpected"] += 1
            return
        is_int = msg.get_type() == "MISSION_ITEM_INT"
        try:
            record = decode_item(msg.command, msg.frame, msg.param1, msg.x, msg.y, is_int=is_int,
                                 xy_mode=self.options.xy_scale, field_cm=self._field_cm(),
                                 tile_cm=self.options.tile_cm)
        except ItemRejected as exc:
            self._fail_upload(exc.result, f"mission item {msg.seq} rejected: {exc}")
            return
        if record["kind"] == "fire" and self.fire_refusal:
            self._fail_upload(mavlink.MAV_MISSION_DENIED, f"mission item {msg.seq}: fire refused: {self.fire_refusal}")
            return
        if not is_int:
            up.use_int = False          # an old GCS: ask it in its own terms
        if not up.receive(msg.seq, record):
            self._stats["items_unexpected"] += 1
        self._advance_upload(now)

    def _advance_upload(self, now: float) -> None:
        up = self._upload
        action = up.poll(now)
        if action is None:
            return
        what, seq = action
        if what == MissionUpload.REQUEST:
            if up.retries:
                self._stats["upload_retries"] += 1
            send = self._conn.mav.mission_request_int_send if up.use_int else self._conn.mav.mission_request_send
            send(up.partner[0], up.partner[1], seq, mavlink.MAV_MISSION_TYPE_MISSION)
        elif what == MissionUpload.FAILED:
            self._fail_upload(mavlink.MAV_MISSION_OPERATION_CANCELLED,
                              f"mission upload failed: no item {seq} after {up.max_retries} retries")
        else:
            self._stats["uploads_ok"] += 1
            self._stats["upload_duplicates"] += up.duplicates
            self._commit_mission(up.items())
            self._last_uploader = up.partner
            self._upload = None
            self._mission_ack(up.partner, mavlink.MAV_MISSION_ACCEPTED)
            self.statustext("info", f"mission accepted: {len(self._mission)} items")

    def _fail_upload(self, result: int, text: str) -> None:
        up, self._upload = self._upload, None
        self._stats["uploads_failed"] += 1
        self._mission_ack(up.partner, result)
        self.statustext("warning", text + " (old mission kept)")

    def _commit_mission(self, items: list[dict]) -> None:
        self._mission = items
        self._current = 0
        self._event({"kind": "mission", "count": len(items)})

    def _on_mission_request_list(self, msg, src, now) -> None:
        self._stats["downloads"] += 1
        count = len(self._mission) if msg.mission_type == mavlink.MAV_MISSION_TYPE_MISSION else 0
        self._conn.mav.mission_count_send(src[0], src[1], count, msg.mission_type)

    def _on_mission_request(self, msg, src, now) -> None:
        # stateless: MAVProxy asks for several at once and sends no final ACK
        if msg.mission_type != mavlink.MAV_MISSION_TYPE_MISSION or not 0 <= msg.seq < len(self._mission):
            self._mission_ack(src, mavlink.MAV_MISSION_INVALID_SEQUENCE, msg.mission_type)
            return
        as_int = msg.get_type() == "MISSION_REQUEST_INT"
        f = encode_item(self._mission[msg.seq], as_int=as_int)
        send = self._conn.mav.mission_item_int_send if as_int else self._conn.mav.mission_item_send
        send(src[0], src[1], msg.seq, f["frame"], f["command"], int(msg.seq == self._current), 1,
             f["param1"], f["param2"], f["param3"], f["param4"], f["x"], f["y"], f["z"],
             mavlink.MAV_MISSION_TYPE_MISSION)

    def _on_mission_ack(self, msg, src, now) -> None:
        pass    # the end of a download; nothing to do (and MAVProxy sends none)

    def _on_mission_clear_all(self, msg, src, now) -> None:
        if msg.mission_type in (mavlink.MAV_MISSION_TYPE_MISSION, mavlink.MAV_MISSION_TYPE_ALL):
            self._mission = []
            self._current = 0
            self._event({"kind": "mission_cleared"})
        self._mission_ack(src, mavlink.MAV_MISSION_ACCEPTED, msg.mission_type)

    def _set_current_from_gcs(self, seq: int) -> bool:
        if not 0 <= seq < len(self._mission):
            self.statustext("error", f"no mission item {seq} ({len(self._mission)} items)")
            self._send_mission_current()
            return False
        self._current = seq
        self._event({"kind": "set_current", "seq": seq})
        self._send_mission_current()
        return True

    def _on_mission_set_current(self, msg, src, now) -> None:
        self._set_current_from_gcs(msg.seq)

    def _send_mission_current(self) -> None:
        state = _MISSION_STATE[self._state] if self._mission else mavlink.MISSION_STATE_NO_MISSION
        mode = 1 if self._state in ("running", "paused") else 0
        self._conn.mav.mission_current_send(self._current, len(self._mission), state, mode)

    # ---- commands -------------------------------------------------------------

    def _on_command(self, msg, src, now) -> None:
        if msg.get_type() == "COMMAND_LONG":
            p = (msg.param1, msg.param2, msg.param3, msg.param4, msg.param5, msg.param6, msg.param7)
            confirmation = msg.confirmation
        else:
            p = (msg.param1, msg.param2, msg.param3, msg.param4, msg.x, msg.y, msg.z)
            confirmation = 0
        key = (src, msg.command, p)
        last = self._last_command
        if confirmation > 0 and last is not None and last[0] == key and now - last[2] <= self.options.command_dedupe_s:
            # a re-send because our ACK was lost: ACK again, act once
            self._stats["commands_duplicate"] += 1
            self._conn.mav.command_ack_send(msg.command, last[1], 0, 0, src[0], src[1])
            return
        self._stats["commands"] += 1
        result = self._run_command(msg.command, p)
        if result == mavlink.MAV_RESULT_UNSUPPORTED:
            self._stats["commands_unsupported"] += 1
        self._last_command = (key, result, now)
        self._conn.mav.command_ack_send(msg.command, result, 0, 0, src[0], src[1])

    def _run_command(self, command: int, p) -> int:
        ok, denied = mavlink.MAV_RESULT_ACCEPTED, mavlink.MAV_RESULT_DENIED
        if command == mavlink.MAV_CMD_MISSION_START:
            self._event({"kind": "start", "first": int(p[0]), "last": int(p[1])})
            return ok
        if command in (mavlink.MAV_CMD_USER_1, mavlink.MAV_CMD_DO_SET_SERVO):
            if command == mavlink.MAV_CMD_USER_1:
                n = round(p[0])
                if abs(p[0] - n) > 1e-6 or n < 0:
                    return denied
                count = max(1, int(n))
            else:
                count = 1           # DO_SET_SERVO: one ball, servo and PWM ignored
            why = self.fire_refusal or (self.fire_check(count) if self.fire_check is not None else None)
            if why:
                self.statustext("warning", f"fire refused: {why}")
                return denied
            self._event({"kind": "fire", "count": count})
            return ok
        if command == mavlink.MAV_CMD_DO_PAUSE_CONTINUE:
            if p[0] not in (0.0, 1.0):
                return denied
            self._event({"kind": "continue" if p[0] == 1.0 else "pause"})
            return ok
        if command == mavlink.MAV_CMD_DO_FLIGHTTERMINATION:
            if p[0] <= 0.5:
                return mavlink.MAV_RESULT_FAILED     # as common.xml says for "not activated"
            self._event({"kind": "estop", "source": "DO_FLIGHTTERMINATION"})
            return ok
        if command == mavlink.MAV_CMD_COMPONENT_ARM_DISARM:
            if p[0] == 0.0 and round(p[1]) == ARM_FORCE_MAGIC:
                self._event({"kind": "estop", "source": "COMPONENT_ARM_DISARM"})
            elif p[0] in (0.0, 1.0):
                self._event({"kind": "arm" if p[0] == 1.0 else "disarm"})
            else:
                return denied
            return ok
        if command == mavlink.MAV_CMD_DO_SET_MISSION_CURRENT:
            seq = self._current if round(p[0]) == -1 else round(p[0])
            return ok if self._set_current_from_gcs(seq) else denied
        if command in (mavlink.MAV_CMD_REQUEST_MESSAGE, mavlink.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES):
            if command == mavlink.MAV_CMD_REQUEST_MESSAGE and round(p[0]) != mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION:
                return mavlink.MAV_RESULT_UNSUPPORTED
            self._conn.mav.autopilot_version_send(CAPABILITIES, 0, 0, 0, 0, [0] * 8, [0] * 8, [0] * 8, 0, 0, 0)
            return ok
        return mavlink.MAV_RESULT_UNSUPPORTED

    # ---- MAVLink FTP: none here, say so at once --------------------------------

    def _on_ftp(self, msg, src, now) -> None:
        payload = bytes(msg.payload)
        seq, session, opcode = struct.unpack_from("<HBB", payload, 0)
        if opcode in (FTP_OP_TERMINATE, FTP_OP_RESET):
            reply, size, data = FTP_OP_ACK, 0, b""
        else:
            # any NAK makes MAVProxy give up the FTP parameter download and
            # fall back to PARAM_REQUEST_LIST (ERR_Fail is avoided: MAVProxy
            # may read that as "already open" on a retried open)
            reply, size, data = FTP_OP_NAK, 1, bytes([FTP_ERR_UNKNOWN_COMMAND])
            self._stats["ftp_naks"] += 1
        header = struct.pack("<HBBBBBBI", (seq + 1) & 0xFFFF, session, reply, size, opcode, 0, 0, 0)
        body = (header + data).ljust(FTP_PAYLOAD_LEN, b"\0")
        self._conn.mav.file_transfer_protocol_send(0, src[0], src[1], list(body))

    # ---- telemetry ------------------------------------------------------------

    def _send_periodic(self, now: float) -> None:
        if now >= self._next_heartbeat:
            self._next_heartbeat = _next_deadline(self._next_heartbeat, now, 1.0 / self.options.heartbeat_hz)
            self._send_heartbeat()
            self._send_sys_status()
            if self._state in ("running", "paused"):
                self._send_mission_current()
        if self._pose is not None and now >= self._next_telemetry:
            self._next_telemetry = _next_deadline(self._next_telemetry, now, 1.0 / self.options.telemetry_hz)
            self._send_pose(now)

    def _send_heartbeat(self) -> None:
        base = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
        if self._state in ("running", "paused"):
            base |= mavlink.MAV_MODE_FLAG_SAFETY_ARMED
        if self._state == "running":
            base |= mavlink.MAV_MODE_FLAG_AUTO_ENABLED
        self._conn.mav.heartbeat_send(mavlink.MAV_TYPE_GROUND_ROVER, mavlink.MAV_AUTOPILOT_GENERIC, base,
                                      MISSION_STATES.index(self._state), _SYSTEM_STATUS[self._state])

    def _send_sys_status(self) -> None:
        volts, pct = self._battery
        mv = 0xFFFF if volts is None else max(0, min(0xFFFE, int(round(volts * 1000))))
        remaining = -1 if pct is None else max(0, min(100, int(round(pct))))
        errors = min(0xFFFF, self._stats["bad_data"] + self._stats["signing_rejected"])
        # no sensors reported; the geofence health bit is set because there is no
        # fence to breach (MAVProxy's fence module says "fence breach" otherwise)
        healthy = mavlink.MAV_SYS_STATUS_GEOFENCE
        self._conn.mav.sys_status_send(0, 0, healthy, 0, mv, -1, remaining, 0, errors, 0, 0, 0, 0)

    def _boot_ms(self, now: float) -> int:
        return int((now - self._t0) * 1000.0) & 0xFFFFFFFF

    def _send_pose(self, now: float) -> None:
        x_cm, y_cm, theta, vx, vy, yaw_rate = self._pose
        north, east = frames.field_to_ned_m(x_cm, y_cm)
        v_north, v_east = frames.field_velocity_to_ned(vx, vy)
        t = self._boot_ms(now)
        self._conn.mav.local_position_ned_send(t, north, east, 0.0, v_north, v_east, 0.0)
        self._conn.mav.attitude_send(t, 0.0, 0.0, frames.heading_to_yaw(theta), 0.0, 0.0,
                                     math.radians(yaw_rate))

    def _event(self, event: dict) -> None:
        self._events.append(event)


__all__ = ["Vehicle", "VehicleOptions", "MISSION_STATES", "statustext_chunks", "ParamSpec", "ParamTable",
           "map_params"]
