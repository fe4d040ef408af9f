# expect: 4:5 two faults are named 'motor_stall': give each a name
faults:
  - {kind: motor_stall, start: {at_s: 1}}
  - {kind: motor_stall, start: {at_s: 5}}
