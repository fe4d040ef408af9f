# expect: 3:15 field_size[0] must be a whole number of tiles, got nan
blackboard:
  field_size: [.nan, 12]
root:
  wait: {seconds: 0.1}
