# expect: 5:41 odometer 'midpoint': 'start_pose' must be [x_cm, y_cm, theta_deg], three finite numbers
control: {period_s: 0.02, tick_hz: 25}
modules:
  driver: {use: sim}
  odometer: {use: midpoint, start_pose: [1, 2]}
