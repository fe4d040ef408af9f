# expect: 4:19 odometer: no implementation 'midpiont' (did you mean 'midpoint'?)
modules:
  driver: {use: sim}
  odometer: {use: midpiont}
