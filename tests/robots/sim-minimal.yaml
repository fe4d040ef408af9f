robot: sim-minimal
description: "the simulator with an odometer only: for engine tests"
modules:
  driver: {use: sim}
  odometer: {use: midpoint}
