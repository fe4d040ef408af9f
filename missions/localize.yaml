# Localize in the start corner: ultrasonic heading and rough position from the
# two corner walls, drive to the corner's first gridline crossing, light fix.
# Afterwards the odometer holds the field pose and the summary's
# `localization` block compares it with the truth.
#
#   istallion sim missions/localize.yaml --field missions/fields/corner2.yaml --seed 7
#
# start_corner and field_size are what the world says: the simulator's field
# file overrides them (a real robot takes them from the ground station).
mission: localize
description: "corner localization: ultrasonic, then light at the crossing (1, 1) of the corner"
blackboard:
  start_corner: 0
  field_size: [12, 12]
root:
  sequence:
    name: localize in the start corner
    children:
      - localize: {edge: falling, corner: "${start_corner}", field_size: "${field_size}"}
      - log: {message: "localized in corner {start_corner}"}
