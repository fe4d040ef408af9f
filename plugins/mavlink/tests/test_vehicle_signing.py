"""MAVLink 2 signing: the right key works; no key, a wrong key, replays and forgeries do not."""
import logging
import struct

import pytest

from plugins.mavlink.vehicle import VehicleOptions

from .helpers import Rig, mavlink, of_type, record_writes

KEY = bytes(range(32))
OTHER = bytes(range(1, 33))


def start_command(rig):
    rig.mav.command_long_send(1, 1, mavlink.MAV_CMD_MISSION_START, 0, 0, 0, 0, 0, 0, 0, 0)
    return of_type(rig.run(0.05), "COMMAND_ACK")


@pytest.fixture
def signed():
    r = Rig(vehicle_key=KEY, gcs_key=KEY)
    r.gcs.connect()
    yield r
    assert r.vehicle.stats()["handler_errors"] == 0
    r.close()


def test_right_key_is_accepted_both_ways(signed):
    assert [a.result for a in start_command(signed)] == [mavlink.MAV_RESULT_ACCEPTED]
    assert signed.vehicle.drain_events() == [{"kind": "start", "first": 0, "last": 0}]
    hb = signed.gcs.wait_heartbeat()
    assert hb.get_signed()                       # the vehicle signs what it sends
    s = signed.vehicle.stats()
    assert s["signed_ok"] >= 2 and s["signing_rejected"] == 0
    assert signed.vehicle.link_age(signed.t) is not None


def test_unsigned_messages_are_rejected_and_counted():
    r = Rig(vehicle_key=KEY, gcs_key=None)
    try:
        r.run(0.1)                               # the GCS's (unsigned) heartbeat
        assert start_command(r) == []
        r.mav.param_set_send(1, 1, b"BALLS", 5.0, mavlink.MAV_PARAM_TYPE_REAL32)
        r.run(0.05)
        s = r.vehicle.stats()
        assert s["signing_unsigned_rejected"] == 3 and s["signing_rejected"] == 3
        assert s["signing_bad_signature"] == 0 and s["bad_data"] == 0
        assert r.vehicle.drain_events() == [] and r.vehicle.params.get("BALLS") == 3
        assert r.vehicle.link_age(r.t) is None   # an unsigned GCS heartbeat does not count
    finally:
        r.close()


def test_wrong_key_is_rejected_and_counted():
    r = Rig(vehicle_key=KEY, gcs_key=OTHER)
    try:
        r.run(0.1)
        start_command(r)
        s = r.vehicle.stats()
        assert s["signing_bad_signature"] == 2 and s["signing_rejected"] == 2
        assert s["signing_unsigned_rejected"] == 0
        assert r.vehicle.drain_events() == []
    finally:
        r.close()


def test_a_replayed_signed_packet_is_refused(signed):
    sent = record_writes(signed.gcs.conn)
    start_command(signed)
    assert len(signed.vehicle.drain_events()) == 1
    captured = [f for f in sent if struct.unpack_from("<I", f + b"\0", 7)[0] & 0xFFFFFF ==
                mavlink.MAVLINK_MSG_ID_COMMAND_LONG]
    assert len(captured) == 1 and captured[0][2] & mavlink.MAVLINK_IFLAG_SIGNED
    signed.gcs.conn.port.sendto(captured[0], signed.gcs.conn.destination_addr)
    assert of_type(signed.run(0.05), "COMMAND_ACK") == []
    assert signed.vehicle.drain_events() == []
    s = signed.vehicle.stats()
    assert s["signing_replayed"] == 1 and s["signing_rejected"] == 1
    # and the real ground station carries on
    assert [a.result for a in start_command(signed)] == [mavlink.MAV_RESULT_ACCEPTED]


def test_a_forged_future_timestamp_does_not_lock_the_gcs_out(signed):
    sent = record_writes(signed.gcs.conn)
    start_command(signed)
    forged = bytearray(sent[-1])
    # same stream (link id, system, component), timestamp far in the future, no key to sign it
    forged[-12:-6] = struct.pack("<IH", 0xFFFFFFFF, 0xFFFF)
    signed.gcs.conn.port.sendto(bytes(forged), signed.gcs.conn.destination_addr)
    signed.run(0.05)
    assert signed.vehicle.stats()["signing_bad_signature"] == 1
    signed.vehicle.drain_events()
    assert [a.result for a in start_command(signed)] == [mavlink.MAV_RESULT_ACCEPTED]
    assert signed.vehicle.drain_events() == [{"kind": "start", "first": 0, "last": 0}]


def test_allowed_unsigned_ids():
    r = Rig(vehicle_key=KEY, gcs_key=None,
            options=VehicleOptions(allow_unsigned_ids=frozenset({mavlink.MAVLINK_MSG_ID_RADIO_STATUS})))
    try:
        r.mav.radio_status_send(200, 190, 0, 80, 70, 0, 0)
        r.run(0.05)
        s = r.vehicle.stats()
        assert s["messages_in"] == 1                      # the radio's status got through
        assert s["signing_unsigned_rejected"] == 1        # the GCS's unsigned heartbeat did not
    finally:
        r.close()


def test_the_key_never_shows(signed, caplog):
    caplog.set_level(logging.DEBUG)
    signed.vehicle.statustext("info", "hello")
    start_command(signed)
    forms = [KEY.hex(), KEY.hex().upper(), repr(KEY), str(list(KEY))]
    texts = [repr(signed.vehicle), str(signed.vehicle.stats()), str(signed.vehicle.params.values()),
             str(signed.gcs.statustexts), caplog.text, repr(signed.gcs)]
    for text in texts:
        for form in forms:
            assert form not in text
    assert "signing=on" in repr(signed.vehicle)
