"""The parameter microservice on the vehicle: the list streamed a burst per
service(), reads by index or id, sets checked against the table (a refused
value is echoed unchanged, with a STATUSTEXT)."""
from __future__ import annotations

from .params import PARAM_TYPES, ParamError, ParamTable, decode_param_value, int_bytewise
from .wire import mavlink


class ParamProtocol:
    """types: "real32" (every value REAL32: MAVProxy, pymavlink) or "declared" (int parameters
    INT32 in the bytewise encoding MAVSDK and QGroundControl read from a generic autopilot)."""

    def __init__(self, conn, params: ParamTable, burst: int, stats: dict, emit, statustext,
                 types: str = "real32"):
        if types not in PARAM_TYPES:
            raise ValueError(f"param types are {' or '.join(PARAM_TYPES)}, got {types!r}")
        self._declared = types == "declared"
        self._conn = conn
        self.params = params
        self._burst = burst
        self._stats = stats
        self._emit = emit                   # emit(event dict)
        self._statustext = statustext       # statustext(severity, text)
        self._queue: list[int] = []

    def set(self, name: str, value: float):
        """The executive's change: stored and broadcast as PARAM_VALUE, no event."""
        old, new = self.params.set(name, value)
        self.send(name)
        return new

    def send(self, name: str) -> None:
        value = self.params.get(name)
        if self._declared and self.params.spec(name).kind == "int":
            wire, kind = int_bytewise(value), mavlink.MAV_PARAM_TYPE_INT32
        else:
            wire, kind = float(value), mavlink.MAV_PARAM_TYPE_REAL32
        self._conn.mav.param_value_send(name.encode("ascii"), wire, kind, len(self.params),
                                        self.params.index(name))

    def stream(self) -> None:
        """The next burst of a requested list."""
        burst, self._queue = self._queue[:self._burst], self._queue[self._burst:]
        for i in burst:
            self.send(self.params.name_at(i))

    def on_request_list(self, msg, src, now) -> None:
        self._queue = list(range(len(self.params)))   # a repeated request restarts the list

    def on_request_read(self, msg, src, now) -> None:
        if msg.param_index >= 0:
            if msg.param_index < len(self.params):
                self.send(self.params.name_at(msg.param_index))
                return
        else:
            name = msg.param_id.upper()
            if name in self.params:
                self.send(name)
                return
        self._stats["param_unknown"] += 1

    def on_set(self, msg, src, now) -> None:
        self._stats["param_sets"] += 1
        name = msg.param_id.upper()     # MAVProxy upper-cases names; so do we
        if name not in self.params:
            self._stats["param_unknown"] += 1
            self._stats["param_set_rejected"] += 1
            self._statustext("warning", f"PARAM_SET {name}: no such parameter")
            return
        try:
            old, new = self.params.set(name, decode_param_value(msg.param_value, msg.param_type))
        except ParamError as exc:
            self._stats["param_set_rejected"] += 1
            self._statustext("warning", f"PARAM_SET rejected: {exc}")
        else:
            if new != old:
                self._emit({"kind": "param", "name": name, "value": new, "old": old})
        self.send(name)          # always echoed: the new value, or the kept old one
