"""What the two localizer services share: while one of their routines runs they record, every control
cycle, the odometer heading (tracking.HeadingTrack), so an edge or a line is timed to the cycle, not to
the tick."""
from __future__ import annotations

from contextlib import contextmanager

from .tracking import HeadingTrack


class RecordsHeading:
    """A localizer module's per-cycle record (put it before the role class in the bases).

    `with self.recorded(): ...` around a routine's turn starts a fresh record and stops it however
    the routine ends (done, failed, or stopped half-way); meanwhile `update` pushes the odometer
    heading each cycle into `track`, then calls `record(frame, now)` for what else a localizer keeps
    (with `clear_records` to clear it)."""

    def __init__(self, **settings):
        super().__init__(**settings)
        self.track = HeadingTrack()
        self.recording = False

    def update(self, frame, now: float) -> None:
        if self.recording:
            self.track.push(now, self.robot.pose.theta_deg)
            self.record(frame, now)

    def record(self, frame, now: float) -> None:
        """What else to record this cycle (none here)."""

    def clear_records(self) -> None:
        self.track.clear()

    def reset(self) -> None:
        self.recording = False
        self.clear_records()

    @contextmanager
    def recorded(self):
        self.clear_records()
        self.recording = True
        try:
            yield
        finally:
            self.recording = False
