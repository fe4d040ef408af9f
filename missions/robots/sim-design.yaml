# The original design document's own choices on the default simulated robot (sim.yaml),
# so the comparison with iStallion's is one command:
#
#   istallion sweep missions/competition.yaml -n 100 --jobs 2 --robot missions/robots/sim-design.yaml
#   istallion sweep missions/competition.yaml -n 100 --jobs 2        # iStallion's choices (sim.yaml)
#
# Each line below swaps one of iStallion's choices for the design's; everything else
# (geometry, control rates, localizers, corrector, navigator, launcher) is sim.yaml's.
# What each choice costs alone, measured by sweep, is in README.md (Measured figures).
robot: ev3-sim-design
description: "the design document's choices: end-of-step odometry, batch filters, y-first tile path, swap-axes detours"
include: sim.yaml
modules:
  # heading first, then the move along the end-of-step heading (iStallion: midpoint rule)
  odometer: {use: end_of_step}
  # one output per window of samples (iStallion: a moving window, an output per sample)
  ultrasonic_filter: {use: median, mode: batch, size: 5}
  colour_filter: {use: mean, mode: batch, size: 3, line_below: 27, floor_above: 38}
  # axis by axis, y first, a waypoint at every tile (iStallion: x first)
  pathfinder: {use: segmented, order: yx}
  # an obstacle ahead: redo the path with the other axis first (iStallion: A* round it on the tile map)
  obstacle_avoider: {use: swap_axes}
