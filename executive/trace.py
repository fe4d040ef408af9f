"""The run trace: one JSON object per line, written as the run goes.

Line types (documented in docs/trace.md):
  start  {type, version, mission, robot, seed, period_s, tick_every, simulated,
          nodes: [[name, class, parent, {type, params}]] (root.iterate() order: children first)}
  tick   {type, tick, t, nodes: {name: status} (changed only), feedback: {name: message} (changed
          only), bb: {key: value} (changed only), est: [x, y, theta], true: [x, y, theta] (simulation only),
          us: the raw ultrasonic reading, cm (when it changed)}
  event  {type, t, kind, ...}
  end    {type, t, status, reason, ticks, stats, errors, coverage}
         + success, objectives [{name, required, value, met, op, unit, text}], time_limit (version 4)
Each line is one unbuffered write, so a crash loses at most the current tick.
"""
from __future__ import annotations

import copy
import json
import math
import os
from json.encoder import encode_basestring, encode_basestring_ascii
from typing import Any

from .errors import OutputError

VERSION = 5  # 2: `feedback` in tick lines, each node's type and params, `errors` in the end line; 3: `coverage` in the end line;
# 4: `success`, `objectives` and `time_limit` in the end line; 5: `pose_est` and `pose_true` in the end line
_MISSING = object()
# a tick line with both poses and nothing else changed (most ticks), without and with its "us",
# formatted straight to bytes (%a of a number is its repr): one format call and no encode
_POSES_TICK = b'{"type":"tick","tick":%d,"t":%a,"est":[%.4f,%.4f,%.4f],"true":[%.4f,%.4f,%.4f]'
_POSES_TICK_END, _POSES_TICK_US = _POSES_TICK + b'}\n', _POSES_TICK + b',"us":%a}\n'


def _jsonable(value: Any) -> Any:
    if isinstance(value, float):
        return round(value, 4) if math.isfinite(value) else str(value)
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (str, int, bool)) or value is None:
        return value
    if hasattr(value, "as_dict"):
        return _jsonable(value.as_dict())
    if hasattr(value, "tolist"):
        return _jsonable(value.tolist())
    return repr(value)


def dumps(obj: dict) -> str:
    return json.dumps(_jsonable(obj), separators=(",", ":"), ensure_ascii=False)


class Trace:
    """Unbuffered: each line is one write() to the file, so it is on disk
    (in the OS) as soon as it is written and a crash loses at most the current tick.

    A write that fails (a full disk, a file too large) raises OutputError once:
    the file is cut back to its last whole line, and later writes do nothing
    (`error` says what happened; the run that owns the trace stops)."""

    def __init__(self, stream=None, path: str = ""):
        self.stream = stream
        self.path = path
        self.lines = 0
        self.size = 0   # bytes of whole lines written
        self.error: OutputError | None = None

    @classmethod
    def open(cls, path: str | None) -> "Trace":
        if not path:
            return cls(None)
        try:
            return cls(open(path, "wb", buffering=0), path)
        except OSError as exc:
            raise OutputError(f"{path}: cannot write the trace: {exc.strerror or exc}") from None

    def write(self, obj: dict) -> None:
        if self.stream is None:
            return
        self._put((dumps(obj) + "\n").encode("utf-8"))

    def _put(self, data: bytes) -> None:
        """One whole line, or none: a short write goes on; a failed one cuts the file back."""
        try:
            done = self.stream.write(data)   # all of it, nearly always
            if done != len(data):
                view = memoryview(data)[done or 0:]
                while view:
                    view = view[self.stream.write(view) or 0:]
        except OSError as exc:
            self._failed(exc)
        self.size += len(data)
        self.lines += 1

    def _failed(self, exc: OSError) -> None:
        stream, self.stream = self.stream, None
        try:
            os.ftruncate(stream.fileno(), self.size)  # no half line at the end
        except OSError:
            pass
        finally:
            try:
                stream.close()
            except OSError:
                pass
        self.error = OutputError(f"{self.path}: {exc.strerror or exc}; the run was stopped, the trace keeps "
                                 f"its first {self.lines} lines")
        raise self.error from None

    def write_tick(self, tick: int, t: float, nodes: dict, feedback: dict, bb: dict, est, true,
                   us: float | None = None) -> None:
        """The per-tick line, assembled by hand: json.dumps of the whole dict costs
        more than the rest of the executive's work in a tick."""
        if self.stream is None:
            return
        if not (nodes or feedback or bb) and est is not None and true is not None:  # most ticks: one format
            if us is None:
                self._put(_POSES_TICK_END % (tick, round(t, 6), *est, *true))
                return
            if math.isfinite(us):   # (an inf or nan "us" is written as a string, below)
                self._put(_POSES_TICK_US % (tick, round(t, 6), *est, *true, round(us, 2)))
                return
        parts = ['{"type":"tick","tick":%d,"t":%r' % (tick, round(t, 6))]
        if nodes:
            parts += [',"nodes":', _strings(nodes, encode_basestring_ascii)]
        if feedback:
            parts += [',"feedback":', _strings(feedback, encode_basestring)]
        if bb:
            parts += [',"bb":', dumps(bb)]
        if est is not None:  # poses to 1 µm and 0.0001°: plenty, and one format call
            parts.append(',"est":[%.4f,%.4f,%.4f]' % est)
        if true is not None:
            parts.append(',"true":[%.4f,%.4f,%.4f]' % true)
        if us is not None:   # the raw ultrasonic reading, written when it changed
            parts.append(',"us":%s' % (repr(round(us, 2)) if math.isfinite(us) else '"%s"' % us))
        parts.append("}\n")
        self._put("".join(parts).encode("utf-8"))

    def close(self) -> None:
        if self.stream is not None and not self.stream.closed:
            self.stream.close()


def _strings(d: dict, quote) -> str:
    """A {str: str} map as compact JSON, as json.dumps writes it but a few times faster
    (json.dumps with options builds an encoder on every call)."""
    return "{" + ",".join([quote(k) + ":" + quote(v if isinstance(v, str) else str(v))
                           for k, v in d.items()]) + "}"


_ATOMIC = (int, float, str, bool, type(None))


def kept_value(value: Any) -> Any:
    """What a change tracker keeps of a blackboard value to compare a later one with: the value
    itself when it cannot change in place (a number, a string), else a deep copy (a node may
    change a list, a dict or an object in place)."""
    return value if value.__class__ in _ATOMIC else copy.deepcopy(value)


def same_value(kept: Any, value: Any) -> bool:
    """Is `value` the value `kept` (from kept_value) was made of? An array is compared element
    by element; a value whose == raises counts as changed."""
    if kept is value:
        return True
    try:
        equal = kept == value
        return equal if equal.__class__ is bool else bool(equal.all())   # an array's == is one
    except Exception:
        return False


class ChangeTracker:
    """Which node statuses, feedback messages and blackboard values changed since the last tick."""

    def __init__(self, root, storage: dict):
        self.nodes = list(root.iterate())
        self.last_status = [None] * len(self.nodes)
        self.last_feedback = [""] * len(self.nodes)  # "": no message yet
        self.storage = storage
        self.last_bb: dict = {}

    def node_changes(self) -> tuple[dict, dict]:
        """({name: status}, {name: feedback message}) of the nodes where they changed."""
        status, feedback = {}, {}
        last_status, last_feedback = self.last_status, self.last_feedback
        nodes = self.nodes
        # most ticks change nothing: two list comparisons (each element `is`, then ==) say so
        if [n.status for n in nodes] == last_status and [n.feedback_message for n in nodes] == last_feedback:
            return status, feedback
        for i, node in enumerate(nodes):
            s = node.status
            if s is not last_status[i]:
                last_status[i] = s
                status[node.name] = s.name
            m = node.feedback_message
            if m is not last_feedback[i] and m != last_feedback[i]:
                last_feedback[i] = m
                feedback[node.name] = m
        return status, feedback

    def bb_changes(self) -> dict:
        """{key: value} of the keys whose value changed since the last call (None: removed).
        Each value is kept as kept_value keeps it and compared by same_value, so one a node
        changes in place is seen to change."""
        last = self.last_bb
        storage = self.storage
        try:  # most ticks: nothing changed, and one comparison in C says so (`is`, then ==, per key)
            if last == storage:   # each last value first, as below
                return {}
        except Exception:  # arrays and odd objects: key by key
            pass
        out = {}
        for k, v in storage.items():
            p = last.get(k, _MISSING)
            if p is not _MISSING and same_value(p, v):
                continue
            last[k] = kept_value(v)
            out[k.lstrip("/")] = v
        if len(last) != len(storage):   # every key of storage is in last now: some were removed
            for k in [k for k in last if k not in storage]:
                del last[k]
                out[k.lstrip("/")] = None
        return out

