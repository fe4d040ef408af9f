"""Instructions files: what a ground station would send, as YAML.

    parameters:          # map information, landing on the mission's blackboard
      start_corner: 1
      launch_point: [5, 5]
    items:               # the mission items, in order (tile units)
      - waypoint: [3, 4]
      - fire: 2
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from .includes import not_a_mapping, unknown_top_keys
from .errors import SourceError, SourceErrors
from .ports import PortError, Setting, did_you_mean
from .yamlsrc import Where, load_file, plain, where_item, where_key, where_value

ITEM_PORTS = {"waypoint": Setting("waypoint", "point", description="a point to visit, in tiles"),
              "fire": Setting("fire", "int", 1, description="balls to fire", min=1)}


ITEMS_KEY = "mission_items"  # the blackboard key the items land on (a link's upload lands there too)


@dataclass
class Instructions:
    """A checked instructions file: `parameters` (key: value), where each
    value stands (`wheres`) and each key (`key_wheres`), the `items` in order
    and where each stands (`item_wheres`)."""

    path: str
    parameters: dict = field(default_factory=dict)
    wheres: dict = field(default_factory=dict)
    items: list = field(default_factory=list)
    key_wheres: dict = field(default_factory=dict)
    item_wheres: list = field(default_factory=list)
    items_where: Where | None = None

    def check(self, mission) -> tuple[dict, list]:
        """(the blackboard values the instructions give, typed like the mission's
        initial values; every problem). A value that does not fit is left out."""
        errors, out = [], {}
        for key, value in self.parameters.items():
            if key not in mission.blackboard:
                errors.append(self.key_wheres.get(key, self.wheres[key]).error(
                    f"the mission '{mission.name}' has no parameter '{key}'{did_you_mean(key, mission.blackboard)}"))
                continue
            ok, v = _like(mission.blackboard[key], value, key, self.wheres[key], errors)
            entry = mission.entries.get(key)
            problem = entry.problem(v) if ok and entry is not None else None
            if problem:
                errors.append(self.wheres[key].error(problem))
            elif ok:
                out[key] = v
        if self.items:
            if ITEMS_KEY not in mission.blackboard:
                errors.append((self.items_where or Where(self.path)).error(
                    f"the mission '{mission.name}' takes no items (it declares no '{ITEMS_KEY}' key)"))
            out[ITEMS_KEY] = self.items
        return out, errors

    def blackboard(self, mission, path: str | None = None) -> dict:
        """The parameters as blackboard values, checked against the mission's keys."""
        out, errors = self.check(mission)
        if errors:
            raise SourceErrors(errors)
        return out


def _like(initial, value, key, w, errors) -> tuple[bool, object]:
    """(fits, the value coerced to the type of the mission's initial value)."""
    if initial is None:
        return True, value
    if isinstance(initial, bool):
        kind = "bool"
    elif isinstance(initial, int):
        kind = "int"
    elif isinstance(initial, float):
        kind = "float"
    elif isinstance(initial, list) and len(initial) == 2 and all(isinstance(v, (int, float)) for v in initial):
        kind = "point"
    elif isinstance(initial, str):
        kind = "str"
    else:
        kind = "any"
    try:
        v = Setting(key, kind).coerce(value)
        return True, (list(v) if kind == "point" else v)
    except PortError as exc:
        errors.append(w.error(str(exc)))
        return False, initial


TOP_KEYS = ("parameters", "items")


def _not_finite(value):
    """The first NaN or infinity in a parameter's value (a number, or numbers in lists
    and mappings), or None: no instruction may carry one to the run."""
    if isinstance(value, float) and not math.isfinite(value):
        return value
    items = value.values() if isinstance(value, dict) else value if isinstance(value, list) else ()
    return next((bad for bad in map(_not_finite, items) if bad is not None), None)


def load_instructions(path: str) -> Instructions:
    try:
        doc = load_file(path)
    except SourceError as exc:
        raise SourceErrors([exc]) from None
    errors = []
    ins = Instructions(path)
    if not isinstance(doc, dict):
        raise SourceErrors([Where(path).error(f"instructions are a mapping with 'parameters' and 'items' "
                                              f"({not_a_mapping(doc)})")])
    errors.extend(unknown_top_keys(doc, path, TOP_KEYS))
    params = doc.get("parameters") or {}
    if not isinstance(params, dict):
        errors.append(where_value(doc, "parameters", path).error("'parameters' is a mapping of name: value"))
        params = {}
    for k, v in params.items():
        bad = _not_finite(plain(v))
        if bad is not None:
            errors.append(where_value(params, k, path).error(f"'{k}' must hold finite numbers, got {bad}"))
            continue
        ins.parameters[str(k)] = plain(v)
        ins.wheres[str(k)] = where_value(params, k, path)
        ins.key_wheres[str(k)] = where_key(params, k, path)
    items = doc.get("items") or []
    ins.items_where = where_key(doc, "items", path)
    if not isinstance(items, list):
        errors.append(where_value(doc, "items", path).error("'items' is a list"))
        items = []
    for i, item in enumerate(items):
        w = where_item(items, i, path)
        if not isinstance(item, dict) or len(item) != 1 or next(iter(item)) not in ITEM_PORTS:
            errors.append(w.error("an item is 'waypoint: [x, y]' or 'fire: N'"))
            continue
        kind, value = next(iter(item.items()))
        try:
            v = ITEM_PORTS[kind].coerce(value)
        except PortError as exc:
            errors.append(where_value(item, kind, path).error(str(exc)))
            continue
        ins.items.append({"kind": kind, "point": list(v)} if kind == "waypoint" else {"kind": kind, "count": v})
        ins.item_wheres.append(where_value(item, kind, path))
    if errors:
        raise SourceErrors(errors)
    return ins
