"""The `link` role's `mavlink` module: the Vehicle wired into the control loop.

Once per control cycle (`update`, a service after the odometer) it hands the
pose to the vehicle, lets it read a bounded number of messages
(`max_messages_per_cycle`) and acts on what the ground station asked:

  parameter set    -> the mission's blackboard key (bridge.py has the table)
  mission upload   -> blackboard `mission_items`; next_item runs them
  MISSION_START    -> the robot, held still since the run began, goes
  pause / continue -> robot.pause() / robot.resume()
  emergency stop   -> robot.emergency_stop(): motors stopped at once, the
                      loop halts the tree in this same cycle
  disarm           -> the run ends (stopped by the ground station)
  fire now         -> the launcher's shot sequence, run from here
  link lost        -> the LINK_LOSS policy: continue, hold still, or stop

Robot events go back as STATUSTEXT; the link's own events (`link_*`) go in
the trace.  The signing key is read from the environment or a key file and
appears nowhere else.

Timers.  The vehicle's timers (re-requests, link loss, telemetry rates) run
on the executive clock, except in a free-running simulation talking to an
outside ground station: that ground station lives on the wall clock, so the
vehicle does too, and while the robot is held (before start, paused, link
lost) each cycle is paced to the wall clock, so waiting for an operator does
not eat the run's time limit in a few seconds.  Once started, the simulation
runs as fast as it can again.
"""
from __future__ import annotations

import json
import logging
import time

from py_trees.blackboard import Blackboard

from executive import IStallionError, Link, Port

from . import bridge
from .keys import DEFAULT_KEY_ENV, SigningKeyError, load_signing_key
from .params import ParamError

# pymavlink (gcs_client, vehicle) is imported when a link opens, not when the
# plugin registers: `istallion validate` and `plugins` need only the ports.

log = logging.getLogger("istallion.mavlink")

DELIVER_STEP_S = 0.01        # vehicle time per step while the in-process ground station talks
SECURITY_REPORT_S = 1.0      # at most one link_rejected event per second of executive time
UNSIGNED_FIRE = ("the link is not signed: set the signing key (ISTALLION_MAVLINK_KEY or key_file), "
                 "or pass --allow-unsigned-fire")

QUIET_EVENTS = ("odometry_correction", "launcher")
EVENT_SEVERITY = {"estop": "critical", "localization_failed": "error", "fire_failed": "error",
                  "link_lost": "warning", "link_rejected": "warning", "link_fire_disabled": "warning",
                  "paused": "notice", "resumed": "notice", "link_start": "notice"}


def event_text(kind: str, data: dict) -> str:
    """A robot event as one short line of text (STATUSTEXT)."""
    if kind == "log" and "message" in data:
        return str(data["message"])
    parts = []
    for k, v in data.items():
        if k == "node":
            continue
        parts.append(f"{k}={_short(v)}")
    return kind + (" " + " ".join(parts) if parts else "")


def _short(v) -> str:
    if isinstance(v, float):
        return f"{v:.1f}"
    if isinstance(v, (list, tuple)):
        return "(" + ",".join(_short(x) for x in v) + ")"
    if isinstance(v, dict):
        return "{" + " ".join(f"{k}={_short(x)}" for k, x in v.items()) + "}"
    return str(v)


def fire_refusal(signed: bool, allow_unsigned: bool, simulated: bool) -> str | None:
    """Why fire over the link is refused, or None: a wall-clock run (`istallion run`)
    needs a signed link or the explicit allow_unsigned_fire."""
    if signed or allow_unsigned or simulated:
        return None
    return UNSIGNED_FIRE


class MavlinkLink(Link):
    NAME = "mavlink"
    DESCRIPTION = ("MAVLink 2 vehicle (SPEC §6): map information as parameters, mission items, commands "
                   "(start, pause/continue, fire now, emergency stop), telemetry, signing")
    PORTS = (
        Port("url", "str", "udpin:0.0.0.0:14550", "", "where the vehicle listens: udpin:HOST:PORT (a ground "
             "station connects with udpout:ROBOT:PORT; port 0 picks a free one), tcpin:, tcp:, a serial port"),
        Port("system_id", "int", 1, "", "MAVLink system id of the robot", min=1, max=255),
        Port("component_id", "int", 1, "", "MAVLink component id (1: autopilot)", min=1, max=255),
        Port("key_env", "str", DEFAULT_KEY_ENV, "", "environment variable holding the signing key (64 hex "
             "digits, or a passphrase as MAVProxy's `signing key`); empty: do not look"),
        Port("key_file", "str", "", "", "file holding the signing key, used when the variable is not set"),
        Port("hold_until_start", "bool", True, "", "hold the robot still until the ground station sends "
             "MISSION_START (false: the tree runs at once; use wait_for_start where it should wait)"),
        Port("link_loss", "str", "continue", "", "when the ground station falls silent: continue the "
             "mission, hold still until it is back, or stop the run (parameter LINK_LOSS 0/1/2)",
             choices=bridge.LINK_LOSS_POLICIES),
        Port("link_timeout_s", "float", 3.0, "s", "no ground-station HEARTBEAT for this long: link lost",
             min=0.1),
        Port("telemetry_hz", "float", 5.0, "Hz", "LOCAL_POSITION_NED + ATTITUDE rate", min=0.1, max=50.0),
        Port("max_messages_per_cycle", "int", 64, "", "messages read per control cycle at most (a flood "
             "waits for the next cycle instead of stretching this one)", min=1),
        Port("allow_unsigned_fire", "bool", False, "", "accept fire commands and fire items on an unsigned "
             "link in a wall-clock run (`istallion run --allow-unsigned-fire`)"),
        Port("statustext_events", "bool", True, "", "send the robot's events to the ground station as "
             "STATUSTEXT"),
        Port("quiet_events", "list", list(QUIET_EVENTS), "", "event kinds not sent as STATUSTEXT (frequent "
             "ones; they are still in the trace)"),
    )

    def __init__(self, **settings):
        super().__init__(**settings)
        self.vehicle: Vehicle | None = None
        self._reset_state()

    def _reset_state(self) -> None:
        self.vehicle = None
        self._gcs = None  # the in-process GroundStation of deliver()
        self._key: bytes | None = None
        self._bindings: dict[str, bridge.Binding] = {}     # blackboard key -> binding
        self._by_param: dict[str, bridge.Binding] = {}     # parameter id -> binding
        self._synced: dict = {}
        self._in_process = False
        self._wall = False
        self._wall0 = 0.0
        self._offset = 0.0
        self._last_now = None
        self._last_wall = None
        self._started = False
        self._gcs_paused = False
        self._link_hold = False
        self._i_paused = False
        self._waiting_cycle = False
        self._finished = False
        self._fire_queue = 0
        self._shot = None
        self._shots_fired = 0
        self._pending_seq: int | None = None
        self._last_pose = None
        self._security_seen = None
        self._next_security = float("-inf")

    def bind(self, robot) -> None:
        super().bind(robot)
        robot.listeners.append(self._on_robot_event)

    # ---- Link API -------------------------------------------------------------

    def started(self) -> bool:
        return self._started

    def deliver(self, instructions) -> None:
        """The instructions through the link: an in-process ground station on loopback sets
        the parameters, uploads the items and starts the mission, before the first tick."""
        self._in_process = True
        vehicle = self._ensure_vehicle()
        addr = vehicle.bound_address()
        if addr is None or not self.settings["url"].startswith("udpin"):
            raise IStallionError(f"link: instructions go through the link over UDP; the url "
                                 f"'{self.settings['url']}' is not a udpin:HOST:PORT")
        host = "127.0.0.1" if addr[0] in ("0.0.0.0", "") else addr[0]
        from .gcs_client import GCSError, GroundStation

        self._gcs = GroundStation(f"udpout:{host}:{addr[1]}", signing_key=self._key,
                                  target_system=self.settings["system_id"],
                                  target_component=self.settings["component_id"],
                                  clock=lambda: self._vtime(self.robot.clock.now()), idle=self._deliver_step)
        try:
            self._gcs.connect()
            self._gcs.send_instructions(instructions.parameters, instructions.items)
            self._gcs.start()
        except (GCSError, ValueError) as exc:
            raise IStallionError(f"link: the in-process ground station could not send "
                                 f"{instructions.path}: {exc}") from None

    def _deliver_step(self) -> None:
        self._offset += DELIVER_STEP_S
        now = self.robot.clock.now()
        self.vehicle.service(self._vtime(now))
        self._handle_events()

    # ---- for the mission-item behaviours -----------------------------------------

    def note_waiting(self) -> None:
        """wait_for_start is waiting this cycle (pace a free-running simulation)."""
        self._waiting_cycle = True

    def take_jump(self) -> int | None:
        """The item the ground station asked to run next (set current, new mission), once."""
        seq, self._pending_seq = self._pending_seq, None
        return seq

    def jump_pending(self) -> bool:
        return self._pending_seq is not None

    def set_current(self, seq: int) -> None:
        if self.vehicle is not None and 0 <= seq < len(self.vehicle.mission_items()):
            self.vehicle.set_current(seq)

    def item_reached(self, seq: int) -> None:
        if self.vehicle is not None:
            self.vehicle.item_reached(seq)

    def stats(self) -> dict:
        return self.vehicle.stats() if self.vehicle is not None else {}

    # ---- the control cycle -----------------------------------------------------

    def update(self, frame, now: float) -> None:
        vehicle = self._ensure_vehicle()
        if self._gcs is not None:
            self._gcs.poll()            # the in-process ground station keeps its HEARTBEAT going
        self._send_pose(now)
        vehicle.service(self._vtime(now))
        self._handle_events()
        self._sync_params()
        self._report_security(now)
        self._apply_hold()
        self._step_fire(frame, now)
        vehicle.set_mission_state(self._state())
        self._pace(now)

    def _vtime(self, now: float) -> float:
        if self._wall:
            return time.monotonic() - self._wall0
        return now + self._offset

    def _ensure_vehicle(self) -> Vehicle:
        if self.vehicle is not None:
            return self.vehicle
        st = self.settings
        try:
            self._key = load_signing_key(st["key_env"] or None, st["key_file"] or None)
        except SigningKeyError as exc:
            raise IStallionError(f"link: {exc}") from None
        values = {k.lstrip("/"): v for k, v in Blackboard.storage.items()}
        specs, bindings, skipped = bridge.bind_blackboard(values, st["link_loss"])
        self._bindings = {b.key: b for b in bindings}
        self._by_param = {pid: b for b in bindings for pid in b.ids}
        self._synced = {b.key: _copy(values[b.key]) for b in bindings}
        from .vehicle import Vehicle, VehicleOptions

        options = VehicleOptions(telemetry_hz=st["telemetry_hz"], link_timeout_s=st["link_timeout_s"],
                                 max_messages_per_service=st["max_messages_per_cycle"])
        try:
            vehicle = Vehicle(st["url"], system_id=st["system_id"], component_id=st["component_id"],
                              params=specs, signing_key=self._key, options=options)
        except Exception as exc:        # pymavlink: OSError, ValueError for a bad URL, ...
            raise IStallionError(f"link: cannot open '{st['url']}': {exc}") from None
        clock = self.robot.clock
        self._wall = bool(clock.simulated) and not self._in_process
        self._wall0 = time.monotonic()
        vehicle.fire_refusal = fire_refusal(self._key is not None, st["allow_unsigned_fire"],
                                            bool(clock.simulated))
        vehicle.fire_check = self._fire_check
        self.vehicle = vehicle
        addr = vehicle.bound_address()
        self.robot.event("link_open", url=st["url"], port=addr[1] if addr else None,
                         signed=self._key is not None, parameters=len(specs),
                         skipped=[f"{k}: {why}" for k, why in skipped])
        if vehicle.fire_refusal and self.robot.has("ball_launcher"):
            log.warning("mavlink link: fire commands refused: %s", vehicle.fire_refusal)
            self.robot.event("link_fire_disabled", reason=vehicle.fire_refusal)
        return vehicle

    # ---- what the ground station asked ---------------------------------------------

    def _handle_events(self) -> None:
        for ev in self.vehicle.drain_events():
            handler = getattr(self, "_on_" + ev["kind"], None)
            if handler is not None:
                handler(ev)

    def _on_param(self, ev) -> None:
        name, value = ev["name"], ev["value"]
        if name == bridge.LINK_LOSS_ID:
            self.robot.event("link_param", param=name, value=bridge.LINK_LOSS_POLICIES[int(value)])
            return
        binding = self._by_param.get(name)
        if binding is None:             # map information the mission does not read
            self.robot.event("link_param", param=name, value=value, key=None)
            return
        current = Blackboard.storage.get("/" + binding.key)
        new = bridge.from_param(binding, current, name, value)
        Blackboard.set("/" + binding.key, new)
        self._synced[binding.key] = _copy(new)
        self.robot.event("link_param", param=name, value=value, key=binding.key, blackboard=new)

    def _on_mission(self, ev) -> None:
        items = self.vehicle.mission_items()
        Blackboard.set("/" + bridge.ITEMS_KEY, items)
        self._pending_seq = 0           # a new mission runs from its first item
        self.robot.event("link_mission", count=len(items),
                         items=[it["point"] if it["kind"] == "waypoint" else f"fire {it['count']}"
                                for it in items])

    def _on_mission_cleared(self, ev) -> None:
        Blackboard.set("/" + bridge.ITEMS_KEY, [])
        self._pending_seq = 0
        self.robot.event("link_mission", count=0, items=[])

    def _on_set_current(self, ev) -> None:
        self._pending_seq = ev["seq"]
        self.robot.event("link_current", seq=ev["seq"])

    def _on_start(self, ev) -> None:
        if not self._started:
            self._started = True
            self.robot.event("link_start")
        self._gcs_paused = False

    def _on_pause(self, ev) -> None:
        self._gcs_paused = True

    def _on_continue(self, ev) -> None:
        self._gcs_paused = False

    def _on_fire(self, ev) -> None:
        self._fire_queue += ev["count"]
        self.robot.event("link_fire", count=ev["count"])

    def _on_estop(self, ev) -> None:
        self.robot.emergency_stop(f"ground station ({ev['source']})")
        self.vehicle.set_mission_state("estopped")
        self.vehicle.send_status()

    def _on_disarm(self, ev) -> None:
        self.robot.event("link_stop")
        self.robot.stop("stopped by the ground station")

    def _on_arm(self, ev) -> None:
        self.vehicle.statustext("info", "arm: nothing to arm; MISSION_START runs the mission")

    def _on_link_lost(self, ev) -> None:
        policy = bridge.LINK_LOSS_POLICIES[int(self.vehicle.param(bridge.LINK_LOSS_ID))]
        self.robot.event("link_lost", policy=policy)
        if policy == "hold":
            self._link_hold = True
        elif policy == "stop":
            self.robot.emergency_stop("ground-station link lost")

    def _on_link_regained(self, ev) -> None:
        self._link_hold = False
        self.robot.event("link_regained")

    # ---- holding still, pacing --------------------------------------------------------

    def _hold_reason(self) -> str | None:
        if self.settings["hold_until_start"] and not self._started:
            return "waiting for MISSION_START"
        if self._gcs_paused:
            return "paused by the ground station"
        if self._link_hold:
            return "ground-station link lost"
        return None

    def _apply_hold(self) -> None:
        reason = self._hold_reason()
        robot = self.robot
        if reason is not None and not robot.paused:
            robot.event("link_hold", reason=reason)
            robot.pause()
            self._i_paused = True
        elif reason is None and robot.paused and self._i_paused:
            self._i_paused = False
            robot.resume()

    def _state(self) -> str:
        if self.robot.estop_reason is not None:
            return "estopped"
        if not self._started and self.settings["hold_until_start"]:
            return "idle"
        return "paused" if self.robot.paused else "running"

    def _pace(self, now: float) -> None:
        """In a free-running simulation with an outside ground station, a held cycle takes
        as long on the wall clock as on the executive clock."""
        wall = time.monotonic()
        waiting, self._waiting_cycle = self._waiting_cycle, False
        if self._wall and self._last_now is not None and (self.robot.paused or waiting):
            late = (now - self._last_now) - (wall - self._last_wall)
            if late > 0:
                time.sleep(late)
                wall += late
        self._last_now, self._last_wall = now, wall

    # ---- fire now -----------------------------------------------------------------

    def _fire_check(self, count: int) -> str | None:
        robot = self.robot
        if not robot.has("ball_launcher"):
            return "this robot has no ball launcher"
        if self.settings["hold_until_start"] and not self._started:
            return "the mission has not started"
        if robot.paused:
            return "the robot is paused"
        balls = Blackboard.storage.get("/balls")
        left = balls if isinstance(balls, int) else robot.module("ball_launcher").magazine.count
        left -= self._fire_queue
        if left < count:
            return "the magazine is empty" if left < 1 else f"only {left} ball{'s' if left != 1 else ''} left"
        return None

    def _step_fire(self, frame, now: float) -> None:
        robot = self.robot
        if self._shot is None:
            if not self._fire_queue or robot.paused:
                return
            launcher = robot.module("ball_launcher")
            balls = Blackboard.storage.get("/balls")
            if isinstance(balls, int):
                launcher.load_magazine(balls)
            if launcher.magazine.empty:
                self._fire_queue = 0
                robot.event("fire_failed", reason="the magazine is empty", source="ground station")
                return
            self._shot = launcher.shot(frame.tacho_deg, now)
        if robot.paused:                # the loop holds every motor still: give the shot up
            self._shot, self._fire_queue = None, 0
            robot.set_speeds(m1=0.0, m2=0.0)
            robot.event("fire_failed", reason="interrupted by a pause", source="ground station")
            return
        speeds, done, error = self._shot.step(frame.tacho_deg, now)
        robot.set_speeds(**speeds)
        if error:
            self._shot, self._fire_queue = None, 0
            robot.set_speeds(m1=0.0, m2=0.0)
            robot.event("fire_failed", reason=error, source="ground station")
        elif done:
            self._shot = None
            self._fire_queue -= 1
            launcher = robot.module("ball_launcher")
            left = launcher.magazine.take()
            if "/balls" in Blackboard.storage:
                Blackboard.set("/balls", left)
            self._shots_fired += 1
            robot.event("fired", ball=self._shots_fired, balls_left=left, source="ground station")

    # ---- telling the ground station -------------------------------------------------

    def _send_pose(self, now: float) -> None:
        if not self.robot.has("odometer"):
            return
        p = self.robot.pose
        vx = vy = rate = 0.0
        if self._last_pose is not None:
            t0, x0, y0, th0 = self._last_pose
            dt = now - t0
            if dt > 0:
                vx, vy = (p.x_cm - x0) / dt, (p.y_cm - y0) / dt
                rate = ((p.theta_deg - th0 + 180.0) % 360.0 - 180.0) / dt
        self._last_pose = (now, p.x_cm, p.y_cm, p.theta_deg)
        self.vehicle.set_pose(p.x_cm, p.y_cm, p.theta_deg, vx, vy, rate)

    def _sync_params(self) -> None:
        """Blackboard values the tree changed (e.g. balls after a shot) -> PARAM_VALUE."""
        storage = Blackboard.storage
        for key, binding in self._bindings.items():
            value = storage.get("/" + key)
            if value == self._synced.get(key):
                continue
            self._synced[key] = _copy(value)
            try:
                for pid, v in bridge.to_params(binding, value).items():
                    if v != self.vehicle.param(pid):
                        self.vehicle.set_param(pid, v)
            except (ParamError, KeyError, TypeError, ValueError):
                pass                    # a value the parameter cannot hold: the parameter keeps its own

    def _report_security(self, now: float) -> None:
        if now < self._next_security:       # executive time: a bounded number of lines per run second
            return
        self._next_security = now + SECURITY_REPORT_S
        s = self.vehicle.stats()
        seen = (s["signing_unsigned_rejected"], s["signing_bad_signature"], s["signing_replayed"], s["bad_data"])
        if seen != self._security_seen and any(seen):
            self.robot.event("link_rejected", unsigned=seen[0], bad_signature=seen[1], replayed=seen[2],
                             malformed=seen[3])
        self._security_seen = seen

    def _on_robot_event(self, kind: str, **data) -> None:
        if self.vehicle is None or not self.settings["statustext_events"] or kind in self.settings["quiet_events"]:
            return
        severity = EVENT_SEVERITY.get(kind, "info")
        if kind == "log":
            severity = {"debug": "debug", "warning": "warning", "error": "error"}.get(data.get("level"), "info")
        try:
            from .vehicle import SEVERITIES

            self.vehicle.statustext(SEVERITIES[severity], event_text(kind, data))
        except Exception:               # the event matters more than its STATUSTEXT
            log.debug("STATUSTEXT for %s failed", kind, exc_info=True)

    # ---- the end ----------------------------------------------------------------------

    def finish(self, status: str, reason: str) -> None:
        """The run ended (status SUCCESS / FAILURE / ...): tell the ground station, trace the counters."""
        self._end(status, reason, trace=True)

    def _end(self, status: str | None, reason: str, trace: bool) -> None:
        vehicle = self.vehicle
        if vehicle is None or self._finished:
            return
        self._finished = True
        if self.robot.estop_reason is not None:
            state = "estopped"
        elif status is None:
            state = "failed" if getattr(getattr(self.robot, "runner", None), "stop_reason", None) else "done"
        else:
            state = "done" if status == "SUCCESS" else "failed"
        try:
            vehicle.set_mission_state(state)
            vehicle.statustext("info" if state == "done" else "error", f"mission {state}: {reason}")
            vehicle.send_status()
        except OSError:
            pass
        if trace:
            s = vehicle.stats()
            self.robot.event("link_stats", **{k: s[k] for k in (
                "messages_in", "messages_out", "bad_data", "signing_rejected", "signing_unsigned_rejected",
                "signing_bad_signature", "signing_replayed", "param_set_rejected", "uploads_ok",
                "uploads_failed", "commands", "service_capped")})

    def reset(self) -> None:
        self.close()
        self._reset_state()

    def close(self) -> None:
        for conn in (self._gcs, self.vehicle):
            if conn is not None:
                try:
                    conn.close()
                except OSError:
                    pass
        self._gcs = None


def _copy(value):
    return list(value) if isinstance(value, (list, tuple)) else value
