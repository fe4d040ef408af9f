"""A module that raises while the run is cleaned up costs nothing else: the
trace gets its `end` line, every module is told and closed, the signal
handlers come back, and the problem is one line in the run's errors (no
traceback)."""
import signal

import pytest

from executive.config import robot_config_from_dict
from fakes import Counter, KinematicDriver
from plugins.odometry.odometer import MidpointOdometer
from test_runtime import REG, run

CLOSED: list = []
FINISHED: list = []


class Watched(Counter):
    """A service that notes being told how the run ended and being closed."""

    NAME = "watched"

    def finish(self, status, reason):
        FINISHED.append(self.NAME)

    def close(self):
        CLOSED.append(self.NAME)


class BadFinish(Watched):
    NAME = "bad_finish"

    def finish(self, status, reason):
        raise RuntimeError("finish went wrong")


class BadClose(Watched):
    NAME = "bad_close"

    def close(self):
        raise OSError("port already gone")


class InterruptedFinish(Watched):
    NAME = "interrupted_finish"

    def finish(self, status, reason):
        raise KeyboardInterrupt  # a second Ctrl-C while the run winds down


class LostOdometer(MidpointOdometer):
    """Its pose fails once the motors were stopped for the shutdown."""

    NAME = "lost"

    def close(self):
        CLOSED.append(self.NAME)

    @property
    def pose(self):
        if self.robot.driver.stop_calls:
            raise RuntimeError("encoder gone")
        return super().pose


class NotedDriver(KinematicDriver):
    NAME = "noted_driver"

    def close(self):
        CLOSED.append(self.NAME)


for cls in (Watched, BadFinish, BadClose, InterruptedFinish, LostOdometer, NotedDriver):
    REG.add_module(cls)


def robot(corrector="watched", odometer="midpoint"):
    return robot_config_from_dict({"modules": {"driver": {"use": "kinematic"}, "odometer": {"use": odometer},
                                               "odometry_corrector": {"use": corrector}}}, REG)


@pytest.fixture(autouse=True)
def own_sigterm_handler():
    CLOSED.clear()
    FINISHED.clear()

    def mine(signum, frame):
        pass

    old = signal.signal(signal.SIGTERM, mine)
    yield mine
    signal.signal(signal.SIGTERM, old)


@pytest.mark.parametrize("cfg, words, closed", [
    (robot(odometer="lost"), "odometer 'lost' pose: RuntimeError: encoder gone", ["watched", "lost"]),
    (robot("bad_finish"), "odometry_corrector 'bad_finish' finish(): RuntimeError: finish went wrong",
     ["bad_finish"]),
    (robot("bad_close"), "odometry_corrector 'bad_close' close(): OSError: port already gone", []),
    (robot("interrupted_finish"), "odometry_corrector 'interrupted_finish' finish(): interrupted (Ctrl-C)",
     ["interrupted_finish"]),
])
def test_a_module_raising_in_the_cleanup_costs_nothing_else(tmp_path, capsys, own_sigterm_handler,
                                                            cfg, words, closed):
    result, lines, runner = run(tmp_path, "root:\n  drive: {distance_cm: 5}\n", cfg=cfg)
    assert result.status == "SUCCESS" and result.reason == "mission complete"
    assert lines[-1]["type"] == "end" and lines[-1]["status"] == "SUCCESS"
    assert sorted(CLOSED) == sorted(closed)  # every module closed, the failing one tried
    assert signal.getsignal(signal.SIGTERM) is own_sigterm_handler
    assert all(v == 0.0 for v in runner.robot.driver.speeds.values())
    assert len(result.errors) == 1 and words in result.errors[0], result.errors
    assert result.errors[0].startswith("cleanup: ")
    err = capsys.readouterr().err
    assert "Traceback" not in err and "File \"" not in err


def test_every_module_is_closed_when_several_fail(tmp_path, capsys):
    # the odometer's pose fails and the corrector's close: the driver, closed last, still is
    cfg = robot_config_from_dict({"modules": {"driver": {"use": "noted_driver"}, "odometer": {"use": "lost"},
                                              "odometry_corrector": {"use": "bad_close"}}}, REG)
    result, lines, runner = run(tmp_path, "root:\n  drive: {distance_cm: 5}\n", cfg=cfg)
    assert lines[-1]["type"] == "end" and lines[-1]["status"] == "SUCCESS"
    assert CLOSED == ["lost", "noted_driver"] and FINISHED == ["bad_close"]
    assert result.errors == ["cleanup: odometer 'lost' pose: RuntimeError: encoder gone",
                             "cleanup: odometry_corrector 'bad_close' close(): OSError: port already gone"]
    assert result.pose_est is None and result.pose_true is not None
    assert "Traceback" not in capsys.readouterr().err
