"""STATUSTEXT: the robot's events as short lines of text, cut into MAVLink's
50-character chunks.  Pure: no pymavlink (the sender passes its `mav`)."""
from __future__ import annotations

import logging

log = logging.getLogger("istallion.mavlink")

SEVERITIES = {"emergency": 0, "alert": 1, "critical": 2, "error": 3, "warning": 4,
              "notice": 5, "info": 6, "debug": 7}
STATUSTEXT_LEN = 50              # STATUSTEXT.text is char[50], no terminator when full

# robot events the link does not send (frequent ones; they are still in the trace)
QUIET_EVENTS = ("odometry_correction", "launcher")
# a retry (a jammed shot, a localization tried again) is a warning: the run goes on, but the
# robot is in trouble a ground station's operator should see
EVENT_SEVERITY = {"estop": "critical", "localization_failed": "error", "fire_failed": "error",
                  "link_lost": "warning", "link_rejected": "warning", "link_fire_disabled": "warning",
                  "launcher_jam": "warning", "localization_retry": "warning", "time_limit": "warning",
                  "warning": "warning",
                  "paused": "notice", "resumed": "notice", "link_start": "notice"}
LOG_SEVERITY = {"debug": "debug", "warning": "warning", "error": "error"}


def statustext_chunks(text: str, max_chunks: int = 4) -> list[bytes]:
    """STATUSTEXT texts (ASCII, <= 50 bytes each) for one logical message.

    pymavlink decodes STATUSTEXT as ASCII, so other characters become '?'.
    A text longer than max_chunks * 50 is cut, ending in "...".  Receivers
    detect the last chunk by a NUL, so a text whose length is a multiple of
    50 gets an empty closing chunk.
    """
    raw = text.encode("ascii", "replace")
    if len(raw) <= STATUSTEXT_LEN:
        return [raw]
    limit = STATUSTEXT_LEN * max(1, max_chunks)
    if len(raw) > limit:
        raw = raw[:limit - 4] + b"..."
    chunks = [raw[i:i + STATUSTEXT_LEN] for i in range(0, len(raw), STATUSTEXT_LEN)]
    if len(chunks) > 1 and len(chunks[-1]) == STATUSTEXT_LEN:
        chunks.append(b"")
    return chunks


class StatusTextSender:
    """Sends one logical text as its chunks; a text of several chunks gets the next id."""

    def __init__(self, conn, max_chunks: int):
        self._conn = conn
        self._max_chunks = max_chunks
        self._id = 0

    def send(self, severity, text: str) -> None:
        """severity: a MAV_SEVERITY int or a name ('info', 'warning', …)."""
        sev = SEVERITIES[severity] if isinstance(severity, str) else int(severity)
        chunks = statustext_chunks(str(text), self._max_chunks)
        if len(chunks) == 1:
            ident = 0
        else:
            self._id = self._id % 0xFFFF + 1
            ident = self._id
        for i, chunk in enumerate(chunks):
            self._conn.mav.statustext_send(sev, chunk, id=ident, chunk_seq=i)
        log.info("STATUSTEXT %d %s", sev, text)


def event_text(kind: str, data: dict) -> str:
    """A robot event as one short line of text (STATUSTEXT)."""
    if kind == "log" and "message" in data:
        return str(data["message"])
    parts = []
    for k, v in data.items():
        if k == "node":
            continue
        parts.append(f"{k}={_short(v)}")
    return kind + (" " + " ".join(parts) if parts else "")


def event_severity(kind: str, data: dict) -> int:
    """The MAV_SEVERITY of a robot event."""
    if kind == "log":
        return SEVERITIES[LOG_SEVERITY.get(data.get("level"), "info")]
    return SEVERITIES[EVENT_SEVERITY.get(kind, "info")]


def _short(v) -> str:
    if isinstance(v, float):
        return f"{v:.1f}"
    if isinstance(v, (list, tuple)):
        return "(" + ",".join(_short(x) for x in v) + ")"
    if isinstance(v, dict):
        return "{" + " ".join(f"{k}={_short(x)}" for k, x in v.items()) + "}"
    return str(v)
