"""The executive clock. Every timer reads it, never time.time(): under
simulation the clock advances with the world, not with the wall.
"""
from __future__ import annotations

import time


class Clock:
    simulated = False  # the times are simulated seconds (the same run whatever the computer's speed)
    overruns = 0  # control cycles that took longer than their period on the wall clock

    def now(self) -> float:
        raise NotImplementedError

    def advance(self, dt: float) -> None:
        raise NotImplementedError


class SimClock(Clock):
    """Advanced by the control loop, as fast as the computer goes."""

    simulated = True

    def __init__(self, start: float = 0.0):
        self._t = start
        self._cycles = 0
        self._start = start
        self._dt = 0.0

    def now(self) -> float:
        return self._t

    def advance(self, dt: float) -> None:
        # Integer cycle count times dt: no drift from summing floats.
        if dt != self._dt:
            self._start, self._cycles, self._dt = self._t, 0, dt
        self._cycles += 1
        self._t = self._start + self._cycles * dt


class PacedClock(SimClock):
    """Simulated time at the wall clock's speed (`istallion sim --realtime`).

    The simulated time moves exactly as a SimClock's, by the period each
    cycle, so the run is the same run; then the clock sleeps until the wall
    clock has caught up. A cycle that took longer than its period is an
    overrun, counted as the WallClock counts them; the pacing then goes on
    from there instead of rushing the next cycles to make the time up."""

    def __init__(self, start: float = 0.0):
        super().__init__(start)
        self._wall0: float | None = None  # the wall time at simulated time 0
        self.overruns = 0
        self.worst_overrun_s = 0.0

    def advance(self, dt: float) -> None:
        if self._wall0 is None:  # the first cycle: the pacing starts from here
            self._wall0 = time.monotonic() - self._t
        super().advance(dt)
        late = time.monotonic() - (self._wall0 + self._t)
        if late > 0:
            self.overruns += 1
            self.worst_overrun_s = max(self.worst_overrun_s, late)
            self._wall0 += late  # no burst to catch up
        else:
            time.sleep(-late)


class WallClock(Clock):
    """Sleeps to keep the period; counts the cycles that overran it."""

    def __init__(self, pace: float = 1.0):
        self._t0 = time.monotonic()
        self._next = 0.0
        self.pace = pace
        self.overruns = 0
        self.worst_overrun_s = 0.0

    def now(self) -> float:
        return (time.monotonic() - self._t0) * self.pace

    def advance(self, dt: float) -> None:
        self._next += dt
        late = self.now() - self._next
        if late > 0:
            self.overruns += 1
            self.worst_overrun_s = max(self.worst_overrun_s, late)
            self._next = self.now()  # do not try to catch up with a burst
        else:
            time.sleep(-late / self.pace)
