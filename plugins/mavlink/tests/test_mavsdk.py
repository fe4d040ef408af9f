"""MAVSDK-Python (the `mavsdk` package, 4.x: the C++ core in the wheel) drives the simulated robot,
the way MAVSDK's own examples drive a vehicle (examples/mission.py, mission_raw.py, params.py,
telemetry.py, geofence.py): connect, parameters typed as declared, a raw mission in the local frame,
a `Mission`-plugin mission in the global frame, start / pause / resume by flight mode, mission
progress to the end, telemetry, arm / disarm / kill.  Each waypoint is reached within 5 cm
(the trace's true pose).

Two runs, each shared by its tests (module fixtures): the robot with a geographic origin
(missions/robots/sim-link-geo.yaml), ended by a disarm; the robot without one (sim-link.yaml),
ended by a kill.
"""
from __future__ import annotations

import asyncio
import math
import threading
import time

import pytest

mavsdk = pytest.importorskip("mavsdk", minversion="4", reason="MAVSDK-Python 4 (pip install mavsdk) is not installed")

from mavsdk.asyncio import ComponentType, Configuration, Mavsdk  # noqa: E402
from mavsdk.asyncio.plugins.action.action import ActionAsync  # noqa: E402
from mavsdk.asyncio.plugins.geofence.geofence import GeofenceAsync  # noqa: E402
from mavsdk.asyncio.plugins.mission.mission import MissionAsync  # noqa: E402
from mavsdk.asyncio.plugins.mission_raw.mission_raw import MissionRawAsync  # noqa: E402
from mavsdk.asyncio.plugins.param.param import ParamAsync  # noqa: E402
from mavsdk.asyncio.plugins.telemetry.telemetry import TelemetryAsync  # noqa: E402
from mavsdk.plugins.geofence import Circle, FenceType, GeofenceData, GeofenceError, Point, Polygon  # noqa: E402
from mavsdk.plugins.mission import MissionError, MissionItem, MissionPlan  # noqa: E402
from mavsdk.plugins.mission_raw import MissionItem as RawItem  # noqa: E402
from mavsdk.plugins.param import ParamError  # noqa: E402
from mavsdk.plugins.telemetry import FlightMode  # noqa: E402

from executive.geometry import TILE_CM  # noqa: E402
from plugins.mavlink.geo import field_to_geo, origin_from  # noqa: E402
from plugins.mavlink.wire import mavlink  # noqa: E402

from .runrig import SIM_LINK, SimRun  # noqa: E402

GEO_ROBOT = SIM_LINK.parent / "sim-link-geo.yaml"
ORIGIN = origin_from([47.397742, 8.545594, 0.0, 488.0])          # as sim-link-geo.yaml says
GLOBAL_POINTS = [(3, 2), (4, 5), (2, 4)]                          # tiles
LOCAL_POINTS = [(2, 3), (3, 3)]
# an exclusion circle on the straight way from waypoint 0 to waypoint 1 (x = 4 tiles): the robot goes round
FENCE_CENTER, FENCE_RADIUS_M = (4 * TILE_CM, 3.5 * TILE_CM), 0.08
LOCAL_NED = mavlink.MAV_FRAME_LOCAL_NED
WAYPOINT = mavlink.MAV_CMD_NAV_WAYPOINT


def mavsdk_instance() -> Mavsdk:
    """MAVSDK's examples: `async with Mavsdk(Configuration...) as m`, add_any_connection, first_autopilot."""
    return Mavsdk(Configuration.create_with_component_type(ComponentType.GROUND_STATION))


async def connect(m: Mavsdk, port: int):
    await m.add_any_connection(f"udpout://127.0.0.1:{port}")
    system = await m.first_autopilot(timeout_s=10.0)
    assert system is not None, "no autopilot found"
    return system


class Gate:
    """Holds the simulation (its thread) at a point of the run until the test has sent what it sends
    there: a free-running simulation would finish the mission before a ground station on the wall
    clock could act in the middle of it.  Points: "first" (waypoint 0 reached: the pause) and
    "home" (the way back to the start planned, after the last waypoint: the disarm)."""

    def __init__(self, run: SimRun):
        self.reached = {"first": threading.Event(), "home": threading.Event()}
        self.go = {name: threading.Event() for name in self.reached}
        self._items_done = False
        end = time.monotonic() + 10
        while run.runner.robot is None and time.monotonic() < end:
            time.sleep(0.01)             # the robot is built before the run holds for MISSION_START
        run.runner.robot.listeners.append(self._on_event)

    def _on_event(self, kind: str, **data) -> None:
        if kind == "item_reached" and data.get("seq") == 0:
            self._hold("first")
        elif kind == "item_reached" and data.get("seq") == len(GLOBAL_POINTS) - 1:
            self._items_done = True
        elif kind == "plan" and self._items_done:
            self._hold("home")

    def _hold(self, name: str) -> None:
        if not self.reached[name].is_set():
            self.reached[name].set()
            self.go[name].wait(10)

    def open(self) -> None:
        for go in self.go.values():
            go.set()

    async def at(self, name: str, send) -> None:
        """When the simulation gets to `name`: start send(), then let the simulation go on."""
        await asyncio.get_running_loop().run_in_executor(None, self.reached[name].wait, 30)
        sending = asyncio.ensure_future(send())
        await asyncio.sleep(0.2)
        self.go[name].set()
        await sending


async def until(getter, pred=lambda value: True, timeout: float = 10.0):
    """getter()'s value (MAVSDK's last one heard) once pred holds, polled."""
    end = time.monotonic() + timeout
    while True:
        value = await getter()
        if pred(value):
            return value
        if time.monotonic() > end:
            raise AssertionError(f"still {value!r} after {timeout:g} s")
        await asyncio.sleep(0.02)


async def progress_to_the_end(mission, timeout: float = 30.0) -> list:
    """Every (current, total) mission_progress() tells, until current == total."""
    seen = []
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        p = await mission.mission_progress()
        if not seen or seen[-1] != (p.current, p.total):
            seen.append((p.current, p.total))
        if p.total and p.current == p.total:
            return seen
        await asyncio.sleep(0.01)
    raise AssertionError(f"mission progress {seen} did not reach the end")


class Drone:
    """The plugins of one system, each made once (a Mission plugin keeps what it uploaded, to map
    the progress back to its items), as MAVSDK's examples hold them on `drone`."""

    def __init__(self, system):
        self.param, self.mission_raw = ParamAsync(system), MissionRawAsync(system)
        self.mission, self.telemetry, self.action = MissionAsync(system), TelemetryAsync(system), ActionAsync(system)
        self.geofence = GeofenceAsync(system)


def raw_local(seq: int, point) -> RawItem:
    """A waypoint in MAV_FRAME_LOCAL_NED: x = NED north = field y, y = east = field x, metres * 1e4."""
    x_cm, y_cm = point[0] * TILE_CM, point[1] * TILE_CM
    return RawItem(seq, LOCAL_NED, WAYPOINT, int(seq == 0), 1, 0.0, 0.0, 0.0, float("nan"),
                   round(y_cm / 100.0 * 1e4), round(x_cm / 100.0 * 1e4), 0.0, 0)


def global_item(point) -> MissionItem:
    lat, lon = field_to_geo(ORIGIN, point[0] * TILE_CM, point[1] * TILE_CM)
    return MissionItem(latitude_deg=lat, longitude_deg=lon, relative_altitude_m=0.0, is_fly_through=False)


# ---- the run with a geographic origin ---------------------------------------------------------

async def params_part(drone: Drone, seen: dict) -> None:
    param = drone.param
    seen["balls"] = await param.get_param_int("BALLS")
    seen["target_x"] = await param.get_param_float("TARGET_X")
    try:
        await param.get_param_float("BALLS")
        seen["balls_as_float"] = "read"
    except ParamError as exc:
        seen["balls_as_float"] = exc.result.name
    await param.set_param_int("BALLS", 2)
    await param.set_param_float("TARGET_X", 9.0)
    seen["balls_set"] = await param.get_param_int("BALLS")
    seen["target_x_set"] = await param.get_param_float("TARGET_X")
    everything = await param.get_all_params()
    seen["ints"] = sorted(p.name for p in everything.int_params)
    seen["floats"] = sorted(p.name for p in everything.float_params)


async def missions_part(drone: Drone, seen: dict) -> None:
    raw = drone.mission_raw
    await raw.upload_mission([raw_local(i, p) for i, p in enumerate(LOCAL_POINTS)])
    seen["raw_download"] = [(i.frame, i.command, i.x, i.y) for i in await raw.download_mission()]
    mission = drone.mission
    plan = MissionPlan([global_item(p) for p in GLOBAL_POINTS])
    await mission.upload_mission(plan)                  # replaces the raw mission
    seen["global_upload"] = [(i.latitude_deg, i.longitude_deg) for i in plan.mission_items]
    seen["global_download"] = [(i.latitude_deg, i.longitude_deg)
                               for i in (await mission.download_mission()).mission_items]
    # MAVSDK's geofence example: an inclusion polygon is refused (the field's walls are ours), an
    # exclusion circle taken
    corners = [Point(*field_to_geo(ORIGIN, x, y)) for x, y in ((0, 0), (300, 0), (300, 300))]
    try:
        await drone.geofence.upload_geofence(GeofenceData([Polygon(corners, FenceType.INCLUSION)], []))
        seen["inclusion"] = "accepted"
    except GeofenceError as exc:
        seen["inclusion"] = exc.result.name
    center = Point(*field_to_geo(ORIGIN, *FENCE_CENTER))
    await drone.geofence.upload_geofence(GeofenceData([], [Circle(center, FENCE_RADIUS_M, FenceType.EXCLUSION)]))


async def fly_part(drone: Drone, seen: dict, gate: Gate) -> None:
    telemetry, mission, action = drone.telemetry, drone.mission, drone.action
    seen["mode_before"] = await until(telemetry.flight_mode, lambda m: m != FlightMode.UNKNOWN)
    seen["home"] = await until(telemetry.home, lambda h: math.isfinite(h.latitude_deg))
    await action.arm()
    seen["armed"] = await until(telemetry.armed, bool)
    await mission.start_mission()                       # a mode change: MISSION
    seen["mode_started"] = await until(telemetry.flight_mode, lambda m: m == FlightMode.MISSION)
    await gate.at("first", mission.pause_mission)             # HOLD
    seen["mode_paused"] = await until(telemetry.flight_mode, lambda m: m == FlightMode.HOLD)
    await asyncio.sleep(0.5)   # the wheels ramp down to a stop (their acceleration limit): then it holds
    held = [await telemetry.position()]
    await asyncio.sleep(0.5)
    held.append(await telemetry.position())
    seen["held"] = held
    progress = asyncio.ensure_future(progress_to_the_end(mission))
    await mission.start_mission()                       # resume: MISSION again
    seen["progress"] = await progress
    seen["finished"] = await mission.is_mission_finished()
    seen["position"] = await telemetry.position()
    seen["heading"] = (await telemetry.heading()).heading_deg
    seen["armed_running"] = await telemetry.armed()
    await gate.at("home", action.disarm)                # on the way back home: the run ends
    seen["mode_end"] = await until(telemetry.flight_mode, lambda m: m == FlightMode.MANUAL)


async def geo_scenario(port: int, gate: Gate) -> dict:
    seen: dict = {}
    async with mavsdk_instance() as m:
        drone = Drone(await connect(m, port))
        await params_part(drone, seen)
        await missions_part(drone, seen)
        await fly_part(drone, seen, gate)
    return seen


def mavsdk_run(folder, scenario, timeout_s: float, **run_options):
    """The waypoints mission in a simulated run that a MAVSDK scenario drives; (the run, what
    the scenario saw with its wall time, the run's result). A failed scenario stops the run."""
    run = SimRun(folder, "waypoints.yaml", max_time_s=300, **run_options)
    t0 = time.monotonic()
    gate = Gate(run)
    try:
        seen = asyncio.run(asyncio.wait_for(scenario(run.port, gate), timeout_s))
    except BaseException:
        run.runner.request_stop("the MAVSDK scenario failed")
        raise
    finally:
        gate.open()
        result = run.wait(60)
    seen["wall_s"] = time.monotonic() - t0
    return run, seen, result


@pytest.fixture(scope="module")
def geo(tmp_path_factory):
    return mavsdk_run(tmp_path_factory.mktemp("mavsdk-geo"), geo_scenario, 90, robot=GEO_ROBOT)


def test_parameters_are_typed_as_declared(geo):
    _, seen, _ = geo
    assert isinstance(seen["balls"], int) and seen["balls"] > 0      # the simulated magazine's count
    assert seen["target_x"] == pytest.approx(9.5)
    assert seen["balls_as_float"] == "WRONG_TYPE"
    assert seen["balls_set"] == 2 and seen["target_x_set"] == pytest.approx(9.0)
    assert {"BALLS", "START_CORNER", "FIELD_X", "FIELD_Y", "LINK_LOSS"} <= set(seen["ints"])
    assert {"TARGET_X", "TARGET_Y"} <= set(seen["floats"]) and "BALLS" not in seen["floats"]


def test_raw_local_mission_round_trips(geo):
    _, seen, _ = geo
    assert seen["raw_download"] == [(i.frame, i.command, i.x, i.y)
                                    for i in (raw_local(k, p) for k, p in enumerate(LOCAL_POINTS))]


def test_mission_plugin_mission_round_trips_in_the_global_frame(geo):
    _, seen, _ = geo
    for (lat, lon), (lat2, lon2) in zip(seen["global_upload"], seen["global_download"], strict=True):
        assert abs(lat - lat2) < 1.5e-7 and abs(lon - lon2) < 1.5e-7


def test_modes_start_pause_and_resume_the_mission(geo):
    run, seen, _ = geo
    assert seen["mode_before"] == FlightMode.READY
    assert seen["mode_started"] == FlightMode.MISSION and seen["mode_paused"] == FlightMode.HOLD
    a, b = seen["held"]
    assert (a.latitude_deg, a.longitude_deg) == (b.latitude_deg, b.longitude_deg)     # held still
    kinds = [e["kind"] for e in run.events() if e["kind"] in ("link_start", "link_hold")]
    assert kinds[0] == "link_hold" and "link_start" in kinds


def test_mission_progress_goes_to_the_end_and_each_waypoint_is_reached_within_5_cm(geo):
    run, seen, _ = geo
    assert seen["progress"][-1] == (3, 3) and seen["finished"] is True
    assert [e["seq"] for e in run.events("item_reached")] == [0, 1, 2]
    truth = [line["true"] for line in run.lines() if line.get("type") == "tick" and "true" in line]
    for x, y in GLOBAL_POINTS:
        nearest = min(math.hypot(t[0] - x * TILE_CM, t[1] - y * TILE_CM) for t in truth)
        assert nearest <= 5.0, (x, y, nearest)


def test_telemetry_position_heading_armed_home(geo):
    run, seen, _ = geo
    assert seen["armed"] is True and seen["armed_running"] is True
    home = seen["home"]
    assert (home.latitude_deg, home.longitude_deg) == pytest.approx((ORIGIN.lat_deg, ORIGIN.lon_deg), abs=1e-7)
    assert home.absolute_altitude_m == pytest.approx(488.0)
    p = seen["position"]
    last = GLOBAL_POINTS[-1]
    lat, lon = field_to_geo(ORIGIN, last[0] * TILE_CM, last[1] * TILE_CM)
    # the robot was at (or just past) the last waypoint when the progress said it was done
    assert math.hypot((p.latitude_deg - lat) * 111_000, (p.longitude_deg - lon) * 75_000) < 0.3
    assert 0.0 <= seen["heading"] < 360.0


def test_disarm_ends_the_run(geo):
    run, seen, result = geo
    assert seen["mode_end"] == FlightMode.MANUAL
    assert "stopped by the ground station" in result.reason
    assert seen["wall_s"] < 40


# ---- the run without a geographic origin ----------------------------------------------------

async def plain_scenario(port: int, gate: Gate) -> dict:
    seen: dict = {}
    async with mavsdk_instance() as m:
        drone = Drone(await connect(m, port))
        seen["balls_float"] = await drone.param.get_param_float("BALLS")     # param_types real32: all floats
        mission = drone.mission
        try:
            await mission.upload_mission(MissionPlan([global_item((2, 2))]))
            seen["global"] = "accepted"
        except MissionError as exc:
            seen["global"] = exc.result.name
        raw = drone.mission_raw
        await raw.upload_mission([raw_local(0, (2, 2)), raw_local(1, (5, 5))])
        await raw.start_mission()
        telemetry = drone.telemetry
        await until(telemetry.flight_mode, lambda fm: fm == FlightMode.MISSION)
        seen["position_ned"] = await telemetry.position_velocity_ned()
        await gate.at("first", drone.action.kill)           # at the first waypoint
        seen["mode_end"] = await until(telemetry.flight_mode, lambda fm: fm == FlightMode.MANUAL)
    return seen


@pytest.fixture(scope="module")
def plain(tmp_path_factory):
    return mavsdk_run(tmp_path_factory.mktemp("mavsdk-plain"), plain_scenario, 60)


def test_without_an_origin_a_global_mission_is_refused(plain):
    run, seen, _ = plain
    assert seen["global"] == "UNSUPPORTED"
    assert seen["balls_float"] > 0 and seen["balls_float"] == int(seen["balls_float"])


def test_kill_is_the_emergency_stop(plain):
    run, seen, result = plain
    assert seen["mode_end"] == FlightMode.MANUAL
    assert result.status == "FAILURE" and "emergency stop" in result.reason
    assert run.events("link_start") and [e["seq"] for e in run.events("item_reached")] == [0]
    assert math.isfinite(seen["position_ned"].position.north_m)


def test_a_fence_becomes_a_no_go_zone_the_robot_goes_round(geo):
    run, seen, _ = geo
    assert seen["inclusion"] == "ERROR"            # MAVSDK's word for our MAV_MISSION_UNSUPPORTED
    fences = run.events("link_fence")
    assert len(fences) == 1
    (zone,) = fences[0]["zones"]
    assert zone["circle"]["center"] == pytest.approx(list(FENCE_CENTER), abs=1.0)
    assert zone["circle"]["radius_cm"] == pytest.approx(FENCE_RADIUS_M * 100)
    on_board = [line["bb"]["no_go"] for line in run.lines() if line.get("type") == "tick" and "no_go" in line.get("bb", {})]
    assert on_board and on_board[-1] == fences[0]["zones"]              # the trace shows the zone
    truth = [line["true"] for line in run.lines() if line.get("type") == "tick" and "true" in line]
    closest = min(math.hypot(t[0] - FENCE_CENTER[0], t[1] - FENCE_CENTER[1]) for t in truth)
    assert closest > FENCE_RADIUS_M * 100, closest
