"""Errors that point at a place in a file: FILE:LINE:COL: message."""
from __future__ import annotations

# the command line's exit codes (README: "The command line")
EXIT_OK = 0          # the mission succeeded (or every file is valid)
EXIT_FAILED = 1      # the mission failed, or was interrupted
EXIT_BAD_INPUT = 2   # bad input: a file, an argument, a robot whose devices do not match its config
EXIT_INTERNAL = 3    # a bug in iStallion or a plugin: one line naming the exception and where it was raised


class IStallionError(Exception):
    """Any error the command line reports as one line, without a traceback."""


def one_line(text: str) -> str:
    """`text` with what would break its line (a newline, U+2028, a control character) escaped."""
    return "".join(c if c.isprintable() else ascii(c)[1:-1] for c in str(text))


class SourceError(IStallionError):
    """A problem at a place in a source file (1-based line and column), on one line."""

    def __init__(self, path: str, line: int, col: int, message: str):
        path, message = one_line(path), one_line(message)
        super().__init__(f"{path}:{line}:{col}: {message}")
        self.path, self.line, self.col, self.message = path, line, col, message


def sorted_errors(errors: list) -> list:
    """By file, line and column, each message once."""
    seen, out = set(), []
    for e in sorted(errors, key=lambda e: (e.path, e.line, e.col)):
        if str(e) not in seen:
            seen.add(str(e))
            out.append(e)
    return out


class SourceErrors(IStallionError):
    """All the problems found in one or more files, reported at once."""

    def __init__(self, errors: list[SourceError]):
        self.errors = list(errors)
        super().__init__("\n".join(str(e) for e in self.errors))


class DriverError(IStallionError):
    """A robot driver could not start or lost its devices."""


class OutputError(IStallionError):
    """The output folder, or a file in it, cannot be written (a file in the way, a
    read-only or full disk)."""


class Stopped(KeyboardInterrupt):
    """SIGTERM: leave at once, as Ctrl-C does (never caught by `except Exception`)."""

    def __init__(self, reason: str = "stopped by SIGTERM"):
        super().__init__(reason)
