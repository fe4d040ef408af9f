# A 16 x 8 tile field (not the competition's 12 x 12): gridlines x = 1..15, y = 1..7 tiles.
# The robot starts at (11.5, 4.5) tiles heading 4° north of east, with no placement error.
description: "16 x 8 field for the odometry corrector's field-size tests"
field:
  size_tiles: [16, 8]
  start_corner: 0
  start: {pose: [11.5, 4.5, 86], error_cm: 0}
  obstacles: []
  targets: []
