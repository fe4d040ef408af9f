"""Parameter declarations, next to the code that takes them, so files are
validated and documented from the declarations (as BT.CPP's ports).

- `Port`: a behaviour's input. Its value is written in the mission, or a
  `${key}` reference read from the blackboard when the node starts.
- `Output`: a behaviour's output. Its value in the mission is the name of the
  blackboard key the behaviour writes (the declaration gives the default key),
  so a mission can remap it; the loader knows every key a mission writes.
- `Setting`: a module's or a config block's setting: a plain value, never a
  reference (modules are made before any blackboard exists).

Each has a name, a type, a default (or REQUIRED), a unit and a description.
"""
from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass, field
from typing import Any

from .yamlsrc import Where, plain, where_key, where_of, where_value


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED: Any = _Required()

# "${key}" points at a blackboard key; resolved when the behaviour starts.
REF_RE = re.compile(r"^\$\{([A-Za-z_][A-Za-z0-9_]*)\}$")

INT_LIMIT = 2 ** 63   # an "int" value is below this in size (19 digits): what a seed or a count can be
TYPES = ("float", "int", "bool", "str", "point", "points", "list", "dict", "any")


@dataclass(frozen=True)
class Ref:
    """A parameter value taken from the blackboard when the node starts."""

    key: str

    def __str__(self) -> str:
        return "${" + self.key + "}"


class PortError(ValueError):
    """A value does not fit its port; the message says why."""


@dataclass(frozen=True)
class Parameter:
    """What the three kinds share: a named, typed value with a default and bounds."""

    name: str
    type: str
    default: Any = REQUIRED
    unit: str = ""
    description: str = ""
    choices: tuple | None = None
    min: float | None = None
    max: float | None = None
    # points only: a blackboard key holding the field size [nx, ny] (tiles); the
    # loader rejects a point outside it (e.g. within="field_size")
    within: str | None = None

    direction = "setting"   # how listings name the kind
    allow_ref = False        # whether a "${key}" reference may stand for the value

    def __post_init__(self):
        if self.type not in TYPES:
            raise ValueError(f"port {self.name}: unknown type {self.type!r}")

    @property
    def required(self) -> bool:
        return self.default is REQUIRED

    def describe(self) -> dict:
        d = {"name": self.name, "direction": self.direction, "type": self.type, "unit": self.unit,
             "description": self.description, "required": self.required}
        d["default"] = None if self.required else self.default
        if self.choices:
            d["choices"] = list(self.choices)
        if self.min is not None:
            d["min"] = self.min
        if self.max is not None:
            d["max"] = self.max
        if self.within:
            d["within"] = self.within
        return d

    def coerce(self, value: Any) -> Any:
        """The value as this port's type, or PortError."""
        value = plain(value)
        t = self.type
        if t == "any":
            out = value
        elif t == "bool":
            if not isinstance(value, bool):
                raise PortError(f"'{self.name}' must be true or false, got {_show(value)}")
            out = value
        elif t == "int":
            if isinstance(value, bool) or not isinstance(value, int):
                if isinstance(value, float) and value.is_integer():
                    value = int(value)
                else:
                    raise PortError(f"'{self.name}' must be an integer, got {_show(value)}")
            if abs(value) >= INT_LIMIT:
                raise PortError(f"'{self.name}' is too large an integer (at most 19 digits)")
            out = int(value)   # a plain int, not the YAML library's ScalarInt (cheaper to send to a sweep)
        elif t == "float":
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise PortError(f"'{self.name}' must be a number, got {_show(value)}")
            out = _finite(self.name, value)
        elif t == "str":
            if not isinstance(value, str):
                raise PortError(f"'{self.name}' must be a string, got {_show(value)}")
            out = value
        elif t == "point":
            out = _point(self.name, value)
        elif t == "points":
            if not isinstance(value, list):
                raise PortError(f"'{self.name}' must be a list of [x, y] points, got {_show(value)}")
            out = [_point(f"{self.name}[{i}]", v) for i, v in enumerate(value)]
        elif t == "list":
            if not isinstance(value, list):
                raise PortError(f"'{self.name}' must be a list, got {_show(value)}")
            out = value
        else:  # dict
            if not isinstance(value, dict):
                raise PortError(f"'{self.name}' must be a mapping, got {_show(value)}")
            out = value
        if self.choices is not None and out not in self.choices:
            hint = _did_you_mean(str(out), [str(c) for c in self.choices])
            raise PortError(f"'{self.name}' must be one of {', '.join(map(str, self.choices))}; "
                            f"got {_show(out)}{hint}")
        if t in ("point", "points"):  # min/max bound each coordinate of a point
            for k, (x, y) in enumerate([out] if t == "point" else out):
                name = self.name if t == "point" else f"{self.name}[{k}]"
                for axis, v in (("x", x), ("y", y)):
                    if (self.min is not None and v < self.min) or (self.max is not None and v > self.max):
                        lo = "-inf" if self.min is None else f"{self.min:g}"
                        hi = "inf" if self.max is None else f"{self.max:g}"
                        raise PortError(f"'{name}' {axis} = {v:g}{_unit(self.unit)} is off the field "
                                        f"(must be within {lo}..{hi}{_unit(self.unit)})")
        elif isinstance(out, (int, float)) and not isinstance(out, bool):
            if self.min is not None and out < self.min:
                raise PortError(f"'{self.name}' must be ≥ {self.min}{_unit(self.unit)}, got {out}")
            if self.max is not None and out > self.max:
                raise PortError(f"'{self.name}' must be ≤ {self.max}{_unit(self.unit)}, got {out}")
        return out



@dataclass(frozen=True)
class Port(Parameter):
    """A behaviour's input port: a value, or a `${key}` reference (unless `allow_ref` is False)."""

    allow_ref: bool = True
    direction = "in"


@dataclass(frozen=True)
class Output(Parameter):
    """A behaviour's output port: the mission gives the blackboard key written
    (`default` is the key when it does not); `type` is the type of what is written."""

    direction = "out"

    def coerce(self, value: Any) -> Any:
        value = plain(value)
        if not isinstance(value, str) or not value.isidentifier():
            raise PortError(f"'{self.name}' is an output: it names the blackboard key written "
                            f"(letters, digits, _), got {_show(value)}")
        return value


@dataclass(frozen=True)
class Setting(Parameter):
    """A module's or config block's setting: a plain value, never a reference."""

    direction = "setting"


def _unit(unit: str) -> str:
    return f" {unit}" if unit else ""


def _show(value: Any) -> str:
    if value is None:
        return "nothing"
    if isinstance(value, str):
        return repr(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (dict, list)):
        return "a mapping" if isinstance(value, dict) else "a list"
    return str(value)


def _point(name: str, value: Any) -> tuple[float, float]:
    if (not isinstance(value, (list, tuple)) or len(value) != 2
            or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)):
        raise PortError(f"'{name}' must be a point [x, y] in tiles, got {_show(value)}")
    return (_finite(f"{name}[0]", value[0]), _finite(f"{name}[1]", value[1]))


def _finite(name: str, value) -> float:
    """A number as a finite float: NaN, infinities and integers too large for a float are refused."""
    try:
        out = float(value)
    except OverflowError:
        out = math.inf
    if not math.isfinite(out):
        shown = f"an integer of {len(str(abs(value)))} digits" if isinstance(value, int) else value
        raise PortError(f"'{name}' must be a finite number, got {shown}")
    return out


def _did_you_mean(word: str, options) -> str:
    close = difflib.get_close_matches(word, list(options), n=3, cutoff=0.6)
    if not close:
        return ""
    # of equally close names, one made of the word's own characters: '=' suggests '==', not '>='
    best = max(close, key=lambda c: (difflib.SequenceMatcher(None, c, word).ratio(), set(c) <= set(word)))
    return f" (did you mean '{best}'?)"


did_you_mean = _did_you_mean


def outside(port: Port, value: Any, bound: Any) -> str | None:
    """Why a point value lies outside the field size `bound` ([nx, ny] tiles), or None."""
    if not (isinstance(bound, (list, tuple)) and len(bound) == 2
            and all(isinstance(b, (int, float)) and not isinstance(b, bool) for b in bound)):
        return None
    nx, ny = bound
    points = [value] if port.type == "point" else value
    for k, (x, y) in enumerate(points):
        if not (0.0 <= x <= nx and 0.0 <= y <= ny):
            name = port.name if port.type == "point" else f"{port.name}[{k}]"
            return (f"'{name}' [{x:g}, {y:g}] is outside the {nx:g} x {ny:g} tile field "
                    f"('{port.within}')")
    return None


def parse_ref(value: Any) -> Ref | None:
    if isinstance(value, str):
        m = REF_RE.match(value)
        if m:
            return Ref(m.group(1))
    return None


@dataclass
class Checked:
    """The result of checking a mapping against ports."""

    values: dict = field(default_factory=dict)
    refs: dict = field(default_factory=dict)  # port name -> Ref
    errors: list = field(default_factory=list)


def check_mapping(mapping, ports, path: str, what: str, *, where: Where | None = None,
                  ignore=(), ref_types: dict | None = None) -> Checked:
    """Check a YAML mapping against ports: unknown, missing, wrong type.

    `ref_types` maps blackboard keys that exist to their initial value (or
    None when unknown); a reference to any other key is an error.
    """
    out = Checked()
    by_name = {p.name: p for p in ports}
    if mapping is None:
        mapping = {}
    if not isinstance(mapping, dict):
        w = where or Where(path)
        out.errors.append(w.error(f"{what} takes a mapping of parameters, got {_show(plain(mapping))}"))
        return out
    base = where or where_of(mapping, path)
    for key, raw in mapping.items():
        if key in ignore:
            continue
        port = by_name.get(key)
        if port is None:
            hint = _did_you_mean(str(key), by_name)
            known = ", ".join(by_name) or "none"
            out.errors.append(where_key(mapping, key, path).error(
                f"{what}: unknown parameter '{key}'{hint} (known: {known})"))
            continue
        ref = parse_ref(raw)
        if ref is not None:
            if not port.allow_ref:
                kind = {"out": "an output (it names the key written)",
                        "setting": "a setting"}.get(port.direction, "a plain value")
                out.errors.append(where_value(mapping, key, path).error(
                    f"{what}: '{key}' cannot be a blackboard reference: it is {kind}"))
            elif ref_types is not None and ref.key not in ref_types:
                hint = _did_you_mean(ref.key, ref_types)
                out.errors.append(where_value(mapping, key, path).error(
                    f"{what}: '{key}' refers to blackboard key '{ref.key}', which is never set{hint}"))
            else:
                initial = (ref_types or {}).get(ref.key)
                if initial is not None:
                    try:
                        port.coerce(initial)
                    except PortError as exc:
                        out.errors.append(where_value(mapping, key, path).error(
                            f"{what}: '{key}' refers to '{ref.key}' whose initial value does not fit: {exc}"))
                out.refs[key] = ref
            continue
        try:
            out.values[key] = port.coerce(raw)
        except PortError as exc:
            out.errors.append(where_value(mapping, key, path).error(f"{what}: {exc}"))
    for port in ports:
        if port.name in mapping:
            continue
        if port.required:
            out.errors.append(base.error(f"{what}: missing required parameter '{port.name}' ({port.type})"))
        else:
            out.values[port.name] = port.default
    return out


def validate_values(ports, values: dict, what: str) -> dict:
    """Check plain values (from Python, not a file) against ports."""
    by_name = {p.name: p for p in ports}
    out = {}
    for key, raw in values.items():
        if key not in by_name:
            raise PortError(f"{what}: unknown parameter '{key}'{_did_you_mean(key, by_name)}")
        out[key] = by_name[key].coerce(raw)
    for p in ports:
        if p.name not in out:
            if p.required:
                raise PortError(f"{what}: missing required parameter '{p.name}'")
            out[p.name] = p.default
    return out
