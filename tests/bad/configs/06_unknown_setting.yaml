# expect: 4:29 odometer 'midpoint': unknown parameter 'rate' (did you mean 'rate_hz'?)
modules:
  driver: {use: sim}
  odometer: {use: midpoint, rate: 10}
