# expect: 4:41 odometer 'midpoint': 'start_pose' must be a list, got 'origin'
modules:
  driver: {use: sim}
  odometer: {use: midpoint, start_pose: origin}
