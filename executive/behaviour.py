"""The base class of every behaviour (tree leaf) a mission can name.

As in py_trees: a minimal `__init__`, drivers and modules arrive in
`setup(robot=...)`, work starts in `initialise()`, `update()` never blocks,
`terminate()` cleans up — also when the node is preempted.
"""
from __future__ import annotations

from typing import Any, ClassVar

import py_trees
from py_trees.common import Access

from .ports import Output, Parameter, Ref


class Behaviour(py_trees.behaviour.Behaviour):
    """A leaf that declares its parameters as ports.

    Subclasses set TYPE (the name used in YAML), DESCRIPTION, PORTS (inputs,
    `Port`, and outputs, `Output`) and, when they need robot modules,
    REQUIRES (role names checked at load time). An input is read with
    `param(name)`; an output is written with `write(name, value)`, to the
    blackboard key the mission gave for it (or the output's default key).
    """

    TYPE: ClassVar[str] = ""
    DESCRIPTION: ClassVar[str] = ""
    PORTS: ClassVar[tuple[Parameter, ...]] = ()
    REQUIRES: ClassVar[tuple[str, ...]] = ()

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
        self._out = None
        outputs = [p for p in self.PORTS if isinstance(p, Output)]
        if outputs:
            self._out = self.attach_blackboard_client(name=f"{self.name} out")
            for port in outputs:
                self._out.register_key(key=self.params[port.name], access=Access.WRITE)

    @classmethod
    def outputs(cls) -> tuple[Output, ...]:
        return tuple(p for p in cls.PORTS if isinstance(p, Output))

    def output_key(self, name: str) -> str:
        """The blackboard key an output writes (the mission may have remapped it)."""
        return self.params[name]

    def write(self, name: str, value: Any) -> None:
        """Write an output port's value to its blackboard key."""
        self._out.set(self.params[name], value)

    def written(self, name: str) -> bool:
        """True when an output's key holds a value."""
        return self._out.exists(self.params[name])

    def read_output(self, name: str) -> Any:
        """The value an output's key holds now (an output the node also reads back)."""
        return self._out.get(self.params[name])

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
