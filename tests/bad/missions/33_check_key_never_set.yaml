# expect: 5:16 check: 'key' is blackboard key 'lanch_point', which is never set (did you mean 'launch_point'?)
blackboard:
  launch_point: [5, 5]
root:
  check: {key: lanch_point, op: exists}
