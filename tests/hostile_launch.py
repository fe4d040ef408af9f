"""`istallion` with the sim driver made observable and slow where a test asks
(tests/test_hostile_runs.py runs it as a real process and sends it real signals).

Environment:
  HOSTILE_SLOW_START=S   the sim driver's start() prints "START" on stdout, then sleeps S seconds
  HOSTILE_START_RAISES=1 the sim driver's start() raises RuntimeError (after printing "START")
  HOSTILE_SLOW_STOP=S    the first stop_all() prints "STOPPING", then sleeps S seconds
  HOSTILE_SLOW_MONITOR=S --monitor: prints "MONITOR" when it waits for the monitor's URL, then sleeps S seconds
  HOSTILE_SLOW_PICTURE=S write_outputs() (the trajectory picture) prints "DRAWING", then sleeps S seconds
Every stop_all() prints "STOP_ALL" on stdout once it has stopped the motors.
"""
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))

import plugins.sim.driver as sim_driver  # noqa: E402

_start, _stop_all = sim_driver.SimDriver.start, sim_driver.SimDriver.stop_all
_write_outputs = sim_driver.SimDriver.write_outputs
_slow_stop = [float(os.environ.get("HOSTILE_SLOW_STOP", "0"))]


def start(self):
    print("START", flush=True)
    if os.environ.get("HOSTILE_START_RAISES"):
        raise RuntimeError("the motor port is gone")
    time.sleep(float(os.environ.get("HOSTILE_SLOW_START", "0")))
    _start(self)


def stop_all(self):
    if _slow_stop[0]:
        print("STOPPING", flush=True)
        delay, _slow_stop[0] = _slow_stop[0], 0
        time.sleep(delay)
    _stop_all(self)
    print("STOP_ALL", flush=True)


def write_outputs(self, out_dir, history):
    if os.environ.get("HOSTILE_SLOW_PICTURE"):
        print("DRAWING", flush=True)
        time.sleep(float(os.environ["HOSTILE_SLOW_PICTURE"]))
    return _write_outputs(self, out_dir, history)


sim_driver.SimDriver.start, sim_driver.SimDriver.stop_all = start, stop_all
sim_driver.SimDriver.write_outputs = write_outputs

from executive import cli_run  # noqa: E402
from executive.cli import main  # noqa: E402

_read_url = cli_run.LiveMonitor._read_url


def read_url(self):
    if os.environ.get("HOSTILE_SLOW_MONITOR"):
        print("MONITOR", flush=True)
        time.sleep(float(os.environ["HOSTILE_SLOW_MONITOR"]))
    return _read_url(self)


cli_run.LiveMonitor._read_url = read_url

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
