"""A trace folded into states: what the monitor knows of a run (docs/monitor.md).

The model reads the records of `trace.jsonl` (docs/trace.md) one line at a
time, as a replay reads a finished file and a live view reads a growing one,
and answers "what was the state at tick N" (node statuses and feedback, the
blackboard, the poses) from a snapshot taken every K ticks plus at most K-1
tick lines after it, so any tick is cheap.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field

SUPPORTED_VERSIONS = (1, 2, 3, 4, 5)
SNAPSHOT_EVERY = 50


class TraceError(Exception):
    """A file that cannot be read as a trace: one line that says where and what."""


@dataclass
class Node:
    """One node of the tree, as the start line gives it; `id` is its index there."""
    id: int
    name: str
    cls: str
    parent: str | None
    type: str
    params: dict = field(default_factory=dict)


def _node(i: int, entry) -> Node:
    name, cls, parent = entry[0], entry[1], entry[2]
    extra = entry[3] if len(entry) > 3 and isinstance(entry[3], dict) else {}
    params = extra.get("params") if isinstance(extra.get("params"), dict) else {}
    return Node(i, str(name), str(cls), parent, str(extra.get("type") or cls), params)


def _pose(p):
    if not isinstance(p, (list, tuple)) or len(p) < 3:
        return None
    return {"x_cm": p[0], "y_cm": p[1], "theta_deg": p[2]}


class TraceModel:
    """The records of one trace, in file order, and their fold.

    `lines` keeps the JSON text of every record accepted (what the page is
    sent); `ticks` the tick records; `events` the events, each with the tick
    it belongs to (the first tick line after it; one after the last tick line
    belongs to the last tick); `end` the end record once read."""

    def __init__(self, source: str = "trace", snapshot_every: int = SNAPSHOT_EVERY):
        self.source = source
        self.k = max(1, int(snapshot_every))
        self.start: dict | None = None
        self.nodes: list[Node] = []
        self.index: dict[str, int] = {}
        self.lines: list[str] = []
        self.ticks: list[dict] = []
        self.events: list[dict] = []
        self.end: dict | None = None
        self.warnings: list[str] = []
        self.snapshots: list[tuple] = []
        self._status: list[str] = []
        self._feedback: list = []
        self._bb: dict = {}

    @property
    def tick_count(self) -> int:
        return len(self.ticks)

    # -- reading ---------------------------------------------------------------
    def feed(self, text: str, lineno: int) -> bool:
        """One line of the file; True when it was a record (kept in `lines`)."""
        text = text.strip()
        if not text:
            return False
        try:
            rec = json.loads(text)
        except ValueError as exc:
            return self._bad(lineno, f"not JSON ({getattr(exc, 'msg', exc)})")
        if not isinstance(rec, dict) or not isinstance(rec.get("type"), str):
            return self._bad(lineno, "not a trace record (no \"type\")")
        if self.start is None:
            self._on_start(rec, lineno)
        elif self.end is not None:
            self.warnings.append(f"{self.source}:{lineno}: a record after the end line; ignored")
            return False
        elif not self._dispatch(rec, lineno):
            return False
        self.lines.append(text)
        return True

    def _bad(self, lineno: int, what: str) -> bool:
        if self.start is None:
            raise TraceError(f"{self.source}:{lineno}: not an iStallion trace: {what}")
        self.warnings.append(f"{self.source}:{lineno}: {what}; line skipped")
        return False

    def _on_start(self, rec: dict, lineno: int) -> None:
        if rec["type"] != "start":
            raise TraceError(f"{self.source}:{lineno}: not an iStallion trace: the first line is not a start "
                             f"line (it is a {rec['type']!r} record)")
        version = rec.get("version", 1)
        if not isinstance(version, int) or version > max(SUPPORTED_VERSIONS):
            raise TraceError(f"{self.source}:{lineno}: trace format version {version} is newer than this "
                             f"monitor reads (versions {SUPPORTED_VERSIONS[0]} to {SUPPORTED_VERSIONS[-1]}); "
                             "update istallion")
        nodes = rec.get("nodes")
        if not isinstance(nodes, list) or not all(isinstance(n, list) and len(n) >= 3 for n in nodes):
            raise TraceError(f"{self.source}:{lineno}: the start line's \"nodes\" is not a list of "
                             "[name, class, parent]")
        self.start = rec
        self.nodes = [_node(i, n) for i, n in enumerate(nodes)]
        self.index = {n.name: n.id for n in self.nodes}
        self._status = ["INVALID"] * len(self.nodes)
        self._feedback = [None] * len(self.nodes)
        self.snapshots = [self._snapshot()]

    def _dispatch(self, rec: dict, lineno: int) -> bool:
        kind = rec["type"]
        if kind == "tick":
            return self._on_tick(rec, lineno)
        if kind == "event":
            self.events.append({**rec, "tick": len(self.ticks) + 1})
        elif kind == "end":
            self.end = rec
            last = len(self.ticks)
            for ev in self.events:
                ev["tick"] = min(ev["tick"], last)
        else:
            self.warnings.append(f"{self.source}:{lineno}: unknown record type {kind!r}; kept")
        return True

    def _on_tick(self, rec: dict, lineno: int) -> bool:
        if rec.get("tick") != len(self.ticks) + 1:
            self.warnings.append(f"{self.source}:{lineno}: tick {rec.get('tick')!r} after tick "
                                 f"{len(self.ticks)}; line skipped")
            return False
        self.ticks.append(rec)
        self._apply(rec, self._status, self._feedback, self._bb)
        if len(self.ticks) % self.k == 0:
            self.snapshots.append(self._snapshot())
        return True

    def _apply(self, rec: dict, status: list, feedback: list, bb: dict) -> None:
        index = self.index
        for name, s in (rec.get("nodes") or {}).items():
            i = index.get(name)
            if i is not None:
                status[i] = s
        for name, msg in (rec.get("feedback") or {}).items():
            i = index.get(name)
            if i is not None:
                feedback[i] = msg
        for key, value in (rec.get("bb") or {}).items():
            if value is None:
                bb.pop(key, None)
            else:
                bb[key] = value

    def _snapshot(self) -> tuple:
        return list(self._status), list(self._feedback), dict(self._bb)

    # -- folding ---------------------------------------------------------------
    def clamp(self, tick: int) -> int:
        return max(0, min(int(tick), len(self.ticks)))

    def ticks_applied_for(self, tick: int) -> int:
        """How many tick lines folding `tick` applies after its snapshot."""
        tick = self.clamp(tick)
        return tick - (tick // self.k) * self.k

    def state(self, tick: int) -> dict:
        """The state after tick `tick` (0: before the first tick), clamped to the ticks read."""
        tick = self.clamp(tick)
        base = tick // self.k
        status, feedback, bb = self.snapshots[base]
        status, feedback, bb = list(status), list(feedback), dict(bb)
        for rec in self.ticks[base * self.k:tick]:
            self._apply(rec, status, feedback, bb)
        rec = self.ticks[tick - 1] if tick else {}
        return {"tick": tick, "t": rec.get("t", 0.0), "ticks": len(self.ticks), "ended": self.end is not None,
                "nodes": [{"id": n.id, "name": n.name, "status": status[n.id], "feedback": feedback[n.id]}
                          for n in self.nodes],
                "est": _pose(rec.get("est")), "true": _pose(rec.get("true")),
                "bb": bb, "changed": sorted((rec.get("bb") or {}).keys())}


def load_trace(path: str, snapshot_every: int = SNAPSHOT_EVERY) -> TraceModel:
    """A whole trace file, read now."""
    model = TraceModel(path, snapshot_every)
    try:
        fh = open(path, "rb")
    except FileNotFoundError:
        raise TraceError(f"{path}: no such file") from None
    except OSError as exc:
        raise TraceError(f"{path}: cannot read: {exc.strerror or exc}") from None
    with fh:
        for lineno, raw in enumerate(fh, 1):
            model.feed(raw.decode("utf-8", errors="replace"), lineno)
    if model.start is None:
        raise TraceError(f"{path}: an empty file, not a trace yet")
    return model
