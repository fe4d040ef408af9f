# expect: 4:12 'start' has exactly one of at_s, node, rate_per_s; got at_s, rate_per_s
faults:
  - kind: motor_stall
    start: {at_s: 1, rate_per_s: 0.1}
