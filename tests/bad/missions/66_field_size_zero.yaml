# expect: 3:15 field_size[1] must be within 1..64 tiles, got 0
blackboard:
  field_size: [12, 0]
root:
  wait: {seconds: 0.1}
