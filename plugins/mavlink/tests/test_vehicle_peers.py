"""Who a listening UDP vehicle sends to (README "Ground stations on UDP"): real sockets on
loopback, a bounded set of ground stations (HEARTBEAT senders, signed ones on a signed
link), dropped after a silence; a one-shot sender gets the answer to what it asked, no
telemetry stream."""
import socket
import time

import pytest

from plugins.mavlink.vehicle import VehicleOptions

from .helpers import Rig, mavlink, of_type

KEY = bytes(range(32))


class Sender:
    """A one-shot UDP sender on its own port: sends some frames, then only counts what comes back."""

    def __init__(self, port: int, mav_signing_key=None):
        from pymavlink.dialects.v20 import common
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.setblocking(False)
        self.port = port
        self.mav = common.MAVLink(None, 200 + self.sock.getsockname()[1] % 50, 190)
        if mav_signing_key is not None:
            self.mav.signing.secret_key = mav_signing_key
            self.mav.signing.link_id = 1
            self.mav.signing.sign_outgoing = True
            self.mav.signing.timestamp = int((time.time() - 1420070400) * 1e5)   # 10 us since 2015

    def send(self, msg) -> None:
        self.sock.sendto(msg.pack(self.mav), ("127.0.0.1", self.port))

    def heartbeat(self) -> None:
        self.send(self.mav.heartbeat_encode(mavlink.MAV_TYPE_GCS, mavlink.MAV_AUTOPILOT_INVALID, 0, 0, 0))

    def received(self) -> int:
        n = 0
        while True:
            try:
                self.sock.recv(65535)
            except BlockingIOError:
                return n
            n += 1

    def close(self) -> None:
        self.sock.close()


@pytest.fixture
def senders():
    made = []
    yield made
    for s in made:
        s.close()


def make(senders, port, count, **kw):
    new = [Sender(port, **kw) for _ in range(count)]
    senders.extend(new)
    return new


def test_one_shot_heartbeats_get_no_lasting_stream(rig, senders):
    rig.vehicle.set_pose(30.0, 30.0, 0.0)
    crowd = make(senders, rig.port, 200)
    for s in crowd:
        s.heartbeat()
    rig.run(3.0)                                   # 3 s: 3 heartbeats, 15 poses, ... to each destination
    got = [s.received() for s in crowd]
    limit = rig.vehicle.options.max_ground_stations
    assert sum(1 for n in got if n) <= limit - 1   # the real ground station holds one place
    assert sum(got) < 300                          # was ~38 datagrams each, 7,600 in all
    assert len(rig.vehicle.ground_stations()) <= limit
    # the real ground station (heartbeating) kept its stream throughout
    beats = [m for m in rig.heard if m.get_type() == "HEARTBEAT"]
    assert len(beats) >= 3
    # silent for ground_station_timeout_s: nobody but the real one is sent anything
    rig.run(rig.vehicle.options.ground_station_timeout_s + 0.5)
    for s in crowd:
        s.received()
    rig.run(2.0)
    assert sum(s.received() for s in crowd) == 0
    assert len(of_type(rig.run(1.5), "HEARTBEAT")) >= 1


def test_a_request_without_heartbeat_gets_its_answer_only(rig, senders):
    rig.vehicle.set_pose(30.0, 30.0, 0.0)
    crowd = make(senders, rig.port, 50)
    for s in crowd:
        s.send(s.mav.param_request_read_encode(1, 1, b"BALLS", -1))
    rig.run(0.05)
    assert [s.received() for s in crowd] == [1] * 50      # its PARAM_VALUE, nothing else
    rig.run(2.0)
    assert sum(s.received() for s in crowd) == 0
    assert rig.vehicle.ground_stations() == [{"system": 255, "component": mavlink.MAV_COMP_ID_MISSIONPLANNER,
                                              "address": rig.vehicle.ground_stations()[0]["address"]}]


def test_a_ground_station_in_place_is_not_pushed_out_and_a_new_one_joins_when_one_leaves(senders):
    r = Rig(options=VehicleOptions(max_ground_stations=2, ground_station_timeout_s=2.0))
    try:
        r.gcs.connect()
        a, b = make(senders, r.port, 2)
        a.heartbeat()
        r.run(0.05)
        b.heartbeat()                           # the set is full: b is not taken
        r.run(1.2)
        assert a.received() > 0 and b.received() == 0
        r.run(2.0)                              # a falls silent: dropped
        a.received()
        b.heartbeat()
        r.run(1.2)
        assert b.received() > 0 and a.received() == 0
        assert len(of_type(r.heard, "HEARTBEAT")) >= 4      # the rig's own ground station all along
    finally:
        r.close()


def test_a_signed_link_sends_only_to_peers_that_signed(senders):
    r = Rig(vehicle_key=KEY, gcs_key=KEY)
    try:
        r.gcs.connect()
        r.vehicle.set_pose(30.0, 30.0, 0.0)
        unsigned = make(senders, r.port, 20)
        wrong = make(senders, r.port, 5, mav_signing_key=bytes(32))
        for s in unsigned + wrong:
            s.heartbeat()
            s.send(s.mav.param_request_read_encode(1, 1, b"BALLS", -1))
        signed, = make(senders, r.port, 1, mav_signing_key=KEY)
        signed.heartbeat()
        r.run(2.0)
        assert [s.received() for s in unsigned + wrong] == [0] * 25
        assert signed.received() > 5
        assert len(of_type(r.heard, "LOCAL_POSITION_NED")) >= 5
    finally:
        r.close()
