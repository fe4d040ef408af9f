"""The field as Foxglove scene entities, from the simulator's `field` event (the monitor
contract: size_cm, tile_cm, gridline_width_cm, start_corner, obstacles, targets,
launch_point, all in cm), and the shots where the balls landed."""
from __future__ import annotations

from .scene import (CORNER_TILE, OBSTACLE_HEIGHT_M, WALL_M, cube, cylinder, entity, label,
                    line_list, m, pose, sphere)


def field_entities(ev: dict, ns: int) -> list:
    """Floor, walls, gridlines, start corner, obstacles, targets, launch point."""
    w, h = m(ev["size_cm"][0]), m(ev["size_cm"][1])
    out = [entity("floor", ns, cubes=[cube(pose(w / 2, h / 2, -0.005), (w, h, 0.01), "floor")]),
           entity("walls", ns, cubes=_walls(w, h))]
    width = m(ev.get("gridline_width_cm", 0.0))
    if width > 0:
        out.append(entity("gridlines", ns, lines=[line_list(_gridlines(w, h, m(ev["tile_cm"])), width, "gridline")]))
    if ev.get("start_corner") is not None:
        out.append(_start_corner(ev["start_corner"], w, h, m(ev["tile_cm"]), ns))
    for i, ob in enumerate(ev.get("obstacles", []), start=1):
        out.append(_obstacle(f"obstacle {i}", ob, ns))
    for i, tg in enumerate(ev.get("targets", []), start=1):
        x, y = m(tg["center"][0]), m(tg["center"][1])
        out.append(entity(f"target {i}", ns, cylinders=[cylinder(pose(x, y, 0.002), 2 * m(tg["radius_cm"]), 0.004,
                                                                 "target")],
                          texts=[label(x, y, f"target {i}")]))
    if ev.get("launch_point") is not None:
        x, y = m(ev["launch_point"][0]), m(ev["launch_point"][1])
        out.append(entity("launch point", ns, spheres=[sphere(pose(x, y, 0.015), 0.03, "launch")],
                          texts=[label(x, y, "launch point")]))
    return out


def _walls(w: float, h: float) -> list:
    t, height = WALL_M
    z = height / 2
    return [cube(pose(w / 2, -t / 2, z), (w + 2 * t, t, height), "wall"),
            cube(pose(w / 2, h + t / 2, z), (w + 2 * t, t, height), "wall"),
            cube(pose(-t / 2, h / 2, z), (t, h, height), "wall"),
            cube(pose(w + t / 2, h / 2, z), (t, h, height), "wall")]


def _gridlines(w: float, h: float, tile: float) -> list:
    """Point pairs of the lines x = k·T and y = k·T inside the field (a LINE_LIST)."""
    points, z = [], 0.001
    for size, other, vertical in ((w, h, True), (h, w, False)):
        k = 1
        while k * tile < size - 1e-9:
            c = round(k * tile, 6)
            points += [(c, 0.0, z), (c, other, z)] if vertical else [(0.0, c, z), (other, c, z)]
            k += 1
    return points


def _start_corner(corner: int, w: float, h: float, tile: float, ns: int) -> dict:
    ex, ey = CORNER_TILE[corner]
    x = w - tile / 2 if ex else tile / 2
    y = h - tile / 2 if ey else tile / 2
    return entity("start corner", ns, cubes=[cube(pose(x, y, 0.0008), (tile, tile, 0.0016), "corner")])


def _obstacle(eid: str, ob: dict, ns: int) -> dict:
    x, y, z = m(ob["center"][0]), m(ob["center"][1]), OBSTACLE_HEIGHT_M / 2
    if ob["kind"] == "box":   # size_cm along x and y before the turn; angle_deg clockwise like headings
        yaw = -ob.get("angle_deg", 0.0)
        size = (m(ob["size_cm"][0]), m(ob["size_cm"][1]), OBSTACLE_HEIGHT_M)
        return entity(eid, ns, cubes=[cube(pose(x, y, z, yaw), size, "obstacle")])
    return entity(eid, ns, cylinders=[cylinder(pose(x, y, z), 2 * m(ob["radius_cm"]), OBSTACLE_HEIGHT_M,
                                               "obstacle")])


def shots_entity(shots: list, ns: int) -> dict:
    """Every shot so far: a line from where it was fired to where it landed, and a ball there
    (green a hit, red a miss). Each message holds them all, so a seek shows them all."""
    lines, balls = [], []
    for shot in shots:
        if shot.get("landed") is None:
            continue
        (fx, fy), (lx, ly) = shot["from"], shot["landed"]
        lines += [(m(fx), m(fy), 0.05), (m(lx), m(ly), 0.02)]
        balls.append(sphere(pose(m(lx), m(ly), 0.02), 0.04, "hit" if shot.get("hit") else "miss"))
    return entity("shots", ns, spheres=balls, lines=[line_list(lines, 0.005, "shot")] if lines else [])
