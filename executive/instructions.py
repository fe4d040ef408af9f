"""Instructions files: what a ground station would send, as YAML.

    parameters:          # map information, landing on the mission's blackboard
      start_corner: 1
      launch_point: [5, 5]
    items:               # the mission items, in order (tile units)
      - waypoint: [3, 4]
      - fire: 2
"""
from __future__ import annotations

from dataclasses import dataclass, field

from .includes import unknown_top_keys
from .errors import SourceError, SourceErrors
from .ports import PortError, Setting, did_you_mean
from .yamlsrc import Where, load_file, plain, where_item, where_value

ITEM_PORTS = {"waypoint": Setting("waypoint", "point", description="a point to visit, in tiles"),
              "fire": Setting("fire", "int", 1, description="balls to fire", min=1)}


@dataclass
class Instructions:
    path: str
    parameters: dict = field(default_factory=dict)
    wheres: dict = field(default_factory=dict)
    items: list = field(default_factory=list)

    def blackboard(self, mission, path: str | None = None) -> dict:
        """The parameters as blackboard values, checked against the mission's keys."""
        errors, out = [], {}
        for key, value in self.parameters.items():
            w = self.wheres[key]
            if key not in mission.blackboard:
                errors.append(w.error(f"the mission '{mission.name}' has no parameter '{key}'"
                                      f"{did_you_mean(key, mission.blackboard)}"))
                continue
            out[key] = _like(mission.blackboard[key], value, key, w, errors)
        if self.items:
            if "mission_items" not in mission.blackboard:
                errors.append(Where(self.path).error(f"the mission '{mission.name}' takes no items "
                                                     "(it declares no 'mission_items' key)"))
            out["mission_items"] = self.items
        if errors:
            raise SourceErrors(errors)
        return out


def _like(initial, value, key, w, errors):
    """Coerce a value to the type of the mission's initial value."""
    if initial is None:
        return value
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
        return list(v) if kind == "point" else v
    except PortError as exc:
        errors.append(w.error(str(exc)))
        return initial


TOP_KEYS = ("parameters", "items")


def load_instructions(path: str) -> Instructions:
    try:
        doc = load_file(path)
    except SourceError as exc:
        raise SourceErrors([exc]) from None
    errors = []
    ins = Instructions(path)
    if not isinstance(doc, dict):
        raise SourceErrors([Where(path).error("instructions are a mapping with 'parameters' and 'items'")])
    errors.extend(unknown_top_keys(doc, path, TOP_KEYS))
    params = doc.get("parameters") or {}
    if not isinstance(params, dict):
        errors.append(where_value(doc, "parameters", path).error("'parameters' is a mapping of name: value"))
        params = {}
    for k, v in params.items():
        ins.parameters[str(k)] = plain(v)
        ins.wheres[str(k)] = where_value(params, k, path)
    items = doc.get("items") or []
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
    if errors:
        raise SourceErrors(errors)
    return ins
