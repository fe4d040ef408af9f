"""Randomized competition layouts for sweeps (pure: a Field and a numpy Generator in,
a Field out).

A layout draws the start corner, the target, a launch point at the
crossbow's range from it, and obstacles placed where a competition would
allow them: never in the start corner's localization area, never on the launch
point, the target or the line of fire, and apart from each other.
"""
from __future__ import annotations

import dataclasses
import math

from .field import Box, Cylinder, Field, Target

# directions from the target to the launch point, tried in a random order
_DIRECTIONS = [(0, -1), (1, 0), (0, 1), (-1, 0), (0.7071, -0.7071), (0.7071, 0.7071), (-0.7071, 0.7071),
               (-0.7071, -0.7071)]


def _corner_xy(corner: int, size) -> tuple[float, float]:
    return [(0.0, 0.0), (size[0], 0.0), (size[0], size[1]), (0.0, size[1])][corner]


def _seg_dist(p, a, b) -> float:
    """Distance from point p to segment ab (tiles)."""
    ax, ay = a
    bx, by = b
    dx, dy = bx - ax, by - ay
    L2 = dx * dx + dy * dy
    t = 0.0 if L2 == 0 else max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / L2))
    return math.hypot(p[0] - ax - t * dx, p[1] - ay - t * dy)


def random_layout(base: Field, rng, range_cm: float, obstacles: int = 2) -> Field:
    """A random competition layout on `base`'s size, tile and gridlines."""
    nx, ny = base.size_tiles
    T = base.tile_cm
    reach = range_cm / T
    corner = int(rng.integers(0, 4))
    cx, cy = _corner_xy(corner, (nx, ny))
    for _ in range(1000):
        target = (float(rng.integers(2, nx - 1)) + 0.5, float(rng.integers(2, ny - 1)) + 0.5)
        if abs(target[0] - cx) + abs(target[1] - cy) < 6:
            continue  # not next to the start corner
        order = rng.permutation(len(_DIRECTIONS))
        launch = None
        for k in order:
            ux, uy = _DIRECTIONS[k]
            lx, ly = target[0] + ux * reach, target[1] + uy * reach
            if 1.0 <= lx <= nx - 1.0 and 1.0 <= ly <= ny - 1.0 and math.hypot(lx - cx, ly - cy) > 2.5:
                launch = (round(lx, 3), round(ly, 3))
                break
        if launch is not None:
            break
    else:  # pragma: no cover - a 12 x 12 field always has one
        raise ValueError("no layout fits this field")
    placed = []
    local = (1.0 if corner in (0, 3) else nx - 1.0, 1.0 if corner in (0, 1) else ny - 1.0)
    attempts = 0
    while len(placed) < obstacles and attempts < 2000:
        attempts += 1
        p = (float(rng.integers(0, nx)) + 0.5, float(rng.integers(0, ny)) + 0.5)
        if math.hypot(p[0] - local[0], p[1] - local[1]) < 2.2:      # the localization area
            continue
        if math.hypot(p[0] - launch[0], p[1] - launch[1]) < 1.5 or math.hypot(p[0] - target[0], p[1] - target[1]) < 1.2:
            continue
        if _seg_dist(p, launch, target) < 1.0:                       # the line of fire
            continue
        if p[0] < 1 or p[1] < 1 or p[0] > nx - 1 or p[1] > ny - 1:    # leave the wall lanes free
            continue
        if any(math.hypot(p[0] - q[0], p[1] - q[1]) < 2.0 for q in placed):
            continue
        placed.append(p)
    obs = []
    for p in placed:
        ccm = (p[0] * T, p[1] * T)
        if rng.random() < 0.5:
            obs.append(Cylinder(p, ccm, float(rng.uniform(5.0, 8.0))))
        else:
            side = float(rng.uniform(12.0, 20.0))
            obs.append(Box(p, ccm, (side, side), 0.0))
    return dataclasses.replace(
        base, start_corner=corner, start_random=True, start_pose_tiles=None,
        obstacles=tuple(obs), targets=(Target(target, (target[0] * T, target[1] * T), 15.0),),
        launch_point_tiles=launch, description=f"random layout (corner {corner}, {len(obs)} obstacles)")
