field:
  size_tiles: [6, 6]
  start_corner: 2
