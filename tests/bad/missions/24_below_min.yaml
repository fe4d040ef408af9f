# expect: 3:19 wait: 'seconds' must be ≥ 0.0 s, got -1.0
root:
  wait: {seconds: -1}
