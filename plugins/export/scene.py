"""Foxglove messages (as plain JSON-ready dicts) for a run: units, frames and the scene.

The trace is in the field frame (docs/conventions.md): centimetres, x east, y north, heading
in degrees from +y (north), clockwise positive. Foxglove is in metres, z up, with rotations
counter-clockwise from +x, so a heading θ is the yaw 90° − θ about z. Every message here is
in the frame `field` (Foxglove's 3D panel shows it when it is the display frame)."""
from __future__ import annotations

import math

FRAME = "field"
ROBOT_SIZE_M = (0.16, 0.12, 0.08)   # a nominal EV3-class footprint (the trace holds no robot geometry)
WALL_M = (0.02, 0.10)               # wall thickness and height
OBSTACLE_HEIGHT_M = 0.15
CORNER_TILE = {0: (0, 0), 1: (1, 0), 2: (1, 1), 3: (0, 1)}   # corner k: which end of x and of y

COLOURS = {
    "floor": (0.94, 0.94, 0.91, 1.0), "gridline": (0.12, 0.12, 0.12, 1.0), "wall": (0.55, 0.40, 0.25, 1.0),
    "obstacle": (0.45, 0.46, 0.52, 1.0), "target": (0.90, 0.20, 0.20, 0.55), "launch": (0.15, 0.35, 0.90, 1.0),
    "corner": (0.20, 0.70, 0.30, 0.35), "true": (0.10, 0.35, 0.85, 1.0), "est": (0.95, 0.55, 0.10, 0.55),
    "hit": (0.10, 0.75, 0.25, 1.0), "miss": (0.90, 0.15, 0.15, 1.0), "shot": (0.30, 0.30, 0.30, 0.6),
    "text": (0.05, 0.05, 0.05, 1.0),
}


def m(cm: float) -> float:
    """Centimetres to metres, to the micrometre."""
    return round(cm / 100.0, 6)


def time_of(ns: int) -> dict:
    return {"sec": ns // 1_000_000_000, "nsec": ns % 1_000_000_000}


def quaternion(yaw_deg: float) -> dict:
    """A rotation of yaw_deg about z (counter-clockwise from +x)."""
    half = math.radians(yaw_deg) / 2.0
    return {"x": 0.0, "y": 0.0, "z": round(math.sin(half), 12), "w": round(math.cos(half), 12)}


def heading_yaw(theta_deg: float) -> float:
    """The trace's heading (0 north, clockwise) as Foxglove's yaw (0 along +x, counter-clockwise)."""
    return 90.0 - theta_deg


def pose(x_m: float, y_m: float, z_m: float = 0.0, yaw_deg: float = 0.0) -> dict:
    return {"position": {"x": x_m, "y": y_m, "z": z_m}, "orientation": quaternion(yaw_deg)}


def colour(name: str) -> dict:
    r, g, b, a = COLOURS[name]
    return {"r": r, "g": g, "b": b, "a": a}


def vec(x: float, y: float, z: float) -> dict:
    return {"x": x, "y": y, "z": z}


def entity(eid: str, ns: int, **primitives) -> dict:
    """A SceneEntity with every field Foxglove's schema requires; `primitives` fills the
    lists (cubes=[...], lines=[...], ...)."""
    out = {"timestamp": time_of(ns), "frame_id": FRAME, "id": eid, "lifetime": {"sec": 0, "nsec": 0},
           "frame_locked": False, "metadata": []}
    for kind in ("arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"):
        out[kind] = primitives.pop(kind, [])
    assert not primitives, f"unknown primitives {sorted(primitives)}"
    return out


def scene_update(entities: list) -> dict:
    return {"deletions": [], "entities": entities}


def cube(p: dict, size: tuple, name: str) -> dict:
    return {"pose": p, "size": vec(*size), "color": colour(name)}


def cylinder(p: dict, diameter: float, height: float, name: str) -> dict:
    return {"pose": p, "size": vec(diameter, diameter, height), "bottom_scale": 1.0, "top_scale": 1.0,
            "color": colour(name)}


def sphere(p: dict, diameter: float, name: str) -> dict:
    return {"pose": p, "size": vec(diameter, diameter, diameter), "color": colour(name)}


def line_list(points: list, thickness: float, name: str) -> dict:
    return {"type": 2, "pose": pose(0.0, 0.0), "thickness": thickness, "scale_invariant": False,
            "points": [vec(*p) for p in points], "color": colour(name), "colors": [], "indices": []}


def label(x_m: float, y_m: float, text: str) -> dict:
    return {"pose": pose(x_m, y_m, 0.12), "billboard": True, "font_size": 14.0, "scale_invariant": True,
            "color": colour("text"), "text": text}


def pose_in_frame(ns: int, p: list) -> dict:
    """foxglove.PoseInFrame of a trace pose [x_cm, y_cm, theta_deg]."""
    return {"timestamp": time_of(ns), "frame_id": FRAME, "pose": pose(m(p[0]), m(p[1]), 0.0, heading_yaw(p[2]))}


def robot_entity(eid: str, ns: int, p: list, name: str) -> dict:
    """The robot at a trace pose: its footprint (a box, length along the heading) and an arrow."""
    x, y, yaw = m(p[0]), m(p[1]), heading_yaw(p[2])
    height = ROBOT_SIZE_M[2]
    arrow = {"pose": pose(x, y, height + 0.01, yaw), "shaft_length": 0.10, "shaft_diameter": 0.015,
             "head_length": 0.05, "head_diameter": 0.04, "color": colour(name)}
    return entity(eid, ns, cubes=[cube(pose(x, y, height / 2, yaw), ROBOT_SIZE_M, name)], arrows=[arrow])
