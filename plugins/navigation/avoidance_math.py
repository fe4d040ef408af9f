"""Obstacle avoiders (seed design: Obstacle Avoider), as pure planners.

Three ways round an obstacle the front ultrasonic sensor sees, each from
the seed design's list:
- swap_axes_replan: redo the axis-by-axis path with the other axis first
  (the design's choice);
- astar_replan: put the obstacle on a tile map and plan round it with A*;
- WallFollow: a small state machine that skirts the obstacle and lets go
  once the robot points back at the target with a clear way ahead (the
  design's "until the direction has flipped 180°", made robust).

Conventions (docs/conventions.md): centimetres, heading 0 = north, clockwise positive;
wheel speeds in °/s of the wheel, the left wheel faster turns clockwise.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple, Optional

from executive import Maneuver, Pose, advance

from .navigator_math import heading_to, turn_angle
from .pathfinding_math import Point, TileGrid, astar_path, axis_path, segmented_path, swap_order


def swap_axes_replan(pose: Pose, target: Point, original_order: str,
                     tile_cm: Optional[float] = None,
                     blocked_half_angle_deg: float = 45.0,
                     min_leg_cm: float = 1.0) -> Optional[list[Point]]:
    """The axis path from the pose with the axes in the other order.

    With tile_cm, the segmented path (a waypoint per tile). The obstacle is
    straight ahead, so a new path whose first leg still points within
    blocked_half_angle_deg of the robot's heading cannot avoid it: that
    happens when the robot was already on its last axis, and gives None.
    Leading waypoints closer than min_leg_cm to the pose are dropped first:
    a robot a hair off the target's x has no real x leg, and the direction
    of such a leg says nothing about the obstacle.
    """
    start = (pose.x_cm, pose.y_cm)
    order = swap_order(original_order)
    if tile_cm is None:
        path = axis_path(start, target, order)
    else:
        path = segmented_path(start, target, tile_cm, order)
    while len(path) > 1 and math.hypot(path[0][0] - start[0], path[0][1] - start[1]) < min_leg_cm:
        path = path[1:]
    if not path:
        return path
    first_leg = heading_to(start[0], start[1], path[0][0], path[0][1])
    if abs(turn_angle(pose.theta_deg, first_leg)) < blocked_half_angle_deg:
        return None
    return path


class Replan(NamedTuple):
    path: Optional[list[Point]]  # None when the target cannot be reached
    grid: TileGrid               # the map with the new obstacle on it


def astar_replan(grid: TileGrid, pose: Pose, target: Point, obstacle_distance_cm: float,
                 radius_cm: float = 10.0, margin_cm: float = 0.0, sensor_offset_cm: float = 0.0,
                 cone_half_angle_deg: float = 0.0, allow_diagonal: bool = False) -> Replan:
    """Mark the obstacle seen ahead on a copy of the map, then plan with A*.

    The input grid is left as it was; keep the returned grid to remember
    the obstacle for later plans. See TileGrid.mark_obstacle_ahead for the
    obstacle model and astar_path for the path.
    """
    updated = grid.copy()
    updated.mark_obstacle_ahead(pose, obstacle_distance_cm, radius_cm=radius_cm,
                                margin_cm=margin_cm, sensor_offset_cm=sensor_offset_cm,
                                cone_half_angle_deg=cone_half_angle_deg)
    return Replan(astar_path(updated, (pose.x_cm, pose.y_cm), target, allow_diagonal), updated)


@dataclass(frozen=True)
class WallFollowParams:
    clearance_cm: float = 12.0       # half-width of the corridor kept free: half the robot + margin
    look_cm: float = 30.0            # length of that corridor ahead of the robot's centre
    hysteresis_cm: float = 4.0       # extra width the corridor needs before turning away stops
    clear_cm: float = 60.0           # a reading beyond this (or beyond the target) is clear
    clear_count: int = 3             # consecutive clear readings before letting go
    exit_tolerance_deg: float = 10.0
    sensor_offset_cm: float = 5.0    # sensor ahead of the rotation centre
    cone_half_angle_deg: float = 15.0
    cruise_dps: float = 300.0        # wheel speed at the centre while moving on
    turn_dps: float = 150.0          # wheel speed while turning away
    arc_radius_cm: float = 25.0      # curve while steering back to the target
    wheelbase_cm: float = 15.0
    max_net_turn_deg: float = 450.0  # give up after circling: net heading change beyond this
    memory_points: int = 300         # obstacle points remembered (the latest)


TURN_AWAY = "turn_away"
STEER = "steer"
DONE = "done"


class WallFollow(Maneuver):
    """Bang-bang edge following with a front range sensor, as a state machine.

    side is where the obstacle is kept: "right" turns away counter-clockwise,
    "left" clockwise. Each step takes the pose estimate and one range
    reading and returns (left_dps, right_dps, done).

    The sensor's cone is narrower than the robot, so every reading closer
    than clear_cm is remembered as obstacle points (in the field frame, at
    the cone's axis and both edges), and the robot keeps a corridor
    clearance_cm either side of its heading, look_cm long, free of them:
    - TURN_AWAY: turn on the spot, away from the obstacle, until the
      corridor widened by hysteresis_cm is free;
    - STEER: arc towards the target (straight within exit_tolerance_deg),
      which swings the robot back to the obstacle's edge until it has
      passed it; a point in the corridor starts TURN_AWAY again;
    - done once the heading is within exit_tolerance_deg of the target,
      the last clear_count readings were clear and no remembered point
      lies in the corridor towards the target; also done, with gave_up
      set, once the net turn exceeds max_net_turn_deg (going round in
      circles). A spurious far reading (the ultrasonic's 255) only misses
      a point: letting go needs clear_count clear readings in a row and a
      corridor to the target free of everything seen before.
    The state (remembered points, counters) lives in the object; no I/O.
    """

    def __init__(self, target: Point, side: str = "right",
                 params: WallFollowParams = WallFollowParams()):
        if side not in ("left", "right"):
            raise ValueError(f"side must be 'left' or 'right', got {side!r}")
        self.target = (float(target[0]), float(target[1]))
        self.side = side
        self.params = params
        self.state = STEER
        self.gave_up = False
        self.points: list[Point] = []
        self._clear_run = 0
        self._net_turn_deg = 0.0
        self._last_heading: Optional[float] = None

    def _remember(self, pose: Pose, distance_cm: float) -> None:
        p = self.params
        sx, sy = advance(pose.x_cm, pose.y_cm, pose.theta_deg, p.sensor_offset_cm)
        for off_axis in (-p.cone_half_angle_deg, 0.0, p.cone_half_angle_deg):
            self.points.append(advance(sx, sy, pose.theta_deg + off_axis, distance_cm))
        del self.points[:-p.memory_points]

    def _corridor_blocked(self, pose: Pose, half_width_cm: float, length_cm: float) -> bool:
        """Whether a remembered point lies within the corridor ahead of the robot."""
        t = math.radians(pose.theta_deg)
        ux, uy = math.sin(t), math.cos(t)
        for qx, qy in self.points:
            dx, dy = qx - pose.x_cm, qy - pose.y_cm
            along = dx * ux + dy * uy
            if 0.0 <= along <= length_cm and abs(dx * uy - dy * ux) < half_width_cm:
                return True
        return False

    def _arc(self, clockwise: bool) -> tuple[float, float]:
        """Wheel speeds on an arc of arc_radius_cm at cruise speed."""
        p = self.params
        outer = p.cruise_dps * (p.arc_radius_cm + p.wheelbase_cm / 2.0) / p.arc_radius_cm
        inner = p.cruise_dps * (p.arc_radius_cm - p.wheelbase_cm / 2.0) / p.arc_radius_cm
        return (outer, inner) if clockwise else (inner, outer)

    def step(self, pose: Pose, us_distance_cm: float) -> tuple[float, float, bool]:
        p = self.params
        if self.state == DONE:
            return 0.0, 0.0, True
        if self._last_heading is not None:
            self._net_turn_deg += turn_angle(self._last_heading, pose.theta_deg)
        self._last_heading = pose.theta_deg
        if abs(self._net_turn_deg) > p.max_net_turn_deg:
            self.state, self.gave_up = DONE, True
            return 0.0, 0.0, True

        if us_distance_cm < p.clear_cm:
            self._remember(pose, us_distance_cm)
        to_target = math.hypot(self.target[0] - pose.x_cm, self.target[1] - pose.y_cm)
        clear = us_distance_cm > min(p.clear_cm, to_target)
        self._clear_run = self._clear_run + 1 if clear else 0

        if self.state == TURN_AWAY:
            if not self._corridor_blocked(pose, p.clearance_cm + p.hysteresis_cm, p.look_cm):
                self.state = STEER
        elif self._corridor_blocked(pose, p.clearance_cm, p.look_cm):
            self.state = TURN_AWAY

        if self.state == TURN_AWAY:
            away = -1.0 if self.side == "right" else 1.0  # +1 = clockwise
            return away * p.turn_dps, -away * p.turn_dps, False

        error = turn_angle(pose.theta_deg, heading_to(pose.x_cm, pose.y_cm, *self.target))
        if abs(error) <= p.exit_tolerance_deg:
            if (self._clear_run >= p.clear_count
                    and not self._corridor_blocked(pose, p.clearance_cm, to_target)):
                self.state = DONE
                return 0.0, 0.0, True
            return p.cruise_dps, p.cruise_dps, False
        left, right = self._arc(clockwise=error > 0.0)
        return left, right, False
