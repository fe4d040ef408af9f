"""The `link` role's `mavlink` module: the Vehicle wired into the control loop.

Once per control cycle (`update`, a service after the odometer) it hands the
pose to the vehicle, lets it read a bounded number of messages
(`max_messages_per_cycle`) and acts on what the ground station asked:

  parameter set    -> the mission's blackboard key (bridge.py has the table)
  mission upload   -> blackboard `mission_items`; next_item runs them
  fence upload     -> blackboard `no_go` (exclusion zones, field cm): the navigation plans round them
  MISSION_START    -> the robot, held still since the run began, goes
  pause / continue -> robot.pause() / robot.resume()   (hold.py)
  emergency stop   -> robot.emergency_stop(): motors stopped at once, the
                      loop halts the tree in this same cycle
  disarm           -> robot.stop(): the run ends (stopped by the ground station)
  fire now         -> the launcher's salvo, run from here   (fire_now.py)
  link lost        -> the LINK_LOSS policy: continue, hold still, or stop

Robot events go back as STATUSTEXT (statustext.py); the link's own events
(`link_*`) go in the trace.  The signing key is read from the environment or
a key file and appears nowhere else.  The vehicle's clock and the pacing of
held cycles: hold.py.

Serving an outside ground station (not the in-process one of deliver), the
link says on stderr what it does: the address it listens on, each ground
station heard, parameters set, the mission received, start, pause, stops.
"""
from __future__ import annotations

import logging
import sys
from dataclasses import dataclass

from executive import IStallionError, Link, PortError, Setting

from . import bridge
from .fire_now import GroundFire, fire_refusal
from .geo import origin_from
from .hold import Hold, VehicleClock
from .keys import DEFAULT_KEY_ENV, SigningKeyError, load_signing_key
from .link_blackboard import LinkBlackboard
from .params import PARAM_TYPES
from .statustext import QUIET_EVENTS, event_severity, event_text
from .urls import listen_problem, url_problem

# pymavlink (gcs_client, vehicle) is imported when a link opens, not when the
# plugin registers: `istallion validate` and `plugins` need only the settings.

log = logging.getLogger("istallion.mavlink")

DELIVER_STEP_S = 0.01        # vehicle time per step while the in-process ground station talks
XY_SCALES = {"auto": "auto", "mavlink": "1e4", "mavproxy": "1e7"}   # link setting -> VehicleOptions
SECURITY_REPORT_S = 1.0      # at most one link_rejected event per second of executive time
STATS_TRACED = ("messages_in", "messages_out", "bad_data", "signing_rejected", "signing_unsigned_rejected",
                "signing_bad_signature", "signing_replayed", "param_set_rejected", "uploads_ok",
                "uploads_failed", "commands", "service_capped", "fault_dropped_in", "fault_dropped_out",
                "fault_delayed")


@dataclass(frozen=True)
class UrlSetting(Setting):
    """A connection URL: its form is checked with the config (FILE:LINE:COL); the host
    and the port when the link is made (bind)."""

    def coerce(self, value):
        url = super().coerce(value)
        problem = url_problem(url, resolve=False)
        if problem:
            raise PortError(f"'{self.name}' {url!r}: {problem}")
        return url


@dataclass(frozen=True)
class OriginSetting(Setting):
    """The field's geographic origin: [] (none) or [lat, lon(, bearing_deg(, alt_m))], checked
    with the config (FILE:LINE:COL)."""

    def coerce(self, value):
        value = super().coerce(value)
        if not value:
            return []
        try:
            origin_from(value)
        except ValueError as exc:
            raise PortError(f"'{self.name}': {exc}") from None
        return [float(v) for v in value]


class MavlinkLink(Link):
    NAME = "mavlink"
    DESCRIPTION = ("MAVLink 2 vehicle (plugins/mavlink/README.md): map information as parameters, mission items, commands "
                   "(start, pause/continue, fire now, emergency stop), telemetry, signing")
    SETTINGS = (
        UrlSetting("url", "str", "udpin:0.0.0.0:14550", "", "where the vehicle listens: udpin:HOST:PORT (a "
                "ground station connects with udpout:ROBOT:PORT; port 0 picks a free one), tcpin:, tcp:, "
                "a serial port"),
        Setting("system_id", "int", 1, "", "MAVLink system id of the robot", min=1, max=255),
        Setting("component_id", "int", 1, "", "MAVLink component id (1: autopilot)", min=1, max=255),
        Setting("key_env", "str", DEFAULT_KEY_ENV, "", "environment variable holding the signing key (64 "
                "hex digits, or a passphrase as MAVProxy's `signing key`); empty: do not look"),
        Setting("key_file", "str", "", "", "file holding the signing key, used when the variable is not set"),
        Setting("hold_until_start", "bool", True, "", "hold the robot still until the ground station sends "
                "MISSION_START (false: the tree runs at once; use wait_for_start where it should wait)"),
        Setting("link_loss", "str", "continue", "", "when the ground station falls silent: continue the "
                "mission, hold still until it is back, or stop the run (parameter LINK_LOSS 0/1/2)",
                choices=bridge.LINK_LOSS_POLICIES),
        Setting("link_timeout_s", "float", 3.0, "s", "no ground-station HEARTBEAT for this long: link lost",
                min=0.1),
        Setting("telemetry_hz", "float", 5.0, "Hz", "LOCAL_POSITION_NED + ATTITUDE rate", min=0.1, max=50.0),
        Setting("max_messages_per_cycle", "int", 64, "", "messages read per control cycle at most (a flood "
                "waits for the next cycle instead of stretching this one)", min=1),
        Setting("xy_scale", "str", "auto", "", "how a local MISSION_ITEM_INT's x/y are read: mavlink (metres "
                "x 1e4), mavproxy (x 1e7, MAVProxy's wp load), auto (x 1e7 only when x 1e4 puts the point outside "
                "the field and x 1e7 inside it, 5 cm from the walls)", choices=tuple(XY_SCALES)),
        Setting("param_types", "str", "real32", "", "how parameters are typed on the wire: real32 (every "
                "value a float: MAVProxy, pymavlink, istallion gcs) or declared (int parameters INT32, bytewise, "
                "as MAVSDK and QGroundControl read a generic autopilot; a set is read in either encoding)",
                choices=PARAM_TYPES),
        OriginSetting("origin", "list", [], "", "the field's geographic origin: [latitude, longitude] of the "
                      "field's (0, 0) and the bearing of its +y axis (degrees clockwise from true north), "
                      "optionally its altitude (m); with it the vehicle sends GPS_GLOBAL_ORIGIN, HOME_POSITION, "
                      "GLOBAL_POSITION_INT and takes waypoints in global frames; [] none"),
        Setting("mavlink2_only", "bool", True, "", "refuse parameter sets, mission uploads and commands sent "
                "in MAVLink 1 frames (they cannot be signed); false: take them on an unsigned link"),
        Setting("allow_unsigned_fire", "bool", False, "", "accept fire commands and fire items on an "
                "unsigned link on a real robot (`istallion run --allow-unsigned-fire`; a simulation always "
                "may fire)"),
        Setting("statustext_events", "bool", True, "", "send the robot's events to the ground station as "
                "STATUSTEXT"),
        Setting("quiet_events", "list", list(QUIET_EVENTS), "", "event kinds not sent as STATUSTEXT "
                "(frequent ones; they are still in the trace)"),
    )

    def __init__(self, **settings):
        super().__init__(**settings)
        self._reset_state()
        self._handlers = {"param": self._on_param, "mission": self._on_mission,
                          "mission_cleared": self._on_mission_cleared, "set_current": self._on_set_current,
                          "fence": self._on_fence,
                          "start": self._on_start, "pause": self._on_pause, "continue": self._on_continue,
                          "fire": self._on_fire, "estop": self._on_estop, "disarm": self._on_disarm,
                          "arm": self._on_arm, "link_lost": self._on_link_lost,
                          "link_regained": self._on_link_regained}

    def _reset_state(self) -> None:
        self.vehicle = None
        self._impairment = (False, 0.0)  # a link fault (impair) in force
        self._gcs = None                # the in-process GroundStation of deliver()
        self._key: bytes | None = None
        self._bb: LinkBlackboard | None = None
        self._initial: dict = {}   # the run's first blackboard (begin), made into parameters
        self._fire: GroundFire | None = None
        self._in_process = False
        self._clock = VehicleClock()
        self._hold = Hold(self.settings["hold_until_start"])
        self._finished = False
        self._pending_seq: int | None = None
        self._last_pose = None
        self._security_seen = None
        self._next_security = float("-inf")
        self._heard = 0                 # ground stations announced

    def bind(self, robot) -> None:
        """Also checks the url, and that nothing listens on its port already: a bad url or
        a taken port stops the run before it starts (bad input, exit 2)."""
        super().bind(robot)
        url = self.settings["url"]
        problem = url_problem(url) or listen_problem(url)
        if problem:
            raise IStallionError(f"link: {url}: {problem}")
        robot.listeners.append(self._on_robot_event)

    # ---- the Link role ----------------------------------------------------------

    def started(self) -> bool:
        return self._hold.started

    def begin(self, blackboard: dict) -> None:
        self._initial = dict(blackboard)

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
                                  clock=lambda: self._clock.time(self.robot.clock.now()), idle=self._deliver_step)
        try:
            self._gcs.connect()
            self._gcs.send_instructions(instructions.parameters, instructions.items)
            self._gcs.start()
        except (GCSError, ValueError) as exc:
            raise IStallionError(f"link: the in-process ground station could not send "
                                 f"{instructions.path}: {exc}") from None

    def _deliver_step(self) -> None:
        self._clock.skip(DELIVER_STEP_S)
        self.vehicle.service(self._clock.time(self.robot.clock.now()))
        self._handle_events()

    def note_waiting(self) -> None:
        """wait_for_start is waiting this cycle (pace a free-running simulation)."""
        self._clock.note_waiting()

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
        vehicle.service(self._clock.time(now))
        self._handle_events()
        self._bb.sync(vehicle)
        self._report_security(now)
        self._hold.apply(self.robot)
        self._greet_ground_stations()
        self._fire.step(frame, now)
        vehicle.set_mission_state(self._hold.state(self.robot))
        self._clock.pace(now, self.robot.paused)

    def _ensure_vehicle(self):
        if self.vehicle is None:
            self._open()
        return self.vehicle

    def _open(self) -> None:
        """The vehicle on the url, its parameters made from the blackboard as it is now."""
        st = self.settings
        try:
            self._key = load_signing_key(st["key_env"] or None, st["key_file"] or None)
        except SigningKeyError as exc:
            raise IStallionError(f"link: {exc}") from None
        self._bb = bb = LinkBlackboard(st["link_loss"], self._initial)
        self._fire = GroundFire(self.robot, bb)
        from .vehicle import Vehicle, VehicleOptions

        options = VehicleOptions(telemetry_hz=st["telemetry_hz"], link_timeout_s=st["link_timeout_s"],
                                 max_messages_per_service=st["max_messages_per_cycle"],
                                 xy_scale=XY_SCALES[st["xy_scale"]], mavlink2_only=st["mavlink2_only"],
                                 param_types=st["param_types"],
                                 origin=origin_from(st["origin"]) if st["origin"] else None)
        try:
            vehicle = Vehicle(st["url"], system_id=st["system_id"], component_id=st["component_id"],
                              params=bb.specs, signing_key=self._key, options=options)
        except Exception as exc:        # pymavlink: OSError, ValueError for a bad URL, ...
            raise IStallionError(f"link: cannot open '{st['url']}': {exc}") from None
        # a free-running clock: against an outside ground station the vehicle keeps the wall's time
        self._clock.start(wall=bool(self.robot.clock.simulated) and not self._in_process)
        # a simulation may always fire (its crossbow is not real), at any pace
        vehicle.fire_refusal = fire_refusal(self._key is not None, st["allow_unsigned_fire"],
                                            self.robot.simulator is not None)
        vehicle.fire_check = lambda count: self._fire.check(count, self._hold.waiting_for_start)
        self.vehicle = vehicle
        vehicle.impair(*self._impairment)
        addr = vehicle.bound_address()
        self.robot.event("link_open", url=st["url"], port=addr[1] if addr else None,
                         signed=self._key is not None, parameters=len(bb.specs),
                         skipped=[f"{k}: {why}" for k, why in bb.skipped])
        self._say_listening(addr)
        if vehicle.fire_refusal and self.robot.has("ball_launcher"):
            log.warning("mavlink link: fire commands refused: %s", vehicle.fire_refusal)
            self.robot.event("link_fire_disabled", reason=vehicle.fire_refusal)

    # ---- saying what it does (stderr) ----------------------------------------------

    def _say(self, text: str) -> None:
        """One line on stderr for the operator of an outside ground station."""
        if not self._in_process:
            print(f"istallion: link: {text}", file=sys.stderr, flush=True)

    def _say_listening(self, addr) -> None:
        url = self.settings["url"]
        if addr is None:
            self._say(f"open on {url}")
            return
        scheme, port = url.split(":", 1)[0], addr[1]
        if addr[0] in ("0.0.0.0", ""):
            gcs = f"udpout:127.0.0.1:{port} from this machine, udpout:ROBOT:{port} from another"
        else:
            gcs = f"udpout:{addr[0]}:{port}"
        hold = "; holding still until MISSION_START" if self._hold.waiting_for_start else ""
        self._say(f"listening on {scheme}:{addr[0]}:{port} (a ground station connects with {gcs}){hold}")

    def _greet_ground_stations(self) -> None:
        """Each ground station newly heard: a trace event, a line, and why fire is refused."""
        vehicle = self.vehicle
        for gs in vehicle.ground_stations()[self._heard:]:
            self._heard += 1
            self.robot.event("link_gcs", system=gs["system"], component=gs["component"], address=gs["address"])
            where = f" from {gs['address']}" if gs["address"] else ""
            self._say(f"ground station connected: system {gs['system']}{where}")
            if vehicle.fire_refusal and self.robot.has("ball_launcher"):
                vehicle.statustext("warning", f"fire commands refused: {vehicle.fire_refusal}")

    # ---- what the ground station asked ---------------------------------------------

    def _handle_events(self) -> None:
        for ev in self.vehicle.drain_events():
            handler = self._handlers.get(ev["kind"])
            if handler is not None:
                handler(ev)

    def _on_param(self, ev) -> None:
        name, value = ev["name"], ev["value"]
        if name == bridge.LINK_LOSS_ID:
            policy = bridge.LINK_LOSS_POLICIES[int(value)]
            self.robot.event("link_param", param=name, value=policy)
            self._say(f"parameter {name} = {int(value)} ({policy})")
            return
        landed = self._bb.land(name, value)
        if landed is None:              # map information the mission does not read
            self.robot.event("link_param", param=name, value=value, key=None)
            self._say(f"parameter {name} = {value:g} (this mission does not read it)")
            return
        key, new = landed
        self.robot.event("link_param", param=name, value=value, key=key, blackboard=new)
        self._say(f"parameter {name} = {value:g} ({key})")

    def _on_mission(self, ev) -> None:
        items = self.vehicle.mission_items()
        self._bb.set_items(items)
        self._pending_seq = 0           # a new mission runs from its first item
        self.robot.event("link_mission", count=len(items),
                         items=[it["point"] if it["kind"] == "waypoint" else f"fire {it['count']}"
                                for it in items])
        self._say(f"mission received: {len(items)} item{'' if len(items) == 1 else 's'}")

    def _on_mission_cleared(self, ev) -> None:
        self._bb.set_items([])
        self._pending_seq = 0
        self.robot.event("link_mission", count=0, items=[])
        self._say("mission cleared")

    def _on_fence(self, ev) -> None:
        zones = ev["zones"]
        self._bb.set_no_go(zones)
        self.robot.event("link_fence", count=len(zones), zones=zones)
        self._say(f"fence received: {len(zones)} no-go zone{'' if len(zones) == 1 else 's'}" if zones
                  else "fence cleared")

    def _on_set_current(self, ev) -> None:
        self._pending_seq = ev["seq"]
        self.robot.event("link_current", seq=ev["seq"])
        self._say(f"next item: {ev['seq']}")

    def _on_start(self, ev) -> None:
        if not self._hold.started:
            self._hold.started = True
            self.robot.event("link_start")
            self._say("started (MISSION_START)")
        elif self._hold.gcs_paused:
            self._say("carrying on (MISSION_START)")
        self._hold.gcs_paused = False

    def _on_pause(self, ev) -> None:
        self._hold.gcs_paused = True
        self._say("paused by the ground station")

    def _on_continue(self, ev) -> None:
        self._hold.gcs_paused = False
        self._say("carrying on (continue)")

    def _on_fire(self, ev) -> None:
        self._fire.queue += ev["count"]
        self.robot.event("link_fire", count=ev["count"])
        self._say(f"fire {ev['count']} now")

    def _on_estop(self, ev) -> None:
        self.robot.emergency_stop(f"ground station ({ev['source']})")
        self._say(f"emergency stop from the ground station ({ev['source']})")
        self.vehicle.set_mission_state("estopped")
        self._send_pose(self.robot.clock.now())
        self.vehicle.send_status()

    def _on_disarm(self, ev) -> None:
        self.robot.event("link_stop")
        self._say("stopped by the ground station")
        self.robot.stop("stopped by the ground station")

    def _on_arm(self, ev) -> None:
        self.vehicle.statustext("info", "arm: nothing to arm (shown armed); MISSION_START or mode MISSION runs the mission")

    def _on_link_lost(self, ev) -> None:
        policy = bridge.LINK_LOSS_POLICIES[int(self.vehicle.param(bridge.LINK_LOSS_ID))]
        self.robot.event("link_lost", policy=policy)
        self._say(f"ground station silent for {self.settings['link_timeout_s']:g} s: link lost ({policy})")
        if policy == "hold":
            self._hold.link_lost = True
        elif policy == "stop":
            self.robot.emergency_stop("ground-station link lost")

    def _on_link_regained(self, ev) -> None:
        self._hold.link_lost = False
        self.robot.event("link_regained")
        self._say("ground station heard again")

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
        self.vehicle.set_pose(p.x_cm, p.y_cm, p.theta_deg, vx, vy, rate, t=now)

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
        try:
            self.vehicle.statustext(event_severity(kind, data), event_text(kind, data))
        except Exception:               # the event matters more than its STATUSTEXT
            log.debug("STATUSTEXT for %s failed", kind, exc_info=True)

    def impair(self, lost: bool, delay_s: float) -> None:
        self._impairment = (lost, delay_s)
        if self.vehicle is not None:
            self.vehicle.impair(lost, delay_s)

    # ---- the end ----------------------------------------------------------------------

    def finish(self, status: str, reason: str) -> None:
        """The run ended (status SUCCESS / FAILURE / ...): tell the ground station, trace the counters."""
        vehicle = self.vehicle
        if vehicle is None or self._finished:
            return
        self._finished = True
        if self.robot.estop_reason is not None:
            state = "estopped"
        else:
            state = "done" if status == "SUCCESS" else "failed"
        try:
            self._send_pose(self.robot.clock.now())     # the end pose, stamped at the end
        except Exception:               # an odometer that fails now must not cost the end state
            log.debug("final pose for the ground station failed", exc_info=True)
        try:
            vehicle.set_mission_state(state)
            vehicle.statustext("info" if state == "done" else "error", f"mission {state}: {reason}")
            vehicle.send_status()
        except OSError:
            pass
        s = vehicle.stats()
        self.robot.event("link_stats", **{k: s[k] for k in STATS_TRACED})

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
