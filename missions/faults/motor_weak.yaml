# the right motor gives 60 % of its command for 2-5 s
# Strikes every run once, at a random time in the first 100 s.
#
#   istallion sweep missions/competition.yaml -n 100 --faults missions/faults/motor_weak.yaml
description: "the right motor gives 60 % of its command for 2-5 s"
faults:
  - {kind: motor_weak, start: {at_s: [0, 100]}, duration_s: [2, 5], motor: right, factor: 0.6}
