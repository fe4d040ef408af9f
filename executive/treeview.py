"""Pictures of a checked mission tree: text for a terminal, Graphviz for a
document. Each node shows its name, its type and the parameters it is
given; `${key}` references show as written. With a trace, the text
carries every node's status and feedback at one tick."""
from __future__ import annotations

import json
import os
import sys
from dataclasses import dataclass, field
from typing import Any

from .errors import IStallionError
from .mission import NodeSpec
from .trace import VERSION as TRACE_VERSION

# py_trees' own ascii symbols, so the picture reads like py_trees.display's
SYMBOLS = {"sequence": "{-}", "selector": "[o]", "parallel": "/_/", "subtree": "{-}"}
LEAF, DECORATOR = "-->", "-^-"
MAX_VALUE = 40   # characters of one parameter value before it is cut


def _value(v: Any) -> str:
    text = str(v) if not isinstance(v, str) else v
    if isinstance(v, (list, tuple)):
        text = "[" + ", ".join(f"{x:g}" if isinstance(x, float) else str(x) for x in v) + "]"
    elif isinstance(v, float):
        text = f"{v:g}"
    return text if len(text) <= MAX_VALUE else text[:MAX_VALUE - 1] + "…"


def params_text(spec: NodeSpec) -> str:
    """`key: value, …` of the parameters that differ from their declared defaults."""
    return ", ".join(f"{k}: {_value(v)}" for k, v in spec.given_params().items())


def _symbol(spec: NodeSpec) -> str:
    if spec.kind == "leaf":
        return LEAF
    if spec.kind == "decorator":
        return DECORATOR
    return SYMBOLS.get(spec.type, "{-}")


def _line(spec: NodeSpec, depth: int, name: str | None = None) -> str:
    """A node's line: indent, symbol, name, [type], {parameters}."""
    name = spec.name if name is None else name
    kind = f" [{spec.type}]" if spec.type != name else ""
    params = params_text(spec)
    return "    " * depth + f"{_symbol(spec)} {name}{kind}" + (f" {{{params}}}" if params else "")


def ascii_lines(spec: NodeSpec, depth: int = 0, names=None) -> list[str]:
    """One line a node, indented by depth: symbol, name, [type], {parameters}. `names`
    (an iterator of Mission.node_names()) gives each node its name in the built tree."""
    out = [_line(spec, depth, next(names, None) if names is not None else None)]
    for child in spec.children:
        out += ascii_lines(child, depth + 1, names)
    return out


def mission_lines(mission, names=None) -> list[str]:
    """What a run must achieve besides the tree's SUCCESS: the objectives, the time limit and
    what runs when it is up (docs/missions.md, "Objectives" and "Time limit")."""
    out = []
    for o in mission.objectives:
        kind = o.kind
        unit = f" {kind.bound.unit}" if kind.bound.unit else ""
        out.append(f"objective {o.name} {kind.op} {_value(o.bound)}{unit}")
    if mission.time_limit_s is not None:
        then = "the mission fails" if mission.on_timeout is None else "it runs:"
        out.append(f"time limit: {mission.time_limit_s:g} s; when it is up the running branch stops and {then}")
        if mission.on_timeout is not None:
            out += ascii_lines(mission.on_timeout, 1, names)
    return out


def dot_graph(spec: NodeSpec, title: str = "", names=None):
    """A pydot graph of the tree, top-down, composites as boxes, leaves as ellipses."""
    import pydot

    graph = pydot.Dot(graph_type="digraph", rankdir="TB", ordering="out", label=title, labelloc="t")
    graph.set_node_defaults(fontname="Helvetica", fontsize="10")

    made: list[str] = []

    def add(node: NodeSpec, parent: str | None) -> None:
        name = f"n{len(made)}"
        made.append(name)
        shown = (next(names, None) if names is not None else None) or node.name
        label = shown if node.type == shown else f"{shown}\\n[{node.type}]"
        params = params_text(node)
        if params:
            label += "\\n" + params.replace(", ", "\\n")
        shape = "ellipse" if node.kind == "leaf" else ("octagon" if node.kind == "decorator" else "box")
        graph.add_node(pydot.Node(name, label=_escape(label), shape=shape))
        if parent is not None:
            graph.add_edge(pydot.Edge(parent, name))
        for child in node.children:
            add(child, name)

    add(spec, None)
    return graph


def _escape(label: str) -> str:
    return '"' + label.replace('"', '\\"') + '"'


# ---- the tree at one tick of a trace (`istallion show MISSION --trace TRACE --tick N`)

COLOURS = {"RUNNING": "33", "SUCCESS": "32", "FAILURE": "31", "INVALID": "2"}  # amber, green, red, dim


@dataclass
class TraceState:
    """A trace folded to one tick: the start line, the statuses and feedback messages then."""
    path: str
    start: dict
    tick: int
    ticks: int                 # the last tick in the trace
    t: float = 0.0
    status: dict = field(default_factory=dict)
    feedback: dict = field(default_factory=dict)
    end: dict | None = None


def _records(path: str):
    """(line number, record) of the trace's JSON lines: the first whatever it is (_start_line checks
    it), then the mappings; a line that is not JSON is skipped, said on stderr."""
    if os.path.isdir(path):
        raise IStallionError(f"{path}: a folder; give its trace, e.g. {os.path.join(path, 'trace.jsonl')}")
    try:
        fh = open(path, "rb")
    except FileNotFoundError:
        raise IStallionError(f"{path}: no such file") from None
    except OSError as exc:
        raise IStallionError(f"{path}: cannot read: {exc.strerror or exc}") from None
    with fh:
        first = True
        for number, raw in enumerate(fh, 1):
            if not raw.strip():
                continue
            try:  # a byte that is not UTF-8 (a damaged file) is a line like any other that is not JSON
                rec = json.loads(raw.decode("utf-8"))
            except ValueError as exc:
                if first:
                    raise IStallionError(f"{path}:{number}: not an iStallion trace: not JSON ({exc})") from None
                print(f"istallion: warning: {path}:{number}: not JSON ({exc}); line skipped", file=sys.stderr)
                continue
            if first or isinstance(rec, dict):
                yield number, rec
            first = False


def _tick_line(path: str, number: int, rec: dict) -> bool:
    """A tick line `fold_trace` can use: a whole tick number, a numeric time, maps of names; else a warning."""
    ok = (isinstance(rec.get("t", 0), (int, float)) and not isinstance(rec.get("t", 0), bool)
          and all(isinstance(rec.get(k) or {}, dict) for k in ("nodes", "feedback")))
    if not ok:
        print(f"istallion: warning: {path}:{number}: not a tick line of this format; line skipped", file=sys.stderr)
    return ok


def _start_line(path: str, number: int, rec) -> dict:
    if not isinstance(rec, dict) or rec.get("type") != "start" or not isinstance(rec.get("nodes"), list):
        raise IStallionError(f"{path}:{number}: not an iStallion trace: the first line is not a start line")
    version = rec.get("version", 1)
    if not isinstance(version, int) or version > TRACE_VERSION:
        raise IStallionError(f"{path}:{number}: trace format version {version} is newer than this istallion "
                             f"reads ({TRACE_VERSION}): update istallion")
    return rec


def fold_trace(path: str, tick: int | None = None) -> TraceState:
    """The trace's state after tick `tick` (None: the last), as docs/trace.md folds it."""
    records = _records(path)
    first = next(records, None)
    if first is None:
        raise IStallionError(f"{path}: not an iStallion trace: the file is empty")
    state = TraceState(path, _start_line(path, *first), 0, 0)
    steps = []
    for number, rec in records:
        if rec.get("type") == "tick" and isinstance(rec.get("tick"), int) and _tick_line(path, number, rec):
            steps.append(rec)
        elif rec.get("type") == "end":
            state.end = rec
    state.ticks = steps[-1]["tick"] if steps else 0
    state.tick = state.ticks if tick is None else tick
    if not 0 <= state.tick <= state.ticks:
        raise IStallionError(f"{path}: tick {state.tick} is out of range: the trace has ticks 0 to {state.ticks}")
    for rec in steps:
        if rec["tick"] > state.tick:
            break
        state.t = rec.get("t", state.t)
        state.status.update(rec.get("nodes") or {})
        state.feedback.update(rec.get("feedback") or {})
    return state


def check_trace_matches(state: TraceState, root, mission_path: str, substituted: bool = False) -> None:
    """The trace's nodes are the built tree's, in `root.iterate()` order (the start line's): or one line why not."""
    built = [n.name for n in root.iterate()]
    traced = [str(n[0]) if isinstance(n, list) and n else "?" for n in state.start["nodes"]]
    if built == traced:
        return
    i = next((i for i, (a, b) in enumerate(zip(traced, built)) if a != b), min(len(built), len(traced)))
    a = f"'{traced[i]}'" if i < len(traced) else "missing"
    b = f"'{built[i]}'" if i < len(built) else "missing"
    subs = state.start.get("substitutions")
    files = sorted({str(x.get("file")) for x in subs if isinstance(x, dict) and x.get("file")}) \
        if isinstance(subs, list) else []
    hint = (f" (the run replaced nodes with --substitute {', '.join(files)}: give it to show too)"
            if files and not substituted else "")
    raise IStallionError(f"{state.path}: a trace of mission '{state.start.get('mission', '?')}' ({len(traced)} "
                         f"nodes), not of {mission_path} ({len(built)} nodes): node {i} is {a} in the trace, "
                         f"{b} in the mission{hint}")


def status_mark(status: str, colour: bool) -> str:
    """`[SUCCESS]`; on a terminal a coloured dot and the status."""
    if not colour:
        return f"[{status}]"
    return f"\033[{COLOURS.get(status, '0')}m● {status}\033[0m"


def status_lines(root, state: TraceState, colour: bool = False) -> list[str]:
    """The built tree, depth first from the root, each line with its node's status and latest feedback."""
    out = []

    def walk(node, depth: int) -> None:
        spec = getattr(node, "spec", None)
        line = _line(spec, depth, node.name) if spec is not None else "    " * depth + f"{LEAF} {node.name}"
        line += "  " + status_mark(str(state.status.get(node.name, "INVALID")), colour)
        message = " ".join(str(state.feedback.get(node.name) or "").split())
        out.append(line + (f" — {message}" if message else ""))
        for child in node.children:
            walk(child, depth + 1)

    walk(root, 0)
    return out


def trace_header(state: TraceState) -> str:
    """`MISSION: tick N of LAST (t S s)`, and how the run ended when N is its last tick."""
    text = f"{state.start.get('mission', '?')}: tick {state.tick} of {state.ticks} (t {state.t:g} s)"
    if state.end is not None and state.tick == state.ticks:
        text += f"; ended {state.end.get('status', '?')}: {state.end.get('reason', '')}"
    return text
