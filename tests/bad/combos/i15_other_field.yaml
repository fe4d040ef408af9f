parameters:
  field_size: [12, 12]
  start_corner: 0
