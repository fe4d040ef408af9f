# Instructions for missions/waypoints.yaml (what a ground station sends):
#   istallion sim missions/waypoints.yaml --robot missions/robots/sim-link.yaml \
#       --instructions missions/instructions/waypoints.yaml
#   istallion gcs run missions/instructions/waypoints.yaml      # to a robot listening on 14550
# Points in tiles (T = 30.48 cm). Parameters are the mission's blackboard keys
# (START_CORNER, FIELD_X/FIELD_Y, TARGET_X/TARGET_Y, BALLS on the wire).
parameters:
  start_corner: 0
  target: [9.5, 9.5]
  balls: 3
items:
  - waypoint: [3, 4]          # round the box at (5.5, 2.5) on the way east later
  - waypoint: [9.5, 4.58]     # 150 cm due south of the target: the crossbow's range
  - fire: 2                   # aims at the target, fires two balls
  - waypoint: [6, 9]
