"""The plugin registry, filled from the `istallion.plugins` entry points.

Each entry point names a `register(registry)` callable. The built-in plugins
register exactly as a third-party distribution would.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from importlib import metadata
from typing import Callable

from .behaviour import Behaviour
from .entries import ENGINE_ENTRIES, BlackboardEntry
from .errors import IStallionError
from .modules import Module
from .ports import did_you_mean
from .roles import ROLE_CLASSES, ROLES, missing_members

ENTRY_POINT_GROUP = "istallion.plugins"


class RegistryError(IStallionError):
    pass


@dataclass
class ConfigKind:
    """A kind of YAML file a plugin knows how to check (e.g. a simulator field)."""

    name: str
    top_key: str
    check: Callable[[str], list]  # path -> list[SourceError]
    description: str = ""
    keys: tuple = ()  # the keys found under top_key, to recognise a file written without it


@dataclass
class Registry:
    """Every node type, module implementation, file kind and command the
    installed plugins provide, with the plugin each came from.

    Plugins fill it from their `register(registry)` entry point. It refuses
    what would break the contracts: a behaviour without a TYPE, a module that
    does not subclass its role's class (`executive.roles`) or leaves one of
    its abstract members out, and a second plugin claiming a name already
    taken (naming both plugins).
    """

    behaviours: dict[str, type] = field(default_factory=dict)
    modules: dict[str, dict[str, type]] = field(default_factory=lambda: {r: {} for r in ROLES})
    config_kinds: dict[str, ConfigKind] = field(default_factory=dict)
    commands: dict[str, Callable] = field(default_factory=dict)
    entries: dict[str, BlackboardEntry] = field(default_factory=dict)  # blackboard keys with a defined shape
    origins: dict[str, str] = field(default_factory=dict)
    broken: list = field(default_factory=list)  # plugins that failed to load: one line each
    _current: str = "python"

    def __post_init__(self) -> None:
        # the keys the engine defines itself (field_size, no_go): checked whichever plugins load
        for entry in ENGINE_ENTRIES:
            if entry.key not in self.entries:
                self.entries[entry.key] = entry
                self.origins.setdefault("e:" + entry.key, "executive")

    # -- adding --------------------------------------------------------------
    def add_behaviour(self, cls: type) -> type:
        if not (isinstance(cls, type) and issubclass(cls, Behaviour)) or not cls.TYPE:
            raise RegistryError(f"{self._current}: {cls!r} is not a Behaviour with a TYPE")
        if cls.TYPE in self.behaviours and self.behaviours[cls.TYPE] is not cls:
            raise RegistryError(f"{self._current}: behaviour '{cls.TYPE}' is already registered "
                                f"by {self.origins.get('b:' + cls.TYPE)}")
        self.behaviours[cls.TYPE] = cls
        self.origins["b:" + cls.TYPE] = self._current
        return cls

    def add_module(self, cls: type) -> type:
        if not (isinstance(cls, type) and issubclass(cls, Module)) or not cls.NAME:
            raise RegistryError(f"{self._current}: {cls!r} is not a Module with a NAME")
        if cls.ROLE not in ROLES:
            raise RegistryError(f"{self._current}: {cls.__name__} has unknown role '{cls.ROLE}'"
                                f"{did_you_mean(cls.ROLE, ROLES)}")
        base = ROLE_CLASSES[cls.ROLE]
        if not issubclass(cls, base):
            raise RegistryError(f"{self._current}: {cls.__name__} ({cls.ROLE} '{cls.NAME}') must subclass "
                                f"executive.roles.{base.__name__}")
        missing = missing_members(cls)
        if missing:
            raise RegistryError(f"{self._current}: {cls.__name__} ({cls.ROLE} '{cls.NAME}') does not "
                                f"implement {', '.join(f'{base.__name__}.{m}' for m in missing)}")
        key = f"m:{cls.ROLE}:{cls.NAME}"
        known = self.modules[cls.ROLE].get(cls.NAME)
        if known is not None and known is not cls:
            raise RegistryError(f"{self._current}: {cls.ROLE} '{cls.NAME}' is already registered "
                                f"by {self.origins.get(key)}")
        self.modules[cls.ROLE][cls.NAME] = cls
        self.origins[key] = self._current
        return cls

    def add_config_kind(self, kind: ConfigKind) -> None:
        self.config_kinds[kind.name] = kind

    def add_blackboard_entry(self, entry: BlackboardEntry) -> None:
        """A blackboard key whose value this plugin defines; the loader checks it in files."""
        known = self.entries.get(entry.key)
        if known is not None and known != entry:
            raise RegistryError(f"{self._current}: blackboard entry '{entry.key}' is already defined "
                                f"by {self.origins.get('e:' + entry.key)}")
        self.entries[entry.key] = entry
        self.origins["e:" + entry.key] = self._current

    def add_command(self, name: str, run: Callable) -> None:
        """A sub-command of `istallion` a plugin provides (e.g. `gcs`)."""
        if name in self.commands and self.commands[name] is not run:
            raise RegistryError(f"{self._current}: command '{name}' is already registered "
                                f"by {self.origins.get('c:' + name)}")
        self.commands[name] = run
        self.origins["c:" + name] = self._current

    # -- looking up ------------------------------------------------------------
    def module_class(self, role: str, name: str) -> type:
        impls = self.modules.get(role)
        if impls is None:
            raise RegistryError(f"unknown role '{role}'{did_you_mean(role, ROLES)}")
        if name not in impls:
            known = ", ".join(sorted(impls)) or "none registered"
            raise RegistryError(f"no {role} implementation '{name}'{did_you_mean(name, impls)} "
                                f"(known: {known})")
        return impls[name]

    # -- loading -----------------------------------------------------------------
    def load_entry_points(self, group: str = ENTRY_POINT_GROUP) -> "Registry":
        for ep in sorted(metadata.entry_points(group=group), key=lambda e: e.name):
            self.load_one(ep.name, ep.load)
        return self

    def load_one(self, name: str, loader: Callable[[], Callable]) -> None:
        self._current = name
        try:
            register = loader()
            register(self)
        except Exception as exc:  # one broken plugin must not take the others down
            self.broken.append(f"plugin '{name}' failed to load: {type(exc).__name__}: {exc}")
        finally:
            self._current = "python"

    def describe(self) -> dict:
        """Everything registered, with its parameters (for `istallion plugins`)."""
        from .nodes import ALL as NODE_KINDS

        return {
            "control_nodes": [
                {"type": k.type, "kind": k.kind, "description": k.description,
                 "ports": [p.describe() for p in k.ports]} for k in NODE_KINDS.values()
            ],
            "behaviours": [
                {"type": t, "description": c.DESCRIPTION, "plugin": self.origins.get("b:" + t),
                 "requires": list(c.REQUIRES), "ports": [p.describe() for p in c.PORTS],
                 "outputs": [p.name for p in c.outputs()]}
                for t, c in sorted(self.behaviours.items())
            ],
            "modules": [
                {"role": role, "name": n, "description": c.DESCRIPTION,
                 "plugin": self.origins.get(f"m:{role}:{n}"), "service": c.SERVICE,
                 "settings": [p.describe() for p in c.SETTINGS]}
                for role, impls in self.modules.items() for n, c in sorted(impls.items())
            ],
            "config_kinds": [{"name": k.name, "top_key": k.top_key, "description": k.description}
                             for k in self.config_kinds.values()],
            "blackboard_entries": [{**e.describe(), "plugin": self.origins.get("e:" + k)}
                                   for k, e in sorted(self.entries.items())],
        }


_default: Registry | None = None


def default_registry() -> Registry:
    """The registry of every installed plugin, loaded once per process."""
    global _default
    if _default is None:
        _default = Registry().load_entry_points()
    return _default
