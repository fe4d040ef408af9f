"""Obstacle avoider modules: `swap_axes`, `astar`, `wall_follow` (avoidance_math.py plans).

The pilot, having stopped in front of an obstacle, calls
detour(situation) and gets a Detour: a new path to the goal, or a
manoeuvre to run first (wall following, after which the pilot drives
straight to the goal), or neither with the reason there is no way round.
"""
from __future__ import annotations

import math
from typing import Optional

from executive import Detour, ObstacleAvoider, Pathfinder, Setting, Situation

from .avoidance_math import WallFollow, WallFollowParams, astar_replan, swap_axes_replan
from .pathfinding_math import TileGrid, unreachable_reason


def travelled_axis_order(theta_deg: float) -> str:
    """The axis order of a path whose first axis the robot is driving along now.

    Heading mostly east-west: the x axis ("xy"); mostly north-south: "yx".
    """
    t = math.radians(theta_deg)
    return "xy" if abs(math.sin(t)) >= abs(math.cos(t)) else "yx"


class SwapAxesAvoider(ObstacleAvoider):
    NAME = "swap_axes"
    DESCRIPTION = ("redo the axis-by-axis path with the other axis first (seed design's choice); "
                   "no way round when the new path still starts at the obstacle")
    SETTINGS = (
        Setting("blocked_half_angle_deg", "float", 45.0, "deg",
                "a new first leg within this of the heading still points at the obstacle", min=1.0, max=89.0),
    )

    def detour(self, s: Situation) -> Detour:
        # the axis the robot is on now is the first axis of "the original path"
        order = travelled_axis_order(s.pose.theta_deg)
        path = swap_axes_replan(s.pose, s.goal, order, tile_cm=s.pathfinder.tile_step_cm,
                                blocked_half_angle_deg=self.settings["blocked_half_angle_deg"])
        if path is None:
            return Detour(reason="the other axis order still leads straight at the obstacle")
        return Detour(path=path)


class AStarAvoider(ObstacleAvoider):
    NAME = "astar"
    DESCRIPTION = ("mark the obstacle seen ahead on the tile map (the astar pathfinder's, so it is "
                   "remembered) and plan round it with A*")
    SETTINGS = (
        Setting("radius_cm", "float", 10.0, "cm", "the obstacle is taken as a disc of this radius behind the echo",
                min=1.0, max=100.0),
        Setting("margin_cm", "float", 0.0, "cm", "extra clearance round the disc", min=0.0, max=100.0),
        Setting("cone_half_angle_deg", "float", 5.0, "deg",
                "the echo may come from this far off the sensor axis: discs along the arc", min=0.0, max=45.0),
        Setting("allow_diagonal", "bool", False, "", "8-connected moves"),
    )

    def __init__(self, **settings):
        super().__init__(**settings)
        self.grid: Optional[TileGrid] = None   # used when the pathfinder has no grid of its own

    def _grid(self, pathfinder: Pathfinder) -> TileGrid:
        """The pathfinder's grid when it plans on one (so it remembers the obstacle), else this avoider's."""
        if pathfinder.grid is not None:
            return pathfinder.grid
        if self.grid is None or (self.grid.nx, self.grid.ny) != tuple(pathfinder.field_tiles):
            self.grid = TileGrid(*pathfinder.field_tiles)
        return self.grid

    def detour(self, s: Situation) -> Detour:
        st = self.settings
        grid = self._grid(s.pathfinder)
        replan = astar_replan(grid, s.pose, s.goal, s.distance_cm,
                              radius_cm=st["radius_cm"], margin_cm=st["margin_cm"],
                              sensor_offset_cm=s.sensor_offset_cm,
                              cone_half_angle_deg=st["cone_half_angle_deg"],
                              allow_diagonal=st["allow_diagonal"])
        for cell in replan.grid.blocked - grid.blocked:   # remember the obstacle on the grid kept
            grid.block_cell(*cell)
        if replan.path is None:
            return Detour(reason=unreachable_reason(grid, s.goal))
        return Detour(path=replan.path)

    def reset(self) -> None:
        self.grid = None


_WF = WallFollowParams()


class WallFollowAvoider(ObstacleAvoider):
    NAME = "wall_follow"
    DESCRIPTION = ("skirt the obstacle keeping it on one side until the robot points at the goal with a "
                   "clear way, then drive straight to the goal; gives up after circling")
    SETTINGS = (
        Setting("side", "str", "right", "", "keep the obstacle on this side", choices=("left", "right")),
        Setting("clearance_cm", "float", _WF.clearance_cm, "cm", "half-width of the corridor kept free",
                min=1.0, max=100.0),
        Setting("look_cm", "float", _WF.look_cm, "cm", "length of that corridor ahead", min=1.0, max=200.0),
        Setting("clear_cm", "float", _WF.clear_cm, "cm", "a reading beyond this is clear", min=5.0, max=255.0),
        Setting("cruise_dps", "float", _WF.cruise_dps, "deg/s", "wheel speed while skirting",
                min=10.0, max=1050.0),
        Setting("turn_dps", "float", _WF.turn_dps, "deg/s", "wheel speed while turning away",
                min=10.0, max=1050.0),
        Setting("arc_radius_cm", "float", _WF.arc_radius_cm, "cm", "curve while steering back",
                min=5.0, max=200.0),
        Setting("max_net_turn_deg", "float", _WF.max_net_turn_deg, "deg", "give up after turning this much net",
                min=90.0, max=3600.0),
    )

    def detour(self, s: Situation) -> Detour:
        st = self.settings
        g = self.robot.geometry if self.robot is not None else None
        params = WallFollowParams(
            clearance_cm=st["clearance_cm"], look_cm=st["look_cm"], clear_cm=st["clear_cm"],
            cruise_dps=st["cruise_dps"], turn_dps=st["turn_dps"], arc_radius_cm=st["arc_radius_cm"],
            max_net_turn_deg=st["max_net_turn_deg"], sensor_offset_cm=s.sensor_offset_cm,
            wheelbase_cm=g.wheelbase_cm if g else _WF.wheelbase_cm)
        return Detour(maneuver=WallFollow(s.goal, st["side"], params))
