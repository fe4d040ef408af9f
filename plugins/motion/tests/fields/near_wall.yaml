field:
  size_tiles: [12, 12]
  start_corner: 0
  start: {pose: [1.5, 6.5, 270]}   # facing the west wall, 45 cm away
  targets: []
