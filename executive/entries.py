"""Blackboard entries with a shape: a key a plugin defines the value of (navigation's `no_go`
zones, say), checked where the value is written in a file, before any run.

A plugin declares one with `registry.add_blackboard_entry(BlackboardEntry(...))`; the
loader then checks a mission's initial value of that key (in every file of its includes)
and an instructions file's, and reports a bad one as `FILE:LINE:COL: message` with the
other problems. A value written at run time (a ground station's upload) is the writer's
to check.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable


@dataclass(frozen=True)
class BlackboardEntry:
    """A blackboard key whose value a plugin defines: `check(value)` raises ValueError saying what
    is wrong (None, "not given", is never checked)."""

    key: str
    type: str          # in words, for `istallion plugins`
    description: str
    check: Callable[[Any], Any]

    def problem(self, value: Any) -> str | None:
        """What is wrong with `value` for this key, in one sentence, or None."""
        if value is None:
            return None
        try:
            self.check(value)
        except (ValueError, TypeError) as exc:
            return str(exc)
        return None

    def describe(self) -> dict:
        return {"key": self.key, "type": self.type, "description": self.description}
