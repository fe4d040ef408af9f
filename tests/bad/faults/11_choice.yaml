# expect: 4:13 fault 'colour_miss': 'sensor' must be one of left, right, both
faults:
  - kind: colour_miss
    sensor: middle
    start: {at_s: 1}
