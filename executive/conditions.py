"""Comparisons of blackboard values, shared by the `check` leaf and `guard`."""
from __future__ import annotations

import operator
from typing import Any

OPS = {
    "==": operator.eq, "!=": operator.ne, "<": operator.lt, "<=": operator.le,
    ">": operator.gt, ">=": operator.ge,
    "in": lambda a, b: a in b, "not_in": lambda a, b: a not in b,
    "exists": None,  # handled by the caller: the key is set
}


def compare(actual: Any, op: str, expected: Any) -> bool:
    """True when `actual op expected`; a type mismatch is simply False."""
    try:
        return bool(OPS[op](actual, expected))
    except TypeError:
        return False
