"""The calibrated, windowed signal both filter services are built on, and the
window settings they share.

Each control cycle (or every 1/rate_hz) a service pushes the raw sample
through the calibration, then the window, of filter_math (what
chain(OffsetCalibration, window) would pipe, applied directly: this runs
every cycle for every sensor, and a calibration never stops a sample) and keeps
the latest output, a counter of new outputs (so a consumer can tell a fresh
value from the same one read twice), and the time the value stands for: the
centre of the samples it summarises, which takes the filter's delay out of
anything timed on it.

Window modes: "moving" (the design's alternative: one output per sample,
over the last `size` samples) and "batch" (the design's choice: one output
per `size` samples).
"""
from __future__ import annotations

from collections import deque
from typing import Optional

from executive import Setting

from .filter_math import BatchFilter, MovingWindowFilter, OffsetCalibration

MODES = ("moving", "batch")


def mode_setting(default: str) -> Setting:
    return Setting("mode", "str", default, "", "moving: an output per sample over the last `size`; "
                   "batch: an output per `size` samples (the original design)", choices=MODES)


def size_setting(default: int, what: str) -> Setting:
    return Setting("size", "int", default, "samples", f"{what} window length", min=1, max=99)


class WindowedSignal:
    """A calibrated, windowed signal; remembers when its output stands for."""

    def __init__(self, mode: str, size: int, reducer, offset: float, scale: float):
        self._window = MovingWindowFilter(size, reducer) if mode == "moving" else BatchFilter(size, reducer)
        cal = OffsetCalibration(offset, scale)   # checks them
        # push applies cal (scale * raw + offset) itself: a call less every cycle for every sensor
        # (tests/test_fast_paths.py compares it with the stages chained)
        self._scale, self._offset = cal.scale, cal.offset
        self._window_push = self._window.push
        self.size = size
        self._times: deque[float] = deque(maxlen=size)
        self.value: Optional[float] = None
        self.t_value: Optional[float] = None
        self.count = 0

    def push(self, t: float, raw: float) -> bool:
        """Push one raw sample taken at t; True when a new output came out."""
        times = self._times
        times.append(t)
        out = self._window_push(self._scale * float(raw) + self._offset)
        if out is None:
            return False
        self.value = out
        # the output summarises the last `size` samples: it stands for their mean time
        self.t_value = sum(times) / len(times)
        self.count += 1
        return True

    def reset(self) -> None:
        self._window.reset()
        self._times.clear()
        self.value = self.t_value = None
        self.count = 0
