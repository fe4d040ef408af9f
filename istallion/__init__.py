"""The `istallion` command's entry point.

It imports the engine inside a guard: Python takes about half a second to load
py_trees, pymunk and the plugins, and a Ctrl-C or SIGTERM in that time must be
one line and exit 1, like everywhere else, not a traceback. Once loaded,
executive.cli.main handles the signals itself.
"""
from __future__ import annotations

import signal
import sys

EXIT_FAILED = 1  # executive.errors.EXIT_FAILED, which is not loaded yet


def _stopped(signum, frame):
    raise KeyboardInterrupt("stopped by SIGTERM")


def main() -> int:
    signal.signal(signal.SIGTERM, _stopped)
    try:
        from executive.cli import main as cli_main
    except KeyboardInterrupt as exc:
        print(f"istallion: {str(exc) or 'interrupted'}", file=sys.stderr)
        return EXIT_FAILED
    return cli_main()
