"""Per-cycle bookkeeping for the localizers (pure: no clock, no I/O).

The behaviours tick slower than the control loop, so the localizer services
record every cycle and the routines read the records: an edge or a line is
timed to the cycle (or better, by interpolation), not to the tick.
"""
from __future__ import annotations

import bisect
from typing import Optional

from executive import wrap180


class HeadingTrack:
    """The odometer heading, unwrapped (continuous through 360), against time.

    push(t, heading) once per cycle with increasing t; heading_at(t)
    interpolates linearly between the two samples around t (clamped at the
    ends). A jump of more than 180 deg between two samples cannot be told
    from a wrap; the control cycle keeps a turn far below that.
    """

    def __init__(self):
        self.t: list[float] = []
        self.h: list[float] = []

    def clear(self) -> None:
        self.t.clear()
        self.h.clear()

    def push(self, t: float, heading_deg: float) -> float:
        if self.h:
            if t <= self.t[-1]:
                raise ValueError(f"heading samples must be in time order ({t} after {self.t[-1]})")
            unwrapped = self.h[-1] + wrap180(heading_deg - self.h[-1])
        else:
            unwrapped = float(heading_deg)
        self.t.append(float(t))
        self.h.append(unwrapped)
        return unwrapped

    def __len__(self) -> int:
        return len(self.t)

    @property
    def latest(self) -> Optional[float]:
        return self.h[-1] if self.h else None

    @property
    def turned_deg(self) -> float:
        """Signed rotation since the first sample (clockwise positive)."""
        return self.h[-1] - self.h[0] if self.h else 0.0

    def heading_at(self, t: float) -> float:
        if not self.t:
            raise ValueError("no heading recorded")
        i = bisect.bisect_left(self.t, t)
        if i <= 0:
            return self.h[0]
        if i >= len(self.t):
            return self.h[-1]
        t0, t1 = self.t[i - 1], self.t[i]
        u = (t - t0) / (t1 - t0)
        return self.h[i - 1] + u * (self.h[i] - self.h[i - 1])


class WallState:
    """Is a wall in front? A distance below `threshold_cm` says yes; the answer
    goes back to no only above threshold + hysteresis. None until the first
    distance."""

    def __init__(self, threshold_cm: float, hysteresis_cm: float = 0.0):
        if threshold_cm <= 0.0 or hysteresis_cm < 0.0:
            raise ValueError(f"wall threshold must be > 0 and hysteresis >= 0 cm, got "
                             f"{threshold_cm}, {hysteresis_cm}")
        self.threshold_cm = threshold_cm
        self.release_cm = threshold_cm + hysteresis_cm
        self.wall: Optional[bool] = None

    def push(self, distance_cm: Optional[float]) -> Optional[bool]:
        if distance_cm is None:
            return self.wall
        if distance_cm < self.threshold_cm:
            self.wall = True
        elif distance_cm > self.release_cm or self.wall is None:
            self.wall = False
        return self.wall


class EdgeFinder:
    """Finds where a sweep enters state `want` after `arm_deg` of the other state.

    push(heading, state) with the unwrapped heading of each cycle. A run of
    `want` counts only once it has held over `confirm_deg`; a shorter run is
    a blip and does not interrupt the opposite run. The edge is the start
    of the first confirmed `want` run that follows an opposite run of at
    least `arm_deg`; its heading is returned (once confirmed), else None.
    A state that cannot be false (a wall reading is never a no-echo) needs
    no confirmation; one that can (no echo looks like open field) does.
    """

    def __init__(self, want: bool, arm_deg: float = 0.0, confirm_deg: float = 0.0):
        self.want = want
        self.arm_deg = arm_deg
        self.confirm_deg = confirm_deg
        self._other_since: Optional[float] = None
        self._want_since: Optional[float] = None

    def push(self, heading: float, state: Optional[bool]) -> Optional[float]:
        if state is None:
            return None
        if state != self.want:
            self._want_since = None        # an unconfirmed blip: the opposite run goes on
            if self._other_since is None:
                self._other_since = heading
            return None
        if self._want_since is None:
            self._want_since = heading
        if abs(heading - self._want_since) < self.confirm_deg:
            return None
        armed = self._other_since is not None and abs(self._want_since - self._other_since) >= self.arm_deg
        if armed:
            return self._want_since
        self._other_since = None           # a confirmed run of `want` ends a too-short opposite run
        return None
