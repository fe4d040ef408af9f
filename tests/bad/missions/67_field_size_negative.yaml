# expect: 3:15 field_size[0] must be within 1..64 tiles, got -3
blackboard:
  field_size: [-3, 12]
root:
  wait: {seconds: 0.1}
