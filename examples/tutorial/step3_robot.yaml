# Tutorial step 3: a robot whose driver is the kinematic toy, with the real odometer.
robot: kinematic
modules:
  driver: {use: kinematic}
  odometer: {use: midpoint, start_pose: [45.72, 45.72, 0.0]}
