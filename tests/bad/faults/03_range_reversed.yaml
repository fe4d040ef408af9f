# expect: 5:17 'duration_s' is a number ≥ 0 or [low, high] with 0 ≤ low ≤ high, got [3, 1]
faults:
  - kind: motor_stall
    start: {at_s: 1}
    duration_s: [3, 1]
