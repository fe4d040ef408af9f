# expect: 1:1 the config has no 'driver' module
modules:
  odometer: {use: midpoint}
