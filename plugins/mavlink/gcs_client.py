"""A small MAVLink 2 ground station for iStallion (pymavlink), for `istallion gcs` and tests.

Every call is non-blocking underneath: `poll()` reads what is pending and
sends a HEARTBEAT when due.  The blocking helpers loop poll() / `idle()` until
their answer arrives or their timeout passes on `clock()`.  A CLI keeps the
defaults (wall clock, a 5 ms sleep); a test that drives a Vehicle in the same
thread passes its simulated clock and an idle that services the vehicle.

Mission items go up in tile units (as in an instructions file) and are sent
as MAV_CMD_NAV_WAYPOINT in MAV_FRAME_LOCAL_NED, NED metres * 1e4 (NED x =
field y), and MAV_CMD_USER_1 (param1 = balls) for fire items.
"""
from __future__ import annotations

import math
import time

from executive import TILE_CM

from . import frames, modes
from .bridge import instruction_params
from .commands import ARM_FORCE_MAGIC
from .mission import ItemRejected, decode_item, encode_item, fire, waypoint
from .params import decode_param_value, float32
from .wire import DIALECT, mavlink, mavutil

RESULT_NAMES = {k: v.name for k, v in mavlink.enums["MAV_RESULT"].items()}
MISSION_RESULT_NAMES = {k: v.name for k, v in mavlink.enums["MAV_MISSION_RESULT"].items()}


class GCSError(Exception):
    reason: str | None = None      # why the vehicle refused, as it said in a STATUSTEXT
    result_name: str | None = None  # the refusal's MAV_RESULT / MAV_MISSION_RESULT name


class GCSTimeout(GCSError):
    pass


class MissionError(GCSError):
    def __init__(self, result: int, what: str = "mission upload", reason: str | None = None):
        self.result, self.reason = result, reason
        self.result_name = MISSION_RESULT_NAMES.get(result, result)
        super().__init__(f"{what}: {self.result_name}" + (f": {reason}" if reason else ""))


class ParamRejected(GCSError):
    def __init__(self, name: str, wanted: float, echoed: float):
        self.name, self.wanted, self.echoed = name, wanted, echoed
        super().__init__(f"vehicle kept {name} = {echoed:g} (asked for {wanted:g})")


class CommandError(GCSError):
    def __init__(self, command: int, result: int, reason: str | None = None):
        self.command, self.result, self.reason = command, result, reason
        self.result_name = RESULT_NAMES.get(result, result)
        name = mavlink.enums["MAV_CMD"][command].name if command in mavlink.enums["MAV_CMD"] else command
        super().__init__(f"{name}: {self.result_name}" + (f": {reason}" if reason else ""))


def item_record(item, tile_cm: float = TILE_CM) -> dict:
    """A mission record from any of: a Vehicle record ({"kind", "x_cm", "y_cm"}),
    an instructions item ({"kind": "waypoint", "point": [x, y]} in tiles,
    {"kind": "fire", "count": n}) or the YAML short form ({"waypoint": [x, y]}, {"fire": n})."""
    if not isinstance(item, dict):
        raise ValueError(f"a mission item is a mapping, got {item!r}")
    if "kind" not in item and len(item) == 1:
        (kind, value), = item.items()
        item = {"kind": kind, "point": value} if kind == "waypoint" else {"kind": kind, "count": value}
    kind = item.get("kind")
    if kind == "waypoint":
        if "x_cm" in item:
            return waypoint(item["x_cm"], item["y_cm"], tile_cm)
        x_t, y_t = item["point"]
        return waypoint(float(x_t) * tile_cm, float(y_t) * tile_cm, tile_cm)
    if kind == "fire":
        return fire(int(item.get("count", 1)))
    raise ValueError(f"a mission item is a waypoint or a fire item, got {item!r}")


class GroundStation:
    def __init__(self, url: str = "udpout:127.0.0.1:14550", *, source_system: int = 255,
                 source_component: int = mavlink.MAV_COMP_ID_MISSIONPLANNER, target_system: int = 1,
                 target_component: int = mavlink.MAV_COMP_ID_AUTOPILOT1, signing_key: bytes | None = None,
                 clock=time.monotonic, idle=None, heartbeat_hz: float = 1.0, retry_s: float = 1.0,
                 tile_cm: float = TILE_CM):
        self.target = (target_system, target_component)
        self.clock = clock
        self.idle = idle or (lambda: time.sleep(0.005))
        self.retry_s = retry_s
        self.tile_cm = tile_cm
        self._heartbeat_period = 1.0 / heartbeat_hz
        self._next_heartbeat = float("-inf")
        self.conn = mavutil.mavlink_connection(url, source_system=source_system,
                                               source_component=source_component, dialect=DIALECT)
        if signing_key is not None:
            self.conn.setup_signing(bytes(signing_key), sign_outgoing=True)
        self.last = {}                     # message type -> latest message from the vehicle
        self.statustexts: list[tuple[int, str]] = []
        self._chunks = {}
        self._backlog: list = []           # read, not yet returned: until() stopped mid-batch

    def __repr__(self) -> str:
        return f"GroundStation(target={self.target})"

    # ---- plumbing -------------------------------------------------------------

    def poll(self) -> list:
        """Read everything pending from the vehicle (never blocks); heartbeat when due."""
        now = self.clock()
        if now >= self._next_heartbeat:
            self._next_heartbeat = now + self._heartbeat_period
            self.conn.mav.heartbeat_send(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0)
        out, self._backlog = self._backlog, []
        while True:
            m = self.conn.recv_match(blocking=False)
            if m is None:
                return out
            if m.get_type() == "BAD_DATA" or (m.get_srcSystem(), m.get_srcComponent()) != self.target:
                continue
            self.last[m.get_type()] = m
            if m.get_type() == "STATUSTEXT":
                self._statustext(m)
            out.append(m)

    def warning_since(self, mark: int) -> str | None:
        """The last warning (or worse) the vehicle sent since statustexts[mark]: why it
        refused what it was just asked (it says so before its ACK)."""
        worse = [text for severity, text in self.statustexts[mark:] if severity <= mavlink.MAV_SEVERITY_WARNING]
        return worse[-1] if worse else None

    def _statustext(self, m) -> None:
        if m.id == 0:
            self.statustexts.append((m.severity, m.text))
            return
        parts = self._chunks.setdefault(m.id, {})
        parts[m.chunk_seq] = m.text
        if len(m.text) < 50:      # a NUL ended it: the last chunk
            self.statustexts.append((m.severity, "".join(parts[i] for i in sorted(parts))))
            del self._chunks[m.id]

    def until(self, answer, timeout: float, tick=None):
        """Poll until answer(msg) returns non-None; tick() runs between polls (resends)."""
        end = self.clock() + timeout
        while True:
            msgs = self.poll()
            for i, m in enumerate(msgs):
                r = answer(m)
                if r is not None:
                    self._backlog = msgs[i + 1:] + self._backlog   # the next poll() returns the rest
                    return r
            if self.clock() >= end:
                raise GCSTimeout(f"no answer from the vehicle in {timeout:g} s")
            if tick is not None:
                tick()
            self.idle()

    def _retrying(self, send, retries: int = 3):
        """tick() for until(): send() now and again every retry_s, `retries` more times."""
        state = {"next": self.clock() + self.retry_s, "left": retries}
        send()

        def tick():
            if self.clock() >= state["next"] and state["left"] > 0:
                state["left"] -= 1
                state["next"] = self.clock() + self.retry_s
                send()
        return tick

    def connect(self, timeout: float = 5.0):
        """Announce ourselves and wait for the vehicle's HEARTBEAT."""
        return self.wait_heartbeat(timeout)

    def wait_heartbeat(self, timeout: float = 5.0):
        return self.until(lambda m: m if m.get_type() == "HEARTBEAT" else None, timeout)

    def close(self) -> None:
        self.conn.close()

    # ---- parameters -----------------------------------------------------------

    def get_param(self, name: str, timeout: float = 3.0) -> float:
        name = name.upper()
        tick = self._retrying(lambda: self.conn.mav.param_request_read_send(
            *self.target, name.encode("ascii"), -1))
        return self.until(lambda m: _value(m) if m.get_type() == "PARAM_VALUE" and m.param_id == name
                          else None, timeout, tick)

    def fetch_params(self, timeout: float = 5.0) -> dict:
        """All parameters: PARAM_REQUEST_LIST, then missing indices one by one."""
        got, count = {}, [None]
        last_seen = [self.clock()]

        def answer(m):
            if m.get_type() == "PARAM_VALUE":
                got[m.param_index] = (m.param_id, _value(m))
                count[0] = m.param_count
                last_seen[0] = self.clock()
                if len(got) >= count[0]:
                    return True
            return None

        def tick():
            if self.clock() - last_seen[0] >= self.retry_s:
                last_seen[0] = self.clock()
                if count[0] is None:
                    self.conn.mav.param_request_list_send(*self.target)
                else:
                    for i in range(count[0]):
                        if i not in got:
                            self.conn.mav.param_request_read_send(*self.target, b"", i)

        self.conn.mav.param_request_list_send(*self.target)
        self.until(answer, timeout, tick)
        return {name: value for name, value in got.values()}

    def set_param(self, name: str, value: float, timeout: float = 3.0) -> float:
        """Set and return the echoed value; ParamRejected when the vehicle kept another."""
        name = name.upper()
        tick = self._retrying(lambda: self.conn.mav.param_set_send(
            *self.target, name.encode("ascii"), float(value), mavlink.MAV_PARAM_TYPE_REAL32))
        echoed = self.until(lambda m: _value(m) if m.get_type() == "PARAM_VALUE" and m.param_id == name
                            else None, timeout, tick)
        close = math.isfinite(value) and abs(echoed - value) <= 1e-4 * max(1.0, abs(value))
        if not (echoed == float32(value) or close):
            raise ParamRejected(name, value, echoed)
        return echoed

    def send_instructions(self, parameters: dict, items: list) -> list[tuple[str, float]]:
        """An instructions file's content: each parameter (blackboard keys, mapped as in
        bridge.py, or upper-case parameter ids) set and echoed, then the items uploaded
        (when there are any).  Returns the (id, value) pairs set.  GCSError (ParamRejected,
        MissionError, ...) on the first refusal; ValueError for a value no parameter carries."""
        sets = instruction_params(parameters)
        known = self.fetch_params()
        for key, pid, _ in sets:
            if pid not in known:
                raise GCSError(f"the vehicle has no parameter {pid} (for '{key}'): the mission does not "
                               "declare it or it is not a number or a point")
        done = []
        for _, pid, value in sets:
            done.append((pid, self.set_param(pid, value)))
        if items:
            self.upload_mission(items)
        return done

    # ---- missions -------------------------------------------------------------

    def upload_mission(self, items, timeout: float = 10.0, attempts: int = 3, quiet_s: float = 2.0) -> None:
        """Upload items (see item_record); MissionError with the vehicle's result if refused.

        On a lossy link a whole upload can still fail: the vehicle gives up on an item
        after its retries (OPERATION_CANCELLED), or its final ACK is lost and it goes
        quiet. Either way the upload starts again, up to `attempts` times: uploading the
        same items twice is harmless, the vehicle keeps one copy."""
        records = [item_record(it, self.tile_cm) for it in items]
        error: GCSError | None = None
        for _ in range(attempts):
            mark = len(self.statustexts)
            try:
                result = self._upload_once(records, timeout, quiet_s)
            except GCSTimeout as exc:
                error = exc
                continue
            if result == mavlink.MAV_MISSION_ACCEPTED:
                return
            error = MissionError(result, reason=self.warning_since(mark))
            if result != mavlink.MAV_MISSION_OPERATION_CANCELLED:  # a refusal, not a lost message
                raise error
        raise error

    def _upload_once(self, records: list, timeout: float, quiet_s: float):
        asked = [False]
        heard = [self.clock()]

        def send_count():
            if not asked[0]:
                self.conn.mav.mission_count_send(*self.target, len(records), mavlink.MAV_MISSION_TYPE_MISSION)

        def answer(m):
            t = m.get_type()
            if t in ("MISSION_REQUEST_INT", "MISSION_REQUEST") and m.mission_type == 0:
                asked[0] = True
                heard[0] = self.clock()
                if 0 <= m.seq < len(records):
                    self._send_item(m.seq, records[m.seq], as_int=t == "MISSION_REQUEST_INT")
            elif t == "MISSION_ACK" and m.mission_type == 0:
                return m.type
            return None

        resend = self._retrying(send_count, retries=5)

        def tick():
            resend()
            if asked[0] and self.clock() - heard[0] > quiet_s:
                raise GCSTimeout(f"the vehicle went quiet during the upload for {quiet_s:g} s")

        return self.until(answer, timeout, tick)

    def _send_item(self, seq: int, record: dict, as_int: bool = True) -> None:
        f = encode_item(record, as_int=as_int)
        send = self.conn.mav.mission_item_int_send if as_int else self.conn.mav.mission_item_send
        send(*self.target, seq, f["frame"], f["command"], 0, 1, f["param1"], f["param2"], f["param3"],
             f["param4"], f["x"], f["y"], f["z"], mavlink.MAV_MISSION_TYPE_MISSION)

    def download_mission(self, timeout: float = 10.0) -> list[dict]:
        """The vehicle's mission as records (kind waypoint x_cm/y_cm/point, kind fire count)."""
        count = self.until(lambda m: m.count if m.get_type() == "MISSION_COUNT" and m.mission_type == 0 else None,
                           timeout, self._retrying(lambda: self.conn.mav.mission_request_list_send(*self.target)))
        got = {}

        def request_missing():
            for seq in range(count):
                if seq not in got:
                    self.conn.mav.mission_request_int_send(*self.target, seq, mavlink.MAV_MISSION_TYPE_MISSION)
                    return

        def answer(m):
            if m.get_type() == "MISSION_ITEM_INT" and m.mission_type == 0 and 0 <= m.seq < count:
                try:
                    got[m.seq] = decode_item(m.command, m.frame, m.param1, m.x, m.y, is_int=True,
                                             xy_mode="1e4", tile_cm=self.tile_cm)
                except ItemRejected as exc:
                    raise GCSError(f"vehicle sent item {m.seq} we cannot read: {exc}") from None
                if len(got) == count:
                    return True
                request_missing()
            return None

        if count:
            self.until(answer, timeout, self._retrying(request_missing, retries=10))
        self.conn.mav.mission_ack_send(*self.target, mavlink.MAV_MISSION_ACCEPTED, mavlink.MAV_MISSION_TYPE_MISSION)
        return [got[s] for s in range(count)]

    def clear_mission(self, timeout: float = 3.0) -> None:
        result = self.until(lambda m: m.type if m.get_type() == "MISSION_ACK" else None, timeout,
                            self._retrying(lambda: self.conn.mav.mission_clear_all_send(
                                *self.target, mavlink.MAV_MISSION_TYPE_MISSION)))
        if result != mavlink.MAV_MISSION_ACCEPTED:
            raise MissionError(result, "mission clear")

    def set_current(self, seq: int, timeout: float = 3.0) -> None:
        self.until(lambda m: True if m.get_type() == "MISSION_CURRENT" and m.seq == seq else None, timeout,
                   self._retrying(lambda: self.conn.mav.mission_set_current_send(*self.target, seq)))

    # ---- commands -------------------------------------------------------------

    def command(self, command: int, *params: float, timeout: float = 3.0) -> int:
        """COMMAND_LONG, re-sent with confirmation+1 until its COMMAND_ACK; returns MAV_RESULT."""
        p = (list(params) + [0.0] * 7)[:7]
        confirmation = [0]

        def send():
            self.conn.mav.command_long_send(*self.target, command, confirmation[0], *p)
            confirmation[0] = min(255, confirmation[0] + 1)

        return self.until(lambda m: m.result if m.get_type() == "COMMAND_ACK" and m.command == command else None,
                          timeout, self._retrying(send))

    def _must(self, command: int, *params: float) -> None:
        mark = len(self.statustexts)
        result = self.command(command, *params)
        if result != mavlink.MAV_RESULT_ACCEPTED:
            raise CommandError(command, result, self.warning_since(mark))

    def start(self, first: int = 0, last: int = 0) -> None:
        self._must(mavlink.MAV_CMD_MISSION_START, first, last)

    def pause(self) -> None:
        self._must(mavlink.MAV_CMD_DO_PAUSE_CONTINUE, 0)

    def resume(self) -> None:
        self._must(mavlink.MAV_CMD_DO_PAUSE_CONTINUE, 1)

    def stop(self) -> None:
        """End the run: COMPONENT_ARM_DISARM 0 (not forced; forced is the emergency stop)."""
        self._must(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0)

    def estop(self, via: str = "terminate") -> None:
        """Emergency stop: "terminate" (DO_FLIGHTTERMINATION) or "disarm" (ARM_DISARM force)."""
        if via == "terminate":
            self._must(mavlink.MAV_CMD_DO_FLIGHTTERMINATION, 1)
        elif via == "disarm":
            self._must(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0, ARM_FORCE_MAGIC)
        else:
            raise ValueError("estop via 'terminate' or 'disarm'")

    def fire(self, count: int = 1) -> None:
        self._must(mavlink.MAV_CMD_USER_1, count)

    # ---- telemetry ------------------------------------------------------------

    def telemetry(self) -> dict:
        """What the vehicle last said, in field units (None where nothing was heard yet)."""
        out = {"pose": None, "velocity_cm_s": None, "state": None, "armed": None, "time_s": None,
               "mission_current": None, "mission_total": None, "statustexts": list(self.statustexts)}
        hb = self.last.get("HEARTBEAT")
        if hb is not None:
            out["state"] = modes.state_of(hb.custom_mode, hb.system_status)
            out["armed"] = bool(hb.base_mode & mavlink.MAV_MODE_FLAG_SAFETY_ARMED)
        lp, att = self.last.get("LOCAL_POSITION_NED"), self.last.get("ATTITUDE")
        if lp is not None:
            x_cm, y_cm = frames.ned_m_to_field(lp.x, lp.y)
            theta = frames.yaw_to_heading(att.yaw) if att is not None else None
            out["pose"] = {"x_cm": x_cm, "y_cm": y_cm, "theta_deg": theta}
            out["velocity_cm_s"] = frames.ned_m_to_field(lp.vx, lp.vy)
            out["time_s"] = lp.time_boot_ms / 1000.0      # the robot's time (simulated in a simulation)
        mc = self.last.get("MISSION_CURRENT")
        if mc is not None:
            out["mission_current"], out["mission_total"] = mc.seq, mc.total
        return out


def _value(msg) -> float:
    """A PARAM_VALUE's number: an int type may come bytewise (a vehicle with param_types declared)."""
    return decode_param_value(msg.param_value, msg.param_type)
