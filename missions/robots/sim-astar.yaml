# The default simulated robot (sim.yaml) with A* paths on the tile grid (waypoints at tile
# centres, long straight legs) and A* detours round the obstacles it detects.
robot: ev3-sim-astar
description: "A* paths and A* detours; otherwise the default simulated EV3"
include: sim.yaml
modules:
  pathfinder: {use: astar}
