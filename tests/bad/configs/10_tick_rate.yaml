# expect: 2:36 control: 'tick_hz' 30 Hz does not divide the control rate of 50 Hz
control: {period_s: 0.02, tick_hz: 30}
modules:
  driver: {use: sim}
