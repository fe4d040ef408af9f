"""Holding the robot still for the ground station, and the vehicle's clock.

The link holds the robot (robot.pause) until MISSION_START, while the ground
station has it paused, and while the link is lost under the `hold` policy;
it reports the mission state (HEARTBEAT) from that and the robot's own.

Timers.  The vehicle's timers (re-requests, link loss, telemetry rates) run
on the executive clock, except in a free-running simulation talking to an
outside ground station: that ground station lives on the wall clock, so the
vehicle does too, and while the robot is held (before start, paused, link
lost) each cycle is paced to the wall clock, so waiting for an operator does
not eat the run's time limit in a few seconds.  Once started, the simulation
runs as fast as it can again.
"""
from __future__ import annotations

import time


class Hold:
    """Why the robot is held still, if it is; the link's pause of the robot."""

    def __init__(self, hold_until_start: bool):
        self.hold_until_start = hold_until_start
        self.started = False            # MISSION_START came
        self.gcs_paused = False         # DO_PAUSE_CONTINUE 0, until 1 or a start
        self.link_lost = False          # the `hold` policy while the link is lost
        self._i_paused = False

    @property
    def waiting_for_start(self) -> bool:
        return self.hold_until_start and not self.started

    def reason(self) -> str | None:
        if self.waiting_for_start:
            return "waiting for MISSION_START"
        if self.gcs_paused:
            return "paused by the ground station"
        if self.link_lost:
            return "ground-station link lost"
        return None

    def apply(self, robot) -> None:
        """Pause the robot while there is a reason; resume it (only a pause of ours) after."""
        reason = self.reason()
        if reason is not None and not robot.paused:
            robot.event("link_hold", reason=reason)
            robot.pause()
            self._i_paused = True
        elif reason is None and robot.paused and self._i_paused:
            self._i_paused = False
            robot.resume()

    def state(self, robot) -> str:
        """The mission state the vehicle reports while the run goes on."""
        if robot.estop_reason is not None:
            return "estopped"
        if self.waiting_for_start:
            return "idle"
        return "paused" if robot.paused else "running"


class VehicleClock:
    """The vehicle's time: the executive clock (plus the in-process ground station's
    steps), or the wall clock against an outside ground station in a simulation."""

    def __init__(self):
        self.wall = False
        self._wall0 = 0.0
        self._offset = 0.0
        self._anchor = None             # (executive, wall) time when the robot began to be held
        self._waiting = False

    def start(self, wall: bool) -> None:
        self.wall = wall
        self._wall0 = time.monotonic()

    def time(self, now: float) -> float:
        """The vehicle's time at executive time `now`."""
        if self.wall:
            return time.monotonic() - self._wall0
        return now + self._offset

    def skip(self, dt: float) -> None:
        """The vehicle's time moves on by dt while the executive clock stands (deliver)."""
        self._offset += dt

    def note_waiting(self) -> None:
        """A behaviour waits for the start this cycle."""
        self._waiting = True

    def pace(self, now: float, paused: bool) -> None:
        """On the wall clock, held cycles take as long on the wall as on the executive clock
        (counted from the first held cycle, so no jitter adds up, and an executive clock
        that keeps to the wall already, `--realtime`, is never slowed down further)."""
        waiting, self._waiting = self._waiting, False
        if not (self.wall and (paused or waiting)):
            self._anchor = None
            return
        wall = time.monotonic()
        if self._anchor is None:
            self._anchor = (now, wall)
            return
        late = (now - self._anchor[0]) - (wall - self._anchor[1])
        if late > 0:
            time.sleep(late)
