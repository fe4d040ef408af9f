# expect: 3:15 field_size[1] must be a whole number of tiles, got 12.5
blackboard:
  field_size: [12, 12.5]
root:
  wait: {seconds: 0.1}
