"""The base class of every behaviour (tree leaf) a mission can name.

As in py_trees: a minimal `__init__`, drivers and modules arrive in
`setup(robot=...)`, work starts in `initialise()`, `update()` never blocks,
`terminate()` cleans up — also when the node is preempted.
"""
from __future__ import annotations

from typing import Any, ClassVar

import py_trees
from py_trees.common import Access

from .ports import Port, Ref


class Behaviour(py_trees.behaviour.Behaviour):
    """A leaf that declares its parameters as ports.

    Subclasses set TYPE (the name used in YAML), PORTS, DESCRIPTION and, when
    they need robot modules, REQUIRES (role names checked at load time).
    """

    TYPE: ClassVar[str] = ""
    DESCRIPTION: ClassVar[str] = ""
    PORTS: ClassVar[tuple[Port, ...]] = ()
    REQUIRES: ClassVar[tuple[str, ...]] = ()
    # the node writes these blackboard keys (so references to them are valid)
    WRITES: ClassVar[tuple[str, ...]] = ()

    def __init__(self, name: str = "", params: dict | None = None, refs: dict | None = None):
        super().__init__(name or self.TYPE or type(self).__name__)
        self.params: dict[str, Any] = dict(params or {})
        self.refs: dict[str, Ref] = dict(refs or {})
        self.robot = None
        self._bb = None
        if self.refs:
            self._bb = self.attach_blackboard_client(name=f"{self.name} params")
            for ref in self.refs.values():
                self._bb.register_key(key=ref.key, access=Access.READ)

    @classmethod
    def build(cls, name: str = "", **params) -> "Behaviour":
        """Make the behaviour from Python with defaults applied (for tests, scripts)."""
        from .ports import parse_ref, validate_values

        refs = {k: parse_ref(v) for k, v in params.items() if parse_ref(v) is not None}
        plain = {k: v for k, v in params.items() if k not in refs}
        values = validate_values([p for p in cls.PORTS if p.name not in refs], plain, cls.TYPE)
        return cls(name=name, params=values, refs=refs)

    def setup(self, **kwargs: Any) -> None:
        self.robot = kwargs.get("robot")

    @property
    def clock(self):
        return self.robot.clock

    def param(self, name: str) -> Any:
        """A parameter's value; a "${key}" reference reads the blackboard now."""
        ref = self.refs.get(name)
        if ref is None:
            return self.params[name]
        value = self._bb.get(ref.key)
        port = next(p for p in self.PORTS if p.name == name)
        return port.coerce(value)
