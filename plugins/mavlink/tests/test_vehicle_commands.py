"""COMMAND_LONG / COMMAND_INT -> COMMAND_ACK and executive events; MAVLink FTP NAK."""
import struct

import pytest

from plugins.mavlink.gcs_client import CommandError

from .helpers import mavlink, of_type

ACCEPTED = mavlink.MAV_RESULT_ACCEPTED


@pytest.mark.parametrize("command,params,event", [
    (mavlink.MAV_CMD_MISSION_START, (0, 0), {"kind": "start", "first": 0, "last": 0}),
    (mavlink.MAV_CMD_MISSION_START, (2, 5), {"kind": "start", "first": 2, "last": 5}),
    (mavlink.MAV_CMD_USER_1, (3,), {"kind": "fire", "count": 3}),
    (mavlink.MAV_CMD_USER_1, (), {"kind": "fire", "count": 1}),
    (mavlink.MAV_CMD_DO_SET_SERVO, (9, 1900), {"kind": "fire", "count": 1}),
    (mavlink.MAV_CMD_DO_PAUSE_CONTINUE, (0,), {"kind": "pause"}),
    (mavlink.MAV_CMD_DO_PAUSE_CONTINUE, (1,), {"kind": "continue"}),
    (mavlink.MAV_CMD_DO_FLIGHTTERMINATION, (1,), {"kind": "estop", "source": "DO_FLIGHTTERMINATION"}),
    (mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (0, 21196), {"kind": "estop", "source": "COMPONENT_ARM_DISARM"}),
    (mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (0,), {"kind": "disarm"}),
    (mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (1,), {"kind": "arm"}),
])
def test_command_becomes_one_event_and_an_accepted_ack(rig, command, params, event):
    rig.vehicle.drain_events()
    assert rig.gcs.command(command, *params) == ACCEPTED
    assert rig.vehicle.drain_events() == [event]


@pytest.mark.parametrize("command,params,result", [
    (mavlink.MAV_CMD_DO_PAUSE_CONTINUE, (2,), mavlink.MAV_RESULT_DENIED),
    (mavlink.MAV_CMD_DO_FLIGHTTERMINATION, (0,), mavlink.MAV_RESULT_FAILED),
    (mavlink.MAV_CMD_COMPONENT_ARM_DISARM, (0.5,), mavlink.MAV_RESULT_DENIED),
    (mavlink.MAV_CMD_USER_1, (1.5,), mavlink.MAV_RESULT_DENIED),
    (mavlink.MAV_CMD_NAV_TAKEOFF, (), mavlink.MAV_RESULT_UNSUPPORTED),
    (mavlink.MAV_CMD_DO_SET_MISSION_CURRENT, (3,), mavlink.MAV_RESULT_DENIED),   # no mission
])
def test_refused_commands_make_no_event(rig, command, params, result):
    rig.vehicle.drain_events()
    assert rig.gcs.command(command, *params) == result
    assert rig.vehicle.drain_events() == []
    assert rig.vehicle.stats()["commands_unsupported"] == (result == mavlink.MAV_RESULT_UNSUPPORTED)


def test_client_helpers(rig):
    rig.gcs.start()
    rig.gcs.pause()
    rig.gcs.resume()
    rig.gcs.fire(2)
    rig.gcs.estop()
    rig.gcs.estop(via="disarm")
    kinds = [e["kind"] for e in rig.vehicle.drain_events()]
    assert kinds == ["start", "pause", "continue", "fire", "estop", "estop"]
    with pytest.raises(CommandError):
        rig.gcs._must(mavlink.MAV_CMD_NAV_LAND)


def test_resent_command_is_acked_again_but_acts_once(rig):
    rig.vehicle.drain_events()
    for confirmation in (0, 1, 2):     # the GCS did not get our ACK and re-sends
        rig.mav.command_long_send(1, 1, mavlink.MAV_CMD_USER_1, confirmation, 2, 0, 0, 0, 0, 0, 0)
    got = rig.run(0.05)
    assert [m.result for m in of_type(got, "COMMAND_ACK")] == [ACCEPTED] * 3
    assert rig.vehicle.drain_events() == [{"kind": "fire", "count": 2}]
    assert rig.vehicle.stats()["commands_duplicate"] == 2
    # a fresh command (confirmation 0) always acts, even if identical
    rig.mav.command_long_send(1, 1, mavlink.MAV_CMD_USER_1, 0, 2, 0, 0, 0, 0, 0, 0)
    rig.run(0.05)
    assert rig.vehicle.drain_events() == [{"kind": "fire", "count": 2}]


def test_command_int_is_handled_like_command_long(rig):
    rig.vehicle.drain_events()
    rig.mav.command_int_send(1, 1, 0, mavlink.MAV_CMD_DO_PAUSE_CONTINUE, 0, 0, 0, 0, 0, 0, 0, 0, 0)
    ack, = of_type(rig.run(0.05), "COMMAND_ACK")
    assert (ack.command, ack.result) == (mavlink.MAV_CMD_DO_PAUSE_CONTINUE, ACCEPTED)
    assert rig.vehicle.drain_events() == [{"kind": "pause"}]


def test_ack_is_addressed_to_the_sender(rig):
    rig.mav.command_long_send(1, 1, mavlink.MAV_CMD_MISSION_START, 0, 0, 0, 0, 0, 0, 0, 0)
    ack, = of_type(rig.run(0.05), "COMMAND_ACK")
    assert (ack.target_system, ack.target_component) == (255, mavlink.MAV_COMP_ID_MISSIONPLANNER)


def test_commands_for_another_system_are_ignored(rig):
    rig.mav.command_long_send(7, 1, mavlink.MAV_CMD_MISSION_START, 0, 0, 0, 0, 0, 0, 0, 0)
    assert of_type(rig.run(0.05), "COMMAND_ACK") == []
    assert rig.vehicle.drain_events() == []
    assert rig.vehicle.stats()["not_for_us"] == 1


def test_autopilot_version_on_request(rig):
    assert rig.gcs.command(mavlink.MAV_CMD_REQUEST_MESSAGE, mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION) == ACCEPTED
    rig.run(0.02)
    caps = rig.gcs.last["AUTOPILOT_VERSION"].capabilities
    assert caps & mavlink.MAV_PROTOCOL_CAPABILITY_MISSION_INT
    assert caps & mavlink.MAV_PROTOCOL_CAPABILITY_MAVLINK2
    assert not caps & mavlink.MAV_PROTOCOL_CAPABILITY_FTP


def test_mavlink_ftp_gets_an_immediate_nak(rig):
    # MAVProxy's parameter download opens @PARAM/param.pck first (OpenFileRO = 4)
    name = b"@PARAM/param.pck?withdefaults=1"
    payload = struct.pack("<HBBBBBBI", 41, 0, 4, len(name), 0, 0, 0, 0) + name
    rig.mav.file_transfer_protocol_send(0, 1, 1, list(payload.ljust(251, b"\0")))
    reply, = of_type(rig.run(0.05), "FILE_TRANSFER_PROTOCOL")
    seq, session, opcode, size, req_opcode = struct.unpack_from("<HBBBB", bytes(reply.payload))
    assert (seq, session, opcode, size, req_opcode) == (42, 0, 129, 1, 4)   # NAK of OpenFileRO
    assert bytes(reply.payload)[12] == 7                                     # ERR_UnknownCommand
    assert (reply.target_system, reply.target_component) == (255, mavlink.MAV_COMP_ID_MISSIONPLANNER)


def test_setup_signing_over_the_air_is_ignored(rig):
    rig.mav.setup_signing_send(1, 1, [1] * 32, 123)
    got = rig.run(0.05)
    assert rig.vehicle.stats()["setup_signing_ignored"] == 1
    assert any("SETUP_SIGNING ignored" in m.text for m in of_type(got, "STATUSTEXT"))
    assert rig.vehicle._conn.mav.signing.secret_key is None
