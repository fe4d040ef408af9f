"""Hostile values over loopback UDP: NaN / infinite command parameters, mission items
with NaN / inf or far outside the field, MAVLink 1 writes (README "Hostile input")."""
import logging

import pytest

from plugins.mavlink.commands import Commands
from plugins.mavlink.vehicle import VehicleOptions

from .helpers import Rig, mavlink, of_type

NAN, INF = float("nan"), float("inf")
DENIED = mavlink.MAV_RESULT_DENIED
MISSION_TYPE = mavlink.MAV_MISSION_TYPE_MISSION
M = mavlink


def command_acks(rig, command, params):
    rig.vehicle.drain_events()
    p = (list(params) + [0.0] * 7)[:7]
    rig.mav.command_long_send(1, 1, command, 0, *p)
    got = rig.run(0.05)
    return [a.result for a in of_type(got, "COMMAND_ACK") if a.command == command], got


# every command of the table, with each parameter it reads made NaN, +inf and -inf
READ = {M.MAV_CMD_MISSION_START: (0, 1), M.MAV_CMD_USER_1: (0,), M.MAV_CMD_DO_SET_SERVO: (0, 1),
        M.MAV_CMD_DO_PAUSE_CONTINUE: (0,), M.MAV_CMD_DO_FLIGHTTERMINATION: (0,),
        M.MAV_CMD_COMPONENT_ARM_DISARM: (0,), M.MAV_CMD_DO_SET_MISSION_CURRENT: (0,),
        M.MAV_CMD_REQUEST_MESSAGE: (0,), M.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES: (0,),
        M.MAV_CMD_DO_SET_MODE: (0, 1), M.MAV_CMD_DO_SET_STANDARD_MODE: (0,)}
GOOD = {M.MAV_CMD_MISSION_START: (0, 0), M.MAV_CMD_USER_1: (1,), M.MAV_CMD_DO_SET_SERVO: (9, 1900),
        M.MAV_CMD_DO_PAUSE_CONTINUE: (0,), M.MAV_CMD_DO_FLIGHTTERMINATION: (1,),
        M.MAV_CMD_COMPONENT_ARM_DISARM: (0, 21196), M.MAV_CMD_DO_SET_MISSION_CURRENT: (0,),
        M.MAV_CMD_REQUEST_MESSAGE: (M.MAVLINK_MSG_ID_AUTOPILOT_VERSION,),
        M.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES: (1,), M.MAV_CMD_DO_SET_MODE: (1, 4, 4),
        M.MAV_CMD_DO_SET_STANDARD_MODE: (M.MAV_STANDARD_MODE_MISSION,)}
CASES = [(cmd, i, bad) for cmd, used in READ.items() for i in used for bad in (NAN, INF, -INF)]


def test_the_list_covers_the_whole_command_table():
    commands = Commands(None, VehicleOptions(), {}, None, None, None, None, None, None)
    assert set(READ) == set(commands.table) == set(commands.reads)
    assert {c: tuple(r) for c, r in commands.reads.items()} == READ


@pytest.mark.parametrize("command,index,bad", CASES)
def test_a_non_finite_parameter_is_denied_with_a_reason(rig, caplog, command, index, bad):
    params = list(GOOD[command]) + [0.0] * 7
    params[index] = bad
    with caplog.at_level(logging.DEBUG, logger="istallion.mavlink"):
        results, got = command_acks(rig, command, params)
    assert results == [DENIED]
    assert rig.vehicle.drain_events() == []             # no start, no fire, no estop, no disarm
    assert any(f"param{index + 1}" in text and "not finite" in text for _, text in rig.gcs.statustexts)
    assert of_type(got, "AUTOPILOT_VERSION") == []
    assert not [r for r in caplog.records if r.exc_info]    # no traceback logged
    assert rig.vehicle.stats()["handler_errors"] == 0


def test_terminate_with_nan_does_not_estop_and_the_robot_still_obeys_a_real_one(rig):
    assert command_acks(rig, M.MAV_CMD_DO_FLIGHTTERMINATION, (NAN,))[0] == [DENIED]
    assert command_acks(rig, M.MAV_CMD_DO_FLIGHTTERMINATION, (1,))[0] == [M.MAV_RESULT_ACCEPTED]


def test_unread_parameters_may_be_nan(rig):
    # MAVLink uses NaN for "unused / default" in some commands: the ones a command ignores don't matter
    assert rig.gcs.command(M.MAV_CMD_DO_PAUSE_CONTINUE, 0, NAN, INF, NAN, NAN, NAN, NAN) == M.MAV_RESULT_ACCEPTED
    assert rig.vehicle.drain_events() == [{"kind": "pause"}]


def test_a_handler_that_raises_still_answers_failed_and_logs_one_line(rig, caplog):
    rig.vehicle._commands.table[M.MAV_CMD_MISSION_START] = lambda p: 1 // 0
    with caplog.at_level(logging.DEBUG, logger="istallion.mavlink"):
        results, _ = command_acks(rig, M.MAV_CMD_MISSION_START, (0, 0))
    assert results == [M.MAV_RESULT_FAILED]
    assert [r for r in caplog.records if r.levelno >= logging.WARNING and r.exc_info] == []
    rig.vehicle._stats["handler_errors"] = 0


# ---- mission items ---------------------------------------------------------------

def upload_one(rig, *, command=M.MAV_CMD_NAV_WAYPOINT, frame=M.MAV_FRAME_LOCAL_NED, p=(0, 0, 0, 0),
               x=6096, y=3048, z=0.0, as_int=True):
    rig.mav.mission_count_send(1, 1, 1, MISSION_TYPE)
    rig.run(0.03)
    send = rig.mav.mission_item_int_send if as_int else rig.mav.mission_item_send
    send(1, 1, 0, frame, command, 0, 1, *p, x, y, z, MISSION_TYPE)
    got = rig.run(0.05)
    return [a.type for a in of_type(got, "MISSION_ACK")], got


FIELDS = ["param1", "param2", "param3", "param4", "x", "y", "z"]
RESULT = {f: getattr(M, name) for f, name in zip(FIELDS, (
    "MAV_MISSION_INVALID_PARAM1", "MAV_MISSION_INVALID_PARAM2", "MAV_MISSION_INVALID_PARAM3",
    "MAV_MISSION_INVALID_PARAM4", "MAV_MISSION_INVALID_PARAM5_X", "MAV_MISSION_INVALID_PARAM6_Y",
    "MAV_MISSION_INVALID_PARAM7"))}


def item_fields(field, bad):
    f = {"p": [0.0, 0.0, 0.0, 0.0], "x": 0.6096, "y": 0.3048, "z": 0.0}
    if field.startswith("param"):
        f["p"][int(field[-1]) - 1] = bad
    else:
        f[field] = bad
    return f


# a NaN yaw (param4) on a waypoint means "no yaw" (common.xml): accepted, see below
ITEM_CASES = [(c, f, bad) for c in (M.MAV_CMD_NAV_WAYPOINT, M.MAV_CMD_USER_1) for f in FIELDS
              for bad in (NAN, INF, -INF) if not (c == M.MAV_CMD_NAV_WAYPOINT and f == "param4" and bad != bad)]


@pytest.mark.parametrize("command,field,bad", ITEM_CASES)
def test_a_non_finite_item_field_is_refused_with_its_invalid_param(rig, command, field, bad):
    f = item_fields(field, bad)
    acks, got = upload_one(rig, command=command, p=f["p"], x=f["x"], y=f["y"], z=f["z"], as_int=False)
    assert acks == [RESULT[field]]
    assert rig.vehicle.mission_items() == []
    assert any(field in text and "not finite" in text for _, text in rig.gcs.statustexts)


def test_a_non_finite_z_or_param_of_an_int_item_is_refused_too(rig):
    assert upload_one(rig, z=NAN)[0] == [M.MAV_MISSION_INVALID_PARAM7]
    assert upload_one(rig, p=(0, INF, 0, 0))[0] == [M.MAV_MISSION_INVALID_PARAM2]
    assert upload_one(rig, command=M.MAV_CMD_DO_SET_SERVO, p=(NAN, 1900, 0, 0))[0] == [M.MAV_MISSION_INVALID_PARAM1]
    assert rig.vehicle.mission_items() == []


def test_a_waypoint_with_nan_yaw_is_accepted(rig):
    # QGroundControl sends param4 (yaw) NaN: "use the current system yaw heading mode"
    assert upload_one(rig, p=(0, 0, 0, NAN))[0] == [M.MAV_MISSION_ACCEPTED]
    assert rig.vehicle.mission_items()[0]["point"] == pytest.approx([1.0, 2.0])


@pytest.mark.parametrize("north_m,east_m,result", [
    (99.0, 1.0, M.MAV_MISSION_INVALID_PARAM5_X),        # 99 m north: not 9.9 cm by the 1e7 guess
    (1.0, 99.0, M.MAV_MISSION_INVALID_PARAM6_Y),
    (-50.0, 1.0, M.MAV_MISSION_INVALID_PARAM5_X),
    (25.0, 25.0, M.MAV_MISSION_INVALID_PARAM5_X),
])
def test_a_waypoint_far_outside_the_field_is_refused_not_reread(rig, north_m, east_m, result):
    acks, got = upload_one(rig, x=round(north_m * 1e4), y=round(east_m * 1e4))
    assert acks == [result]
    assert rig.vehicle.mission_items() == []


def test_mavproxy_1e7_form_is_still_read_when_only_it_lies_inside_the_field(rig):
    # MAVProxy's wp load: metres * 1e7 (1.2192 m north, 0.6096 m east = field (2, 4) tiles)
    assert upload_one(rig, x=12192000, y=6096000)[0] == [M.MAV_MISSION_ACCEPTED]
    assert rig.vehicle.mission_items()[0]["point"] == pytest.approx([2.0, 4.0])


@pytest.mark.parametrize("mode,x,y,point", [("1e4", 12192000, 6096000, None), ("1e4", 12192, 6096, [2.0, 4.0]),
                                            ("1e7", 12192000, 6096000, [2.0, 4.0])])
def test_a_forced_scale_is_never_guessed(mode, x, y, point):
    r = Rig(options=VehicleOptions(xy_scale=mode))
    try:
        r.gcs.connect()
        acks, _ = upload_one(r, x=x, y=y)
        if point is None:
            assert acks[0] != M.MAV_MISSION_ACCEPTED and r.vehicle.mission_items() == []
        else:
            assert acks == [M.MAV_MISSION_ACCEPTED]
            assert r.vehicle.mission_items()[0]["point"] == pytest.approx(point)
    finally:
        r.close()


# ---- MAVLink 1 writes ------------------------------------------------------------

def v1_frame(build):
    from pymavlink.dialects.v10 import common as v10
    mav = v10.MAVLink(None, 255, mavlink.MAV_COMP_ID_MISSIONPLANNER)
    return build(mav).pack(mav)


def test_a_mavlink1_param_set_is_refused_and_the_kept_value_echoed(rig):
    from .helpers import send_raw
    before = rig.vehicle.param("BALLS")
    frame = v1_frame(lambda mav: mav.param_set_encode(1, 1, b"BALLS", before + 1, 9))
    assert frame[0] == 0xFE                             # really a MAVLink 1 frame
    send_raw(rig.port, frame)
    got = rig.run(0.05)
    assert rig.vehicle.param("BALLS") == before
    assert [m.param_value for m in of_type(got, "PARAM_VALUE")] == [before]
    assert any("MAVLink 1" in text for _, text in rig.gcs.statustexts)
    assert rig.vehicle.drain_events() == [] and rig.vehicle.stats()["mavlink1_refused"] == 1


def test_mavlink1_commands_and_missions_are_refused_reads_answered(rig):
    from .helpers import send_raw
    send_raw(rig.port, v1_frame(lambda mav: mav.command_long_encode(1, 1, M.MAV_CMD_MISSION_START, 0,
                                                                    0, 0, 0, 0, 0, 0, 0)))
    send_raw(rig.port, v1_frame(lambda mav: mav.mission_count_encode(1, 1, 2)))
    send_raw(rig.port, v1_frame(lambda mav: mav.mission_clear_all_encode(1, 1)))
    send_raw(rig.port, v1_frame(lambda mav: mav.param_request_read_encode(1, 1, b"BALLS", -1)))
    got = rig.run(0.05)
    assert [a.result for a in of_type(got, "COMMAND_ACK")] == [DENIED]
    assert [a.type for a in of_type(got, "MISSION_ACK")] == [M.MAV_MISSION_DENIED] * 2
    assert of_type(got, "MISSION_REQUEST_INT") == []
    assert [m.param_id for m in of_type(got, "PARAM_VALUE")] == ["BALLS"]      # a read is fine
    assert rig.vehicle.drain_events() == []


def test_mavlink1_writes_allowed_when_mavlink2_only_is_off():
    from .helpers import send_raw
    r = Rig(options=VehicleOptions(mavlink2_only=False))
    try:
        r.gcs.connect()
        send_raw(r.port, v1_frame(lambda mav: mav.param_set_encode(1, 1, b"BALLS", 2, 9)))
        r.run(0.05)
        assert r.vehicle.param("BALLS") == 2
    finally:
        r.close()


def test_a_signed_vehicle_refuses_mavlink1_whatever_the_setting():
    from .helpers import send_raw
    key = bytes(range(32))
    r = Rig(vehicle_key=key, gcs_key=key, options=VehicleOptions(mavlink2_only=False))
    try:
        r.gcs.connect()
        before = r.vehicle.param("BALLS")
        send_raw(r.port, v1_frame(lambda mav: mav.param_set_encode(1, 1, b"BALLS", before + 1, 9)))
        r.run(0.05)
        assert r.vehicle.param("BALLS") == before
        assert r.vehicle.stats()["signing_unsigned_rejected"] == 1
    finally:
        r.close()


@pytest.mark.parametrize("bad", [NAN, INF, -INF])
def test_the_ground_station_client_reports_a_refused_non_finite_parameter(rig, bad):
    from plugins.mavlink.gcs_client import ParamRejected
    with pytest.raises(ParamRejected) as refused:
        rig.gcs.set_param("BALLS", bad)
    assert refused.value.echoed == rig.vehicle.param("BALLS")


@pytest.mark.parametrize("count", [256, 1e30, 3.4e38])
def test_an_absurd_ball_count_is_denied(rig, count):
    assert command_acks(rig, M.MAV_CMD_USER_1, (count,))[0] == [DENIED]
    assert rig.vehicle.drain_events() == []
