# The default simulated robot (sim.yaml) that skirts a detected obstacle by wall following,
# then drives straight to the goal.
robot: ev3-sim-wallfollow
description: "wall-following detours; otherwise the default simulated EV3"
include: sim.yaml
modules:
  obstacle_avoider: {use: wall_follow, side: right}
