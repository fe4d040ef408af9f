"""Malformed byte streams, unknown messages, floods: counted, never fatal."""
import random
import time

from pymavlink.dialects.v20 import ardupilotmega

from plugins.mavlink.vehicle import VehicleOptions

from .helpers import Rig, of_type, send_raw


def param_read_answered_in_one_step(rig, name=b"BALLS"):
    rig.mav.param_request_read_send(1, 1, name, -1)
    rig.step()
    return [m.param_id for m in of_type(rig.gcs.poll(), "PARAM_VALUE")]


def test_random_datagrams_are_counted_and_ignored(rig):
    rng = random.Random(1234)
    for i in range(200):
        junk = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 300)))
        if i % 3 == 0:
            junk = bytes([0xFD]) + junk          # looks like a MAVLink 2 start
        elif i % 3 == 1:
            junk = bytes([0xFE]) + junk          # looks like a MAVLink 1 start
        send_raw(rig.port, junk)
    before = rig.vehicle.stats()["messages_in"]
    rig.run(1.0)                                 # a few service() calls drain the flood
    s = rig.vehicle.stats()
    assert s["bad_data"] >= 200 and s["bad_bytes"] > 10000
    assert s["handler_errors"] == 0
    assert s["messages_in"] - before <= 3        # the GCS's heartbeat(s); garbage is not a message
    assert param_read_answered_in_one_step(rig) == ["BALLS"]


def test_a_frame_start_at_the_end_of_garbage_does_not_swallow_the_next_datagram(rig):
    send_raw(rig.port, b"\x00\x01\x02\xfd\xff\x00\x00")   # claims a 255-byte payload, then stops
    assert param_read_answered_in_one_step(rig) == ["BALLS"]
    # half of a real frame, then a real one
    frame = rig.mav.param_request_read_encode(1, 1, b"FIELD_X", -1).pack(rig.mav)
    send_raw(rig.port, frame[:len(frame) // 2])
    assert param_read_answered_in_one_step(rig, b"FIELD_Y") == ["FIELD_Y"]
    assert rig.vehicle.stats()["bad_data"] >= 2


def test_bad_crc_and_unknown_messages(rig):
    frame = bytearray(rig.mav.param_request_read_encode(1, 1, b"BALLS", -1).pack(rig.mav))
    frame[-1] ^= 0xFF                                          # break the checksum
    send_raw(rig.port, bytes(frame))
    apm = ardupilotmega.MAVLink(None, 255, 190)
    send_raw(rig.port, ardupilotmega.MAVLink_meminfo_message(1, 2, 3).pack(apm))  # not in common
    got = rig.run(0.05)
    assert of_type(got, "PARAM_VALUE") == []
    s = rig.vehicle.stats()
    assert s["bad_data"] == 1 and s["unknown_messages"] == 1


def test_a_flood_is_drained_a_bounded_batch_per_service_call():
    r = Rig(options=VehicleOptions(max_messages_per_service=50))
    try:
        r.gcs.connect()
        for _ in range(200):
            r.mav.param_request_read_send(1, 1, b"BALLS", -1)
        t0 = time.perf_counter()
        handled = r.vehicle.service(r.t + 0.01)
        took = time.perf_counter() - t0
        assert handled == 50
        assert r.vehicle.stats()["service_capped"] == 1
        assert took < 0.25                       # ~50 parse+answer pairs; generous for CI
        first = len(of_type(r.gcs.poll(), "PARAM_VALUE"))
        rest = len(of_type(r.run(0.1), "PARAM_VALUE"))
        assert (first, first + rest) == (50, 200)     # nothing lost, just spread over cycles
    finally:
        r.close()
