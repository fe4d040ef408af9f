# An empty 12 x 12 field: walls and gridlines only, start corner 0, one target.
description: "12 x 12 field without obstacles"
field:
  size_tiles: [12, 12]
  tile_cm: 30.48
  gridline_width_cm: 1.0
  start_corner: 0
  start: {random: true, error_cm: 2.0}
  obstacles: []
  targets:
    - {center: [9.5, 9.5], radius_cm: 15}
