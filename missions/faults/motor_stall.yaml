# the left motor stalls for 0.5-2 s
# Strikes every run once, at a random time in the first 100 s.
#
#   istallion sweep missions/competition.yaml -n 100 --faults missions/faults/motor_stall.yaml
description: "the left motor stalls for 0.5-2 s"
faults:
  - {kind: motor_stall, start: {at_s: [0, 100]}, duration_s: [0.5, 2], motor: left}
