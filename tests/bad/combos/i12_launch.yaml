parameters:
  # inside the mission's 12 x 12 field, not inside the given 6 x 6 one
  launch_point: [7, 3]
