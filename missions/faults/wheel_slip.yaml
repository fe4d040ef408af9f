# the left wheel slips (30 %) for 0.5-1.5 s
# Strikes every run once, at a random time in the first 100 s.
#
#   istallion sweep missions/competition.yaml -n 100 --faults missions/faults/wheel_slip.yaml
description: "the left wheel slips (30 %) for 0.5-1.5 s"
faults:
  - {kind: wheel_slip, start: {at_s: [0, 100]}, duration_s: [0.5, 1.5], wheel: left, fraction: 0.3}
