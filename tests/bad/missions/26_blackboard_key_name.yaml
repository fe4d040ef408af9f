# expect: 3:3 blackboard key 'launch point' must be a name
blackboard:
  launch point: [1, 2]
root: success
