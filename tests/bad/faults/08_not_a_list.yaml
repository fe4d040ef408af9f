# expect: 2:9 'faults' is a list of faults: - {kind, start, duration_s, ...}
faults: {kind: motor_stall}
