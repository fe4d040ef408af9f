field:
  size_tiles: [6, 6]
