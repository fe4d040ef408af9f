"""Errors that point at a place in a file: FILE:LINE:COL: message."""
from __future__ import annotations


class IStallionError(Exception):
    """Any error the command line reports as one line, without a traceback."""


class SourceError(IStallionError):
    """A problem at a place in a source file (1-based line and column)."""

    def __init__(self, path: str, line: int, col: int, message: str):
        super().__init__(f"{path}:{line}:{col}: {message}")
        self.path, self.line, self.col, self.message = path, line, col, message


class SourceErrors(IStallionError):
    """All the problems found in one or more files, reported at once."""

    def __init__(self, errors: list[SourceError]):
        self.errors = list(errors)
        super().__init__("\n".join(str(e) for e in self.errors))


class DriverError(IStallionError):
    """A robot driver could not start or lost its devices."""
