"""A pymavlink ground station drives a simulated robot through missions/waypoints.yaml:
parameters (one refused), an upload over a lossy link, items out of order and twice,
malformed bytes on the wire, then start; the robot carries out every item in order."""
import os
import random

import pytest

from executive.geometry import TILE_CM
from plugins.mavlink.gcs_client import ParamRejected
from plugins.mavlink.mission import encode_item, fire, waypoint
from plugins.mavlink.modes import state_of
from plugins.mavlink.wire import mavlink

from .helpers import make_lossy, send_raw
from .runrig import SimRun, drive

def same_items(got, want, tol_cm=0.02):
    """Equal mission records, waypoints to the wire's 0.1 mm."""
    assert len(got) == len(want)
    for g, w in zip(got, want):
        assert g["kind"] == w["kind"]
        if w["kind"] == "waypoint":
            assert abs(g["x_cm"] - w["x_cm"]) <= tol_cm and abs(g["y_cm"] - w["y_cm"]) <= tol_cm
        else:
            assert g["count"] == w["count"]
    return True


ITEMS = [waypoint(3 * TILE_CM, 4 * TILE_CM), waypoint(9.5 * TILE_CM, 4.58 * TILE_CM), fire(2),
         waypoint(6 * TILE_CM, 9 * TILE_CM)]


def test_lossy_upload_bad_param_garbage_then_the_mission_runs(tmp_path):
    run = SimRun(tmp_path)
    gcs = run.gcs()
    try:
        gcs.connect()
        params = gcs.fetch_params()
        assert params["FIELD_X"] == 12 and params["BALLS"] == 5     # the simulated world's values
        # a bad parameter: refused, the old value echoed and kept
        with pytest.raises(ParamRejected) as bad:
            gcs.set_param("START_CORNER", 7)
        assert bad.value.echoed == 0
        assert gcs.set_param("BALLS", 3) == 3
        assert gcs.set_param("TARGET_Y", 9.5) == 9.5
        # malformed bytes between the messages: ignored, counted
        rng = random.Random(3)
        for _ in range(20):
            send_raw(run.port, bytes(rng.randrange(256) for _ in range(rng.randrange(1, 80))))
        send_raw(run.port, b"\xfd\x09\x00\x00\x00\xff\xbe\x00\x00\x00" + os.urandom(5))   # a truncated frame
        # 30 % of what either side sends is lost during the upload
        vehicle_conn = run.link.vehicle._conn
        up, down = make_lossy(gcs.conn, 0.3, seed=4), make_lossy(vehicle_conn, 0.3, seed=8)
        gcs.upload_mission(ITEMS, timeout=20)
        del gcs.conn.write, vehicle_conn.write                          # lossless again
        assert up["dropped"] > 0 and down["dropped"] > 0
        assert same_items(gcs.download_mission(), ITEMS)
        gcs.start()
        reached = []
        current = []

        def progress(m):
            if m.get_type() == "MISSION_ITEM_REACHED":
                reached.append(m.seq)
            if m.get_type() == "MISSION_CURRENT":
                current.append(m.seq)
            return m.get_type() == "HEARTBEAT" and state_of(m.custom_mode, m.system_status) == "done"

        drive(gcs, progress, timeout=30)
    finally:
        gcs.close()
    result = run.wait()
    assert result.status == "SUCCESS", result.reason
    assert reached == [0, 1, 2, 3]
    assert sorted(set(current)) == [0, 1, 2, 3] and current == sorted(current)
    stats = run.link.vehicle.stats()
    assert stats["bad_data"] >= 10 and stats["handler_errors"] == 0
    assert stats["upload_retries"] > 0 and stats["param_set_rejected"] == 1
    # the items were carried out in order, at the places uploaded
    goals = [e["point"] for e in run.events("goal_reached")]
    assert goals[:3] == [[91.44, 121.92], [289.56, 139.6], [182.88, 274.32]]
    assert goals[-1] == [30.48, 30.48]                     # back at the start corner's crossing
    assert [e["ball"] for e in run.events("fired")] == [1, 2]
    assert result.stats["shots"] == 2
    # parameters landed on the blackboard: the mission fired from a magazine of 3
    assert run.events("fired")[-1]["balls_left"] == 1
    assert [e["param"] for e in run.events("link_param")] == ["BALLS"]


def test_items_out_of_order_and_twice_are_kept_by_seq(tmp_path):
    """A hand-made ground station answers each request with the wrong item first and
    sends items twice; the vehicle keeps them by seq and asks for what is missing."""
    run = SimRun(tmp_path, mission="waypoints.yaml")
    gcs = run.gcs()
    try:
        gcs.connect()
        mav = gcs.conn.mav
        mav.mission_count_send(1, 1, len(ITEMS), mavlink.MAV_MISSION_TYPE_MISSION)

        def send(seq):
            f = encode_item(ITEMS[seq], as_int=True)
            mav.mission_item_int_send(1, 1, seq, f["frame"], f["command"], 0, 1, f["param1"], 0, 0, 0,
                                      f["x"], f["y"], 0, mavlink.MAV_MISSION_TYPE_MISSION)

        def answer(m):
            if m.get_type() == "MISSION_REQUEST_INT":
                for seq in (3, 2, m.seq, m.seq):              # out of order, and duplicates
                    send(seq)
            return m.get_type() == "MISSION_ACK"

        ack = drive(gcs, answer)
        assert ack.type == mavlink.MAV_MISSION_ACCEPTED
        assert same_items(gcs.download_mission(), ITEMS)
        stats = run.link.vehicle.stats()
        assert stats["upload_duplicates"] >= 3
        gcs.estop()                  # end the run at once (tested in test_link_commands)
    finally:
        gcs.close()
    result = run.wait()
    assert result.status == "FAILURE" and "emergency stop" in result.reason
    assert run.events("link_mission")[0]["count"] == 4
