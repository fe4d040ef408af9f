"""The ultrasonic filter service: the median of the front distance, after an
offset/scale calibration (see windowed_signal.py)."""
from __future__ import annotations

from typing import Optional

from executive import Setting, UltrasonicFilter

from .filter_math import median
from .windowed_signal import WindowedSignal, mode_setting, size_setting


class UltrasonicMedianFilter(UltrasonicFilter):
    NAME = "median"
    DESCRIPTION = ("median of the ultrasonic distance (robust to the sensor's 255 cm no-echo readings), "
                   "after an offset/scale calibration")
    SETTINGS = (
        mode_setting("moving"),
        size_setting(5, "median"),
        Setting("offset_cm", "float", 0.0, "cm", "calibration: added to every raw reading (after scale)",
                min=-100.0, max=100.0),
        Setting("scale", "float", 1.0, "", "calibration: every raw reading is multiplied by this",
                min=0.1, max=10.0),
    )

    def __init__(self, **settings):
        super().__init__(**settings)
        s = self.settings
        self._signal = WindowedSignal(s["mode"], s["size"], median, s["offset_cm"], s["scale"])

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

    def update(self, frame, now: float) -> None:
        raw = frame.ultrasonic_cm
        if raw is None:
            return
        self._signal.push(now, raw)

    def reset(self) -> None:
        self._signal.reset()
