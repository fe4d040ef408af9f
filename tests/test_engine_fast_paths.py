"""The engine's per-cycle shortcuts give what the general code gives (issue 17: exact savings only):
the blackboard change tracker, the tick line's one-format path, the coverage counter's one loop
and Robot.pose. Each is compared with a reference (the code before the shortcut) on seeded
random cases."""
from __future__ import annotations

import copy
import io
import math
import random

import numpy as np
import pytest
from py_trees.common import Status

from executive.coverage import CoverageVisitor
from executive.robot import MissingModule, Robot
from executive.trace import ChangeTracker, Trace, dumps, kept_value, same_value
from executive.clock import SimClock



class _ReferenceTracker:
    """ChangeTracker.bb_changes's rule written plainly, key by key (no whole-dict comparison):
    each value kept as kept_value keeps it, compared by same_value."""

    def __init__(self, storage):
        self.storage, self.last_bb = storage, {}

    def bb_changes(self) -> dict:
        out, last = {}, self.last_bb
        for k, v in self.storage.items():
            if k not in last or not same_value(last[k], v):
                last[k] = kept_value(v)
                out[k.lstrip("/")] = v
        for k in [k for k in last if k not in self.storage]:
            del last[k]
            out[k.lstrip("/")] = None
        return out


class _Root:
    def iterate(self):
        return iter(())


def _value(rng: random.Random):
    kind = rng.randrange(8)
    if kind == 0:
        return rng.randrange(3)
    if kind == 1:
        return rng.choice([0.5, 1.0, math.nan, math.inf])
    if kind == 2:
        return [rng.randrange(3), rng.randrange(3)]
    if kind == 3:
        return {"a": rng.randrange(2)}
    if kind == 4:
        return (rng.randrange(2), [rng.randrange(2)])
    if kind == 5:
        return np.array([rng.randrange(2), 1])
    if kind == 6:
        return rng.choice(["x", "y", None, True])
    return [[rng.randrange(2)], {"b": [rng.randrange(2)]}]


def _mutate(rng: random.Random, storage: dict) -> None:
    """A tick's writes: new values, the same value again, in-place changes, removals."""
    for _ in range(rng.randrange(4)):
        key = "/k%d" % rng.randrange(6)
        op = rng.randrange(6)
        if op == 0 and key in storage:
            del storage[key]
        elif op == 1 and isinstance(storage.get(key), list) and storage[key]:
            storage[key][0] = rng.randrange(3)           # in place
        elif op == 2 and isinstance(storage.get(key), dict):
            storage[key]["a"] = rng.randrange(2)        # in place
        elif op == 3 and key in storage:
            storage[key] = copy.copy(storage[key])       # an equal copy
        else:
            storage[key] = _value(rng)


@pytest.mark.parametrize("seed", range(40))
def test_bb_changes_as_the_plain_rule(seed):
    rng = random.Random(seed)
    storage_new, storage_old = {}, {}
    new, old = ChangeTracker(_Root(), storage_new), _ReferenceTracker(storage_old)
    for _ in range(60):
        _mutate(random.Random(rng.random()), storage_new)
        storage_old.clear()
        storage_old.update(storage_new)   # the same objects in both
        assert dumps(new.bb_changes()) == dumps(old.bb_changes())


def _old_write_tick(tick, t, est, true, us) -> str:
    """Trace.write_tick's general path (every line with changes takes it), with no changes."""
    parts = ['{"type":"tick","tick":%d,"t":%r' % (tick, round(t, 6))]
    if est is not None:
        parts.append(',"est":[%.4f,%.4f,%.4f]' % est)
    if true is not None:
        parts.append(',"true":[%.4f,%.4f,%.4f]' % true)
    if us is not None:
        parts.append(',"us":%s' % (repr(round(us, 2)) if math.isfinite(us) else '"%s"' % us))
    return "".join(parts) + "}\n"


class _Sink(io.RawIOBase):
    def __init__(self):
        self.data = b""

    def write(self, b):
        self.data += bytes(b)
        return len(b)


def test_the_poses_only_tick_line_is_the_general_one():
    rng = random.Random(17)
    for i in range(2000):
        sink = _Sink()
        trace = Trace(sink, "x")
        t = rng.choice([0.0, rng.uniform(0, 900), round(rng.uniform(0, 900), 2), 1e-7])
        est = tuple(rng.uniform(-1e4, 1e4) for _ in range(3))
        true = tuple(rng.choice([rng.uniform(-500, 500), -0.0, 1e-9, 0.00005]) for _ in range(3))
        # a float as the drivers give it, or an int, inf or nan (a fault's or a replay's)
        us = rng.choice([None, rng.uniform(0, 255), math.inf, -math.inf, math.nan, 255.0, rng.randint(0, 255)])
        trace.write_tick(i, t, {}, {}, {}, est, true, us)
        assert sink.data.decode() == _old_write_tick(i, t, est, true, us)


class _Node:
    def __init__(self, name):
        self.name, self.status = name, Status.INVALID


class _Tree:
    def __init__(self, nodes):
        self.nodes = nodes

    def iterate(self):
        return iter(self.nodes)


def _old_run(rows, node, t) -> None:
    """CoverageVisitor.run as it was, one call per node."""
    row = rows[id(node)]
    row[0] += 1
    if node.status == Status.RUNNING:
        row[3] += 1
    elif node.status == Status.SUCCESS:
        row[1] += 1
    elif node.status == Status.FAILURE:
        row[2] += 1
    if row[4] is None:
        row[4] = t
    row[5] = t


@pytest.mark.parametrize("repeating", [False, True], ids=["every tick new", "runs of the same tick"])
def test_coverage_count_is_run_per_node(repeating):
    """count() (which keeps a run of identical ticks as one pattern) gives the rows the old
    per-node run() gave, whenever they are read."""
    rng = random.Random(3)
    nodes = [_Node(f"n{i}") for i in range(8)]
    now = SimClock()
    visitor = CoverageVisitor(_Tree(nodes), now.now)
    rows = {id(n): [0, 0, 0, 0, None, None] for n in nodes}
    # three ticks the tree can make (nodes and the status each has when yielded)
    shapes = [[(n, rng.choice(list(Status))) for n in rng.sample(nodes, rng.randrange(1, len(nodes)))]
              for _ in range(3)]

    for i in range(300):
        now.advance(0.04)
        visitor.initialise()
        if repeating:
            shape = shapes[(i // rng.randint(1, 12)) % 3]
        else:
            shape = [(n, rng.choice(list(Status))) for n in rng.sample(nodes, rng.randrange(len(nodes)))]
        seen = []

        def ticked():  # a tick yields each node with the status it has then
            for node, status in shape:
                node.status = status
                seen.append((node, node.status))
                yield node
        visitor.count(ticked())
        for node, status in seen:
            node.status = status
            _old_run(rows, node, now.now())
        if rng.random() < 0.3 and any(n is nodes[0] for n, _ in shape):
            visitor.run(nodes[0])   # run() counts as count() does
            _old_run(rows, nodes[0], now.now())
        if i % 97 == 0:   # read half-way: what is pending is counted, and counting goes on
            assert visitor.counts == [rows[id(n)] for n in nodes]
    assert visitor.counts == [rows[id(n)] for n in nodes]


class _Odometer:
    ROLE = "odometer"
    pose = "the pose"


def test_robot_pose_is_the_odometers_and_a_robot_without_one_says_so():
    robot = Robot(object(), {"odometer": _Odometer()}, SimClock())
    assert robot.pose == "the pose"
    bare = Robot(object(), {}, SimClock())
    with pytest.raises(MissingModule, match="no 'odometer' module"):
        bare.pose


@pytest.mark.parametrize("make, change", [
    (lambda: (1, [2]), lambda v: v[1].append(3)),         # a list inside a tuple
    (lambda: {1, 2}, lambda v: v.add(3)),                  # a set
    (lambda: _Box(1), lambda v: setattr(v, "n", 2)),       # an object with a value
    (lambda: np.array([1, 2]), lambda v: v.__setitem__(0, 5)),   # an array, element by element
], ids=["tuple of a list", "set", "object", "array"])
def test_a_value_changed_in_place_is_a_change_to_both_trackers(make, change):
    """The trace's tracker and the objectives' given values keep a value the same way
    (trace.kept_value): anything that can change in place is kept as a copy."""
    from executive.runtime import _GivenValues
    from py_trees.blackboard import Blackboard

    value = make()
    storage = {"/k": value}
    tracker = ChangeTracker(_Root(), storage)
    assert tracker.bb_changes() == {"k": value}
    assert tracker.bb_changes() == {}                     # unchanged
    storage["/k"] = value = copy.deepcopy(value)
    assert tracker.bb_changes() == {}                     # an equal copy is no change
    change(value)
    assert list(tracker.bb_changes()) == ["k"]

    Blackboard.storage["/k"] = value = make()
    given = _GivenValues(None, ["k"])
    given._after(None)       # the tree's tick ended with this value
    change(value)            # then something outside the tree changed it in place
    given._before(None)
    assert given.values()["k"] is value
    del Blackboard.storage["/k"]


class _Box:
    def __init__(self, n):
        self.n = n

    def __eq__(self, other):
        return isinstance(other, _Box) and other.n == self.n

    __hash__ = None
