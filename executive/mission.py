"""Mission trees in YAML: loading, checking against the declarations, building.

Every problem of a file is collected and reported at once as
FILE:LINE:COL: message, before anything runs. The format is documented in
docs/missions.md.
"""
from __future__ import annotations

import os
import re
import string
from dataclasses import dataclass, field, replace
from typing import Any

import py_trees

from .errors import SourceError, SourceErrors, sorted_errors
from .includes import not_a_mapping, resolve_include, unknown_top_keys
from .nodes import ALL as NODE_KINDS
from .objectives import KINDS as OBJECTIVE_KINDS, Objective, wrap_time_limit
from .ports import Output, Port, PortError, Ref, Setting, check_mapping, did_you_mean, outside
from .yamlsrc import Where, load_file, plain, where_item, where_key, where_of, where_value

TOP_KEYS = ("mission", "description", "blackboard", "include", "subtrees", "root", "objectives",
            "time_limit_s", "on_timeout")
TIME_LIMIT = Setting("time_limit_s", "float", None, "s", "the mission's time limit on the executive clock")
NAME_PORT = Port("name", "str", "", description="the node's name in traces and pictures", allow_ref=False)
SPECIAL = ("subtree", "include")

# How big a mission's tree may get (docs/missions.md, "Limits"): a subtree used
# twice counts twice, so subtrees of subtrees cannot build an exponential tree.
MAX_TREE_DEPTH = 100
MAX_TREE_NODES = 10_000
MAX_INCLUDE_DEPTH = 16   # files including files
MAX_INCLUDES = 100       # includes in one mission, each use counted
# node types with a parameter naming a blackboard key they read (a name, not a ${ref}): it must be set
KEY_PARAMS = {"check": "key", "guard": "key"}
# node types with a text parameter whose {key} placeholders are blackboard keys
TEXT_PARAMS = {"log": "message"}


@dataclass
class NodeSpec:
    """A checked node, ready to be built (as many times as needed)."""

    type: str
    kind: str  # leaf, composite, decorator, subtree
    name: str
    where: Where
    params: dict = field(default_factory=dict)
    refs: dict = field(default_factory=dict)
    children: list = field(default_factory=list)
    cls: Any = None
    node_kind: Any = None

    def count(self) -> int:
        return 1 + sum(c.count() for c in self.children)

    def given_params(self) -> dict:
        """The parameters that differ from their declared defaults, in declaration order:
        references as `${key}` strings (a remapped output as the key it writes), tuples as
        lists. `istallion show` draws them; the trace's start line records them."""
        declared = tuple(self.cls.PORTS) if self.kind == "leaf" else (
            tuple(self.node_kind.ports) if self.node_kind is not None else ())
        defaults = {p.name: p.default for p in declared if not p.required}
        items = {k: v for k, v in self.params.items() if k not in defaults or defaults[k] != v}
        items.update({k: str(r) for k, r in self.refs.items()})
        order = [p.name for p in declared]
        keys = sorted(items, key=lambda k: order.index(k) if k in order else len(order))
        return {k: list(items[k]) if isinstance(items[k], tuple) else items[k] for k in keys}

    def info(self) -> dict:
        """The fourth element of the node's entry in the trace's start line."""
        return {"type": self.type, "params": self.given_params()}


@dataclass
class Mission:
    """A checked mission file, ready to build a fresh tree for each run.

    `blackboard` holds the initial values (included files' first, this
    file's own over them); `requires` the roles its behaviours need (with
    `requires_at`, role -> (where, node type) of the first node needing it);
    `writes` every blackboard key a node of the tree writes (its outputs).
    `refs` (where, port, Ref, node type) and `bounded` (where, port, value or
    Ref, node type) let a run's values be checked again once the world and
    the instructions are known (`cli_files.check_combination`).
    """

    path: str
    name: str
    description: str
    blackboard: dict
    root: NodeSpec
    requires: set
    writes: set = field(default_factory=set)
    requires_at: dict = field(default_factory=dict)
    refs: list = field(default_factory=list)
    bounded: list = field(default_factory=list)
    objectives: list = field(default_factory=list)   # Objective, in the file's order (docs/missions.md)
    time_limit_s: float | None = None
    on_timeout: NodeSpec | None = None                # what runs once the time limit has stopped the tree
    substitutions: list = field(default_factory=list)  # the rules applied (executive/substitute.py)
    entries: dict = field(default_factory=dict)        # key -> BlackboardEntry the plugins define (checked)

    def node_count(self) -> int:
        return self.root.count()

    def with_time_limit(self, seconds: float) -> "Mission":
        """This mission with another time limit; a `time` objective the old limit gave (or
        none) takes the new one."""
        old = self.time_limit_s
        objectives = [o for o in self.objectives if not (o.name == "time" and o.bound == old)]
        return replace(self, time_limit_s=float(seconds), objectives=with_time_objective(objectives, float(seconds)))

    def node_names(self) -> list[str]:
        """The name each node of the file gets in the built tree, depth first: the root's
        nodes, then on_timeout's. A name given twice is `NAME #2` from its second node on, as
        the trace, coverage, reasons, substitution rules and faults name it."""
        out: list[str] = []

        def walk(node) -> None:
            if getattr(node, "spec", None) is not None:   # not the time limit's own wrappers
                out.append(node.name)
            for child in node.children:
                walk(child)

        walk(self.build())
        return out

    def build(self) -> py_trees.behaviour.Behaviour:
        """Fresh py_trees nodes for one run; names made unique for the trace; each
        node's `spec` is the NodeSpec it was built from."""
        seen: dict[str, int] = {}

        def unique(name: str) -> str:
            n = seen.get(name, 0) + 1
            seen[name] = n
            return name if n == 1 else f"{name} #{n}"

        def make(spec: NodeSpec):
            node = make_node(spec)
            node.spec = spec  # the trace's start line and `show --trace` read its type and parameters
            return node

        def make_node(spec: NodeSpec):
            name = unique(spec.name)
            if spec.kind == "leaf":
                return spec.cls(name=name, params=spec.params, refs=spec.refs)
            if spec.kind == "subtree":
                # a subtree is a named sequence of one child, so it shows in pictures
                return py_trees.composites.Sequence(name=name, memory=True,
                                                    children=[make(spec.children[0])])
            if spec.kind == "composite":
                return spec.node_kind.build(name, [make(c) for c in spec.children], **spec.params)
            return spec.node_kind.build(name, make(spec.children[0]), **spec.params)

        root = make(self.root)
        if self.time_limit_s is None:
            return root
        fallback = make(self.on_timeout) if self.on_timeout is not None else None
        return wrap_time_limit(self.name, root, self.time_limit_s, fallback)


class _Loader:
    def __init__(self, registry, extra_keys=()):
        self.registry = registry
        self.errors: list[SourceError] = []
        self.refs: list[tuple[Where, Port, Ref, str]] = []  # (where, port, reference, node type)
        self.written: set[str] = set(extra_keys)
        self.requires: dict[str, tuple] = {}  # role -> (where, node type) of the first node needing it
        self.bounded: list = []  # (where, port, value or Ref, node type): points with a `within` bound
        self.reads: list = []    # (where, node type, parameter, key): keys read by name (check, guard)
        self.texts: list = []    # (where, node type, parameter, text): {key} placeholders (log)
        # key -> where its initial value is written; the first file read wins, as its value does
        self.value_at: dict[str, Where] = {}
        self.depth, self.too_deep = 0, False  # how deep node() is now; whether that was too deep once
        self.loads = 0  # files included so far

    # -- files -------------------------------------------------------------
    def load(self, path: str, stack: tuple = ()) -> dict | None:
        """Read a file; returns its pieces or None when it cannot be used."""
        real = os.path.realpath(path)
        try:
            doc = load_file(path)
        except SourceError as exc:
            self.errors.append(exc)
            return None
        if not isinstance(doc, dict):
            self.errors.append(Where(path).error(f"a mission file is a mapping with a 'root' node "
                                                 f"({not_a_mapping(doc)})"))
            return None
        self.errors.extend(unknown_top_keys(doc, path, TOP_KEYS))
        pieces = {"path": path, "doc": doc, "blackboard": {}, "subtrees": {}, "stack": stack + (real,)}
        bb = doc.get("blackboard")
        if bb is not None:
            if not isinstance(bb, dict):
                self.errors.append(where_value(doc, "blackboard", path).error(
                    "'blackboard' is a mapping of key: initial value"))
            else:
                for k, v in bb.items():
                    if not isinstance(k, str) or not k.isidentifier():
                        self.errors.append(where_key(bb, k, path).error(
                            f"blackboard key '{k}' must be a name (letters, digits, _)"))
                    pieces["blackboard"][str(k)] = plain(v)
                    self.value_at.setdefault(str(k), where_value(bb, k, path))
                    entry = self.registry.entries.get(k)
                    problem = entry.problem(plain(v)) if entry is not None else None
                    if problem:
                        self.errors.append(where_value(bb, k, path).error(problem))
        for key in ("mission", "description"):
            if key in doc and not isinstance(doc[key], str):
                self.errors.append(where_value(doc, key, path).error(f"'{key}' must be a string"))
        # included files first, so this file's own definitions win
        inc = doc.get("include")
        if inc is not None:
            items = inc if isinstance(inc, list) else [inc]
            for i, item in enumerate(items):
                w = where_item(inc, i, path) if isinstance(inc, list) else where_value(doc, "include", path)
                sub = self.include(item, w, pieces["stack"])
                if sub is None:
                    continue
                for k, v in sub["blackboard"].items():
                    pieces["blackboard"].setdefault(k, v)
                pieces["subtrees"].update(sub["subtrees"])
                if sub["root_raw"] is not None:
                    pieces["subtrees"].setdefault(sub["name"], (sub["root_raw"], sub["path"]))
        subs = doc.get("subtrees")
        if subs is not None:
            if not isinstance(subs, dict):
                self.errors.append(where_value(doc, "subtrees", path).error(
                    "'subtrees' is a mapping of name: node"))
            else:
                for name, node in subs.items():
                    pieces["subtrees"][str(name)] = (node, path)
        pieces["root_raw"] = doc.get("root")
        pieces["name"] = str(doc.get("mission") or os.path.splitext(os.path.basename(path))[0])
        return pieces

    def include(self, item, w: Where, stack: tuple) -> dict | None:
        if len(stack) >= MAX_INCLUDE_DEPTH or self.loads >= MAX_INCLUDES:
            self.errors.append(w.error(f"includes nested deeper than {MAX_INCLUDE_DEPTH} files"
                                       if len(stack) >= MAX_INCLUDE_DEPTH else
                                       f"more than {MAX_INCLUDES} includes in one mission (each use counts)"))
            return None
        self.loads += 1
        target, error = resolve_include(item, w, stack)
        if error is not None:
            self.errors.append(error)
            return None
        return self.load(target, stack)

    # -- nodes ---------------------------------------------------------------
    def parse_all(self, pieces: dict) -> NodeSpec | None:
        self.subtree_raw = pieces["subtrees"]
        self.subtree_specs: dict[str, NodeSpec | None] = {}
        self.in_progress: list[str] = []
        self.stack = pieces["stack"]
        for name in list(self.subtree_raw):
            self.subtree(name, None)
        doc, path = pieces["doc"], pieces["path"]
        if pieces["root_raw"] is None:
            self.errors.append(Where(path).error("the mission has no 'root' node"))
            return None
        return self.node(pieces["root_raw"], where_value(doc, "root", path), path)

    def subtree(self, name: str, w: Where | None) -> NodeSpec | None:
        if name in self.in_progress:
            chain = " → ".join(self.in_progress[self.in_progress.index(name):] + [name])
            self.errors.append((w or Where(self.stack[0])).error(f"subtree cycle: {chain}"))
            return None
        if name not in self.subtree_specs:
            raw, path = self.subtree_raw[name]
            self.in_progress.append(name)
            spec = self.node(raw, where_of(raw, path) if hasattr(raw, "lc") else Where(path), path)
            self.in_progress.pop()
            self.subtree_specs[name] = spec
        return self.subtree_specs[name]

    def node(self, raw, w: Where, path: str) -> NodeSpec | None:
        """The node `raw`, refused past MAX_TREE_DEPTH levels (a subtree or an included
        root counts as the levels it adds), which is said once."""
        if self.depth >= MAX_TREE_DEPTH:
            if not self.too_deep:
                self.errors.append(w.error(f"the tree is deeper than {MAX_TREE_DEPTH} nodes"
                                           " (subtrees and included roots count as the levels they add)"))
            self.too_deep = True
            return None
        self.depth += 1
        try:
            return self._node(raw, w, path)
        finally:
            self.depth -= 1

    def _node(self, raw, w: Where, path: str) -> NodeSpec | None:
        if isinstance(raw, str):
            type_, body, tw, body_w = raw, None, w, w
        elif isinstance(raw, dict) and len(raw) == 1:
            type_ = next(iter(raw))
            body = raw[type_]
            tw, body_w = where_key(raw, type_, path), where_value(raw, type_, path)
        elif isinstance(raw, dict):
            keys = ", ".join(map(str, raw)) or "nothing"
            self.errors.append(w.error(f"a node is a mapping with exactly one key, its type; got {keys}"))
            return None
        else:
            self.errors.append(w.error(f"a node is a type name or a mapping 'type: {{parameters}}', got "
                                       f"{type(plain(raw)).__name__ if raw is not None else 'nothing'}"))
            return None
        if not isinstance(type_, str):
            self.errors.append(tw.error("a node type must be a name"))
            return None
        if type_ == "subtree":
            return self.subtree_ref(body, body_w, path)
        if type_ == "include":
            return self.include_node(body, body_w, path)
        if type_ in NODE_KINDS:
            return self.control_node(type_, body, tw, body_w, path)
        cls = self.registry.behaviours.get(type_)
        if cls is None:
            options = list(self.registry.behaviours) + list(NODE_KINDS) + list(SPECIAL)
            self.errors.append(tw.error(f"unknown node type '{type_}'{did_you_mean(type_, options)}"))
            return None
        ports = (NAME_PORT,) + tuple(cls.PORTS)
        checked = check_mapping(body, ports, path, type_, where=body_w)
        self.errors.extend(checked.errors)
        self.collect_refs(body, cls.PORTS, checked.refs, path, body_w, type_)
        self.collect_names(type_, body, path)
        for port in cls.PORTS:  # points to check against the field size once it is known
            if port.within and isinstance(body, dict) and port.name in body:
                value = checked.refs.get(port.name) or checked.values.get(port.name)
                if value is not None:
                    self.bounded.append((where_value(body, port.name, path), port, value, type_))
        for role in cls.REQUIRES:
            self.requires.setdefault(role, (tw, type_))
        for port in cls.PORTS:  # the keys this node writes (its outputs, as the mission maps them)
            if isinstance(port, Output) and isinstance(checked.values.get(port.name), str):
                self.written.add(checked.values[port.name])
        name = checked.values.pop("name", "") or type_
        return NodeSpec(type_, "leaf", name, tw, checked.values, checked.refs, cls=cls)

    def control_node(self, type_, body, tw, body_w, path) -> NodeSpec | None:
        kind = NODE_KINDS[type_]
        child_key = "children" if kind.kind == "composite" else "child"
        ports = (NAME_PORT,) + kind.ports
        if body is not None and not isinstance(body, dict):
            self.errors.append(body_w.error(f"{type_} takes a mapping with '{child_key}'"))
            return None
        body = body if body is not None else {}
        checked = check_mapping(body, ports, path, type_, where=body_w, ignore=(child_key,))
        self.errors.extend(checked.errors)
        self.collect_names(type_, body, path)
        name = checked.values.pop("name", "") or type_
        spec = NodeSpec(type_, kind.kind, name, tw, checked.values, node_kind=kind)
        raw_children = body.get(child_key)
        if kind.kind == "composite":
            if raw_children is None or (isinstance(raw_children, list) and not raw_children):
                self.errors.append(body_w.error(f"{type_} '{name}' has no children (an empty composite)"))
                return spec
            if not isinstance(raw_children, list):
                self.errors.append(where_value(body, child_key, path).error(
                    f"{type_}: 'children' is a list of nodes"))
                return spec
            for i, c in enumerate(raw_children):
                cw = where_item(raw_children, i, path)
                child = self.node(c, cw, path)
                if child is not None:
                    spec.children.append(child)
        else:
            if raw_children is None:
                self.errors.append(body_w.error(f"{type_} '{name}' needs a 'child' node"))
                return spec
            if isinstance(raw_children, list):
                self.errors.append(where_value(body, child_key, path).error(
                    f"{type_}: 'child' is one node (wrap several in a sequence)"))
                return spec
            child = self.node(raw_children, where_value(body, child_key, path), path)
            if child is not None:
                spec.children.append(child)
        return spec

    def subtree_ref(self, body, w, path) -> NodeSpec | None:
        name = body.get("name") if isinstance(body, dict) else body
        if not isinstance(name, str):
            self.errors.append(w.error("subtree takes the name of a subtree: 'subtree: NAME'"))
            return None
        if name not in self.subtree_raw:
            hint = did_you_mean(name, self.subtree_raw)
            known = ", ".join(self.subtree_raw) or "none defined"
            self.errors.append(w.error(f"unknown subtree '{name}'{hint} (defined: {known})"))
            return None
        inner = self.subtree(name, w)
        if inner is None:
            return None
        return NodeSpec("subtree", "subtree", name, w, children=[inner])

    def include_node(self, body, w, path) -> NodeSpec | None:
        sub = self.include(body, w, self.stack)
        if sub is None:
            return None
        if sub["root_raw"] is None:
            self.errors.append(w.error(f"included file '{body}' has no 'root' node"))
            return None
        saved = (self.subtree_raw, self.subtree_specs, self.in_progress, self.stack)
        self.written.update(sub["blackboard"])
        self.included_blackboard.update({k: v for k, v in sub["blackboard"].items()})
        try:
            root = self.parse_all(sub)
        finally:
            self.subtree_raw, self.subtree_specs, self.in_progress, self.stack = saved
        if root is None:
            return None
        return NodeSpec("subtree", "subtree", sub["name"], w, children=[root])

    def collect_refs(self, body, ports, refs, path, body_w, type_):
        by_name = {p.name: p for p in ports}
        for k, ref in refs.items():
            w = where_value(body, k, path) if isinstance(body, dict) else body_w
            self.refs.append((w, by_name[k], ref, type_))

    def collect_names(self, type_, body, path):
        """Keys a node reads by name and texts with {key} placeholders, checked once every key is known."""
        if not isinstance(body, dict):
            return
        for table, out in ((KEY_PARAMS, self.reads), (TEXT_PARAMS, self.texts)):
            param = table.get(type_)
            if param is not None and isinstance(body.get(param), str):
                out.append((where_value(body, param, path), type_, param, body[param]))


def load_mission(path: str, registry, extra_keys=()) -> Mission:
    """Load and check a mission file; raises SourceErrors with every problem."""
    loader = _Loader(registry, extra_keys)
    loader.included_blackboard = {}
    pieces = loader.load(path)
    root = loader.parse_all(pieces) if pieces is not None else None
    limits = _parse_limits(loader, pieces) if pieces is not None else ([], None, None)
    for spec in (root, limits[2]):
        if spec is not None and not loader.errors:
            _check_size(loader, spec)
    blackboard = dict(loader.included_blackboard)
    if pieces is not None:
        blackboard.update(pieces["blackboard"])
    known = set(blackboard) | loader.written
    _check_refs(loader, blackboard, known)
    _check_bounded(loader, blackboard)
    _check_names(loader, known)
    if loader.errors:
        raise SourceErrors(sorted_errors(loader.errors))
    return Mission(path=path, name=pieces["name"], description=str(pieces["doc"].get("description", "")),
                   blackboard=blackboard, root=root, requires=set(loader.requires),
                   writes=set(loader.written) - set(extra_keys), requires_at=dict(loader.requires),
                   refs=list(loader.refs), bounded=list(loader.bounded), objectives=limits[0],
                   time_limit_s=limits[1], on_timeout=limits[2], entries=dict(registry.entries))


def with_time_objective(objectives: list, limit: float) -> list:
    """A time limit implies a `time` objective: the limit is its bound unless one is declared."""
    return objectives if any(o.name == "time" for o in objectives) else objectives + [Objective("time", limit)]


def parse_node(raw, w: Where, registry, mission: Mission | None, errors: list) -> NodeSpec | None:
    """One node written outside a mission file (a substitution rule's `node:`), checked as if
    it stood in `mission` (None: on its own): its references must name keys the mission sets.
    Its problems go to `errors`; the roles it needs are added to the mission's."""
    loader = _Loader(registry, mission.writes if mission is not None else ())
    spec = loader.node(raw, w, w.path)
    if mission is not None:
        _check_refs(loader, mission.blackboard, set(mission.blackboard) | loader.written)
        for role, at in loader.requires.items():
            mission.requires_at.setdefault(role, at)
            mission.requires.add(role)
    errors.extend(loader.errors)
    return spec if not loader.errors else None


def _parse_limits(loader: _Loader, pieces: dict) -> tuple[list, float | None, NodeSpec | None]:
    """The file's `objectives:`, `time_limit_s:` and `on_timeout:` (docs/missions.md); a time
    limit without a `time` objective adds one with the limit as its bound."""
    doc, path = pieces["doc"], pieces["path"]
    objectives = _parse_objectives(loader, doc, path)
    limit, fallback = None, None
    if "time_limit_s" in doc:
        w = where_value(doc, "time_limit_s", path)
        try:
            limit = TIME_LIMIT.coerce(doc["time_limit_s"])
        except PortError as exc:
            loader.errors.append(w.error(str(exc)))
        if limit is not None and limit <= 0:
            loader.errors.append(w.error("'time_limit_s' must be more than 0 s"))
            limit = None
        if limit is not None:
            objectives = with_time_objective(objectives, limit)
    if "on_timeout" in doc:
        if "time_limit_s" not in doc:
            loader.errors.append(where_key(doc, "on_timeout", path).error(
                "'on_timeout' needs 'time_limit_s' (the time limit it follows)"))
        fallback = loader.node(doc["on_timeout"], where_value(doc, "on_timeout", path), path)
    return objectives, limit, fallback


def _parse_objectives(loader: _Loader, doc: dict, path: str) -> list:
    raw = doc.get("objectives")
    if raw is None:
        return []
    if not isinstance(raw, dict):
        loader.errors.append(where_value(doc, "objectives", path).error(
            "'objectives' is a mapping of objective: {bound}, e.g. hits: {at_least: 3}"))
        return []
    out = []
    for name, body in raw.items():
        kind = OBJECTIVE_KINDS.get(name)
        if kind is None:
            loader.errors.append(where_key(raw, name, path).error(
                f"unknown objective '{name}'{did_you_mean(str(name), OBJECTIVE_KINDS)} "
                f"(known: {', '.join(OBJECTIVE_KINDS)})"))
            continue
        what, w = f"objective '{name}'", where_value(raw, name, path)
        if not isinstance(body, dict):
            loader.errors.append(w.error(f"{what} takes a mapping: {{{kind.bound.name}: N}}"))
            continue
        checked = check_mapping(body, (kind.bound,), path, what, where=w)
        loader.errors.extend(checked.errors)
        loader.collect_refs(body, (kind.bound,), checked.refs, path, w, what)
        bound = checked.refs.get(kind.bound.name, checked.values.get(kind.bound.name))
        if bound is not None and not checked.errors:
            out.append(Objective(name, bound))
    return out


def _check_size(loader: _Loader, root: NodeSpec) -> None:
    """The tree as it will be built (each use of a subtree counted) within MAX_TREE_NODES
    nodes and MAX_TREE_DEPTH levels; specs are shared, so their sizes are memoized."""
    memo: dict[int, tuple[int, int]] = {}
    todo = [root]   # without recursion: a chain of subtrees may be deeper than Python's stack
    while todo:
        spec = todo[-1]
        waiting = [c for c in spec.children if id(c) not in memo]
        if waiting:
            todo.extend(waiting)
            continue
        todo.pop()
        inner = [memo[id(c)] for c in spec.children]
        memo[id(spec)] = (min(1 + sum(n for n, _ in inner), MAX_TREE_NODES + 1),
                          1 + max((h for _, h in inner), default=0))
    nodes, height = memo[id(root)]
    if nodes > MAX_TREE_NODES:
        loader.errors.append(root.where.error(f"the tree expands to more than {MAX_TREE_NODES} nodes"
                                              " (each use of a subtree counts)"))
    elif height > MAX_TREE_DEPTH:
        loader.errors.append(root.where.error(f"the tree is deeper than {MAX_TREE_DEPTH} nodes"
                                              " (subtrees and included roots count as the levels they add)"))


def _never_set(key: str, known) -> str:
    hint = did_you_mean(key, known) or " (declare it under 'blackboard:', or write it with a node's output)"
    return f"which is never set{hint}"


def _check_refs(loader: _Loader, blackboard: dict, known: set) -> None:
    """Every `${key}` names a key something sets, whose initial value fits the port."""
    for w, port, ref, _type in loader.refs:
        if ref.key not in known:
            loader.errors.append(w.error(f"'{port.name}' refers to blackboard key '{ref.key}', which is "
                                         f"never set{did_you_mean(ref.key, known)} (declare it under "
                                         f"'blackboard:')"))
        elif ref.key in blackboard and blackboard[ref.key] is not None:
            try:
                port.coerce(blackboard[ref.key])
            except PortError as exc:
                at = loader.value_at.get(ref.key)
                value = "" if at is None or not at.line else (
                    f" (the value: line {at.line}:{at.col})" if at.path == w.path else
                    f" (the value: {at.path}:{at.line}:{at.col})")
                loader.errors.append(w.error(f"'{port.name}' refers to '{ref.key}' whose initial value "
                                             f"does not fit: {exc}{value}"))


def _check_bounded(loader: _Loader, blackboard: dict) -> None:
    """Points with a `within` bound lie inside the field size the blackboard gives (a size its
    entry refuses is reported there, once, and bounds nothing)."""
    for w, port, value, type_ in loader.bounded:
        bound = blackboard.get(port.within)
        entry = loader.registry.entries.get(port.within)
        if entry is not None and entry.problem(bound):
            continue
        if isinstance(value, Ref):
            value = blackboard.get(value.key)
            try:
                value = port.coerce(value) if value is not None else None
            except PortError:
                continue  # already reported as a type error
        why = outside(port, value, bound) if value is not None else None
        if why:
            loader.errors.append(w.error(f"{type_}: {why}"))


def _check_names(loader: _Loader, known: set) -> None:
    """Keys read by name (check, guard) and {key} placeholders (log) name keys something sets."""
    for w, type_, param, key in loader.reads:
        if key not in known:
            loader.errors.append(w.error(f"{type_}: '{param}' is blackboard key '{key}', {_never_set(key, known)}"))
    for w, type_, param, text in loader.texts:
        try:
            fields = [f for _, f, _, _ in string.Formatter().parse(text) if f is not None]
        except ValueError as exc:
            loader.errors.append(w.error(f"{type_}: '{param}' is not text with {{key}} placeholders: {exc} "
                                         f"(write '{{{{' and '}}}}' for a brace)"))
            continue
        for f in fields:
            key = re.split(r"[.\[]", f, maxsplit=1)[0]
            if not key or key.isdigit():
                loader.errors.append(w.error(f"{type_}: '{{{f}}}' in '{param}' names no blackboard key "
                                             f"(write '{{KEY}}' with the key's name)"))
            elif key not in known:
                loader.errors.append(w.error(f"{type_}: '{{{f}}}' in '{param}' is blackboard key '{key}', "
                                             f"{_never_set(key, known)}"))
