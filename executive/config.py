"""Robot configs: geometry, control rates and one implementation per role.

    robot: ev3-sim
    geometry: {wheel_diameter_cm: 5.6, wheelbase_cm: 15.0}
    control: {period_s: 0.02, tick_hz: 25}
    modules:
      driver: {use: sim}
      odometer: {use: midpoint}
      pathfinder: {use: segmented, axis_order: yx}

Checked like a mission file, every problem at once as FILE:LINE:COL.
`include: sim.yaml` starts from another config (beside this file, else one
of the shipped configs in missions/robots/): what this file gives replaces
it (geometry and control key by key, modules role by role; a role set to
null is removed).
"""
from __future__ import annotations

import os
from dataclasses import asdict, dataclass, field, fields

from .errors import SourceError, SourceErrors
from .includes import not_a_mapping, resolve_include, unknown_top_keys
from .ports import PortError, Setting, check_mapping, did_you_mean
from .robot import Geometry
from .roles import ROLES
from .yamlsrc import Where, load_file, plain, where_key, where_value

TOP_KEYS = ("robot", "description", "include", "geometry", "control", "modules")

GEOMETRY_SETTINGS = (
    Setting("wheel_diameter_cm", "float", 5.6, "cm", "drive wheel diameter (EV3 education tyre)", min=1.0, max=30.0),
    Setting("wheelbase_cm", "float", 15.0, "cm", "distance between the wheels' contact points", min=2.0, max=60.0),
    Setting("ultrasonic_offset_cm", "float", 8.0, "cm", "ultrasonic sensor ahead of the axle centre", min=0.0),
    Setting("colour_behind_cm", "float", 5.0, "cm", "colour sensors behind the axle centre", min=0.0),
    Setting("colour_separation_cm", "float", 12.0, "cm", "lateral distance between the two colour sensors",
         min=0.5),
    Setting("max_motor_dps", "float", 1050.0, "deg/s", "drive motor top speed (EV3 large motor)", min=1.0),
)

CONTROL_SETTINGS = (
    Setting("period_s", "float", 0.02, "s", "control cycle: read sensors, services, apply motors",
         min=0.001, max=1.0),
    Setting("tick_hz", "float", 25.0, "Hz", "behaviour-tree tick rate (a divisor of the control rate)",
         min=0.1, max=1000.0),
    Setting("max_time_s", "float", 900.0, "s", "a run that has not finished by then fails", min=0.0),
    Setting("realtime_priority", "int", 10, "", "SCHED_FIFO priority of the control loop in wall-clock "
            "runs (a robot, sim --realtime) where the OS allows it, so other busy processes (a browser "
            "watching) never delay a cycle; 0: normal scheduling", min=0, max=99),
)

SERVICE_SETTING = Setting("rate_hz", "float", 0.0, "Hz", "service update rate; 0 = every control cycle",
                    min=0.0)


@dataclass(frozen=True)
class Control:
    period_s: float = 0.02
    tick_hz: float = 25.0
    max_time_s: float = 900.0
    realtime_priority: int = 10

    @property
    def tick_every(self) -> int:
        return max(1, round(1.0 / (self.tick_hz * self.period_s)))


@dataclass
class ModuleChoice:
    role: str
    use: str
    cls: type
    settings: dict
    rate_hz: float = 0.0
    where: Where | None = None


@dataclass
class RobotConfig:
    """A checked robot config: its geometry, control rates and the chosen
    implementation (class and settings) of each role."""

    path: str
    name: str
    geometry: Geometry
    control: Control
    modules: dict = field(default_factory=dict)  # role -> ModuleChoice

    def with_settings(self, role: str, **overrides) -> "RobotConfig":
        """A copy with some settings of one module replaced (command-line options)."""
        choice = self.modules[role]
        ports = {p.name: p for p in choice.cls.SETTINGS}
        settings = dict(choice.settings)
        for k, v in overrides.items():
            if k not in ports:
                raise PortError(f"{role} '{choice.use}': unknown setting '{k}'{did_you_mean(k, ports)} "
                                f"(known: {', '.join(ports) or 'none'})")
            settings[k] = ports[k].coerce(v)
        mods = dict(self.modules)
        mods[role] = ModuleChoice(role, choice.use, choice.cls, settings, choice.rate_hz, choice.where)
        return RobotConfig(self.path, self.name, self.geometry, self.control, mods)

    def with_module(self, role: str, cls: type) -> "RobotConfig":
        """A copy with one more module at its default settings (e.g. --link adds a link)."""
        settings = {p.name: p.default for p in cls.SETTINGS if not p.required}
        mods = dict(self.modules)
        mods[role] = ModuleChoice(role, cls.NAME, cls, settings)
        return RobotConfig(self.path, self.name, self.geometry, self.control, mods)


def _block(doc, key, ports, path, errors, what):
    raw = doc.get(key) if isinstance(doc, dict) else None
    checked = check_mapping(raw, ports, path, what,
                            where=where_value(doc, key, path) if raw is not None else Where(path))
    errors.extend(checked.errors)
    return checked.values


def _included(doc, registry, stack: tuple) -> "RobotConfig | None":
    """The config this one includes, loaded and checked on its own."""
    inc = doc.get("include")
    if inc is None:
        return None
    target, error = resolve_include(inc, where_value(doc, "include", stack[-1]), stack, "robot config")
    if error is not None:
        raise SourceErrors([error])
    return load_robot_config(target, registry, stack)


def _tick_divides(doc, control: dict, path: str) -> list[SourceError]:
    """The tree ticks every Nth control cycle: `tick_hz` must divide the control rate, else the
    run would silently tick at another rate (30 Hz on a 50 Hz loop ticks at 25 Hz)."""
    period, tick_hz = control.get("period_s"), control.get("tick_hz")
    if not isinstance(period, float | int) or not isinstance(tick_hz, float | int) or period <= 0 or tick_hz <= 0:
        return []
    every = 1.0 / (tick_hz * period)
    if every >= 1.0 - 1e-6 and abs(every - round(every)) <= 1e-6 * every:
        return []
    block = doc.get("control") if isinstance(doc.get("control"), dict) else None
    w = (where_value(block, "tick_hz", path) if block is not None and "tick_hz" in block
         else where_value(doc, "control", path) if block is not None else Where(path))
    rate = 1.0 / period
    near = rate / max(1, round(every))
    return [w.error(f"control: 'tick_hz' {tick_hz:g} Hz does not divide the control rate of {rate:.4g} Hz "
                    f"(period_s {period:g} s): the tree ticks every Nth cycle, so it would tick at {near:.4g} Hz; "
                    f"give {rate:.4g}, {rate / 2:.4g}, {rate / 3:.4g}, ...")]


def parse_robot_config(doc, path: str, registry, _stack: tuple = ()) -> RobotConfig:
    errors: list[SourceError] = []
    if not isinstance(doc, dict):
        raise SourceErrors([Where(path).error(f"a robot config is a mapping with 'modules' ({not_a_mapping(doc)})")])
    errors.extend(unknown_top_keys(doc, path, TOP_KEYS))
    base = _included(doc, registry, _stack + (os.path.realpath(path),))
    geometry = _block(doc, "geometry", GEOMETRY_SETTINGS, path, errors, "geometry")
    control = _block(doc, "control", CONTROL_SETTINGS, path, errors, "control")
    if base is not None:  # the included values, where this file does not say otherwise
        given_g, given_c = doc.get("geometry") or {}, doc.get("control") or {}
        geometry = {**asdict(base.geometry), **{k: v for k, v in geometry.items() if k in given_g}}
        control = {**asdict(base.control), **{k: v for k, v in control.items() if k in given_c}}
    errors.extend(_tick_divides(doc, control, path))
    modules: dict[str, ModuleChoice] = dict(base.modules) if base is not None else {}
    raw_mods = doc.get("modules")
    if raw_mods is None and base is not None:
        raw_mods = {}
    if not isinstance(raw_mods, dict):
        w = where_value(doc, "modules", path) if "modules" in doc else Where(path)
        errors.append(w.error("the config needs 'modules:', a mapping of role: {use: implementation}"))
        raw_mods = {}
    for role, body in raw_mods.items():
        rw = where_key(raw_mods, role, path)
        if role not in ROLES:
            errors.append(rw.error(f"unknown role '{role}'{did_you_mean(str(role), ROLES)} "
                                   f"(roles: {', '.join(ROLES)})"))
            continue
        if body is None and base is not None:  # `role: null` drops what the included config has
            modules.pop(role, None)
            continue
        if isinstance(body, str):  # `pathfinder: segmented` is short for {use: segmented}
            body_map, use = {}, body
        elif isinstance(body, dict) and isinstance(body.get("use"), str):
            body_map, use = body, body["use"]
        else:
            errors.append(where_value(raw_mods, role, path).error(
                f"{role}: give the implementation as '{role}: {{use: NAME, ...settings}}'"))
            continue
        impls = registry.modules.get(role, {})
        if use not in impls:
            uw = where_value(body_map, "use", path) if body_map else where_value(raw_mods, role, path)
            known = ", ".join(sorted(impls)) or "none installed"
            errors.append(uw.error(f"{role}: no implementation '{use}'{did_you_mean(use, impls)} (known: {known})"))
            continue
        cls = impls[use]
        ports = tuple(cls.SETTINGS) + ((SERVICE_SETTING,) if cls.SERVICE else ())
        checked = check_mapping(body_map, ports, path, f"{role} '{use}'",
                                where=where_value(raw_mods, role, path), ignore=("use",))
        errors.extend(checked.errors)
        settings = dict(checked.values)
        rate = settings.pop("rate_hz", 0.0) if cls.SERVICE else 0.0
        modules[role] = ModuleChoice(role, use, cls, settings, rate, rw)
    if "driver" not in modules and not any("driver" in str(e) for e in errors):
        errors.append(Where(path).error("the config has no 'driver' module (e.g. 'driver: {use: sim}')"))
    if errors:
        raise SourceErrors(errors)
    name = str(doc.get("robot") or (base.name if base is not None else path))
    return RobotConfig(path, name, Geometry(**geometry), Control(**control), modules)


def load_robot_config(path: str, registry, _stack: tuple = ()) -> RobotConfig:
    try:
        doc = load_file(path)
    except SourceError as exc:
        raise SourceErrors([exc]) from None
    return parse_robot_config(doc, path, registry, _stack)


def robot_config_from_dict(data: dict, registry, path: str = "<robot config>") -> RobotConfig:
    """The same checks for a config written in Python (tests, scripts)."""
    from .yamlsrc import load_text
    import json

    return parse_robot_config(load_text(json.dumps(plain(data)), path), path, registry)


assert {f.name for f in fields(Geometry)} == {p.name for p in GEOMETRY_SETTINGS}
assert {f.name for f in fields(Control)} == {p.name for p in CONTROL_SETTINGS}
