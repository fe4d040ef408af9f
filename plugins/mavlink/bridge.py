"""Mission blackboard <-> MAVLink parameters. Pure: no I/O, no py_trees.

Every blackboard key a mission declares with a number, a bool or a point
[x, y] becomes one or two parameters; a parameter set by the ground station
lands back on that key.  The map information has fixed ids and ranges
(`map_params`); any other key gets its upper-cased name:

    blackboard key   parameters              range
    start_corner     START_CORNER            0..3
    field_size       FIELD_X, FIELD_Y        1..64 tiles
    launch_point     LAUNCH_X, LAUNCH_Y      0..64 tiles
    target           TARGET_X, TARGET_Y      0..64 tiles
    balls            BALLS                   0..20
    other key k      K (number, bool 0/1)    wide (see AUTO_FLOAT_LIMIT)
    other point k    K_X, K_Y

Keys whose id would not be a MAVLink id (more than 16 characters) are left
out, as are lists other than points, strings and the keys the mission-item
behaviours write.  LINK_LOSS is the link's own parameter, on no key.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from executive import FIELD_SIZE_KEY

from .params import INT_LIMIT, PARAM_ID_RE, ParamError, ParamSpec, map_params

# blackboard key -> parameter ids of the map information (map_params)
STANDARD_KEYS = {
    "start_corner": ("START_CORNER",),
    FIELD_SIZE_KEY: ("FIELD_X", "FIELD_Y"),
    "launch_point": ("LAUNCH_X", "LAUNCH_Y"),
    "target": ("TARGET_X", "TARGET_Y"),
    "balls": ("BALLS",),
}
ITEMS_KEY = "mission_items"
# written by next_item / item_reached (behaviours.py), never parameters
ITEM_KEYS = ("item_seq", "item_kind", "item_point", "item_count", "item_done")
LINK_LOSS_ID = "LINK_LOSS"
LINK_LOSS_POLICIES = ("continue", "hold", "stop")     # LINK_LOSS 0, 1, 2
AUTO_FLOAT_LIMIT = 1e6        # bounds of a parameter made from a mission's own key
DECIMALS = 6                  # float32 noise off a value landing on the blackboard


@dataclass(frozen=True)
class Binding:
    """One blackboard key and its parameter ids (one, or x and y of a point)."""
    key: str
    ids: tuple[str, ...]
    kind: str                 # "int", "float" or "bool": the blackboard value's (components') type

    @property
    def is_point(self) -> bool:
        return len(self.ids) == 2


def is_point(value) -> bool:
    return (isinstance(value, (list, tuple)) and len(value) == 2
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value))


def _kind(value) -> str | None:
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int):
        return "int"
    if isinstance(value, float):
        return "float" if math.isfinite(value) else None
    return None


def param_ids(key: str, point: bool) -> tuple[str, ...]:
    """The parameter ids of a blackboard key (the naming rule above)."""
    if key in STANDARD_KEYS:
        return STANDARD_KEYS[key]
    name = key.upper()
    return (name + "_X", name + "_Y") if point else (name,)


def link_loss_spec(default: str = "continue") -> ParamSpec:
    return ParamSpec(LINK_LOSS_ID, "int", LINK_LOSS_POLICIES.index(default), 0, len(LINK_LOSS_POLICIES) - 1,
                     "on ground-station link loss: 0 carry on, 1 hold still until it is back, 2 stop the run")


def bind_blackboard(values: dict, link_loss: str = "continue"):
    """Parameters for a mission's blackboard.

    values: the blackboard as the run starts ({key: value}); the map
    information is always declared (its default when the mission lacks the
    key, so the vehicle can still check waypoints against FIELD_X/FIELD_Y).
    Returns (specs, bindings, skipped): bindings only for keys in values;
    skipped lists (key, why) for keys that cannot be parameters.
    """
    field = values.get(FIELD_SIZE_KEY)
    field_tiles = tuple(int(v) for v in field) if is_point(field) else (8, 8)
    balls = values.get("balls")
    standard = {s.name: s for s in map_params(field_tiles, int(balls) if _kind(balls) == "int" else 3)}
    specs: list[ParamSpec] = []
    bindings: list[Binding] = []
    skipped: list[tuple[str, str]] = []
    for key, ids in STANDARD_KEYS.items():          # map information first, in map_params order
        value = values.get(key)
        point = len(ids) == 2
        fits = key in values and (is_point(value) if point else _kind(value) in ("int", "float"))
        if key in values and not fits:
            skipped.append((key, f"{value!r} is not a {'point' if point else 'number'}"))
        chosen = [standard[pid] for pid in ids]
        if fits:
            try:
                chosen = [_with_default(standard[pid], v) for pid, v in zip(ids, value if point else [value])]
            except ParamError as exc:
                skipped.append((key, f"its initial value does not fit: {exc}"))
                fits = False
        specs += chosen
        if fits:
            bindings.append(Binding(key, ids, standard[ids[0]].kind))
    taken = {s.name for s in specs} | {LINK_LOSS_ID}
    for key, value in values.items():
        if key in STANDARD_KEYS or key == ITEMS_KEY or key in ITEM_KEYS:
            continue
        point = is_point(value)
        kind = "float" if point else _kind(value)
        if kind is None:
            skipped.append((key, "not a number, a bool or a point"))
            continue
        ids = param_ids(key, point)
        bad = [i for i in ids if not PARAM_ID_RE.match(i) or i in taken]
        if bad:
            skipped.append((key, f"parameter id {bad[0]} is not a free MAVLink id (A-Z0-9_, <= 16 characters)"))
            continue
        comps = list(value) if point else [value]
        for pid, v in zip(ids, comps):
            specs.append(_auto_spec(pid, kind, v, key))
        taken.update(ids)
        bindings.append(Binding(key, ids, "float" if point else kind))
    specs.append(link_loss_spec(link_loss))
    return specs, bindings, skipped


def _with_default(spec: ParamSpec, value) -> ParamSpec:
    """spec with the run's value as its default (ParamError when out of its range)."""
    return ParamSpec(spec.name, spec.kind, spec.coerce(value), spec.minimum, spec.maximum,
                     spec.description, spec.unit)


def _auto_spec(pid: str, kind: str, value, key: str) -> ParamSpec:
    what = f"mission blackboard '{key}'"
    if kind == "bool":
        return ParamSpec(pid, "int", int(value), 0, 1, what + " (0 false, 1 true)")
    if kind == "int":
        return ParamSpec(pid, "int", int(value), -INT_LIMIT, INT_LIMIT, what)
    return ParamSpec(pid, "float", float(value), -AUTO_FLOAT_LIMIT, AUTO_FLOAT_LIMIT, what)


def to_params(binding: Binding, value) -> dict:
    """{id: number} of a blackboard value (a point gives x and y)."""
    comps = list(value) if binding.is_point else [value]
    return {pid: float(v) for pid, v in zip(binding.ids, comps)}


def _as_kind(kind: str, v: float):
    if kind == "bool":
        return bool(round(v))
    if kind == "int":
        return int(round(v))
    return round(float(v), DECIMALS)


def from_param(binding: Binding, current, pid: str, value: float):
    """The blackboard value once parameter pid of binding is set to value (current: its value now)."""
    if not binding.is_point:
        return _as_kind(binding.kind, value)
    out = [_as_kind(binding.kind, c) for c in current] if is_point(current) else [0, 0]
    out[binding.ids.index(pid)] = _as_kind(binding.kind, value)
    return out


def instruction_params(parameters: dict) -> list[tuple[str, str, float]]:
    """(key, parameter id, value) for an instructions file's `parameters`, in order.

    Keys are blackboard keys (mapped as above) or, written in upper case,
    parameter ids themselves.  ValueError for a value no parameter can carry.
    """
    out = []
    for key, value in parameters.items():
        if is_point(value):
            ids = param_ids(key, True)
            out += [(key, pid, float(v)) for pid, v in zip(ids, value)]
        elif _kind(value) is not None:
            pid = key if key.isupper() else param_ids(key, False)[0]
            out.append((key, pid, float(value)))
        else:
            raise ValueError(f"parameter '{key}': {value!r} is not a number, a bool or a point [x, y]")
    return out
