"""Flight modes (modes.py): HEARTBEAT base_mode/custom_mode, DO_SET_MODE / SET_MODE /
DO_SET_STANDARD_MODE, the standard modes protocol, MISSION_CURRENT streamed, AUTOPILOT_VERSION."""
import pytest

from plugins.mavlink import modes
from plugins.mavlink.commands import CAPABILITIES

from .helpers import mavlink, of_type

ACCEPTED, DENIED = mavlink.MAV_RESULT_ACCEPTED, mavlink.MAV_RESULT_DENIED
CUSTOM = mavlink.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
MISSION, HOLD = modes.BY_NAME["MISSION"].custom_mode, modes.BY_NAME["HOLD"].custom_mode


@pytest.mark.parametrize("state,mode", [("idle", "READY"), ("running", "MISSION"), ("paused", "HOLD"),
                                        ("done", "MANUAL"), ("failed", "MANUAL"), ("estopped", "MANUAL")])
def test_heartbeat_and_current_mode_tell_the_mode_of_each_state(rig, state, mode):
    rig.vehicle.set_mission_state(state)
    got = rig.run(1.1)
    hb, cm = of_type(got, "HEARTBEAT")[-1], of_type(got, "CURRENT_MODE")[-1]
    assert hb.base_mode & CUSTOM
    assert hb.custom_mode == cm.custom_mode == modes.BY_NAME[mode].custom_mode
    assert cm.standard_mode == modes.BY_NAME[mode].standard_mode
    assert rig.gcs.telemetry()["state"] == state
    assert of_type(got, "AVAILABLE_MODES_MONITOR")


def test_px4_layout_is_what_mavsdk_decodes():
    # MAVSDK / QGroundControl read a generic autopilot's custom_mode as PX4's: main << 16, sub << 24
    assert MISSION == 0x04040000 and HOLD == 0x03040000
    assert modes.BY_NAME["MANUAL"].custom_mode == 0x00010000


@pytest.mark.parametrize("state,params,event", [
    ("idle", (CUSTOM, 4, 4), {"kind": "start", "first": 0, "last": 0}),         # MAVSDK start_mission
    ("paused", (CUSTOM | 128, 4, 4), {"kind": "continue"}),                      # armed flag too
    ("running", (CUSTOM | 128, 4, 3), {"kind": "pause"}),                        # MAVSDK pause_mission
    ("running", (CUSTOM, HOLD), {"kind": "pause"}),                              # a custom_mode as listed
    ("idle", (CUSTOM, 10), {"kind": "start", "first": 0, "last": 0}),            # MAVProxy `mode AUTO`
    ("running", (CUSTOM, 4), {"kind": "pause"}),                                 # MAVProxy `mode HOLD`
])
def test_do_set_mode_starts_pauses_and_continues(rig, state, params, event):
    rig.vehicle.set_mission_state(state)
    rig.vehicle.drain_events()
    assert rig.gcs.command(mavlink.MAV_CMD_DO_SET_MODE, *params) == ACCEPTED
    assert rig.vehicle.drain_events() == [event]


@pytest.mark.parametrize("state,params", [("running", (CUSTOM, 4, 4)), ("paused", (CUSTOM, 4, 3)),
                                          ("idle", (CUSTOM, 4, 3))])
def test_asking_for_the_mode_it_is_in_is_accepted_and_does_nothing(rig, state, params):
    rig.vehicle.set_mission_state(state)
    rig.vehicle.drain_events()
    assert rig.gcs.command(mavlink.MAV_CMD_DO_SET_MODE, *params) == ACCEPTED
    assert rig.vehicle.drain_events() == []


@pytest.mark.parametrize("state,params", [
    ("running", (CUSTOM, 1)),                       # MANUAL: not selectable
    ("idle", (CUSTOM, 4, 1)),                       # READY: not selectable
    ("running", (CUSTOM, 7, 0)),                    # no such mode
    ("running", (0, 4, 4)),                         # custom mode flag not set
    ("done", (CUSTOM, 4, 4)),                       # the run is over
    ("running", (CUSTOM, 4.5, 4)),
])
def test_modes_that_cannot_be_had_are_denied_with_a_reason(rig, state, params):
    rig.vehicle.set_mission_state(state)
    rig.vehicle.drain_events()
    mark = len(rig.gcs.statustexts)
    assert rig.gcs.command(mavlink.MAV_CMD_DO_SET_MODE, *params) == DENIED
    assert rig.vehicle.drain_events() == []
    rig.run(0.05)
    assert any("mode" in text for _, text in rig.gcs.statustexts[mark:])


def test_set_mode_message_and_do_set_standard_mode(rig):
    rig.vehicle.drain_events()
    rig.mav.set_mode_send(1, CUSTOM, MISSION)
    got = rig.run(0.1)
    assert [a.result for a in of_type(got, "COMMAND_ACK") if a.command == mavlink.MAVLINK_MSG_ID_SET_MODE] == [ACCEPTED]
    assert rig.vehicle.drain_events() == [{"kind": "start", "first": 0, "last": 0}]
    rig.vehicle.set_mission_state("running")
    assert rig.gcs.command(mavlink.MAV_CMD_DO_SET_STANDARD_MODE, mavlink.MAV_STANDARD_MODE_POSITION_HOLD) == ACCEPTED
    assert rig.vehicle.drain_events() == [{"kind": "pause"}]
    assert rig.gcs.command(mavlink.MAV_CMD_DO_SET_STANDARD_MODE, mavlink.MAV_STANDARD_MODE_TAKEOFF) == DENIED


def test_available_modes_lists_every_mode_on_request(rig):
    # REQUEST_MESSAGE: the COMMAND_ACK first, then the message(s) (param2: mode index, 0 = all)
    assert rig.gcs.command(mavlink.MAV_CMD_REQUEST_MESSAGE, mavlink.MAVLINK_MSG_ID_AVAILABLE_MODES, 0) == ACCEPTED
    got = of_type(rig.run(0.1), "AVAILABLE_MODES")
    listed = [(m.mode_index, m.mode_name, m.custom_mode, m.standard_mode, m.properties) for m in got]
    assert listed == [(i + 1, m.name, m.custom_mode, m.standard_mode, m.properties) for i, m in enumerate(modes.MODES)]
    assert {m.number_modes for m in got} == {4}
    assert got[0].properties == mavlink.MAV_MODE_PROPERTY_NOT_USER_SELECTABLE and got[1].properties == 0
    assert rig.gcs.command(mavlink.MAV_CMD_REQUEST_MESSAGE, mavlink.MAVLINK_MSG_ID_AVAILABLE_MODES, 2) == ACCEPTED
    assert [m.mode_name for m in of_type(rig.run(0.1), "AVAILABLE_MODES")] == ["MISSION"]
    assert rig.gcs.command(mavlink.MAV_CMD_REQUEST_MESSAGE, mavlink.MAVLINK_MSG_ID_AVAILABLE_MODES, 9) == DENIED


@pytest.mark.parametrize("msg_id,kind", [(mavlink.MAVLINK_MSG_ID_CURRENT_MODE, "CURRENT_MODE"),
                                         (mavlink.MAVLINK_MSG_ID_MISSION_CURRENT, "MISSION_CURRENT"),
                                         (mavlink.MAVLINK_MSG_ID_HEARTBEAT, "HEARTBEAT")])
def test_request_message_answers_what_we_send(rig, msg_id, kind):
    rig.run(1.2)
    assert rig.gcs.command(mavlink.MAV_CMD_REQUEST_MESSAGE, msg_id) == ACCEPTED
    assert of_type(rig.run(0.05), kind)


def test_request_message_for_what_we_do_not_send_is_unsupported(rig):
    assert rig.gcs.command(mavlink.MAV_CMD_REQUEST_MESSAGE, mavlink.MAVLINK_MSG_ID_GIMBAL_MANAGER_INFORMATION) == \
        mavlink.MAV_RESULT_UNSUPPORTED


def test_mission_current_is_streamed_before_the_start(rig):
    got = rig.run(2.1)
    assert len(of_type(got, "MISSION_CURRENT")) >= 2
    assert of_type(got, "MISSION_CURRENT")[-1].mission_state == mavlink.MISSION_STATE_NO_MISSION


@pytest.mark.parametrize("command", [mavlink.MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES, mavlink.MAV_CMD_REQUEST_MESSAGE])
def test_autopilot_version_has_the_capabilities_we_have(rig, command):
    assert rig.gcs.command(command, mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION if command == 512 else 1) == ACCEPTED
    rig.run(0.05)
    caps = rig.gcs.last["AUTOPILOT_VERSION"].capabilities
    for bit in ("MISSION_INT", "MISSION_FLOAT", "COMMAND_INT", "PARAM_FLOAT", "MAVLINK2", "FLIGHT_TERMINATION",
                "MISSION_FENCE"):
        assert caps & getattr(mavlink, "MAV_PROTOCOL_CAPABILITY_" + bit), bit
    for bit in ("SET_POSITION_TARGET_LOCAL_NED", "TERRAIN", "FTP", "MISSION_RALLY"):
        assert not caps & getattr(mavlink, "MAV_PROTOCOL_CAPABILITY_" + bit), bit
    assert caps == CAPABILITIES


def test_arm_is_reported_in_the_heartbeat_until_the_start(rig):
    assert rig.gcs.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 1) == ACCEPTED
    rig.run(1.1)
    assert rig.gcs.telemetry()["armed"] is True
    assert rig.gcs.telemetry()["state"] == "idle"


NAN = float("nan")


@pytest.mark.parametrize("params,event", [((1, NAN), {"kind": "arm"}), ((0, NAN), {"kind": "disarm"}),
                                          ((0, 21196), {"kind": "estop", "source": "COMPONENT_ARM_DISARM"})])
def test_mavsdk_arm_disarm_and_kill_leave_param2_nan_when_unused(rig, params, event):
    rig.vehicle.drain_events()
    assert rig.gcs.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, *params, NAN, NAN, NAN, NAN, NAN) == ACCEPTED
    assert rig.vehicle.drain_events() == [event]


def test_a_nan_sub_mode_is_unused(rig):
    rig.vehicle.drain_events()
    assert rig.gcs.command(mavlink.MAV_CMD_DO_SET_MODE, CUSTOM, MISSION, NAN, NAN) == ACCEPTED
    assert rig.vehicle.drain_events() == [{"kind": "start", "first": 0, "last": 0}]


def test_mission_current_says_complete_once_the_last_item_is_reached(rig):
    # the tree may go on (return_to_start), but the mission items are done: MAVSDK's
    # mission_progress ends on MISSION_STATE_COMPLETE
    rig.gcs.upload_mission([{"waypoint": [1, 1]}, {"waypoint": [2, 2]}])
    rig.vehicle.set_mission_state("running")
    rig.vehicle.item_reached(0)
    rig.vehicle.set_current(1)
    assert of_type(rig.run(0.05), "MISSION_CURRENT")[-1].mission_state == mavlink.MISSION_STATE_ACTIVE
    rig.vehicle.item_reached(1)
    mc = of_type(rig.run(0.05), "MISSION_CURRENT")[-1]
    assert (mc.seq, mc.mission_state) == (1, mavlink.MISSION_STATE_COMPLETE)
    rig.gcs.upload_mission([{"waypoint": [1, 1]}])          # a new mission is not complete
    assert of_type(rig.run(1.1), "MISSION_CURRENT")[-1].mission_state == mavlink.MISSION_STATE_ACTIVE


@pytest.mark.parametrize("param2", [float("inf"), -float("inf")])
def test_an_infinite_arm_disarm_param2_is_refused(rig, param2):
    rig.vehicle.drain_events()
    assert rig.gcs.command(mavlink.MAV_CMD_COMPONENT_ARM_DISARM, 0, param2) == DENIED
    assert rig.vehicle.drain_events() == []
