parameters:
  start_corner: 0
