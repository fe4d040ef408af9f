# The competition's instructions (what the ground station sends), for
#   istallion sim missions/competition.yaml --instructions missions/instructions/default.yaml
# Points in tiles (T = 30.48 cm); keys are the mission's blackboard keys.
parameters:
  start_corner: 0
  field_size: [12, 12]
  launch_point: [9.5, 4.58]   # 150 cm due south of the target: the crossbow's range
  target: [9.5, 9.5]
  balls: 3
