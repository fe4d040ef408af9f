# expect: 3:15 field_size must be [nx, ny], two whole numbers of tiles, got [12, 12, 12]
blackboard:
  field_size: [12, 12, 12]
root:
  wait: {seconds: 0.1}
