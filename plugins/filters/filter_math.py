"""Sensor filtering as pure functions and small stateful classes.

Reducers turn a window of samples into one value (median, mean). Stages
(BatchFilter, MovingWindowFilter, OffsetCalibration) share one protocol:
``push(sample) -> value | None`` (None: nothing to emit yet) and ``reset()``.
``chain(*stages)`` pipes stages; a None from one stage stops the sample there.
No clock: when samples are taken is the caller's business.
"""
from __future__ import annotations

import math
from collections import deque
from typing import Callable, Iterable, Optional, Sequence


Reducer = Callable[[Sequence[float]], float]


# Below this many samples a plain sort beats numpy's call overhead by far
# (a filter window of 3-9 samples is pushed every control cycle).
SMALL = 32


NO_SAMPLES = "need at least one sample"


def median(samples: Iterable[float]) -> float:
    """Median: O(n) by selection (numpy.partition, introselect) for long
    windows; a sort of a handful of samples for short ones.

    Odd n: the middle value; even n: the mean of the two middle values.
    """
    values = samples if isinstance(samples, list) else list(samples)   # (a window pushes a list)
    n = len(values)
    if not n:
        raise ValueError(NO_SAMPLES)
    mid = n // 2
    if n <= SMALL:
        ordered = sorted(values)
        return float(ordered[mid]) if n % 2 else 0.5 * (float(ordered[mid - 1]) + float(ordered[mid]))
    import numpy as np  # only long windows need it; keeps start-up light

    arr = np.asarray(values, dtype=float)
    if n % 2:
        return float(np.partition(arr, mid)[mid])
    # one selection places both middle order statistics
    part = np.partition(arr, (mid - 1, mid))
    return 0.5 * (float(part[mid - 1]) + float(part[mid]))


def mean(samples: Iterable[float]) -> float:
    """Arithmetic mean."""
    values = samples if isinstance(samples, list) else list(samples)
    if not values:
        raise ValueError(NO_SAMPLES)
    return math.fsum(values) / len(values)


def _check_size(size: int) -> int:
    if isinstance(size, bool) or not isinstance(size, int) or size < 1:
        raise ValueError(f"filter size must be an integer >= 1, got {size!r}")
    return size


class BatchFilter:
    """Collect ``size`` samples, emit ``reducer(batch)``, start a new batch.

    The original design's choice: one output per ``size`` inputs, so the
    output rate is 1/(size*T) for a poll period T. ``push`` returns None
    until a batch is complete.
    """

    def __init__(self, size: int, reducer: Reducer = median):
        self.size = _check_size(size)
        self.reducer = reducer
        self._batch: list[float] = []

    def push(self, sample: float) -> Optional[float]:
        self._batch.append(sample)
        if len(self._batch) < self.size:
            return None
        batch, self._batch = self._batch, []
        return self.reducer(batch)

    def reset(self) -> None:
        self._batch = []


class MovingWindowFilter:
    """Emit ``reducer`` over the last ``size`` samples on every push.

    By default nothing is emitted (None) until the window is full, so every
    output is over exactly ``size`` samples. With ``emit_before_full=True``
    it emits from the first sample, over the samples seen so far.
    """

    def __init__(self, size: int, reducer: Reducer = median, emit_before_full: bool = False):
        self.size = _check_size(size)
        self.reducer = reducer
        self.emit_before_full = emit_before_full
        self._window: deque[float] = deque(maxlen=self.size)

    def push(self, sample: float) -> Optional[float]:
        window = self._window
        window.append(sample)
        if len(window) < self.size and not self.emit_before_full:
            return None
        return self.reducer(list(window))

    def reset(self) -> None:
        self._window.clear()


class OffsetCalibration:
    """Systematic-error correction: ``scale * raw + offset``. Stateless."""

    def __init__(self, offset: float, scale: float = 1.0):
        if not (math.isfinite(offset) and math.isfinite(scale)):
            raise ValueError(f"calibration offset/scale must be finite, got {offset}, {scale}")
        self.offset = offset
        self.scale = scale

    def apply(self, raw: float) -> float:
        return self.scale * raw + self.offset

    __call__ = push = apply

    def reset(self) -> None:
        pass


class Chain:
    """Stages applied in order; see ``chain``."""

    def __init__(self, stages: Sequence):
        if not stages:
            raise ValueError("chain needs at least one stage")
        for stage in stages:
            if not hasattr(stage, "push"):
                raise ValueError(f"chain stage {stage!r} has no push(sample) method")
        self.stages = tuple(stages)

    def push(self, sample: float) -> Optional[float]:
        value: Optional[float] = sample
        for stage in self.stages:
            value = stage.push(value)
            if value is None:
                return None
        return value

    def reset(self) -> None:
        for stage in self.stages:
            stage.reset()


def chain(*stages) -> Chain:
    """Pipe stages: each stage's output is the next stage's input.

    E.g. ``chain(OffsetCalibration(-2.0), BatchFilter(5, median))`` calibrates
    every raw sample and emits the median of each batch of five.
    """
    return Chain(stages)
