# expect: 3:15 field_size[0] must be within 1..64 tiles, got 1e+30
blackboard:
  field_size: [1e30, 12]
root:
  wait: {seconds: 0.1}
