"""The colour filter service: the mean of each colour sensor's reflected light
after a per-sensor calibration (see windowed_signal.py), with gridline
detection (line_detector.py) on the filtered values."""
from __future__ import annotations

from collections import deque
from typing import Optional

from executive import ColourFilter, IStallionError, LineCrossing, Setting

from .filter_math import mean
from .line_detector import LineDetector
from .windowed_signal import WindowedSignal, mode_setting, size_setting


class FilterConfigError(IStallionError):
    pass


def _calibration_settings(side: str) -> tuple[Setting, Setting]:
    return (Setting(f"{side}_offset", "float", 0.0, "%", f"calibration of the {side} sensor: added after scale",
                    min=-100.0, max=100.0),
            Setting(f"{side}_scale", "float", 1.0, "", f"calibration of the {side} sensor: raw multiplier",
                    min=0.1, max=10.0))


class ColourMeanFilter(ColourFilter):
    NAME = "mean"
    DESCRIPTION = ("mean of each colour sensor's reflected light after a per-sensor offset/scale "
                   "calibration, with gridline detection (hysteresis) on the filtered value")
    SETTINGS = (
        mode_setting("moving"),
        size_setting(3, "mean"),
        *_calibration_settings("left"),
        *_calibration_settings("right"),
        Setting("line_below", "float", 27.0, "%", "a sensor is on a gridline once its filtered value is below this",
                min=0.0, max=100.0),
        Setting("floor_above", "float", 38.0, "%", "and off it again once the value is above this "
                "(line times are taken at the level midway between the two)", min=0.0, max=100.0),
    )
    EVENTS_KEPT = 64

    def __init__(self, **settings):
        super().__init__(**settings)
        s = self.settings
        if not s["line_below"] < s["floor_above"]:
            raise FilterConfigError(f"colour_filter 'mean': line_below ({s['line_below']:g}) must be "
                                    f"below floor_above ({s['floor_above']:g})")
        self._signals = {side: WindowedSignal(s["mode"], s["size"], mean, s[f"{side}_offset"],
                                              s[f"{side}_scale"])
                         for side in self.SIDES}
        self._detectors = {side: LineDetector(s["line_below"], s["floor_above"]) for side in self.SIDES}
        # what update needs per side, looked up once (it runs every cycle)
        self._lanes = tuple((side, self._signals[side], self._detectors[side].push) for side in self.SIDES)
        self._count = 0
        self._events: deque[tuple[int, str, LineCrossing]] = deque(maxlen=self.EVENTS_KEPT)
        self._line_count = 0   # serial of the latest line crossing

    @property
    def window(self) -> int:
        return self.settings["size"]

    @property
    def count(self) -> int:
        return self._count

    @property
    def line_count(self) -> int:
        return self._line_count

    def value(self, side: str) -> Optional[float]:
        """Latest filtered reflected light of 'left' or 'right' (None before the first)."""
        return self._signals[side].value

    def on_line(self, side: str) -> bool:
        """Is this sensor on a gridline now (hysteresis state)?"""
        return self._detectors[side].on_line

    def crossings_since(self, serial: int) -> list[tuple[int, str, LineCrossing]]:
        """Line crossings completed after `serial` (oldest first): (serial, side, crossing).

        Keep the last serial you saw and pass it next time; only the latest
        EVENTS_KEPT are remembered.
        """
        newer = []
        for e in reversed(self._events):   # serials grow along the deque: stop at the first old one
            if e[0] <= serial:
                break
            newer.append(e)
        newer.reverse()
        return newer

    def update(self, frame, now: float) -> None:
        fresh = False
        colour = frame.colour
        for side, sig, detect in self._lanes:
            raw = colour.get(side)
            if raw is None:
                continue
            if not sig.push(now, raw):
                continue
            fresh = True
            crossing = detect(sig.t_value, sig.value)
            if crossing is not None:
                self._line_count += 1
                self._events.append((self._line_count, side, crossing))
        if fresh:
            self._count += 1

    def reset(self) -> None:
        for side in self.SIDES:
            self._signals[side].reset()
            self._detectors[side].reset()
        self._count = 0
        self._events.clear()
        self._line_count = 0
