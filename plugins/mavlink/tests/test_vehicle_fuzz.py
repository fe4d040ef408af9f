"""Seeded, bounded fuzz of every message the vehicle handles: fields drawn from hostile
values (NaN, ±inf, float32 extremes, integer edges, random text), sent over loopback UDP.
No handler may raise, every command addressed to the vehicle gets exactly one
COMMAND_ACK, and the vehicle still answers afterwards.  ISTALLION_FUZZ_CASES (default
400) sets the number of messages (split over the seeds) for a longer run."""
import logging
import os
import random

import pytest

from .helpers import Rig, mavlink, of_type

HANDLED = ("HEARTBEAT", "PARAM_REQUEST_LIST", "PARAM_REQUEST_READ", "PARAM_SET", "MISSION_COUNT",
           "MISSION_ITEM_INT", "MISSION_ITEM", "MISSION_REQUEST_LIST", "MISSION_REQUEST_INT", "MISSION_REQUEST",
           "MISSION_CLEAR_ALL", "MISSION_SET_CURRENT", "MISSION_ACK", "COMMAND_LONG", "COMMAND_INT",
           "FILE_TRANSFER_PROTOCOL", "SETUP_SIGNING")
FLOATS = (float("nan"), float("inf"), float("-inf"), 3.4e38, -3.4e38, 1e-45, 0.0, -0.0, 0.5, 1.0, -1.0,
          21196.0, 255.0, 256.0, 1e9)
INT_RANGES = {"uint8_t": (0, 255), "int8_t": (-128, 127), "uint16_t": (0, 65535), "int16_t": (-32768, 32767),
              "uint32_t": (0, 2 ** 32 - 1), "int32_t": (-2 ** 31, 2 ** 31 - 1), "uint64_t": (0, 2 ** 64 - 1),
              "int64_t": (-2 ** 63, 2 ** 63 - 1)}
COMMANDS = (300, 31010, 183, 193, 185, 400, 224, 512, 520, 22, 0, 65535)
CASES = int(os.environ.get("ISTALLION_FUZZ_CASES", "400"))


def value(rng, name, kind, length):
    if length and kind == "char":
        return bytes(rng.randrange(32, 127) for _ in range(rng.randrange(length + 1)))
    if length:
        return [value(rng, name, kind, 0) for _ in range(length)]
    if name in ("target_system", "target_component"):
        return rng.choice((0, 1, 1, 1, 7))
    if name == "command":
        return rng.choice(COMMANDS)
    if name == "mission_type":
        return rng.choice((0, 0, 0, 1, 2, 255))
    if kind in ("float", "double"):
        return rng.choice(FLOATS) if rng.random() < 0.7 else rng.uniform(-1e6, 1e6)
    lo, hi = INT_RANGES[kind]
    return rng.choice((lo, hi, 0, 1, rng.randint(lo, hi), rng.randint(0, min(hi, 300))))


def random_message(rng):
    cls = getattr(mavlink, f"MAVLink_{rng.choice(HANDLED).lower()}_message")
    kinds = dict(zip(cls.fieldnames, cls.fieldtypes))
    lengths = dict(zip(cls.ordered_fieldnames, cls.array_lengths))
    return cls(*(value(rng, n, kinds[n], lengths[n]) for n in cls.fieldnames))


def addressed_command(msg) -> bool:
    return msg.get_type() in ("COMMAND_LONG", "COMMAND_INT") and msg.target_system in (0, 1) \
        and msg.target_component in (0, 1)


@pytest.mark.parametrize("seed", [1, 2])
def test_hostile_fields_in_every_handled_message(seed, caplog):
    rng = random.Random(seed)
    rig = Rig()
    try:
        rig.gcs.connect()
        with caplog.at_level(logging.WARNING, logger="istallion.mavlink"):
            for _ in range(CASES // 2):
                msg = random_message(rng)
                rig.mav.send(msg)
                got = rig.run(0.02)
                acks = [a for a in of_type(got, "COMMAND_ACK") if a.command == getattr(msg, "command", None)]
                if addressed_command(msg):
                    assert len(acks) == 1, msg
                assert rig.vehicle.stats()["handler_errors"] == 0, msg
        assert not [r for r in caplog.records if r.levelno >= logging.WARNING]
        rig.mav.param_request_read_send(1, 1, b"BALLS", -1)
        assert [m.param_id for m in of_type(rig.run(0.05), "PARAM_VALUE")] == ["BALLS"]
        for name in ("START_CORNER", "FIELD_X", "FIELD_Y", "BALLS"):
            spec = rig.vehicle.params.spec(name)
            assert spec.minimum <= rig.vehicle.param(name) <= spec.maximum
    finally:
        rig.close()
