"""Reading a run's trace (docs/trace.md) for the export: each line checked for the fields the
export uses, so that bad input is one line that says FILE:LINE:COL, never a traceback.

Versions 1 and later are read; fields the export does not know are ignored, so a trace that
gained fields (feedback, node parameters, the simulator's `field` event) reads the same."""
from __future__ import annotations

import json
import math
from typing import Iterator

STATUSES = ("SUCCESS", "FAILURE", "RUNNING", "INVALID")


class BadTrace(Exception):
    """A problem with the trace, as one line: where and what."""


def read_trace(path: str) -> Iterator[tuple[int, dict]]:
    """(line number, record) of every line of the trace, each checked (BadTrace if not)."""
    try:
        fh = open(path, "rb")
    except FileNotFoundError:
        raise BadTrace(f"{path}: no such file") from None
    except IsADirectoryError:
        raise BadTrace(f"{path}: is a directory, not a trace file") from None
    except OSError as exc:
        raise BadTrace(f"{path}: cannot read: {exc.strerror}") from None
    with fh:
        first = True
        for n, raw in enumerate(fh, start=1):
            if not raw.strip():
                continue
            rec = _parse(path, n, raw, first)
            if first and not (isinstance(rec, dict) and rec.get("type") == "start"):
                raise BadTrace(f"{path}:{n}:1: not an iStallion trace (its first line is not a `start` record)")
            first = False
            yield n, check_record(Checker(path, n), rec)
        if first:
            raise BadTrace(f"{path}: empty, not an iStallion trace")


def _parse(path: str, n: int, raw: bytes, first: bool):
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise BadTrace(f"{path}:{n}:{exc.start + 1}: not text (UTF-8): not an iStallion trace") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        if first:
            raise BadTrace(f"{path}:{n}:1: not an iStallion trace (its first line is not JSON)") from None
        if not raw.endswith(b"\n"):
            raise BadTrace(f"{path}:{n}:{exc.colno}: the last line is cut short (the run stopped while "
                           f"writing it); to export the lines before it: head -n -1 {path} > whole.jsonl") from None
        raise BadTrace(f"{path}:{n}:{exc.colno}: not JSON: {exc.msg}") from None


class Checker:
    """Checks the fields of one record; the first bad one raises BadTrace at FILE:LINE:1."""

    def __init__(self, path: str, line: int):
        self.path, self.line = path, line
        self.what = "record"

    def fail(self, message: str):
        raise BadTrace(f"{self.path}:{self.line}:1: {self.what}: {message}")

    def number(self, rec: dict, key: str, default=None, minimum=None):
        v = rec.get(key, default)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            self.fail(f"'{key}' must be a number, got {v!r}")
        if minimum is not None and v < minimum:
            self.fail(f"'{key}' must be at least {minimum}, got {v!r}")
        return v

    def vector(self, rec: dict, key: str, size: int, optional: bool = False):
        v = rec.get(key)
        if v is None and optional:
            return None
        if not (isinstance(v, list) and len(v) == size
                and all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v)):
            self.fail(f"'{key}' must be a list of {size} numbers, got {v!r}")
        return v

    def mapping(self, rec: dict, key: str) -> dict:
        v = rec.get(key, {})
        if not isinstance(v, dict):
            self.fail(f"'{key}' must be a map, got {v!r}")
        return v


def check_record(ck: Checker, rec) -> dict:
    if not isinstance(rec, dict) or not isinstance(rec.get("type"), str):
        ck.fail("not a trace record (a JSON object with a 'type')")
    kind = rec["type"]
    ck.what = f"{kind} line"
    if kind == "start":
        _check_start(ck, rec)
    elif kind == "tick":
        _check_tick(ck, rec)
    elif kind == "event":
        ck.number(rec, "t", minimum=0)
        if not isinstance(rec.get("kind"), str):
            ck.fail(f"'kind' must be a string, got {rec.get('kind')!r}")
        ck.what = f"{rec['kind']} event"
        EVENT_CHECKS.get(rec["kind"], lambda ck, rec: None)(ck, rec)
    elif kind == "end":
        ck.number(rec, "t", minimum=0)
        if rec.get("status") not in STATUSES:
            ck.fail(f"'status' must be one of {', '.join(STATUSES)}, got {rec.get('status')!r}")
    return rec


def _check_start(ck: Checker, rec: dict) -> None:
    v = rec.get("version")
    if isinstance(v, bool) or not isinstance(v, int) or v < 1:
        ck.fail(f"'version' must be a whole number from 1, got {v!r}")
    nodes = rec.get("nodes")
    if not isinstance(nodes, list) or not all(isinstance(n, list) and len(n) >= 3 and isinstance(n[0], str)
                                              for n in nodes):
        ck.fail("'nodes' must be a list of [name, class, parent, ...] entries")


def _check_tick(ck: Checker, rec: dict) -> None:
    tick = rec.get("tick")
    if isinstance(tick, bool) or not isinstance(tick, int):
        ck.fail(f"'tick' must be a whole number, got {tick!r}")
    ck.number(rec, "t", minimum=0)
    for name, status in ck.mapping(rec, "nodes").items():
        if status not in STATUSES:
            ck.fail(f"'nodes': the status of '{name}' must be one of {', '.join(STATUSES)}, got {status!r}")
    ck.mapping(rec, "feedback")
    ck.vector(rec, "est", 3, optional=True)
    ck.vector(rec, "true", 3, optional=True)


def _check_field(ck: Checker, rec: dict) -> None:
    ck.vector(rec, "size_cm", 2)
    ck.number(rec, "tile_cm", minimum=1e-6)
    ck.number(rec, "gridline_width_cm", default=0.0, minimum=0)
    corner = rec.get("start_corner")
    if corner not in (None, 0, 1, 2, 3) or isinstance(corner, bool):
        ck.fail(f"'start_corner' must be 0, 1, 2, 3 or null, got {corner!r}")
    for i, ob in enumerate(_items(ck, rec, "obstacles"), start=1):
        ck.what = f"field event, obstacle {i}"
        ck.vector(ob, "center", 2)
        if ob.get("kind") == "box":
            ck.vector(ob, "size_cm", 2)
            ck.number(ob, "angle_deg", default=0.0)
        elif ob.get("kind") == "cylinder":
            ck.number(ob, "radius_cm", minimum=0)
        else:
            ck.fail(f"'kind' must be box or cylinder, got {ob.get('kind')!r}")
    for i, tg in enumerate(_items(ck, rec, "targets"), start=1):
        ck.what = f"field event, target {i}"
        ck.vector(tg, "center", 2)
        ck.number(tg, "radius_cm", minimum=0)
    ck.what = "field event"
    ck.vector(rec, "launch_point", 2, optional=True)


def _items(ck: Checker, rec: dict, key: str) -> list:
    items = rec.get(key, [])
    if not isinstance(items, list) or not all(isinstance(x, dict) for x in items):
        ck.fail(f"'{key}' must be a list of maps, got {items!r}")
    return items


def _check_shot(ck: Checker, rec: dict) -> None:
    ck.vector(rec, "from", 2)
    ck.vector(rec, "landed", 2, optional=True)


EVENT_CHECKS = {"field": _check_field, "shot": _check_shot}
