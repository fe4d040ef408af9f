"""The calibrated, windowed signal both filter services are built on, and the
window settings they share.

Each control cycle (or every 1/rate_hz) a service pushes the raw sample
through the pipeline chain(calibration, window) from filter_math and keeps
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

from .filter_math import BatchFilter, MovingWindowFilter, OffsetCalibration, chain

MODES = ("moving", "batch")


def mode_setting(default: str) -> Setting:
    return Setting("mode", "str", default, "", "moving: an output per sample over the last `size`; "
                   "batch: an output per `size` samples (the original design)", choices=MODES)


def size_setting(default: int, what: str) -> Setting:
    return Setting("size", "int", default, "samples", f"{what} window length", min=1, max=99)


class WindowedSignal:
    """A calibrated, windowed signal; remembers when its output stands for."""

    def __init__(self, mode: str, size: int, reducer, offset: float, scale: float):
        window = MovingWindowFilter(size, reducer) if mode == "moving" else BatchFilter(size, reducer)
        self.pipeline = chain(OffsetCalibration(offset, scale), window)
        self.size = size
        self._times: deque[float] = deque(maxlen=size)
        self.value: Optional[float] = None
        self.t_value: Optional[float] = None
        self.count = 0

    def push(self, t: float, raw: float) -> bool:
        """Push one raw sample taken at t; True when a new output came out."""
        self._times.append(t)
        out = self.pipeline.push(float(raw))
        if out is None:
            return False
        self.value = out
        # the output summarises the last `size` samples: it stands for their mean time
        self.t_value = sum(self._times) / len(self._times)
        self.count += 1
        return True

    def reset(self) -> None:
        self.pipeline.reset()
        self._times.clear()
        self.value = self.t_value = None
        self.count = 0
