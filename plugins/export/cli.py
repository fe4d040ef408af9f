"""`istallion export TRACE --mcap OUT.mcap`: a run's trace as an MCAP file for Foxglove.

Exit codes: 0 written, 2 bad input (the trace, the options, or an output that cannot be
written), 3 an internal error."""
from __future__ import annotations

import argparse
import os
import sys

from .exporter import Exporter, McapOut
from .tracefile import BadTrace, read_trace

EXIT_OK, EXIT_BAD_INPUT, EXIT_INTERNAL = 0, 2, 3


class BadOutput(Exception):
    """The output file cannot be written: one line."""


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="istallion export", description="Write a run's trace as an MCAP file that Foxglove opens: the field "
        "and the robot (3D panel), the true and estimated poses, the tree's status changes (shaped like Nav2's "
        "BehaviorTreeLog) and the events. Times are the trace's (simulated seconds in a simulation).")
    p.add_argument("trace", help="the run's trace.jsonl")
    p.add_argument("--mcap", required=True, metavar="OUT.mcap", help="the MCAP file to write (replaced if it exists)")
    return p


def main(argv: list[str]) -> int:
    try:
        args = build_parser().parse_args(argv)
    except SystemExit as exc:          # argparse printed its usage line or the help
        return EXIT_OK if exc.code == 0 else EXIT_BAD_INPUT
    try:
        meta = export(args.trace, args.mcap)
    except (BadTrace, BadOutput) as exc:
        print(f"istallion export: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except Exception as exc:  # never a traceback for the user
        print(f"istallion export: internal error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return EXIT_INTERNAL
    print(f"wrote {args.mcap}: {meta.get('mission') or 'the run'}, {meta['ticks']} ticks, {meta['messages']} messages "
          f"(open it in Foxglove: plugins/export/README.md)")
    return EXIT_OK


def export(trace: str, out_path: str) -> dict:
    """Write the MCAP file; on any error no file is left at out_path (nor a part of one)."""
    _check_output(trace, out_path)
    part = out_path + ".part"
    try:
        stream = open(part, "wb")
    except OSError as exc:
        raise BadOutput(_cannot_write(out_path, exc)) from None
    try:
        with stream:
            out = McapOut(stream)
            exporter = Exporter(out, os.path.basename(trace))
            for line, rec in read_trace(trace):
                exporter.record(line, rec)
            meta = exporter.finish()
        os.replace(part, out_path)
    except OSError as exc:
        raise BadOutput(_cannot_write(out_path, exc)) from None
    finally:
        if os.path.exists(part):
            os.remove(part)
    return {**meta, "messages": out.count}


def _check_output(trace: str, out_path: str) -> None:
    if os.path.isdir(out_path):
        raise BadOutput(f"{out_path}: cannot write: is a directory (give a file name, e.g. run.mcap)")
    if os.path.exists(out_path) and os.path.exists(trace) and os.path.samefile(trace, out_path):
        raise BadOutput(f"{out_path}: cannot write: it is the trace itself")
    if os.path.exists(out_path) and not os.path.isfile(out_path):
        # a device (/dev/full, /dev/null), a pipe or a socket: replacing it with the written
        # file (os.replace) would destroy it, and writing into it keeps no file
        raise BadOutput(f"{out_path}: cannot write: not a regular file (a device, a pipe or a socket); "
                        f"give a file name, e.g. run.mcap")


def _cannot_write(out_path: str, exc: OSError) -> str:
    folder = os.path.dirname(out_path) or "."
    if isinstance(exc, FileNotFoundError) and not os.path.isdir(folder):
        return f"{out_path}: cannot write: the folder {folder} does not exist"
    return f"{out_path}: cannot write: {exc.strerror or exc}"
