"""Substitution rules (test doubles, as BT.CPP's substitution rules): a YAML file of rules
that replace nodes of a mission when it is loaded (docs/missions.md, "Substitution rules").

    substitutions:
      - name: localize                  # or  glob: "to the *"  or  type: fire
        with:
          test: {result: SUCCESS, after_s: 2, pose: truth, set: {localized: true}}
      - type: fire
        with:
          node: {log: {message: "would fire {balls} balls"}}

A rule matches nodes by name, by a glob on names, or by node type, and replaces each one
(a leaf, or a whole branch) with a test node or with another registered node. The node keeps
its name, so traces, coverage and reasons still say which node it stands for. Every
replacement is recorded (`Mission.substitutions`, the trace's start line)."""
from __future__ import annotations

import fnmatch
import math
from dataclasses import dataclass, replace

from py_trees.common import Status

from .behaviour import Behaviour
from .errors import SourceError, SourceErrors, sorted_errors
from .geometry import Pose
from .includes import not_a_mapping, unknown_top_keys
from .ports import Port, check_mapping, did_you_mean
from .yamlsrc import Where, load_file, plain, where_item, where_key, where_value

MATCHES = ("name", "glob", "type")
REPLACEMENTS = ("test", "node")
RESULTS = ("SUCCESS", "FAILURE", "RUNNING")


class TestNode(Behaviour):
    """What a `test:` substitution puts in a node's place: after `after_s` seconds of
    executive-clock time it writes `set` to the blackboard, sets the odometer's pose
    (`pose`: [x_cm, y_cm, θ_deg], or `truth`: the simulator's true pose, as a localizer
    would find it) and returns `result` (RUNNING: it never ends)."""

    TYPE = "test"
    DESCRIPTION = "a test double: a fixed result after a simulated delay, writing blackboard values"
    PORTS = (Port("result", "str", "SUCCESS", choices=RESULTS, description="what it returns", allow_ref=False),
             Port("after_s", "float", 0.0, min=0.0, unit="s", description="how long it runs first",
                  allow_ref=False),
             Port("set", "any", None, description="blackboard values it writes when it ends {key: value}",
                  allow_ref=False),
             Port("pose", "any", None, description="the odometer pose it sets: [x_cm, y_cm, theta_deg] "
                  "or truth", allow_ref=False),
             Port("corner", "int", None, min=0, max=3, description="with pose: the start corner it reports "
                  "localizing in (return_to_start needs it), e.g. ${start_corner}"),
             Port("message", "str", "", description="its feedback message", allow_ref=False))
    __test__ = False  # not a pytest test class

    def initialise(self) -> None:
        self.until = self.clock.now() + self.params["after_s"]
        self.feedback_message = self.params["message"] or "test node"

    def update(self) -> Status:
        left = self.until - self.clock.now()
        if left > 1e-9:
            self.feedback_message = f"{self.params['message'] or 'test node'}: {left:.2f} s left"
            return Status.RUNNING
        result = Status[self.params["result"]]
        if result == Status.RUNNING:
            return result
        from py_trees.blackboard import Blackboard

        for key, value in (self.params["set"] or {}).items():
            Blackboard.set("/" + key, value)
        if self.params["pose"] is not None and not self._set_pose():
            return Status.FAILURE
        self.feedback_message = self.params["message"] or f"test node: {result.name}"
        return result

    def _set_pose(self) -> bool:
        pose = self.params["pose"]
        if not self.robot.has("odometer"):
            self.feedback_message = "test node: no odometer to set the pose of"
            return False
        if pose == "truth":
            pose = self.robot.true_pose()
            if pose is None:
                self.feedback_message = "test node: pose: truth needs a simulated robot (no ground truth here)"
                return False
        else:
            pose = Pose(*pose)
        self.robot.set_pose(pose)
        self.robot.record_localization(pose, corner=self.param("corner"))
        return True


@dataclass(frozen=True)
class Rule:
    match: str          # name, glob or type
    pattern: str
    where: Where
    test: dict | None = None   # TestNode parameters, checked
    test_refs: dict | None = None  # its ${key} references (port name: Ref)
    node: object = None        # the replacement node's YAML (checked against the mission)
    node_where: Where | None = None

    def matches(self, spec, name: str) -> bool:
        """Whether the rule takes this node; `name` is its name in the built tree (`NAME #2`
        for the second node the file names NAME), which a rule may give as well as NAME."""
        if self.match == "name":
            return self.pattern in (spec.name, name)
        if self.match == "glob":
            return fnmatch.fnmatchcase(spec.name, self.pattern) or fnmatch.fnmatchcase(name, self.pattern)
        return spec.type == self.pattern

    def describe(self) -> str:
        return f"{self.match}: {self.pattern}"


def load_rules(path: str, registry=None) -> list[Rule]:
    """A substitution file, checked (with `registry`, each `node:` as a node on its own);
    raises SourceErrors with every problem."""
    try:
        doc = load_file(path)
    except SourceError as exc:
        raise SourceErrors([exc]) from None
    if not isinstance(doc, dict):
        raise SourceErrors([Where(path).error(f"substitution rules are a mapping with 'substitutions' "
                                              f"({not_a_mapping(doc)})")])
    errors = unknown_top_keys(doc, path, ("substitutions", "description"))
    items = doc.get("substitutions")
    if not isinstance(items, list) or not items:
        errors.append((where_value(doc, "substitutions", path) if "substitutions" in doc else Where(path))
                      .error("'substitutions' is a list of rules: - {name|glob|type: ..., with: ...}"))
        items = []
    rules = [rule for k, item in enumerate(items) if (rule := _rule(item, where_item(items, k, path), path,
                                                                     errors)) is not None]
    if registry is not None:
        from .mission import parse_node

        for rule in rules:
            if rule.node is not None:
                parse_node(rule.node, rule.node_where, registry, None, errors)
    if errors:
        raise SourceErrors(sorted_errors(errors))
    return rules


def _rule(item, w: Where, path: str, errors: list) -> Rule | None:
    if not isinstance(item, dict):
        errors.append(w.error("a rule is a mapping: {name|glob|type: ..., with: {test|node: ...}}"))
        return None
    bad = [k for k in item if k not in MATCHES + ("with",)]
    for k in bad:
        errors.append(where_key(item, k, path).error(
            f"unknown key '{k}' in a rule{did_you_mean(str(k), MATCHES + ('with',))} (known: name, glob, type, with)"))
    given = [k for k in MATCHES if k in item]
    if len(given) != 1:
        errors.append(w.error(f"a rule matches by exactly one of name, glob, type; got "
                              f"{', '.join(given) or 'none'}"))
        return None
    pattern = plain(item[given[0]])
    if not isinstance(pattern, str) or not pattern:
        errors.append(where_value(item, given[0], path).error(f"'{given[0]}' must be a non-empty text"))
        return None
    body = item.get("with")
    if not isinstance(body, dict) or len(body) != 1 or next(iter(body)) not in REPLACEMENTS:
        errors.append((where_value(item, "with", path) if "with" in item else w).error(
            "'with' is 'test: {result, after_s, set, pose, corner, message}' or 'node: {TYPE: {parameters}}'"))
        return None
    kind = next(iter(body))
    if kind == "node":
        return Rule(given[0], pattern, w, node=body["node"], node_where=where_value(body, "node", path))
    checked = _test_params(body["test"], where_value(body, "test", path), path, errors)
    return Rule(given[0], pattern, w, test=checked.values, test_refs=checked.refs) if checked else None


def _test_params(body, w: Where, path: str, errors: list):
    checked = check_mapping(body, TestNode.PORTS, path, "test", where=w)
    errors.extend(checked.errors)
    if checked.errors:
        return None
    values = checked.values
    if values["set"] is not None and not isinstance(values["set"], dict):
        errors.append(where_value(body, "set", path).error("'set' is a mapping of blackboard key: value"))
        return None
    pose = values["pose"]
    if pose is not None and pose != "truth" and not _is_pose(pose):
        errors.append(where_value(body, "pose", path).error(
            f"'pose' is [x_cm, y_cm, theta_deg] or truth, got {plain(pose)!r}"))
        return None
    return checked


def _is_pose(value) -> bool:
    return (isinstance(value, list) and len(value) == 3 and all(
        isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) for v in value))


def apply_rules(mission, rules: list[Rule], registry, source: str):
    """The mission with every rule applied (a new Mission; the tree's other nodes are shared);
    a rule that matches no node is an error at its line, with did-you-mean."""
    from .mission import NodeSpec, parse_node

    mission = replace(mission, requires=set(mission.requires), requires_at=dict(mission.requires_at))
    errors: list = []
    done: list[dict] = []
    names = mission.node_names()
    position = [0]   # where the visit is in `names` (depth first, as they are listed)

    def visit(spec: NodeSpec) -> NodeSpec:
        name = names[position[0]]
        for k, rule in enumerate(rules):
            if rule.matches(spec, name):
                position[0] += len(_specs(spec))   # the replaced node's own nodes are not visited
                done.append({"rule": k + 1, "match": rule.describe(), "node": name,
                             "with": "test" if rule.test is not None else _node_type(rule.node)})
                return _replacement(spec, rule, mission, registry, errors, parse_node, NodeSpec)
        position[0] += 1
        if spec.children:
            return replace(spec, children=[visit(c) for c in spec.children])
        return spec

    for rule in rules:
        _check_test_refs(rule, mission, errors)
    root = visit(mission.root)
    on_timeout = visit(mission.on_timeout) if mission.on_timeout is not None else None
    used = {d["rule"] for d in done}
    for k, rule in enumerate(rules):
        if k + 1 not in used:
            errors.append(rule.where.error(_unused(k, rule, rules, mission, names)))
    if errors:
        raise SourceErrors(sorted_errors(errors))
    return replace(mission, root=root, on_timeout=on_timeout,
                   substitutions=[{**d, "file": source} for d in done])


def _replacement(spec, rule: Rule, mission, registry, errors: list, parse_node, NodeSpec):
    if rule.test is not None:
        return NodeSpec("test", "leaf", spec.name, rule.where, dict(rule.test), dict(rule.test_refs), cls=TestNode)
    new = parse_node(rule.node, rule.node_where, registry, mission, errors)
    if new is None:
        return spec
    return new if _named(rule.node) else replace(new, name=spec.name)


def _check_test_refs(rule: Rule, mission, errors: list) -> None:
    known = set(mission.blackboard) | mission.writes
    for port, ref in (rule.test_refs or {}).items():
        if ref.key not in known:
            errors.append(rule.where.error(f"the test's '{port}' refers to blackboard key '{ref.key}', which "
                                           f"mission '{mission.name}' never sets{did_you_mean(ref.key, known)}"))


def _unused(k: int, rule: Rule, rules: list[Rule], mission, names: list[str]) -> str:
    """Why a rule replaced nothing: it matches no node, or only nodes an earlier rule took."""
    nodes = list(zip(_all_specs(mission), names))
    if any(rule.matches(s, n) for s, n in nodes):
        first = next(j for j, r in enumerate(rules) if any(r.matches(s, n) and rule.matches(s, n) for s, n in nodes))
        return f"rule {k + 1} ({rule.describe()}) matches only nodes rule {first + 1} already replaces"
    options = [s.type for s, _ in nodes] if rule.match == "type" else names
    return (f"rule {k + 1} ({rule.describe()}) matches no node of mission "
            f"'{mission.name}'{did_you_mean(rule.pattern, options)}")


def _specs(spec) -> list:
    return [spec] + [s for c in spec.children for s in _specs(c)]


def _all_specs(mission) -> list:
    """The mission's nodes, its time-limit fallback's too, depth first (as Mission.node_names)."""
    return _specs(mission.root) + (_specs(mission.on_timeout) if mission.on_timeout is not None else [])


def _node_type(raw) -> str:
    return next(iter(raw)) if isinstance(raw, dict) and len(raw) == 1 else str(plain(raw))


def _named(raw) -> bool:
    body = next(iter(raw.values())) if isinstance(raw, dict) and len(raw) == 1 else None
    return isinstance(body, dict) and "name" in body


def substitutions_file(path: str | None, mission, registry, shown: str | None = None):
    """`--substitute FILE` applied to a loaded mission (None: the mission as it is); `shown`:
    the file as the trace names it, when not `path` (a sweep's trial reads the absolute path
    and names the file as the command line gave it, as the trial's reproduce command does)."""
    if path is None:
        return mission
    return apply_rules(mission, load_rules(path), registry, shown or path)

