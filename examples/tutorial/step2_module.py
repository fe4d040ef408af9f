"""Tutorial step 2: a module for a role, here an ultrasonic filter.

A module subclasses its role's class from `executive` and provides every
member the class declares (the registry refuses it otherwise, naming what is
missing). An ultrasonic filter is a service: the control loop calls
`update(frame, now)` every cycle with the raw reading.
"""
import statistics
from collections import deque

from executive import Setting, UltrasonicFilter


class PlainMedian(UltrasonicFilter):
    NAME = "plain_median"
    DESCRIPTION = "median of the last `size` raw readings (a no-frills moving median)"
    SETTINGS = (Setting("size", "int", 5, description="readings in the window", min=1, max=31),)

    def bind(self, robot):
        super().bind(robot)
        self.reset()

    def reset(self):
        self._window = deque(maxlen=self.settings["size"])
        self._value = None
        self._count = 0

    def update(self, frame, now):
        if frame.ultrasonic_cm is None:
            return
        self._window.append(frame.ultrasonic_cm)
        if len(self._window) == self._window.maxlen:
            self._value = statistics.median(self._window)
            self._count += 1

    # the role's contract: what consumers (localizers, the pilot) read
    @property
    def distance_cm(self):
        return self._value

    @property
    def count(self):
        return self._count

    @property
    def window(self):
        return self.settings["size"]


def register(registry):
    registry.add_module(PlainMedian)
