# The competition field of iStallion's simulator (format: plugins/sim/README.md).
# Positions in tiles (T = 30.48 cm), sizes in cm. Start corner 0, random start
# on the corner tile's diagonal. The box and the first cylinder sit away from
# the corner tiles, from the straight lines between corner tile centres (the
# field's edges and diagonals) and from the centre of the field. The second
# cylinder stands on the bottom row's gridline, where missions/competition.yaml's
# path to its launch point runs: the robot sees it and the obstacle avoider
# plans round it. missions/fields/clear.yaml is this field without it.
description: "12 x 12 field, start corner 0, one target, three obstacles (one on the competition's path)"
field:
  size_tiles: [12, 12]
  tile_cm: 30.48
  gridline_width_cm: 1.0
  start_corner: 0
  start: {random: true, error_cm: 2.0}
  obstacles:
    - box: {center: [5.5, 2.5], size_cm: [20, 20], angle_deg: 0}
    - cylinder: {center: [2.5, 6.5], radius_cm: 8}
    - cylinder: {center: [8.5, 1.0], radius_cm: 8}   # on the competition's path to its launch point
  targets:
    - {center: [9.5, 9.5], radius_cm: 15}
