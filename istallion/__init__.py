"""The `istallion` command's entry point.

It imports the engine with Ctrl-C and SIGTERM held back: Python takes about half
a second to load py_trees, pymunk and the plugins, and a signal in that time
must be one line and exit 1, like everywhere else, not a traceback. Raising
inside the import is not safe: Python can wrap the KeyboardInterrupt in another
error (a dataclass's `__set_name__` turns it into a RuntimeError), so the
handler only notes the signal and `main` acts on it once the import is done.
Once loaded, executive.cli.main handles the signals itself.
"""
from __future__ import annotations

import signal
import sys

EXIT_FAILED = 1  # executive.errors.EXIT_FAILED, which is not loaded yet
HELD = (signal.SIGINT, signal.SIGTERM)


class _HeldSignal:
    """A signal handler that notes the first Ctrl-C or SIGTERM and raises nothing."""

    def __init__(self):
        self.reason = ""

    def __call__(self, signum, frame):
        if not self.reason:
            self.reason = "stopped by SIGTERM" if signum == signal.SIGTERM else "interrupted"


def _stopped(signum, frame):
    raise KeyboardInterrupt("stopped by SIGTERM")


def main() -> int:
    held = _HeldSignal()
    old = {signum: signal.signal(signum, held) for signum in HELD}
    try:
        from executive.cli import main as cli_main
    finally:
        signal.signal(signal.SIGINT, old[signal.SIGINT])
        signal.signal(signal.SIGTERM, _stopped)
    if held.reason:
        print(f"istallion: {held.reason}", file=sys.stderr)
        return EXIT_FAILED
    return cli_main()
