"""When a failed localization step is tried again, and what its failure says (pure: the
behaviours apply it, see behaviours.py).

A step (the ultrasonic heading, the ultrasonic position, the light fix) that
fails for a reason a second try can fix (no wall edge in the sweep, a wall
read as no echo, a gridline missed, a turn that did not finish in time) is
tried again, up to `retries` times. A reason no second try can fix (a bad
parameter, a sensor that gives nothing) is raised as
PermanentLocalizationError and fails at once.
"""
from __future__ import annotations

from executive import LocalizationError


class PermanentLocalizationError(LocalizationError):
    """A localization failure a second try cannot fix: a bad parameter, a sensor that gives nothing."""


def should_retry(exc: Exception, tries_done: int, retries: int) -> bool:
    """After `tries_done` failed tries of a step (the last failing with exc): try again?"""
    return isinstance(exc, LocalizationError) and not isinstance(exc, PermanentLocalizationError) \
        and tries_done <= retries


def retry_note(step: str, tries_done: int, retries: int, reason: str) -> str:
    """The feedback message while a failed step is tried again."""
    return f"{step}: try {tries_done} of {retries + 1} failed ({reason}); trying again"


def final_reason(step: str, reasons: list[str]) -> str:
    """The failure of a step after its last try: the one reason, or each try's (tries in a
    row that failed alike share theirs: "tries 1-3: ...")."""
    if len(reasons) == 1:
        return reasons[0]
    groups: list[list] = []   # [first try, last try, reason]
    for i, r in enumerate(reasons, 1):
        if groups and groups[-1][2] == r:
            groups[-1][1] = i
        else:
            groups.append([i, i, r])
    tries = "; ".join(f"try {a}: {r}" if a == b else f"tries {a}-{b}: {r}" for a, b, r in groups)
    return f"{step} failed in {len(reasons)} tries: {tries}"
