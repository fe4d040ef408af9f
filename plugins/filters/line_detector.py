"""Gridline detection on one colour signal: hysteresis for the state, the
mid level for the timing (pure: no clock, no I/O).

A gridline is darker than the floor. The detector is "on a line" once the
value falls below `line_below` and "off" once it rises above `floor_above`;
values in between keep the state, so noise near one threshold cannot make
a line flicker. The state thresholds are deliberately apart, which would
make the entry and exit times late by different amounts; the reported times
are instead where the signal crossed the mid level (line_below +
floor_above) / 2, linearly interpolated between the two samples around it.
For a line profile symmetric about its centre the centre time is then
(t_enter + t_exit) / 2 whatever the thresholds and the sampling phase.

Times are whatever the caller passes with each sample (a filter passes the
centre time of the samples its output summarises, so its delay is already
taken out).
"""
from __future__ import annotations

from collections import deque
from typing import Optional

from executive import LineCrossing


def _interpolate(t0: float, v0: float, t1: float, v1: float, level: float) -> float:
    """Time at which the segment (t0, v0)-(t1, v1) reaches `level`."""
    if v1 == v0:
        return 0.5 * (t0 + t1)
    u = (level - v0) / (v1 - v0)
    return t0 + min(max(u, 0.0), 1.0) * (t1 - t0)


class LineDetector:
    """push(t, value) -> LineCrossing when a pass over a line has ended, else None."""

    def __init__(self, line_below: float, floor_above: float, history: int = 512):
        if not line_below < floor_above:
            raise ValueError(f"line_below ({line_below}) must be below floor_above ({floor_above})")
        self.line_below = float(line_below)
        self.floor_above = float(floor_above)
        self.mid = 0.5 * (self.line_below + self.floor_above)
        # the recent samples, times and values apart (no tuple to make every cycle)
        self._times: deque[float] = deque(maxlen=history)
        self._values: deque[float] = deque(maxlen=history)
        self.reset()

    def reset(self) -> None:
        self._times.clear()
        self._values.clear()
        self.state: Optional[bool] = None   # None until the signal is clearly light or dark
        self._t_enter: Optional[float] = None
        self._darkest = float("inf")
        self.incomplete = 0                 # passes that began before the first light sample

    @property
    def on_line(self) -> bool:
        return bool(self.state)

    def _mid_crossing(self, falling: bool) -> Optional[float]:
        """Latest crossing of the mid level in the given direction, from the history."""
        times, values = self._times, self._values
        for j in range(len(values) - 2, -1, -1):
            v0, v1 = values[j], values[j + 1]
            if (falling and v0 >= self.mid > v1) or (not falling and v0 <= self.mid < v1):
                return _interpolate(times[j], v0, times[j + 1], v1, self.mid)
        return None

    def push(self, t: float, value: float) -> Optional[LineCrossing]:
        self._times.append(t)
        self._values.append(value)
        if self.state is None:
            if value > self.floor_above:
                self.state = False
            elif value < self.line_below:
                self.state = True          # started on a line: its entry is unknown
                self._t_enter = None
                self._darkest = value
            return None
        if self.state:
            self._darkest = min(self._darkest, value)
            if value <= self.floor_above:
                return None
            self.state = False
            t_exit = self._mid_crossing(falling=False)
            if self._t_enter is None or t_exit is None:
                self.incomplete += 1
                return None
            return LineCrossing(self._t_enter, t_exit, self._darkest)
        if value < self.line_below:
            self.state = True
            self._t_enter = self._mid_crossing(falling=True)
            self._darkest = value
        return None
