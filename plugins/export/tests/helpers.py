"""Run `istallion export` in-process and read its MCAP file back with the `mcap` reader."""
import json
import math
import pathlib
from collections import defaultdict

from mcap.reader import make_reader

from plugins.export.cli import main as export_main

FIXTURES = pathlib.Path(__file__).parent / "fixtures"
FIELD_RUN = FIXTURES / "field_run.jsonl"


def export(trace, out) -> int:
    return export_main([str(trace), "--mcap", str(out)])


class Recording:
    """Everything in one MCAP file: per topic, the (log time, decoded JSON message) pairs in
    file order, the schema and channel of each topic, and the metadata records."""

    def __init__(self, path):
        self.messages = defaultdict(list)
        self.schemas, self.channels = {}, {}
        with open(path, "rb") as fh:
            reader = make_reader(fh)
            for schema, channel, message in reader.iter_messages(log_time_order=False):
                self.schemas[channel.topic] = schema
                self.channels[channel.topic] = channel
                self.messages[channel.topic].append((message.log_time, json.loads(message.data)))
            fh.seek(0)
            self.metadata = {m.name: dict(m.metadata) for m in make_reader(fh).iter_metadata()}

    def at(self, topic: str, log_time: int) -> dict:
        found = [m for t, m in self.messages[topic] if t == log_time]
        assert len(found) == 1, f"{topic} has {len(found)} messages at {log_time} ns"
        return found[0]


def records(trace) -> list:
    with open(trace, encoding="utf-8") as fh:
        return [json.loads(line) for line in fh if line.strip()]


def ns(t: float) -> int:
    return round(t * 1e9)


def yaw_deg(q: dict) -> float:
    """The rotation about z of a quaternion (x, y ~ 0), in degrees, counter-clockwise from +x."""
    assert abs(q["x"]) < 1e-9 and abs(q["y"]) < 1e-9
    assert math.isclose(q["x"] ** 2 + q["y"] ** 2 + q["z"] ** 2 + q["w"] ** 2, 1.0, abs_tol=1e-9)
    return math.degrees(2 * math.atan2(q["z"], q["w"]))


def same_angle(a: float, b: float, tol: float = 1e-6) -> bool:
    return abs((a - b + 180.0) % 360.0 - 180.0) < tol


def trace_changes(trace) -> list:
    """(t, node, previous, current) of every status change the trace records, folded by hand:
    a node not yet ticked is IDLE, INVALID is IDLE (Nav2's names)."""
    status, out = {}, []
    for rec in records(trace):
        if rec["type"] != "tick":
            continue
        for name, new in rec.get("nodes", {}).items():
            new = "IDLE" if new == "INVALID" else new
            old = status.get(name, "IDLE")
            if new != old:
                out.append((rec["t"], name, old, new))
            status[name] = new
    return out


def write_lines(path, recs) -> pathlib.Path:
    path.write_text("".join(json.dumps(r) + "\n" for r in recs), encoding="utf-8")
    return path
