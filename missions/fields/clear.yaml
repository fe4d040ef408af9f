# The competition field without an obstacle on the shipped mission's path
# (format: plugins/sim/README.md): missions/fields/default.yaml less the cylinder
# on the bottom row, so the competition never needs the obstacle avoider:
#   istallion sim missions/competition.yaml --field missions/fields/clear.yaml
# Positions in tiles (T = 30.48 cm), sizes in cm. Start corner 0, random start
# on the corner tile's diagonal. The two obstacles sit away from the corner
# tiles, from the straight lines between corner tile centres (the field's edges
# and diagonals) and from the centre of the field.
description: "12 x 12 field, start corner 0, one target, two obstacles off the competition's path"
field:
  size_tiles: [12, 12]
  tile_cm: 30.48
  gridline_width_cm: 1.0
  start_corner: 0
  start: {random: true, error_cm: 2.0}
  obstacles:
    - box: {center: [5.5, 2.5], size_cm: [20, 20], angle_deg: 0}
    - cylinder: {center: [2.5, 6.5], radius_cm: 8}
  targets:
    - {center: [9.5, 9.5], radius_cm: 15}
