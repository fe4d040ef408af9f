"""Node coverage: per node of a tree, how many ticks it got and what it returned, with the
first and last time it was ticked (BT.CPP's TreeObserver idea, as a py_trees visitor).

A run counts it live (`CoverageVisitor`, on the tree's visitors); the trace's end line and
summary.json carry the counts, in the order of the start line's nodes; sweeps and
`istallion coverage` add runs of one mission together (`merge`). The arithmetic is pure."""
from __future__ import annotations

from typing import Callable, Iterable

import py_trees
from py_trees.common import Status

from .errors import IStallionError

# one node's counts: [ticks, successes, failures, running, first_t, last_t]
_TICKS, _SUCCESS, _FAILURE, _RUNNING, _FIRST, _LAST = range(6)
FIELDS = ("ticks", "success", "failure", "running", "first_t", "last_t")
# read once: each `Status.RUNNING` is a Python-level descriptor call (enum members, Python 3.11)
_RUNNING_STATUS, _SUCCESS_STATUS, _FAILURE_STATUS = Status.RUNNING, Status.SUCCESS, Status.FAILURE


class CoverageVisitor(py_trees.visitors.VisitorBase):
    """Counts every node the tick traverses, with the status it returned (times from `now`,
    the executive clock)."""

    def __init__(self, root, now: Callable[[], float]):
        super().__init__(full=False)
        self.nodes = list(root.iterate())  # the trace's start-line order
        self._counts: list[list] = [[0, 0, 0, 0, None, None] for _ in self.nodes]
        self._row = {id(node): row for node, row in zip(self.nodes, self._counts)}
        self._now = now
        self._t = 0.0
        # Most ticks of a run traverse the same nodes with the same statuses as the tick before
        # (a long drive: the same branch RUNNING). Such a run of ticks is kept as one pattern
        # and how often it came, and added to the rows when a different tick ends it.
        self._pattern: list = []
        self._repeats = 0
        self._pattern_first = self._pattern_last = 0.0

    @property
    def counts(self) -> list[list]:
        """Per node, in the start line's order: [ticks, successes, failures, running, first_t, last_t]."""
        self._flush()
        return self._counts

    def initialise(self) -> None:
        self._t = self._now()  # the tick's time, read once (this runs for every node ticked)

    def run(self, behaviour) -> None:
        """One node (the general visitor path: several visitors), counted at once."""
        self._flush()       # the pending ticks came first: they keep first_t and last_t in order
        self._add(behaviour, behaviour.status, 1, self._t, self._t)

    def count(self, ticked) -> None:
        """run() for each node `ticked` yields (a tick: `count(root.tick())`): the status each
        node has when the tick yields it."""
        seen = [(node, node.status) for node in ticked]
        if seen == self._pattern:
            self._repeats += 1
        else:
            self._flush()
            self._pattern, self._repeats, self._pattern_first = seen, 1, self._t
        self._pattern_last = self._t

    def _flush(self) -> None:
        """Add the pending pattern's ticks to the rows."""
        if self._repeats:
            add, n, first, last = self._add, self._repeats, self._pattern_first, self._pattern_last
            for node, status in self._pattern:
                add(node, status, n, first, last)
            self._pattern, self._repeats = [], 0

    def _add(self, node, status, n: int, first: float, last: float) -> None:
        """n ticks of `node` that returned `status`, the first at `first`, the last at `last`."""
        row = self._row[id(node)]
        row[_TICKS] += n
        if status is _RUNNING_STATUS:
            row[_RUNNING] += n
        elif status is _SUCCESS_STATUS:
            row[_SUCCESS] += n
        elif status is _FAILURE_STATUS:
            row[_FAILURE] += n
        if row[_FIRST] is None:
            row[_FIRST] = first
        row[_LAST] = last

    def report(self) -> list[dict]:
        """Per node, in the start line's order: name and the counts."""
        return [{"name": node.name, **dict(zip(FIELDS, row[:_FIRST])), "first_t": _rounded(row[_FIRST]),
                 "last_t": _rounded(row[_LAST])} for node, row in zip(self.nodes, self.counts)]


def _rounded(t):
    return None if t is None else round(t, 6)


def summarize(nodes: list[dict], runs: int = 1) -> dict:
    """What summary.json and sweep.json say: the per-node counts, how many nodes were ticked
    at least once, and the ones never ticked."""
    never = [n["name"] for n in nodes if not n["ticks"]]
    total = len(nodes)
    return {"runs": runs, "nodes": nodes, "ticked": total - len(never), "total": total,
            "fraction": round((total - len(never)) / total, 4) if total else 1.0, "never_ticked": never}


def merge(reports: Iterable[list[dict]]) -> list[dict]:
    """Add runs of one tree: counts summed, first/last the earliest and latest. Runs of
    different trees (other node names) refuse to merge."""
    merged: list[dict] | None = None
    for k, nodes in enumerate(reports):
        if merged is None:
            merged = [dict(n) for n in nodes]
            continue
        if [n["name"] for n in nodes] != [n["name"] for n in merged]:
            raise IStallionError(f"coverage: run {k + 1} is of another tree than the first "
                                 "(its nodes differ); give runs of one mission")
        for into, n in zip(merged, nodes):
            for key in ("ticks", "success", "failure", "running"):
                into[key] += n[key]
            into["first_t"] = _least(into["first_t"], n["first_t"])
            into["last_t"] = _most(into["last_t"], n["last_t"])
    return merged or []


def _least(a, b):
    return b if a is None else a if b is None else min(a, b)


def _most(a, b):
    return b if a is None else a if b is None else max(a, b)


def table(cov: dict) -> list[str]:
    """The terminal table of a coverage summary."""
    width = max([len(n["name"]) for n in cov["nodes"]] + [4])
    lines = [f"{'node':<{width}}  {'ticks':>7} {'success':>7} {'failure':>7} {'running':>7}  first_s   last_s"]
    for n in cov["nodes"]:
        first = "-" if n["first_t"] is None else f"{n['first_t']:.2f}"
        last = "-" if n["last_t"] is None else f"{n['last_t']:.2f}"
        lines.append(f"{n['name']:<{width}}  {n['ticks']:>7} {n['success']:>7} {n['failure']:>7} "
                     f"{n['running']:>7}  {first:>7}  {last:>7}")
    lines.append(f"{cov['ticked']} of {cov['total']} nodes ticked ({100 * cov['fraction']:.0f} %) "
                 f"over {cov['runs']} run(s)")
    if cov["never_ticked"]:
        lines.append("never ticked: " + ", ".join(cov["never_ticked"]))
    return lines


class CoverageReport:
    """A run's (or several runs') coverage, for tests: `report.assert_succeeded("localize")`,
    `report.assert_never_ticked("recover")`. A name that several nodes have counts them all."""

    def __init__(self, nodes: list[dict], runs: int = 1):
        self.nodes, self.runs = nodes, runs

    @property
    def never_ticked(self) -> list[str]:
        return summarize(self.nodes)["never_ticked"]

    def of(self, name: str) -> dict:
        """The counts of the nodes called `name`, summed."""
        found = [n for n in self.nodes if n["name"] == name]
        if not found:
            from .ports import did_you_mean

            names = [n["name"] for n in self.nodes]
            raise AssertionError(f"no node '{name}' in the tree{did_you_mean(name, names)}")
        return merge([[dict(n)] for n in found])[0]

    def assert_succeeded(self, name: str, at_least: int = 1) -> None:
        self._at_least(name, "success", at_least, "succeeded")

    def assert_failed(self, name: str, at_least: int = 1) -> None:
        self._at_least(name, "failure", at_least, "failed")

    def assert_ticked(self, name: str, at_least: int = 1) -> None:
        self._at_least(name, "ticks", at_least, "was ticked")

    def assert_never_ticked(self, name: str) -> None:
        ticks = self.of(name)["ticks"]
        if ticks:
            raise AssertionError(f"node '{name}' was ticked {ticks} time(s), expected never")

    def _at_least(self, name: str, key: str, at_least: int, verb: str) -> None:
        n = self.of(name)[key]
        if n < at_least:
            raise AssertionError(f"node '{name}' {verb} {n} time(s) over {self.runs} run(s), "
                                 f"expected at least {at_least}")
