"""A ray-cast model of a front ultrasonic sensor over discs and segments, for tests only."""
from __future__ import annotations

import math

from executive import Pose


def _ray_disc(sx, sy, dx, dy, disc):
    cx, cy, r = disc
    fx, fy = sx - cx, sy - cy
    b = fx * dx + fy * dy
    disc_ = b * b - (fx * fx + fy * fy - r * r)
    if disc_ < 0.0:
        return math.inf
    t = -b - math.sqrt(disc_)
    return t if t >= 0.0 else math.inf


def _ray_segment(sx, sy, dx, dy, seg):
    (ax, ay), (bx, by) = seg
    ex, ey = bx - ax, by - ay
    denom = dx * ey - dy * ex
    if abs(denom) < 1e-12:
        return math.inf
    # solve s + t d = a + u e
    wx, wy = ax - sx, ay - sy
    t = (wx * ey - wy * ex) / denom
    u = (wx * dy - wy * dx) / denom
    return t if t >= 0.0 and 0.0 <= u <= 1.0 else math.inf


def reading(pose: Pose, discs=(), segments=(), offset_cm=5.0, half_angle_deg=15.0,
            max_cm=255.0, rays=61) -> float:
    """Nearest echo within the cone from a sensor offset_cm ahead, whole cm, max_cm if none."""
    t = math.radians(pose.theta_deg)
    sx, sy = pose.x_cm + offset_cm * math.sin(t), pose.y_cm + offset_cm * math.cos(t)
    best = math.inf
    for k in range(rays):
        a = math.radians(pose.theta_deg - half_angle_deg + 2 * half_angle_deg * k / (rays - 1))
        dx, dy = math.sin(a), math.cos(a)
        for d in discs:
            best = min(best, _ray_disc(sx, sy, dx, dy, d))
        for s in segments:
            best = min(best, _ray_segment(sx, sy, dx, dy, s))
    return float(round(best)) if best < max_cm else max_cm


def distance_to_segment(x, y, seg):
    (ax, ay), (bx, by) = seg
    ex, ey = bx - ax, by - ay
    u = max(0.0, min(1.0, ((x - ax) * ex + (y - ay) * ey) / (ex * ex + ey * ey)))
    return math.hypot(x - ax - u * ex, y - ay - u * ey)
