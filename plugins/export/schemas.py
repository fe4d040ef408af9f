"""The JSON schemas of the messages the export writes (schema encoding `jsonschema`, message
encoding `json`): Foxglove's own `foxglove.SceneUpdate`, `foxglove.PoseInFrame` and
`foxglove.Log`, which Foxglove draws without extensions, and Nav2's `BehaviorTreeLog`.

The Foxglove types follow the field names, types and required fields of Foxglove's published
schemas (foxglove.dev/docs/sdk/schemas); the Nav2 type follows nav2_msgs/msg/BehaviorTreeLog
and BehaviorTreeStatusChange (with builtin_interfaces/Time as {sec, nanosec})."""
from __future__ import annotations

NUMBER, STRING, BOOLEAN = {"type": "number"}, {"type": "string"}, {"type": "boolean"}
UINT = {"type": "integer", "minimum": 0}


def obj(title: str, properties: dict, required: list | None = None, description: str = "") -> dict:
    out = {"title": title, "type": "object", "properties": properties,
           "required": list(properties) if required is None else required}
    if description:
        out["description"] = description
    return out


def array(items: dict) -> dict:
    return {"type": "array", "items": items}


def enum(title: str, names: list) -> dict:
    return {"title": title, "oneOf": [{"title": n, "const": i} for i, n in enumerate(names)]}


TIME = {"type": "object", "title": "time", "properties": {"sec": UINT, "nsec": {**UINT, "maximum": 999999999}}}
DURATION = {"type": "object", "title": "duration",
            "properties": {"sec": {"type": "integer"}, "nsec": {**UINT, "maximum": 999999999}}}
VECTOR3 = obj("foxglove.Vector3", {"x": NUMBER, "y": NUMBER, "z": NUMBER})
POINT3 = obj("foxglove.Point3", {"x": NUMBER, "y": NUMBER, "z": NUMBER})
QUATERNION = obj("foxglove.Quaternion", {"x": NUMBER, "y": NUMBER, "z": NUMBER, "w": NUMBER})
POSE = obj("foxglove.Pose", {"position": VECTOR3, "orientation": QUATERNION})
COLOR = obj("foxglove.Color", {"r": NUMBER, "g": NUMBER, "b": NUMBER, "a": NUMBER})
KEY_VALUE = obj("foxglove.KeyValuePair", {"key": STRING, "value": STRING})

ARROW = obj("foxglove.ArrowPrimitive", {"pose": POSE, "shaft_length": NUMBER, "shaft_diameter": NUMBER,
                                        "head_length": NUMBER, "head_diameter": NUMBER, "color": COLOR})
CUBE = obj("foxglove.CubePrimitive", {"pose": POSE, "size": VECTOR3, "color": COLOR})
SPHERE = obj("foxglove.SpherePrimitive", {"pose": POSE, "size": VECTOR3, "color": COLOR})
CYLINDER = obj("foxglove.CylinderPrimitive", {"pose": POSE, "size": VECTOR3, "bottom_scale": NUMBER,
                                              "top_scale": NUMBER, "color": COLOR})
LINE = obj("foxglove.LinePrimitive", {
    "type": enum("foxglove.LineType", ["LINE_STRIP", "LINE_LOOP", "LINE_LIST"]),
    "pose": POSE, "thickness": NUMBER, "scale_invariant": BOOLEAN, "points": array(POINT3),
    "color": COLOR, "colors": array(COLOR), "indices": array(UINT)})
TRIANGLES = obj("foxglove.TriangleListPrimitive", {"pose": POSE, "points": array(POINT3), "color": COLOR,
                                                   "colors": array(COLOR), "indices": array(UINT)})
TEXT = obj("foxglove.TextPrimitive", {"pose": POSE, "billboard": BOOLEAN, "font_size": NUMBER,
                                      "scale_invariant": BOOLEAN, "color": COLOR, "text": STRING})
MODEL = obj("foxglove.ModelPrimitive", {"pose": POSE, "scale": VECTOR3, "color": COLOR, "override_color": BOOLEAN,
                                        "url": STRING, "media_type": STRING,
                                        "data": {"type": "string", "contentEncoding": "base64"}})
ENTITY = obj("foxglove.SceneEntity", {
    "timestamp": TIME, "frame_id": STRING, "id": STRING, "lifetime": DURATION, "frame_locked": BOOLEAN,
    "metadata": array(KEY_VALUE), "arrows": array(ARROW), "cubes": array(CUBE), "spheres": array(SPHERE),
    "cylinders": array(CYLINDER), "lines": array(LINE), "triangles": array(TRIANGLES), "texts": array(TEXT),
    "models": array(MODEL)})
DELETION = obj("foxglove.SceneEntityDeletion", {
    "timestamp": TIME, "type": enum("foxglove.SceneEntityDeletionType", ["MATCHING_ID", "ALL"]), "id": STRING})

SCENE_UPDATE = obj("foxglove.SceneUpdate", {"deletions": array(DELETION), "entities": array(ENTITY)},
                   description="An update to the entities displayed in a 3D scene")
POSE_IN_FRAME = obj("foxglove.PoseInFrame", {"timestamp": TIME, "frame_id": STRING, "pose": POSE},
                    description="A timestamped pose for an object or reference frame in 3D space")
LOG = obj("foxglove.Log", {
    "timestamp": TIME, "level": enum("foxglove.LogLevel", ["UNKNOWN", "DEBUG", "INFO", "WARNING", "ERROR", "FATAL"]),
    "message": STRING, "name": STRING, "file": STRING, "line": UINT}, description="A log message")

ROS_TIME = obj("builtin_interfaces/msg/Time", {"sec": {"type": "integer"}, "nanosec": {**UINT, "maximum": 999999999}})
STATUS_CHANGE = obj("nav2_msgs/msg/BehaviorTreeStatusChange", {
    "timestamp": ROS_TIME, "node_name": STRING, "uid": {**UINT, "maximum": 65535},
    "previous_status": STRING, "current_status": STRING},
    required=["timestamp", "node_name", "previous_status", "current_status"],
    description="A node's status change: IDLE, RUNNING, SUCCESS or FAILURE")
BT_LOG = obj("nav2_msgs/msg/BehaviorTreeLog", {"timestamp": ROS_TIME, "event_log": array(STATUS_CHANGE)},
             description="The behaviour tree's status changes of one tick")

SCHEMAS = {s["title"]: s for s in (SCENE_UPDATE, POSE_IN_FRAME, LOG, BT_LOG)}
