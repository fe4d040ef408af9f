"""Parameter microservice over loopback UDP with a pymavlink ground station."""
import pytest

from plugins.mavlink.params import ParamSpec, float32, map_params
from plugins.mavlink.gcs_client import ParamRejected

from plugins.mavlink.vehicle import VehicleOptions

from .helpers import Rig, mavlink, of_type


@pytest.fixture
def rig():
    r = Rig(params=map_params() + [ParamSpec("SHOT_DELAY", "float", 0.5, 0.1, 2.0, "s between shots", "s")])
    r.gcs.connect()
    yield r
    assert r.vehicle.stats()["handler_errors"] == 0
    r.close()


def test_request_list_sends_every_parameter_as_real32(rig):
    rig.mav.param_request_list_send(1, 1)
    values = of_type(rig.run(0.3), "PARAM_VALUE")
    names = rig.vehicle.params.names()
    assert sorted(v.param_index for v in values) == list(range(len(names)))
    for v in values:
        assert v.param_count == len(names)
        assert v.param_type == mavlink.MAV_PARAM_TYPE_REAL32
        assert v.param_id == names[v.param_index]
        assert v.param_value == float32(rig.vehicle.params.get(v.param_id))


def test_request_list_is_streamed_a_burst_per_service_call():
    r = Rig(options=VehicleOptions(param_burst=3))
    try:
        r.gcs.connect()
        r.mav.param_request_list_send(1, 1)
        r.step()
        assert len(of_type(r.gcs.poll(), "PARAM_VALUE")) == 3
        r.step()
        assert len(of_type(r.gcs.poll(), "PARAM_VALUE")) == 3
        assert len(of_type(r.run(0.1), "PARAM_VALUE")) == len(r.vehicle.params) - 6
    finally:
        r.close()


def test_request_read_by_id_and_by_index(rig):
    rig.mav.param_request_read_send(1, 1, b"FIELD_Y", -1)
    rig.mav.param_request_read_send(1, 1, b"", rig.vehicle.params.index("BALLS"))
    got = {v.param_id: v.param_value for v in of_type(rig.run(0.05), "PARAM_VALUE")}
    assert got == {"FIELD_Y": 8.0, "BALLS": 3.0}
    rig.mav.param_request_read_send(1, 1, b"NO_SUCH", -1)
    rig.mav.param_request_read_send(1, 1, b"", 999)
    assert of_type(rig.run(0.05), "PARAM_VALUE") == []
    assert rig.vehicle.stats()["param_unknown"] == 2


def test_set_is_echoed_and_becomes_an_event(rig):
    assert rig.gcs.set_param("START_CORNER", 3) == 3.0
    assert rig.gcs.set_param("shot_delay", 0.7) == float32(0.7)      # lower case: upper-cased
    events = [e for e in rig.vehicle.drain_events() if e["kind"] == "param"]
    assert events == [{"kind": "param", "name": "START_CORNER", "value": 3, "old": 0},
                      {"kind": "param", "name": "SHOT_DELAY", "value": float32(0.7), "old": 0.5}]
    assert rig.vehicle.params.get("START_CORNER") == 3


@pytest.mark.parametrize("name,bad", [("START_CORNER", 4), ("BALLS", 2.5), ("SHOT_DELAY", 0.0),
                                      ("FIELD_X", float("nan"))])
def test_bad_value_is_rejected_and_the_old_value_echoed(rig, name, bad):
    old = rig.vehicle.params.get(name)
    with pytest.raises(ParamRejected) as e:
        rig.gcs.set_param(name, bad)
    assert e.value.echoed == float32(old)
    assert rig.vehicle.params.get(name) == old
    stats = rig.vehicle.stats()
    assert stats["param_set_rejected"] == 1
    assert not [ev for ev in rig.vehicle.drain_events() if ev["kind"] == "param"]
    rig.run(0.05)
    warnings = [t for sev, t in rig.gcs.statustexts if sev == mavlink.MAV_SEVERITY_WARNING]
    assert any(name in t and "rejected" in t for t in warnings)


def test_unknown_parameter_set_is_counted_and_warned(rig):
    rig.mav.param_set_send(1, 1, b"NOT_A_PARAM", 1.0, mavlink.MAV_PARAM_TYPE_REAL32)
    got = rig.run(0.05)
    assert of_type(got, "PARAM_VALUE") == []
    assert rig.vehicle.stats()["param_set_rejected"] == 1
    assert any("NOT_A_PARAM" in m.text for m in of_type(got, "STATUSTEXT"))


def test_fetch_params_client(rig):
    params = rig.gcs.fetch_params()
    assert params == {k: float32(v) for k, v in rig.vehicle.params.values().items()}


def test_sixteen_char_id_round_trips(rig):
    r = Rig(params=[ParamSpec("SIXTEEN_CHARS_ID", "int", 1, 0, 9)])
    try:
        r.gcs.connect()
        assert r.gcs.set_param("SIXTEEN_CHARS_ID", 5) == 5.0
        assert r.gcs.get_param("SIXTEEN_CHARS_ID") == 5.0
    finally:
        r.close()


def test_executive_side_set_is_broadcast_without_an_event(rig):
    assert rig.vehicle.set_param("BALLS", 5) == 5
    pv, = of_type(rig.run(0.05), "PARAM_VALUE")
    assert (pv.param_id, pv.param_value, pv.param_index) == ("BALLS", 5.0, rig.vehicle.params.index("BALLS"))
    assert [e for e in rig.vehicle.drain_events() if e["kind"] == "param"] == []
    with pytest.raises(ValueError):
        rig.vehicle.set_param("BALLS", 99)
    assert rig.vehicle.param("BALLS") == 5


# ---- param_types: "declared" (int parameters INT32, bytewise: MAVSDK / QGroundControl) ----------

def bytewise(n: int) -> float:
    import struct
    return struct.unpack("<f", struct.pack("<i", n))[0]


def test_declared_types_send_ints_as_int32_bytewise_and_floats_as_real32():
    r = Rig(options=VehicleOptions(param_types="declared"))
    try:
        r.gcs.connect()
        r.mav.param_request_list_send(1, 1)
        values = {v.param_id: v for v in of_type(r.run(0.3), "PARAM_VALUE")}
        assert values["BALLS"].param_type == mavlink.MAV_PARAM_TYPE_INT32
        import struct
        assert struct.unpack("<i", struct.pack("<f", values["BALLS"].param_value))[0] == 3
        assert values["LAUNCH_X"].param_type == mavlink.MAV_PARAM_TYPE_REAL32
        assert values["LAUNCH_X"].param_value == 4.0
        assert r.gcs.command(mavlink.MAV_CMD_REQUEST_MESSAGE, mavlink.MAVLINK_MSG_ID_AUTOPILOT_VERSION) == 0
        r.run(0.05)
        assert r.gcs.last["AUTOPILOT_VERSION"].capabilities & mavlink.MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE
    finally:
        r.close()


@pytest.mark.parametrize("value,ptype,stored", [
    (bytewise(2), mavlink.MAV_PARAM_TYPE_INT32, 2),          # MAVSDK set_param_int
    (2.0, mavlink.MAV_PARAM_TYPE_INT32, 2),                  # ArduPilot-style cast
    (2.0, mavlink.MAV_PARAM_TYPE_REAL32, 2),                 # MAVProxy
    (bytewise(1), mavlink.MAV_PARAM_TYPE_UINT8, 1),
])
def test_an_int_set_is_read_in_either_encoding(rig, value, ptype, stored):
    rig.mav.param_set_send(1, 1, b"START_CORNER", value, ptype)
    rig.run(0.1)
    assert rig.vehicle.param("START_CORNER") == stored


def test_a_bytewise_negative_int_is_refused_not_taken_as_nan(rig):
    rig.mav.param_set_send(1, 1, b"BALLS", bytewise(-1), mavlink.MAV_PARAM_TYPE_INT32)
    rig.run(0.1)
    assert rig.vehicle.param("BALLS") == 3
    assert any("-1" in text for _, text in rig.gcs.statustexts)
