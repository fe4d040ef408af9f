"""The localizer services' one way of recording the odometer heading every cycle while a routine runs."""
from types import SimpleNamespace

import pytest

from executive import Pose
from plugins.localization.light_localizer import CrossingLocalizer
from plugins.localization.ultrasonic_localizer import WallEdgeLocalizer


class _Robot:
    def __init__(self):
        self.pose = Pose(0.0, 0.0, 10.0)
        self.filter = SimpleNamespace(distance_cm=40.0)

    def module(self, role):
        assert role == "ultrasonic_filter"
        return self.filter


@pytest.mark.parametrize("cls", [CrossingLocalizer, WallEdgeLocalizer])
def test_a_localizer_records_headings_only_while_a_routine_records(cls):
    from plugins.localization.recording import RecordsHeading

    assert issubclass(cls, RecordsHeading)
    loc, robot = cls(), _Robot()
    loc.bind(robot)
    loc.update(None, 0.0)
    assert len(loc.track) == 0                      # no routine: nothing recorded

    def routine():
        with loc.recorded():
            while True:
                yield

    steps = routine()
    next(steps)
    for i in (1, 2, 3):
        robot.pose = Pose(0.0, 0.0, 10.0 + 5 * i)
        loc.update(None, 0.01 * i)
    assert loc.track.h == [15.0, 20.0, 25.0]
    steps.close()                                   # a routine stopped half-way stops the record
    loc.update(None, 0.04)
    assert len(loc.track) == 3 and not loc.recording
    next(routine())                                 # the next routine starts a fresh record
    assert len(loc.track) == 0
    loc.reset()
    assert not loc.recording


def test_the_ultrasonic_localizer_also_records_the_filtered_distance():
    loc, robot = WallEdgeLocalizer(), _Robot()
    loc.bind(robot)
    with loc.recorded():
        loc.update(None, 0.0)
        robot.filter.distance_cm = None
        loc.update(None, 0.01)
    loc.update(None, 0.02)
    assert loc.distances == [40.0, None] and len(loc.track) == 2
    with loc.recorded():
        assert loc.distances == [] and len(loc.track) == 0
    loc.update(None, 0.03)
    loc.reset()
    assert loc.distances == [] and len(loc.track) == 0
