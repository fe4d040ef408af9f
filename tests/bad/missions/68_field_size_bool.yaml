# expect: 3:15 field_size[0] must be a whole number of tiles, got True
blackboard:
  field_size: [true, 12]
root:
  wait: {seconds: 0.1}
