"""`istallion monitor`: watch a run in the browser.

    istallion monitor TRACE.jsonl | RUN_DIR | SWEEP_DIR [--host H] [--port P] [--wait]

Serves the page on http://HOST:PORT/ (127.0.0.1:8765 by default; --port 0
picks a free port) and prints that URL as the first line. A trace still
being written is followed; `--wait` serves a trace that does not exist yet
(a run about to start writes it: what `istallion sim --monitor` starts).
Ctrl-C (or SIGTERM) stops it. Exit codes: 0 stopped, 2 bad input.
"""
from __future__ import annotations

import argparse
import asyncio
import os
import signal
import sys

from .model import TraceError
from .server import DEFAULT_PORT, MonitorServer, TargetError

NICENESS = 10   # how much lower than the run the monitor's process is scheduled

EXIT_OK, EXIT_BAD_INPUT = 0, 2


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2, like the rest of istallion
        raise TargetError(message)


def parser() -> argparse.ArgumentParser:
    p = _Parser(prog="istallion monitor",
                description="Watch a run in the browser: replay a trace, follow one being written, "
                            "or browse a sweep's trials (plugins/monitor/README.md).")
    p.add_argument("path", metavar="TRACE|RUN_DIR|SWEEP_DIR",
                   help="a trace.jsonl, a run's output folder, or a sweep's folder (with sweep.json)")
    p.add_argument("--host", default="127.0.0.1", help="address to serve on (default 127.0.0.1: this machine "
                                                       "only; 0.0.0.0: every interface)")
    p.add_argument("--port", type=int, default=DEFAULT_PORT,
                   help=f"port (default {DEFAULT_PORT}; 0: any free port)")
    p.add_argument("--wait", action="store_true",
                   help="TRACE may not exist yet: wait for the run that writes it")
    p.add_argument("--poll", type=float, default=0.1, metavar="SECONDS",
                   help="how often a growing trace is read (default 0.1 s)")
    return p


def main(argv: list) -> int:
    try:
        args = parser().parse_args(argv)
        if not 0 <= args.port <= 65535:
            raise TargetError(f"--port must be 0 to 65535, got {args.port}")
        if not 0.005 <= args.poll <= 10:
            raise TargetError(f"--poll must be 0.005 to 10 s, got {args.poll:g}")
        server = MonitorServer(args.path, args.host, args.port, poll_s=args.poll, wait=args.wait)
        _yield_to_the_robot()
        return asyncio.run(_serve(server))
    except (TargetError, TraceError) as exc:
        print(f"istallion monitor: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT


def _yield_to_the_robot() -> None:
    """A lower scheduling priority than the run it watches: on a small computer the
    control loop must win the CPU when both want it."""
    try:
        os.nice(NICENESS)
    except (AttributeError, OSError):  # not on this system, or not allowed: serve as we are
        pass


async def _serve(server: MonitorServer) -> int:
    url = await server.serve()
    target = server.target
    what = f"sweep {target.source}" if target.mode == "sweep" else _describe(target.follower)
    print(f"istallion monitor: {what} at {url}  (Ctrl-C to stop)", flush=True)
    if target.mode == "trace":
        for line in target.follower.model.warnings[:5]:
            print(f"istallion monitor: warning: {line}", file=sys.stderr)
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGINT, signal.SIGTERM):
        try:
            loop.add_signal_handler(sig, stop.set)
        except (NotImplementedError, RuntimeError):  # not on this platform: Ctrl-C still ends asyncio.run
            pass
    try:
        await stop.wait()
    finally:
        await server.close()
    print("istallion monitor: stopped", file=sys.stderr)
    return EXIT_OK


def _describe(follower) -> str:
    m = follower.model
    if m.start is None:
        return f"waiting for {follower.path}"
    state = "ended" if m.end is not None else "still being written: following"
    return f"{m.start.get('mission', '?')} ({follower.path}, {m.tick_count} ticks, {state})"
