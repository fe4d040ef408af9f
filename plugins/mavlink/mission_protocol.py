"""The mission microservice on the vehicle: uploads (staged, re-requested,
committed whole), downloads (stateless), clear, and the current item
(README "Missions").  mission.py has the items and the upload's bookkeeping."""
from __future__ import annotations

import copy

from . import fence
from .mission import ItemRejected, MissionUpload, check_finite, decode_item, encode_item
from .telemetry import ACTIVE_STATES, MISSION_PROGRESS
from .wire import mavlink

MISSION = mavlink.MAV_MISSION_TYPE_MISSION
FENCE = mavlink.MAV_MISSION_TYPE_FENCE
WHAT = {MISSION: "mission", FENCE: "fence"}


class MissionProtocol:
    """The committed mission and its current item, and the upload under way.

    fire_refusal() is why fire items are refused (None: accepted); state()
    the mission state (for MISSION_CURRENT)."""

    def __init__(self, conn, options, params, stats: dict, emit, statustext, fire_refusal, state):
        self._conn = conn
        self._options = options
        self._params = params
        self._stats = stats
        self._emit = emit
        self._statustext = statustext
        self._fire_refusal = fire_refusal
        self._state = state
        self.mission: list[dict] = []
        self.current = 0
        self.complete = False           # the last item was reached (MISSION_STATE_COMPLETE)
        self.fence: list[dict] = []     # the fence items as received (fence.py), for downloads
        self.no_go: list[dict] = []     # ... and the zones they make (blackboard no_go, field cm)
        self._upload: MissionUpload | None = None
        self._last_uploader = None

    # ---- the executive's side -------------------------------------------------

    def items(self) -> list[dict]:
        """The committed mission as plain records (copies)."""
        return copy.deepcopy(self.mission)

    def set_current(self, seq: int) -> None:
        """The mission item now being run; tells the ground station (MISSION_CURRENT)."""
        if not 0 <= seq < max(1, len(self.mission)):
            raise ValueError(f"mission item {seq} does not exist ({len(self.mission)} items)")
        self.current = int(seq)
        self.complete = False
        self.send_current()

    def item_reached(self, seq: int) -> None:
        """MISSION_ITEM_REACHED; the last one completes the mission (told at once)."""
        self._conn.mav.mission_item_reached_send(int(seq))
        if self.mission and int(seq) == len(self.mission) - 1:
            self.complete = True
            self.send_current()

    def poll(self, now: float) -> None:
        """Re-request or give up on an upload that stalled."""
        if self._upload is not None:
            self._advance_upload(now)

    def send_current(self) -> None:
        state = self._state()
        progress = MISSION_PROGRESS[state] if self.mission else mavlink.MISSION_STATE_NO_MISSION
        if self.mission and self.complete and state in ACTIVE_STATES:
            progress = mavlink.MISSION_STATE_COMPLETE
        mode = 1 if state in ACTIVE_STATES else 0
        self._conn.mav.mission_current_send(self.current, len(self.mission), progress, mode)

    def set_current_from_gcs(self, seq: int) -> bool:
        if not 0 <= seq < len(self.mission):
            self._statustext("error", f"no mission item {seq} ({len(self.mission)} items)")
            self.send_current()
            return False
        self.current = seq
        self.complete = False
        self._emit({"kind": "set_current", "seq": seq})
        self.send_current()
        return True

    # ---- upload ---------------------------------------------------------------

    def on_count(self, msg, src, now) -> None:
        if msg.mission_type not in WHAT:
            what = "rally points are" if msg.mission_type == mavlink.MAV_MISSION_TYPE_RALLY else \
                f"mission type {msg.mission_type} is"
            self._statustext("warning", f"upload refused: {what} not supported (missions and fences only)")
            self._ack(src, mavlink.MAV_MISSION_UNSUPPORTED, msg.mission_type)
            return
        if self._upload is not None and self._upload.partner != src:
            self._ack(src, mavlink.MAV_MISSION_DENIED, msg.mission_type)
            return
        if msg.count > self._options.max_mission_items:
            self._ack(src, mavlink.MAV_MISSION_NO_SPACE, msg.mission_type)
            self._stats["uploads_failed"] += 1
            return
        # a second MISSION_COUNT from the same partner restarts (its first request was lost)
        self._upload = MissionUpload(msg.count, src, self._options.mission_timeout_s,
                                     self._options.mission_retries, mission_type=msg.mission_type)
        self._advance_upload(now)

    def on_item(self, msg, src, now) -> None:
        up = self._upload
        if up is None or up.partner != src or msg.mission_type != up.mission_type:
            stored = self.mission if msg.mission_type == MISSION else self.fence
            if src == self._last_uploader and up is None and msg.seq < len(stored):
                self._ack(src, mavlink.MAV_MISSION_ACCEPTED, msg.mission_type)   # our final ACK was lost
            else:
                self._stats["items_unexpected"] += 1
            return
        is_int = msg.get_type() == "MISSION_ITEM_INT"
        try:
            record = self._decode(msg, is_int, up.mission_type)
        except ItemRejected as exc:
            self._fail_upload(exc.result, f"{WHAT[up.mission_type]} item {msg.seq} rejected: {exc}")
            return
        refusal = self._fire_refusal()
        if record["kind"] == "fire" and refusal:
            self._fail_upload(mavlink.MAV_MISSION_DENIED, f"mission item {msg.seq}: fire refused: {refusal}")
            return
        if not is_int:
            up.use_int = False          # an old GCS: ask it in its own terms
        if not up.receive(msg.seq, record):
            self._stats["items_unexpected"] += 1
        self._advance_upload(now)

    def _decode(self, msg, is_int: bool, mission_type: int) -> dict:
        check_finite(msg.command, (msg.param1, msg.param2, msg.param3, msg.param4, msg.x, msg.y, msg.z))
        o = self._options
        if mission_type == FENCE:
            return fence.decode_fence_item(msg.command, msg.frame, msg.param1, msg.x, msg.y, is_int=is_int,
                                           xy_mode=o.xy_scale, field_cm=self._field_cm(), origin=o.origin)
        return decode_item(msg.command, msg.frame, msg.param1, msg.x, msg.y, is_int=is_int, xy_mode=o.xy_scale,
                           field_cm=self._field_cm(), tile_cm=o.tile_cm, origin=o.origin)

    def _advance_upload(self, now: float) -> None:
        up = self._upload
        action = up.poll(now)
        if action is None:
            return
        what, seq = action
        if what == MissionUpload.REQUEST:
            if up.retries:
                self._stats["upload_retries"] += 1
            mav = self._conn.mav
            send = mav.mission_request_int_send if up.use_int else mav.mission_request_send
            send(up.partner[0], up.partner[1], seq, up.mission_type)
        elif what == MissionUpload.FAILED:
            self._fail_upload(mavlink.MAV_MISSION_OPERATION_CANCELLED,
                              f"{WHAT[up.mission_type]} upload failed: no item {seq} after {up.max_retries} retries")
        elif up.mission_type == FENCE:
            self._commit_fence(up)
        else:
            self._commit_mission(up)

    def _commit_mission(self, up: MissionUpload) -> None:
        self._stats["uploads_ok"] += 1
        self._stats["upload_duplicates"] += up.duplicates
        self.mission = up.items()
        self.current = 0
        self.complete = False
        self._emit({"kind": "mission", "count": len(self.mission)})
        self._last_uploader = up.partner
        self._upload = None
        self._ack(up.partner, mavlink.MAV_MISSION_ACCEPTED)
        self._statustext("info", f"mission accepted: {len(self.mission)} items")

    def _commit_fence(self, up: MissionUpload) -> None:
        """The fence, whole: its zones (a polygon's vertices must all be there) or nothing."""
        try:
            zones = fence.zones(up.items())
        except ItemRejected as exc:
            self._fail_upload(exc.result, f"fence rejected: {exc}")
            return
        self._stats["uploads_ok"] += 1
        self._stats["upload_duplicates"] += up.duplicates
        self.fence, self.no_go = up.items(), zones
        self._emit({"kind": "fence", "zones": copy.deepcopy(zones)})
        self._last_uploader = up.partner
        self._upload = None
        self._ack(up.partner, mavlink.MAV_MISSION_ACCEPTED, FENCE)
        self._statustext("info", f"fence accepted: {len(zones)} no-go zone{'' if len(zones) == 1 else 's'}")

    def _fail_upload(self, result: int, text: str) -> None:
        up, self._upload = self._upload, None
        self._stats["uploads_failed"] += 1
        self._statustext("warning", f"{text} (old {WHAT[up.mission_type]} kept)")     # why, before the ACK
        self._ack(up.partner, result, up.mission_type)

    def _field_cm(self):
        fx, fy = self._options.field_params
        params, tile_cm = self._params, self._options.tile_cm
        if fx in params and fy in params:
            return params.get(fx) * tile_cm, params.get(fy) * tile_cm
        return None

    def _ack(self, dest, result: int, mission_type: int = MISSION) -> None:
        self._conn.mav.mission_ack_send(dest[0], dest[1], result, mission_type)

    # ---- download, clear, current ----------------------------------------------

    def on_request_list(self, msg, src, now) -> None:
        self._stats["downloads"] += 1
        count = len(self._stored(msg.mission_type))
        self._conn.mav.mission_count_send(src[0], src[1], count, msg.mission_type)

    def _stored(self, mission_type: int) -> list:
        return self.mission if mission_type == MISSION else self.fence if mission_type == FENCE else []

    def on_request(self, msg, src, now) -> None:
        # stateless: MAVProxy asks for several at once and sends no final ACK
        stored = self._stored(msg.mission_type)
        if not 0 <= msg.seq < len(stored):
            self._ack(src, mavlink.MAV_MISSION_INVALID_SEQUENCE, msg.mission_type)
            return
        as_int = msg.get_type() == "MISSION_REQUEST_INT"
        if msg.mission_type == FENCE:
            f = fence.encode_fence_item(stored[msg.seq], as_int=as_int)
        else:
            f = encode_item(stored[msg.seq], as_int=as_int)
        mav = self._conn.mav
        send = mav.mission_item_int_send if as_int else mav.mission_item_send
        current = int(msg.seq == self.current and msg.mission_type == MISSION)
        send(src[0], src[1], msg.seq, f["frame"], f["command"], current, 1,
             f["param1"], f["param2"], f["param3"], f["param4"], f["x"], f["y"], f["z"], msg.mission_type)

    def on_ack(self, msg, src, now) -> None:
        """The end of a download: nothing to do (and MAVProxy sends none)."""

    def on_clear_all(self, msg, src, now) -> None:
        if msg.mission_type in (MISSION, mavlink.MAV_MISSION_TYPE_ALL):
            self.mission = []
            self.current = 0
            self.complete = False
            self._emit({"kind": "mission_cleared"})
        if msg.mission_type in (FENCE, mavlink.MAV_MISSION_TYPE_ALL) and (self.fence or self.no_go):
            self.fence, self.no_go = [], []
            self._emit({"kind": "fence", "zones": []})
        self._ack(src, mavlink.MAV_MISSION_ACCEPTED, msg.mission_type)

    def on_set_current(self, msg, src, now) -> None:
        self.set_current_from_gcs(msg.seq)
