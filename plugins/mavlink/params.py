"""Vehicle parameters: declared specs, a table, REAL32 coercion. Pure, no I/O.

MAVLink parameters travel as REAL32 (PARAM_VALUE / PARAM_SET param_value).
Every value here is reported with MAV_PARAM_TYPE_REAL32 and the vehicle
applies the declared kind itself: an "int" parameter accepts a REAL32 that is
a whole number; a "float" parameter stores the value rounded to float32, so
what is echoed is exactly what is stored.
"""
from __future__ import annotations

import math
import re
import struct
from dataclasses import dataclass
from typing import Iterable

from executive import MAX_FIELD_TILES

PARAM_ID_RE = re.compile(r"^[A-Z][A-Z0-9_]{0,15}$")   # MAVLink ids: <= 16 chars
INT_LIMIT = 2 ** 24          # every integer up to this is exact in a float32
INT_TOLERANCE = 1e-4         # how far from a whole number an int set may be


class ParamError(ValueError):
    """A parameter value or declaration that cannot be accepted."""


def float32(value: float) -> float:
    """value rounded to the nearest IEEE float32, as the wire carries it."""
    return struct.unpack("<f", struct.pack("<f", value))[0]


@dataclass(frozen=True)
class ParamSpec:
    name: str
    kind: str            # "int" or "float"
    default: float
    minimum: float
    maximum: float
    description: str = ""
    unit: str = ""

    def __post_init__(self):
        if not PARAM_ID_RE.match(self.name):
            raise ParamError(f"parameter id {self.name!r} must be upper-case A-Z0-9_, 1..16 chars")
        if self.kind not in ("int", "float"):
            raise ParamError(f"parameter {self.name}: kind is 'int' or 'float', got {self.kind!r}")
        if not self.minimum <= self.maximum:
            raise ParamError(f"parameter {self.name}: minimum {self.minimum} > maximum {self.maximum}")
        if self.kind == "int":
            for v in (self.default, self.minimum, self.maximum):
                if v != int(v) or abs(v) > INT_LIMIT:
                    raise ParamError(f"parameter {self.name}: int bounds/default must be whole numbers "
                                     f"within +-{INT_LIMIT}, got {v}")
        self.coerce(self.default)   # the default itself must be valid

    def coerce(self, value: float):
        """The stored form of a value set from the wire, or ParamError why not."""
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise ParamError(f"{self.name}: {value!r} is not a number") from None
        if not math.isfinite(v):
            raise ParamError(f"{self.name}: {v} is not finite")
        if self.kind == "int":
            n = round(v)
            if abs(v - n) > INT_TOLERANCE:
                raise ParamError(f"{self.name}: {v:g} is not a whole number")
            if not self.minimum <= n <= self.maximum:
                raise ParamError(f"{self.name}: {n} outside [{self.minimum:g}, {self.maximum:g}]")
            return int(n)
        v32 = float32(v)
        # compare in float32 too: float32(1.1) > 1.1, yet setting 1.1 within max 1.1 is fine
        if not float32(self.minimum) <= v32 <= float32(self.maximum):
            raise ParamError(f"{self.name}: {v:g} outside [{self.minimum:g}, {self.maximum:g}]")
        return v32


class ParamTable:
    """Ordered parameters with their current values (index = MAVLink param_index)."""

    def __init__(self, specs: Iterable[ParamSpec]):
        self._specs: list[ParamSpec] = list(specs)
        self._index: dict[str, int] = {}
        for i, s in enumerate(self._specs):
            if s.name in self._index:
                raise ParamError(f"parameter {s.name} declared twice")
            self._index[s.name] = i
        if len(self._specs) > 0xFFFF:
            raise ParamError("at most 65535 parameters")
        self._values = [s.coerce(s.default) for s in self._specs]

    def __len__(self) -> int:
        return len(self._specs)

    def __contains__(self, name: str) -> bool:
        return name in self._index

    def names(self) -> list[str]:
        return [s.name for s in self._specs]

    def spec(self, name: str) -> ParamSpec:
        return self._specs[self._index[name]]

    def index(self, name: str) -> int:
        return self._index[name]

    def name_at(self, index: int) -> str:
        return self._specs[index].name

    def get(self, name: str):
        return self._values[self._index[name]]

    def values(self) -> dict:
        return {s.name: v for s, v in zip(self._specs, self._values)}

    def set(self, name: str, value: float):
        """Store a new value; returns (old, new). Raises KeyError / ParamError."""
        i = self._index[name]
        new = self._specs[i].coerce(value)
        old = self._values[i]
        self._values[i] = new
        return old, new


PARAM_TYPES = ("real32", "declared")    # the link's param_types: how parameters are typed on the wire
# MAV_PARAM_TYPE: (struct format, signed) of the integer types
INT_TYPES = {1: ("<B", False), 2: ("<b", True), 3: ("<H", False), 4: ("<h", True),
             5: ("<I", False), 6: ("<i", True)}
MIN_NORMAL32 = 2.0 ** -126


def int_bytewise(n: int) -> float:
    """The REAL32 whose bytes are the int32 n (PX4's, MAVSDK's and QGroundControl's encoding
    of an integer parameter of a non-ArduPilot autopilot)."""
    return struct.unpack("<f", struct.pack("<i", int(n)))[0]


def decode_param_value(value: float, param_type: int) -> float:
    """A PARAM_SET's value as a number, whichever way an integer type was encoded.

    An integer type's value is bytewise (the integer's own bytes: MAVSDK, QGroundControl)
    or a C cast (the number as a float: ArduPilot, MAVProxy).  Every whole number a cast
    gives is a normal float or zero; every non-zero bytewise int of |n| < 2**23 is a
    subnormal (n > 0) or a NaN (n < 0): so a subnormal or NaN is read bytewise."""
    fmt = INT_TYPES.get(param_type)
    if fmt is None or value == 0.0 or (math.isfinite(value) and abs(value) >= MIN_NORMAL32):
        return value
    raw = struct.pack("<f", value)[:struct.calcsize(fmt[0])]    # little-endian: the low bytes first
    return float(int.from_bytes(raw, "little", signed=fmt[1]))


def map_params(field_tiles: tuple[int, int] = (8, 8), balls: int = 3) -> list[ParamSpec]:
    """The standard map-information parameters (plugins/mavlink/README.md); missions may add more."""
    fx, fy = field_tiles
    return [
        ParamSpec("START_CORNER", "int", 0, 0, 3,
                  "start corner: 0 lower-left, 1 lower-right, 2 upper-right, 3 upper-left"),
        ParamSpec("FIELD_X", "int", fx, 1, MAX_FIELD_TILES, "field width (east-west)", "tiles"),
        ParamSpec("FIELD_Y", "int", fy, 1, MAX_FIELD_TILES, "field height (north-south)", "tiles"),
        ParamSpec("LAUNCH_X", "float", fx / 2.0, 0, MAX_FIELD_TILES, "launch point x", "tiles"),
        ParamSpec("LAUNCH_Y", "float", fy / 2.0, 0, MAX_FIELD_TILES, "launch point y", "tiles"),
        ParamSpec("TARGET_X", "float", fx / 2.0, 0, MAX_FIELD_TILES, "target x", "tiles"),
        ParamSpec("TARGET_Y", "float", float(fy), 0, MAX_FIELD_TILES, "target y", "tiles"),
        ParamSpec("BALLS", "int", balls, 0, 20, "balls to fire at the target"),
        ParamSpec("LINK_LOSS", "int", 1, 0, 2,
                  "on ground-station link loss: 0 carry on, 1 pause until it is back, 2 stop"),
    ]
