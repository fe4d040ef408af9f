# expect: 5:30 set: unknown parameter 'val' (did you mean 'value'?)
blackboard:
  spot: [1, 2]
root:
  set: {key: spot, value: 3, val: 4}
