# expect: 3:11 unknown fault kind 'ultrasonic_drop' (did you mean 'ultrasonic_dropout'?)
faults:
  - kind: ultrasonic_drop
    start: {at_s: 1}
