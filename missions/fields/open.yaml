# A 12 x 12 field with no obstacles and the robot placed by hand in the middle,
# facing north: for motion tests and missions that do not localize.
description: "open field, fixed start in the middle"
field:
  size_tiles: [12, 12]
  tile_cm: 30.48
  gridline_width_cm: 1.0
  start_corner: 0
  start: {pose: [6.5, 6.5, 0]}
  obstacles: []
  targets:
    - {center: [9.5, 9.5], radius_cm: 15}
