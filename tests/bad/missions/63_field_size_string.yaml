# expect: 3:15 field_size must be [nx, ny], two whole numbers of tiles, got 'twelve'
blackboard:
  field_size: twelve
root:
  wait: {seconds: 0.1}
