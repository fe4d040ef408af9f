# expect: 3:15 field_size[0] must be within 1..64 tiles, got 65
blackboard:
  field_size: [65, 12]
root:
  wait: {seconds: 0.1}
