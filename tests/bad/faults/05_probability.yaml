# expect: 5:18 fault 'motor_stall': 'probability' must be ≤ 1.0, got 2.0
faults:
  - kind: motor_stall
    start: {at_s: 1}
    probability: 2
