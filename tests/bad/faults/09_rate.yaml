# expect: 4:25 'rate_per_s' is a number in (0, 100], got 0
faults:
  - kind: wheel_slip
    start: {rate_per_s: 0}
