"""Loopback test rig: a Vehicle on udpin, a pymavlink ground station on udpout,
one thread, a simulated clock advanced per step."""
from __future__ import annotations

import random
import socket

from plugins.mavlink.gcs_client import GroundStation
from plugins.mavlink.vehicle import Vehicle, VehicleOptions
from plugins.mavlink.wire import mavlink

DT = 0.01   # simulated seconds per step


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Rig:
    def __init__(self, vehicle_key=None, gcs_key=None, options=None, params=None, **gcs_kw):
        self.port = free_port()
        self.t = 0.0
        self.vehicle = Vehicle(f"udpin:127.0.0.1:{self.port}", params=params, signing_key=vehicle_key,
                               options=options or VehicleOptions())
        self.gcs = GroundStation(f"udpout:127.0.0.1:{self.port}", clock=lambda: self.t, idle=self.step,
                                 signing_key=gcs_key, **gcs_kw)
        self.heard = []          # every message the GCS has received, in order

    @property
    def mav(self):
        """The ground station's pymavlink sender, for hand-made messages."""
        return self.gcs.conn.mav

    def step(self, dt: float = DT) -> None:
        self.t += dt
        self.vehicle.service(self.t)

    def run(self, seconds: float) -> list:
        """Step the vehicle for `seconds` of simulated time; the messages the GCS got meanwhile."""
        got = []
        end = self.t + seconds - 1e-9
        while self.t < end:
            self.step()
            got.extend(self.gcs.poll())
        self.heard.extend(got)
        return got

    def close(self) -> None:
        self.gcs.close()
        self.vehicle.close()


def of_type(msgs, kind):
    return [m for m in msgs if m.get_type() == kind]


def make_lossy(conn, drop: float, seed: int) -> dict:
    """Drop a fraction of what conn sends (seeded); returns counters {sent, dropped}."""
    rng = random.Random(seed)
    write = conn.write
    counts = {"sent": 0, "dropped": 0}

    def lossy_write(buf):
        if rng.random() < drop:
            counts["dropped"] += 1
            return
        counts["sent"] += 1
        write(buf)

    conn.write = lossy_write      # pymavlink's MAVLink.send writes through conn.write
    return counts


def record_writes(conn) -> list:
    """Keep a copy of every frame conn sends (to replay later)."""
    frames = []
    write = conn.write

    def recording_write(buf):
        frames.append(bytes(buf))
        write(buf)

    conn.write = recording_write
    return frames


def send_raw(port: int, data: bytes) -> None:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.sendto(data, ("127.0.0.1", port))


__all__ = ["Rig", "free_port", "of_type", "make_lossy", "record_writes", "send_raw", "mavlink", "DT"]
