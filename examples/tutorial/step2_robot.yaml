# Tutorial step 2: the default simulated robot with the tutorial's filter.
robot: sim-plain-median
include: ../../missions/robots/sim.yaml
modules:
  ultrasonic_filter: {use: plain_median, size: 5}
