"""Filter services: the ultrasonic median and the colour mean.

Each control cycle (or every 1/rate_hz) a service pushes the raw sample
through its pipeline, chain(calibration, window) from filter_math, and keeps
the latest output. Consumers read the latest value and a counter of new
values (so they can tell a fresh value from the same one read twice), and
the time the value stands for: the centre of the samples it summarises,
which takes the filter's delay out of anything timed on it.

Window modes: "moving" (the design's alternative: one output per sample,
over the last `size` samples) and "batch" (the design's choice: one output
per `size` samples).
"""
from __future__ import annotations

from collections import deque
from typing import Optional

from executive import IStallionError, Module, Port

from .filter_math import BatchFilter, MovingWindowFilter, OffsetCalibration, chain, mean, median
from .line_detector import LineCrossing, LineDetector

MODES = ("moving", "batch")
SIDES = ("left", "right")


class FilterConfigError(IStallionError):
    pass


def _mode_port(default: str) -> Port:
    return Port("mode", "str", default, "", "moving: an output per sample over the last `size`; "
                "batch: an output per `size` samples (the original design)", choices=MODES, allow_ref=False)


def _size_port(default: int, what: str) -> Port:
    return Port("size", "int", default, "samples", f"{what} window length", min=1, max=99, allow_ref=False)


class _Timed:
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


class UltrasonicMedianFilter(Module):
    ROLE = "ultrasonic_filter"
    NAME = "median"
    DESCRIPTION = ("median of the ultrasonic distance (robust to the sensor's 255 cm no-echo readings), "
                   "after an offset/scale calibration")
    SERVICE = True
    PORTS = (
        _mode_port("moving"),
        _size_port(5, "median"),
        Port("offset_cm", "float", 0.0, "cm", "calibration: added to every raw reading (after scale)",
             min=-100.0, max=100.0, allow_ref=False),
        Port("scale", "float", 1.0, "", "calibration: every raw reading is multiplied by this",
             min=0.1, max=10.0, allow_ref=False),
    )

    def __init__(self, **settings):
        super().__init__(**settings)
        s = self.settings
        self._signal = _Timed(s["mode"], s["size"], median, s["offset_cm"], s["scale"])
        self.raw_cm: Optional[float] = None

    @property
    def pipeline(self):
        return self._signal.pipeline

    @property
    def window(self) -> int:
        """Samples one output summarises (a consumer waits this many to flush old ones)."""
        return self._signal.size

    @property
    def distance_cm(self) -> Optional[float]:
        """Latest filtered distance (None until the first window is full)."""
        return self._signal.value

    @property
    def count(self) -> int:
        """How many filtered values have come out (a new value increments it)."""
        return self._signal.count

    @property
    def t_value(self) -> Optional[float]:
        """The time the latest value stands for (centre of its samples)."""
        return self._signal.t_value

    def value(self) -> Optional[float]:
        return self._signal.value

    def update(self, frame, now: float) -> None:
        raw = frame.ultrasonic_cm
        if raw is None:
            return
        self.raw_cm = float(raw)
        self._signal.push(now, raw)

    def reset(self) -> None:
        self._signal.reset()
        self.raw_cm = None


class ColourMeanFilter(Module):
    ROLE = "colour_filter"
    NAME = "mean"
    DESCRIPTION = ("mean of each colour sensor's reflected light after a per-sensor offset/scale "
                   "calibration, with gridline detection (hysteresis) on the filtered value")
    SERVICE = True
    PORTS = (
        _mode_port("moving"),
        _size_port(3, "mean"),
        Port("left_offset", "float", 0.0, "%", "calibration of the left sensor: added after scale",
             min=-100.0, max=100.0, allow_ref=False),
        Port("left_scale", "float", 1.0, "", "calibration of the left sensor: raw multiplier",
             min=0.1, max=10.0, allow_ref=False),
        Port("right_offset", "float", 0.0, "%", "calibration of the right sensor: added after scale",
             min=-100.0, max=100.0, allow_ref=False),
        Port("right_scale", "float", 1.0, "", "calibration of the right sensor: raw multiplier",
             min=0.1, max=10.0, allow_ref=False),
        Port("line_below", "float", 27.0, "%", "a sensor is on a gridline once its filtered value is below this",
             min=0.0, max=100.0, allow_ref=False),
        Port("floor_above", "float", 38.0, "%", "and off it again once the value is above this "
             "(line times are taken at the level midway between the two)", min=0.0, max=100.0,
             allow_ref=False),
    )
    EVENTS_KEPT = 64

    def __init__(self, **settings):
        super().__init__(**settings)
        s = self.settings
        if not s["line_below"] < s["floor_above"]:
            raise FilterConfigError(f"colour_filter 'mean': line_below ({s['line_below']:g}) must be "
                                    f"below floor_above ({s['floor_above']:g})")
        self._signals = {side: _Timed(s["mode"], s["size"], mean, s[f"{side}_offset"], s[f"{side}_scale"])
                         for side in SIDES}
        self._detectors = {side: LineDetector(s["line_below"], s["floor_above"]) for side in SIDES}
        self.raw: dict[str, float] = {}
        self.count = 0
        self._events: deque[tuple[int, str, LineCrossing]] = deque(maxlen=self.EVENTS_KEPT)
        self.line_count = 0   # serial of the latest line crossing

    def pipeline(self, side: str):
        return self._signals[side].pipeline

    @property
    def window(self) -> int:
        return self.settings["size"]

    def value(self, side: str) -> Optional[float]:
        """Latest filtered reflected light of 'left' or 'right' (None before the first)."""
        return self._signals[side].value

    def t_value(self, side: str) -> Optional[float]:
        return self._signals[side].t_value

    def on_line(self, side: str) -> bool:
        """Is this sensor on a gridline now (hysteresis state)?"""
        return self._detectors[side].on_line

    def crossings_since(self, serial: int) -> list[tuple[int, str, LineCrossing]]:
        """Line crossings completed after `serial` (oldest first): (serial, side, crossing).

        Keep the last serial you saw and pass it next time; only the latest
        EVENTS_KEPT are remembered.
        """
        return [e for e in self._events if e[0] > serial]

    def update(self, frame, now: float) -> None:
        fresh = False
        for side in SIDES:
            raw = frame.colour.get(side)
            if raw is None:
                continue
            self.raw[side] = float(raw)
            sig = self._signals[side]
            if not sig.push(now, raw):
                continue
            fresh = True
            crossing = self._detectors[side].push(sig.t_value, sig.value)
            if crossing is not None:
                self.line_count += 1
                self._events.append((self.line_count, side, crossing))
        if fresh:
            self.count += 1

    def reset(self) -> None:
        for side in SIDES:
            self._signals[side].reset()
            self._detectors[side].reset()
        self.raw = {}
        self.count = 0
        self._events.clear()
        self.line_count = 0
