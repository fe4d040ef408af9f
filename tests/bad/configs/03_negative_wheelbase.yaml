# expect: 3:17 geometry: 'wheelbase_cm' must be ≥ 2.0 cm, got -15.0
geometry:
  wheelbase_cm: -15
modules:
  driver: {use: sim}
