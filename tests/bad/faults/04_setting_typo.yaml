# expect: 5:5 fault 'motor_weak': unknown parameter 'factr' (did you mean 'factor'?)
faults:
  - kind: motor_weak
    start: {at_s: 1}
    factr: 0.5
