# expect: 4:3 unknown role 'odometr' (did you mean 'odometer'?)
modules:
  driver: {use: sim}
  odometr: {use: midpoint}
