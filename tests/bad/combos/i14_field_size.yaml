parameters:
  field_size: [100, 12]
