"""`istallion coverage SWEEP_DIR|TRACE...`: which nodes of a mission the runs ticked, and what
they returned; exit 1 below `--min`."""
from __future__ import annotations

import json
import os
import sys

from .coverage import merge, summarize, table
from .errors import EXIT_FAILED, EXIT_OK, IStallionError


def coverage_parser(sub) -> None:
    c = sub.add_parser("coverage", help="per-node coverage of runs: ticks, results, nodes never ticked")
    c.add_argument("runs", nargs="+", metavar="SWEEP_DIR|TRACE",
                   help="a sweep's folder (its sweep.json) or traces of runs of one mission")
    c.add_argument("--min", type=_fraction, metavar="NODE_FRACTION", default=0.0,
                   help="exit 1 when fewer than this fraction (0..1) of the nodes were ticked")
    c.add_argument("--json", action="store_true", help="print the coverage as JSON")
    c.set_defaults(func=cmd_coverage)


def _fraction(text: str) -> float:
    import argparse

    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number from 0 to 1, got {text!r}") from None
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"must be a number from 0 to 1, got {text!r}")
    return value


def cmd_coverage(args, registry) -> int:
    cov = load_coverage(args.runs)
    if args.json:
        print(json.dumps(cov, indent=2))
    else:
        print("\n".join(table(cov)))
    if cov["fraction"] < args.min:
        print(f"coverage {cov['fraction']:.4g} ({cov['ticked']} of {cov['total']} nodes) is below "
              f"--min {args.min:g}", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def load_coverage(paths: list[str]) -> dict:
    """One coverage summary of every run named: sweeps' aggregates and traces' end lines."""
    reports, runs = [], 0
    for path in paths:
        if os.path.isdir(path):
            cov = _sweep_coverage(path)
            reports.append(cov["nodes"])
            runs += cov["runs"]
        else:
            reports.append(trace_coverage(path))
            runs += 1
    return summarize(merge(reports), runs)


def _sweep_coverage(folder: str) -> dict:
    path = os.path.join(folder, "sweep.json")
    try:
        with open(path, encoding="utf-8") as fh:
            cov = json.load(fh).get("coverage")
    except FileNotFoundError:
        raise IStallionError(f"{folder}: not a sweep's folder (no sweep.json)") from None
    except (OSError, ValueError, AttributeError) as exc:
        raise IStallionError(f"{path}: cannot read: {exc}") from None
    if not isinstance(cov, dict) or not isinstance(cov.get("nodes"), list):
        raise IStallionError(f"{path}: has no coverage (a sweep made before iStallion counted it)")
    runs = cov.get("runs")
    if not isinstance(runs, int) or isinstance(runs, bool) or runs < 0:
        raise IStallionError(f"{path}: its coverage's 'runs' is not a count of runs: {runs!r}")
    return {"runs": runs, "nodes": _checked_nodes(path, cov["nodes"])}


COUNTS = ("ticks", "success", "failure", "running")


def _checked_nodes(path: str, nodes: list) -> list[dict]:
    """The per-node records as coverage counts them, or one line saying which is not one."""
    for i, n in enumerate(nodes):
        ok = (isinstance(n, dict) and isinstance(n.get("name"), str)
              and all(isinstance(n.get(k), int) and not isinstance(n.get(k), bool) and n[k] >= 0 for k in COUNTS)
              and all(n.get(k) is None or (isinstance(n.get(k), (int, float)) and not isinstance(n.get(k), bool))
                      for k in ("first_t", "last_t")))
        if not ok:
            raise IStallionError(f"{path}: coverage entry {i} is not a node's counts "
                                 f"({{name, ticks, success, failure, running, first_t, last_t}}): "
                                 f"{json.dumps(n)[:120]}")
    return nodes


def trace_coverage(path: str) -> list[dict]:
    """The per-node counts a trace's end line holds."""
    last = _last_line(path)
    try:
        end = json.loads(last)
    except ValueError:
        end = None
    if not isinstance(end, dict) or end.get("type") != "end":
        raise IStallionError(f"{path}: no end line (the run did not finish, or this is not a trace)")
    nodes = end.get("coverage")
    if not isinstance(nodes, list):
        raise IStallionError(f"{path}: its end line has no coverage (a trace of format version < 3)")
    return _checked_nodes(path, nodes)


def _last_line(path: str) -> str:
    try:
        with open(path, "rb") as fh:
            fh.seek(0, os.SEEK_END)
            size = fh.tell()
            fh.seek(max(0, size - (8 << 20)))
            tail = fh.read().rstrip(b"\n")
    except OSError as exc:
        raise IStallionError(f"{path}: cannot read: {exc.strerror or exc}") from None
    return tail.rsplit(b"\n", 1)[-1].decode("utf-8", errors="replace")
