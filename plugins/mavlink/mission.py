"""Mission items and the receiving side of a mission upload. Pure, no I/O.

A mission is a list of plain records (what `Vehicle.mission_items()` returns):

    {"kind": "waypoint", "x_cm": .., "y_cm": .., "point": [x_tiles, y_tiles]}
    {"kind": "fire", "count": n}

On the wire (MAVLink mission microservice):
  waypoint  MAV_CMD_NAV_WAYPOINT in MAV_FRAME_LOCAL_NED; MISSION_ITEM_INT x/y
            = NED metres * 1e4 (NED x = field y, NED y = field x), or
            MAVProxy's 1e7 (see frames.decode_local_xy); MISSION_ITEM x/y in
            metres.  z and params 1-4 are ignored (a ground rover), but every
            field must be finite (check_finite).
            Or in a global frame (MAV_FRAME_GLOBAL, _RELATIVE_ALT and their _INT
            forms) when the field has a geographic origin (geo.py): x/y =
            latitude/longitude (degE7 in MISSION_ITEM_INT, degrees in
            MISSION_ITEM); the record keeps them ("lat", "lon", "frame") and a
            download gives them back as they came.
  fire      MAV_CMD_USER_1, param1 = balls (0 means 1); any frame.
            MAV_CMD_DO_SET_SERVO is taken as one ball (servo and PWM ignored).
Downloads always give fire items back as MAV_CMD_USER_1.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from executive import TILE_CM

from . import frames, geo

# MAVLink ids (common.xml), spelled out so this module needs no pymavlink
MAV_CMD_NAV_WAYPOINT = 16
MAV_CMD_DO_SET_SERVO = 183
MAV_CMD_USER_1 = 31010
MAV_FRAME_GLOBAL = 0
MAV_FRAME_LOCAL_NED = 1
MAV_FRAME_MISSION = 2
MAV_FRAME_GLOBAL_RELATIVE_ALT = 3
MAV_FRAME_GLOBAL_INT = 5
MAV_FRAME_GLOBAL_RELATIVE_ALT_INT = 6
GLOBAL_FRAMES = (MAV_FRAME_GLOBAL, MAV_FRAME_GLOBAL_RELATIVE_ALT, MAV_FRAME_GLOBAL_INT,
                 MAV_FRAME_GLOBAL_RELATIVE_ALT_INT)
DEG_E7 = 1e7
MAV_MISSION_ACCEPTED = 0
MAV_MISSION_UNSUPPORTED_FRAME = 2
MAV_MISSION_UNSUPPORTED = 3
MAV_MISSION_INVALID_PARAM1 = 6          # .. PARAM4 = 9, PARAM5_X = 10, PARAM6_Y = 11, PARAM7 = 12
MAV_MISSION_INVALID_PARAM5_X = 10
MAV_MISSION_INVALID_PARAM6_Y = 11
ITEM_FIELDS = ("param1", "param2", "param3", "param4", "x", "y", "z")   # INVALID_PARAM1 + index

MAX_BALLS_PER_ITEM = 255


class ItemRejected(ValueError):
    """An item the vehicle cannot run; .result is the MAV_MISSION_RESULT."""

    def __init__(self, result: int, message: str):
        super().__init__(message)
        self.result = result


def waypoint(x_cm: float, y_cm: float, tile_cm: float = TILE_CM) -> dict:
    # 1e-4 cm: finer than any wire form (MISSION_ITEM_INT local is 0.01 cm)
    x_cm, y_cm = round(float(x_cm), 4), round(float(y_cm), 4)
    return {"kind": "waypoint", "x_cm": x_cm, "y_cm": y_cm,
            "point": [round(x_cm / tile_cm, 6), round(y_cm / tile_cm, 6)]}


def fire(count: int) -> dict:
    return {"kind": "fire", "count": int(count)}


def _balls(param1: float) -> int:
    n = round(param1)
    if abs(param1 - n) > 1e-6 or not 0 <= n <= MAX_BALLS_PER_ITEM:
        raise ItemRejected(MAV_MISSION_INVALID_PARAM1,
                           f"fire param1 must be a whole number of balls 0..{MAX_BALLS_PER_ITEM}, got {param1:g}")
    return max(1, int(n))


def check_finite(command: int, values) -> None:
    """ItemRejected (INVALID_PARAMn of the first bad field) unless every one of an item's
    param1..4, x, y, z is a finite number.  A waypoint's param4 (yaw) may be NaN:
    common.xml's "use the current yaw heading mode" (QGroundControl sends it)."""
    for i, (name, value) in enumerate(zip(ITEM_FIELDS, values)):
        if math.isfinite(value) or (command == MAV_CMD_NAV_WAYPOINT and name == "param4" and value != value):
            continue
        raise ItemRejected(MAV_MISSION_INVALID_PARAM1 + i, f"{name} not finite ({value})")


def decode_item(command: int, frame: int, param1: float, x, y, *, is_int: bool,
                xy_mode: str = "auto", field_cm: tuple[float, float] | None = None,
                tile_cm: float = TILE_CM, origin: geo.Origin | None = None) -> dict:
    """The record of one received item, or ItemRejected with the MAV_MISSION_RESULT.

    is_int: x/y come from MISSION_ITEM_INT (scaled integers) rather than
    MISSION_ITEM (metres, or degrees in a global frame).  field_cm: (width,
    height); waypoints outside [0, width] x [0, height] are rejected (PARAM5_X =
    NED north = field y).  origin: the field's geographic origin (global frames).
    """
    if command == MAV_CMD_NAV_WAYPOINT:
        x_cm, y_cm, where = waypoint_xy(frame, x, y, is_int, xy_mode, field_cm, origin)
        if field_cm is not None:
            width, height = field_cm
            if not 0.0 <= y_cm <= height:
                raise ItemRejected(MAV_MISSION_INVALID_PARAM5_X,
                                   f"waypoint north {y_cm:.1f} cm outside the field (0..{height:.1f})")
            if not 0.0 <= x_cm <= width:
                raise ItemRejected(MAV_MISSION_INVALID_PARAM6_Y,
                                   f"waypoint east {x_cm:.1f} cm outside the field (0..{width:.1f})")
        return {**waypoint(x_cm, y_cm, tile_cm), **where}
    if command == MAV_CMD_USER_1:
        return fire(_balls(param1))
    if command == MAV_CMD_DO_SET_SERVO:
        return fire(1)
    raise ItemRejected(MAV_MISSION_UNSUPPORTED, f"unsupported mission command {command}")


def waypoint_xy(frame, x, y, is_int, xy_mode, field_cm, origin):
    """(x_cm, y_cm, what a global item keeps) of a waypoint's x/y in its frame."""
    if frame == MAV_FRAME_LOCAL_NED:
        if is_int:
            return (*frames.decode_local_xy(int(x), int(y), xy_mode, field_cm), {})
        return (*frames.ned_m_to_field(float(x), float(y)), {})
    if frame in GLOBAL_FRAMES:
        if origin is None:
            raise ItemRejected(MAV_MISSION_UNSUPPORTED_FRAME,
                               f"frame {frame} is global and the field has no geographic origin "
                               "(the link setting `origin: [lat, lon, bearing]`)")
        lat, lon = (int(x) / DEG_E7, int(y) / DEG_E7) if is_int else (float(x), float(y))
        if not (-90.0 <= lat <= 90.0 and -180.0 <= lon <= 180.0):
            raise ItemRejected(MAV_MISSION_INVALID_PARAM5_X if abs(lat) > 90.0 else MAV_MISSION_INVALID_PARAM6_Y,
                               f"latitude {lat:g} / longitude {lon:g} out of range")
        return (*geo.geo_to_field(origin, lat, lon), {"lat": lat, "lon": lon, "frame": int(frame)})
    raise ItemRejected(MAV_MISSION_UNSUPPORTED_FRAME,
                       f"waypoints must be in MAV_FRAME_LOCAL_NED (1) or a global frame (0, 3, 5, 6), "
                       f"got frame {frame}")


def encode_item(record: dict, *, as_int: bool) -> dict:
    """MISSION_ITEM(_INT) fields (frame, command, param1..4, x, y, z) of a record."""
    if record["kind"] == "waypoint" and "lat" in record:
        frame = record["frame"]
        if as_int:       # the _INT message carries degE7 whatever the frame's name says
            x, y = int(round(record["lat"] * DEG_E7)), int(round(record["lon"] * DEG_E7))
        else:
            x, y = record["lat"], record["lon"]
        return dict(frame=frame, command=MAV_CMD_NAV_WAYPOINT,
                    param1=0.0, param2=0.0, param3=0.0, param4=0.0, x=x, y=y, z=0.0)
    if record["kind"] == "waypoint":
        if as_int:
            x, y = frames.field_to_mission_int(record["x_cm"], record["y_cm"])
        else:
            x, y = frames.field_to_ned_m(record["x_cm"], record["y_cm"])
        return dict(frame=MAV_FRAME_LOCAL_NED, command=MAV_CMD_NAV_WAYPOINT,
                    param1=0.0, param2=0.0, param3=0.0, param4=0.0, x=x, y=y, z=0.0)
    if record["kind"] == "fire":
        zero = 0 if as_int else 0.0
        return dict(frame=MAV_FRAME_MISSION, command=MAV_CMD_USER_1,
                    param1=float(record["count"]), param2=0.0, param3=0.0, param4=0.0,
                    x=zero, y=zero, z=0.0)
    raise ValueError(f"unknown mission record kind {record.get('kind')!r}")


@dataclass
class MissionUpload:
    """The vehicle side of one upload: which item to ask for, when to ask again.

    Items may come out of order or twice; each is kept by seq (the latest
    wins) and the lowest missing seq is the one requested.  No answer within
    timeout_s: the request is repeated, at most max_retries times per item,
    then the upload has failed.  Nothing here is committed: the caller keeps
    the old mission until `items()` is complete.
    """
    count: int
    partner: tuple[int, int]          # (system, component) of the uploader
    timeout_s: float = 0.25
    max_retries: int = 5
    use_int: bool = True              # request with MISSION_REQUEST_INT
    mission_type: int = 0             # MAV_MISSION_TYPE: MISSION (0) or FENCE (1)
    received: dict = field(default_factory=dict)
    retries: int = 0                  # re-requests of the current item
    duplicates: int = 0
    _asked: int | None = None
    _deadline: float = 0.0

    REQUEST, FAILED, COMPLETE = "request", "failed", "complete"

    def receive(self, seq: int, record: dict) -> bool:
        """Store an item; False when seq is outside 0..count-1."""
        if not 0 <= seq < self.count:
            return False
        if seq in self.received:
            self.duplicates += 1
        self.received[seq] = record
        return True

    def missing(self) -> int | None:
        for seq in range(self.count):
            if seq not in self.received:
                return seq
        return None

    def poll(self, now: float):
        """What to do now: (REQUEST, seq), (FAILED, seq), (COMPLETE, None) or None."""
        seq = self.missing()
        if seq is None:
            return self.COMPLETE, None
        if seq != self._asked:          # progress (or start): ask for the next one at once
            self._asked, self._deadline, self.retries = seq, now + self.timeout_s, 0
            return self.REQUEST, seq
        if now < self._deadline:
            return None
        if self.retries >= self.max_retries:
            return self.FAILED, seq
        self.retries += 1
        self._deadline = now + self.timeout_s
        return self.REQUEST, seq

    def items(self) -> list[dict]:
        return [self.received[s] for s in range(self.count)]
