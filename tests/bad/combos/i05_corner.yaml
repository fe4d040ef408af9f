parameters:
  start_corner: 5
