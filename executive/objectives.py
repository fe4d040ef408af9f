"""What a run must achieve beyond its tree's SUCCESS: the mission's objectives,
and its time limit with a fallback (docs/missions.md, "Objectives and the
time limit").

A mission's `objectives:` maps each kind to its bound (`hits: {at_least:
"${balls}"}`, `back_home: {within_cm: 10}`, ...). `judge()` is a pure
function: the facts of one finished run in, one result per objective out
(`{name, required, value, met, text}`). An objective that needs the ground
truth is `met: None` (unknown) when the run had none (a real robot), never
True.

`time_limit_s:` wraps the mission's tree in a `TimeLimit` over the executive
clock; with `on_timeout:` a py_trees Selector runs that subtree once the limit
has stopped the mission (`wrap_time_limit`).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import py_trees
from py_trees.common import Status

from .geometry import TILE_CM, Pose, corner_transform
from .nodes import ClockDecorator
from .ports import Port, PortError, Ref


@dataclass(frozen=True)
class Kind:
    """One kind of objective: its bound (a port), whether it needs the ground truth."""

    name: str
    bound: Port
    op: str            # "≥" or "≤": how the value must compare with the bound
    truth: bool        # needs the ground truth (a simulation)
    description: str


def _bound(name: str, type_: str, unit: str, description: str) -> Port:
    return Port(name, type_, unit=unit, description=description, min=0)


KINDS: dict[str, Kind] = {k.name: k for k in (
    Kind("hits", _bound("at_least", "int", "", "hits on the target needed (e.g. \"${balls}\": every ball)"),
         "≥", True, "hits on the target (the simulator's count)"),
    Kind("back_home", _bound("within_cm", "float", "cm", "how far from the start corner's crossing the "
                                                          "robot may end"),
         "≤", True, "the true end pose's distance to the start corner's gridline crossing (T, T from its "
                    "walls: where localize ends and return_to_start goes)"),
    Kind("time", _bound("within_s", "float", "s", "executive-clock seconds the mission may take"),
         "≤", False, "when the mission's tree ended; a run whose time limit ran out never meets it"),
    Kind("collisions", _bound("at_most", "int", "", "collisions allowed"),
         "≤", True, "collisions with obstacles and walls (the simulator's count)"),
    Kind("pose_error", _bound("within_cm", "float", "cm", "how far the final estimate may be from the truth"),
         "≤", True, "the distance between the odometer's final pose and the true pose"),
)}


@dataclass(frozen=True)
class Objective:
    """A checked objective: its kind and its bound (a number, or a Ref read at the end)."""

    name: str
    bound: Any

    @property
    def kind(self) -> Kind:
        return KINDS[self.name]


@dataclass
class Facts:
    """What a finished run knows, for judging. Poses are dicts (x_cm, y_cm, theta_deg)."""

    truth: bool                      # the run had a ground truth (a simulator)
    end_s: float                     # executive-clock time at the end
    stats: dict = field(default_factory=dict)
    pose_true: dict | None = None
    pose_est: dict | None = None
    home: tuple | None = None        # (x_cm, y_cm) of the start corner's crossing, when known
    blackboard: dict = field(default_factory=dict)
    limit: dict | None = None        # {limit_s, hit, at_s, ...} when the mission has a time limit
    tree_ended: bool = True          # False when the run was stopped (Ctrl-C, --max-time) with the tree running


def home_point(corner, field_size, tile_cm: float = TILE_CM) -> tuple | None:
    """The start corner's gridline crossing (T, T from its walls), cm; None when unknown."""
    try:
        size = (int(field_size[0]), int(field_size[1]))
        p = corner_transform(int(corner), size, float(tile_cm))(Pose(tile_cm, tile_cm, 0.0))
    except (TypeError, ValueError, IndexError, KeyError):
        return None
    return round(p.x_cm, 4), round(p.y_cm, 4)


def judge(objectives: list[Objective], facts: Facts) -> list[dict]:
    """One result per objective, in order: {name, required, value, met, text}."""
    return [_judge_one(o, facts) for o in objectives]


def _judge_one(o: Objective, facts: Facts) -> dict:
    kind = o.kind
    required, why = _required(o, facts.blackboard)
    out = {"name": o.name, "required": required, "op": kind.op, "unit": kind.bound.unit, "value": None,
           "met": None}
    if why:
        return {**out, "text": f"{o.name}: unknown ({why})"}
    if kind.truth and not facts.truth:
        return {**out, "text": f"{o.name}: unknown (no ground truth on a real robot)"}
    value, detail = _MEASURE[o.name](facts)
    if value is None:
        return {**out, "text": f"{o.name}: unknown ({detail})"}
    met = value >= required if kind.op == "≥" else value <= required   # the measured value, not the shown one
    if o.name in _SHOWN_DIGITS:
        value = round(value, _SHOWN_DIGITS[o.name])
    if o.name == "time" and (facts.limit or {}).get("hit"):
        met = False
    unit = f" {kind.bound.unit}" if kind.bound.unit else ""
    bound = f"{'at least' if kind.op == '≥' else 'at most'} {required:g}{unit}"
    return {**out, "value": value, "met": bool(met), "text": f"{o.name}: {detail}, required {bound}"}


def _required(o: Objective, blackboard: dict) -> tuple[Any, str]:
    """The bound as a number, or (None, why not) when a reference cannot be read."""
    if not isinstance(o.bound, Ref):
        return o.bound, ""
    if o.bound.key not in blackboard or blackboard[o.bound.key] is None:
        return None, f"'{o.bound.key}' is not set"
    try:
        return o.kind.bound.coerce(blackboard[o.bound.key]), ""
    except PortError as exc:
        return None, f"'{o.bound.key}': {exc}"


def _hits(f: Facts):
    if "hits" not in f.stats:
        return None, "the driver counts no hits"
    return int(f.stats["hits"]), f"{f.stats['hits']} hit(s) of {f.stats.get('shots', 0)} shot(s)"


def _collisions(f: Facts):
    if "collisions" not in f.stats:
        return None, "the driver counts no collisions"
    return int(f.stats["collisions"]), f"{f.stats['collisions']} collision(s)"


def _back_home(f: Facts):
    if f.home is None or not f.pose_true:
        return None, "the start corner is not known" if f.home is None else "no true pose"
    d = Pose(**f.pose_true).distance_to(Pose(*f.home))
    return d, f"ended {d:.1f} cm from the start corner's crossing"


def _pose_error(f: Facts):
    if not f.pose_true or not f.pose_est:
        return None, "no pose estimate" if f.pose_true else "no true pose"
    d = Pose(**f.pose_true).distance_to(Pose(**f.pose_est))
    return d, f"the estimate ended {d:.1f} cm from the truth"


def _time(f: Facts):
    if not f.tree_ended:
        return None, f"the run was stopped at {f.end_s:.1f} s, before the tree ended"
    limit = f.limit or {}
    if limit.get("hit"):   # the value is still when the tree ended: its on_timeout ran past the limit
        return f.end_s, (f"the time limit of {limit['limit_s']:g} s ran out at {float(limit['at_s']):.1f} s, "
                                   f"the tree ended at {f.end_s:.1f} s")
    return f.end_s, f"ended at {f.end_s:.1f} s"


# the judged value is recorded rounded (cm to 0.01, s to 0.001); it is compared with its bound unrounded
_SHOWN_DIGITS = {"back_home": 2, "pose_error": 2, "time": 3}
_MEASURE = {"hits": _hits, "collisions": _collisions, "back_home": _back_home, "pose_error": _pose_error,
            "time": _time}
assert set(_MEASURE) == set(KINDS)


def unmet(results: list[dict]) -> list[dict]:
    """The results known to be unmet (met False), in order."""
    return [r for r in results if r["met"] is False]


def unmet_reason(results: list[dict]) -> str:
    """`objectives not met: hits: 0 hit(s) of 5 shot(s), required at least 5; ...`, or ''."""
    bad = unmet(results)
    return "objectives not met: " + "; ".join(r["text"] for r in bad) if bad else ""


def verdict(tree_succeeded: bool, tree_reason: str, results: list[dict]) -> tuple[bool, str]:
    """A run's (success, reason): the tree's SUCCESS and no objective known to be unmet; a
    tree that succeeded with objectives unmet says which (`…, but objectives not met: …`)."""
    why = unmet_reason(results)
    if tree_succeeded and why:
        return False, f"{tree_reason}, but {why}"
    return tree_succeeded, tree_reason


def with_defaults(objectives: list[Objective], *, pose_error_cm: float | None = None,
                  default_pose_error_cm: float | None = None, min_hits: int | None = None) -> list[Objective]:
    """A sweep's objectives: the mission's, `pose_error_cm` / `min_hits` replacing (or adding)
    theirs when given, `default_pose_error_cm` added only where the mission has no pose_error."""
    out = list(objectives)
    names = [o.name for o in out]
    for name, given, default in (("pose_error", pose_error_cm, default_pose_error_cm), ("hits", min_hits, None)):
        if given is not None:
            out = [o for o in out if o.name != name] + [Objective(name, given)]
        elif default is not None and name not in names:
            out.append(Objective(name, default))
    return out


# -- the time limit -------------------------------------------------------------------------

class TimeLimit(ClockDecorator):
    """The mission's time limit on the executive clock: when its child still runs after
    `limit_s`, the running branch is stopped (its terminate() runs), every motor is told to
    stop, a `time_limit` event is written, and it fails. (py_trees' Timeout reads the wall
    clock; this reads `robot.clock`.)"""

    def __init__(self, name: str, child, limit_s: float, fallback: str | None = None):
        super().__init__(name=name, child=child)
        self.limit_s = limit_s
        self.fallback = fallback   # the on_timeout subtree's name, for the event
        self.started_at: float | None = None
        self.hit_at: float | None = None
        self.running: str | None = None   # the node that was running when the limit ran out

    def initialise(self) -> None:
        if self.started_at is None:   # the limit counts from the mission's first tick, once
            self.started_at = self.clock.now()
        self.feedback_message = ""

    def update(self) -> Status:
        now = self.clock.now()
        if self.decorated.status == Status.RUNNING and now - self.started_at >= self.limit_s:
            tip = self.decorated.tip()
            self.running = tip.name if tip is not None else None
            self.hit_at = now
            self.decorated.stop(Status.INVALID)
            self.feedback_message = (f"the mission's time limit of {self.limit_s:g} s ran out at {now:.1f} s"
                                     + (f" while '{self.running}' was running" if self.running else ""))
            if self.robot is not None:
                self.robot.stop_motors()
                self.robot.event("time_limit", limit_s=self.limit_s, at_s=round(now, 6), running=self.running,
                                 fallback=self.fallback)
            return Status.FAILURE
        return self.decorated.status

    def record(self) -> dict:
        """What the summary and the trace's end line say of it."""
        out = {"limit_s": self.limit_s, "hit": self.hit_at is not None,
               "at_s": round(self.hit_at, 6) if self.hit_at is not None else None}
        if self.hit_at is not None:
            out["running"] = self.running
            out["fallback"] = self.fallback
        return out


class _LimitRanOut(py_trees.behaviour.Behaviour):
    """Success once the time limit has stopped the mission, failure otherwise: the
    on_timeout branch runs only then."""

    def __init__(self, name: str, limit: TimeLimit):
        super().__init__(name=name)
        self.limit = limit

    def update(self) -> Status:
        return Status.SUCCESS if self.limit.hit_at is not None else Status.FAILURE


def wrap_time_limit(name: str, root, limit_s: float, fallback=None):
    """The built mission under its time limit. Without a fallback: TimeLimit(root). With one:
    a Selector of TimeLimit(root) and a Sequence [limit ran out?, fallback]. The returned
    node's `mission_root`, `time_limit` and `on_timeout` name the parts (the runner's reason)."""
    limit = TimeLimit("time limit", root, limit_s, fallback.name if fallback is not None else None)
    top = limit
    if fallback is not None:
        branch = py_trees.composites.Sequence(name="on timeout", memory=True,
                                              children=[_LimitRanOut("time limit ran out?", limit), fallback])
        top = py_trees.composites.Selector(name=f"{name} within its time limit", memory=True,
                                           children=[limit, branch])
    top.mission_root, top.time_limit, top.on_timeout = root, limit, fallback
    return top


def time_limit_of(root) -> TimeLimit | None:
    """The TimeLimit `wrap_time_limit` put over a built tree, or None."""
    return getattr(root, "time_limit", None)
