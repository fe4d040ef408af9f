# expect: 4:13 unknown key 'at' in start (did you mean 'at_s'?) (known: at_s, node, after_s, rate_per_s)
faults:
  - kind: wheel_slip
    start: {at: 3, at_s: 3}
