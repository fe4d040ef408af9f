"""A trace, record by record, as MCAP messages: what goes on which topic (plugins/export/README.md).

Log times are the trace's `t` (executive-clock seconds: simulated time in a simulation) in
nanoseconds; every message's own timestamp is the same time."""
from __future__ import annotations

import json

import mcap
from mcap.writer import CompressionType, Writer

from .field import field_entities, shots_entity
from .scene import pose_in_frame, robot_entity, scene_update, time_of
from .schemas import SCHEMAS

NAV2_STATUS = {"INVALID": "IDLE", "RUNNING": "RUNNING", "SUCCESS": "SUCCESS", "FAILURE": "FAILURE"}
LOG_LEVELS = {"debug": 1, "info": 2, "warning": 3, "warn": 3, "error": 4, "fatal": 5}
EVENT_LEVELS = {"collision": 3, "estop": 4, "link_lost": 3, "link_rejected": 3}
END_LEVELS = {"SUCCESS": 2, "RUNNING": 3, "INVALID": 3, "FAILURE": 4}


def nanoseconds(t: float) -> int:
    return round(t * 1e9)


class McapOut:
    """An MCAP writer with JSON channels, each registered (with its schema) when first used."""

    def __init__(self, stream):
        self.writer = Writer(stream, compression=CompressionType.ZSTD)
        self.writer.start(profile="", library=f"istallion export; mcap-python {mcap.__version__}")
        self.schema_ids: dict = {}
        self.channel_ids: dict = {}
        self.count = 0

    def publish(self, topic: str, schema: str, ns: int, message: dict) -> None:
        if topic not in self.channel_ids:
            if schema not in self.schema_ids:
                self.schema_ids[schema] = self.writer.register_schema(
                    name=schema, encoding="jsonschema", data=json.dumps(SCHEMAS[schema]).encode())
            self.channel_ids[topic] = self.writer.register_channel(
                topic=topic, message_encoding="json", schema_id=self.schema_ids[schema])
        data = json.dumps(message, separators=(",", ":"), ensure_ascii=False, allow_nan=False).encode("utf-8")
        self.writer.add_message(channel_id=self.channel_ids[topic], log_time=ns, publish_time=ns,
                                data=data, sequence=self.count)
        self.count += 1

    def finish(self, metadata: dict) -> None:
        self.writer.add_metadata("istallion", {k: v if isinstance(v, str) else json.dumps(v)
                                               for k, v in metadata.items()})
        self.writer.finish()


class Exporter:
    """Turns each trace record into its messages on `out`."""

    def __init__(self, out: McapOut, trace_name: str):
        self.out, self.trace_name = out, trace_name
        self.uids: dict = {}
        self.status: dict = {}
        self.shots: list = []
        self.meta: dict = {}
        self.ticks = 0

    def record(self, line: int, rec: dict) -> None:
        handler = {"start": self._start, "tick": self._tick, "event": self._event, "end": self._end}.get(rec["type"])
        if handler is not None:   # a line type this export does not know is skipped
            handler(line, rec)

    def _start(self, line: int, rec: dict) -> None:
        self.uids = {node[0]: i for i, node in enumerate(rec["nodes"])}
        self.meta = {"trace": self.trace_name, "trace_version": rec["version"], "mission": rec.get("mission"),
                     "robot": rec.get("robot"), "seed": rec.get("seed"), "simulated": rec.get("simulated")}

    def _tick(self, line: int, rec: dict) -> None:
        ns = nanoseconds(rec["t"])
        self.ticks += 1
        robots = []
        for key in ("true", "est"):
            if rec.get(key) is not None:
                self.out.publish(f"/pose/{key}", "foxglove.PoseInFrame", ns, pose_in_frame(ns, rec[key]))
                robots.append(robot_entity(f"robot/{key}", ns, rec[key], key))
        if robots:
            self.out.publish("/robot", "foxglove.SceneUpdate", ns, scene_update(robots))
        changes = self._changes(rec.get("nodes", {}), ns)
        if changes:
            self.out.publish("/behavior_tree/log", "nav2_msgs/msg/BehaviorTreeLog", ns,
                             {"timestamp": _ros_time(ns), "event_log": changes})
        for name, message in rec.get("feedback", {}).items():   # a failing node's own message is an error
            level = 4 if self.status.get(name) == "FAILURE" else 2
            self._log(ns, level, str(message), str(name), line, topic="/feedback")

    def _changes(self, nodes: dict, ns: int) -> list:
        """Nav2 BehaviorTreeStatusChange entries of the nodes whose status changed (INVALID is IDLE)."""
        out = []
        for name, status in nodes.items():
            new, old = NAV2_STATUS[status], self.status.get(name, "IDLE")
            self.status[name] = new
            if new != old:
                change = {"timestamp": _ros_time(ns), "node_name": name, "previous_status": old, "current_status": new}
                if name in self.uids:
                    change["uid"] = self.uids[name]
                out.append(change)
        return out

    def _event(self, line: int, rec: dict) -> None:
        ns = nanoseconds(rec["t"])
        kind = rec["kind"]
        if kind == "field":
            self.out.publish("/field", "foxglove.SceneUpdate", ns, scene_update(field_entities(rec, ns)))
        elif kind == "shot":
            self.shots.append(rec)
            self.out.publish("/shots", "foxglove.SceneUpdate", ns, scene_update([shots_entity(self.shots, ns)]))
        fields = {k: v for k, v in rec.items() if k not in ("type", "t", "kind")}
        if kind == "log":
            text, level = str(rec.get("message", "")), LOG_LEVELS.get(str(rec.get("level")).lower(), 2)
        else:
            text, level = json.dumps(fields, separators=(", ", ": "), ensure_ascii=False), EVENT_LEVELS.get(kind, 2)
        self._log(ns, level, f"{kind}: {text}", str(rec.get("node") or kind), line)

    def _end(self, line: int, rec: dict) -> None:
        ns = nanoseconds(rec["t"])
        self.meta.update(status=rec["status"], reason=rec.get("reason", ""), ticks=rec.get("ticks", self.ticks),
                         end_t=rec["t"])
        self._log(ns, END_LEVELS[rec["status"]], f"end: {rec['status']} ({rec.get('reason', '')})", "end", line)

    def _log(self, ns: int, level: int, message: str, name: str, line: int, topic: str = "/events") -> None:
        self.out.publish(topic, "foxglove.Log", ns, {"timestamp": time_of(ns), "level": level, "message": message,
                                                         "name": name, "file": self.trace_name, "line": line})

    def finish(self) -> dict:
        self.meta.setdefault("ticks", self.ticks)
        self.meta.setdefault("status", "none (the trace has no end line)")
        self.out.finish({k: v for k, v in self.meta.items() if v is not None})
        return self.meta


def _ros_time(ns: int) -> dict:
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}
