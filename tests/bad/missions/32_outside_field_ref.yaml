# expect: 6:18 face: 'target' [8, 9.5] is outside the 6 x 6 tile field ('field_size')
blackboard:
  field_size: [6, 6]
  target: [8, 9.5]
root:
  face: {target: "${target}"}
