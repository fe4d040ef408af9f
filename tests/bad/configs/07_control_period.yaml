# expect: 2:21 control: 'period_s' must be ≥ 0.001 s, got 0.0
control: {period_s: 0, tick_hz: 25}
modules:
  driver: {use: sim}
