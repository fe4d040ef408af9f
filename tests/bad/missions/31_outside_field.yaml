# expect: 6:19 go_to: 'target' [13, 4] is outside the 12 x 12 tile field ('field_size')
blackboard:
  field_size: [12, 12]
  home: [2, 2]
root:
  go_to: {target: [13, 4]}
