# every reading 0.2 s late for 2-5 s (a slow brick agent)
# Strikes every run once, at a random time in the first 100 s.
#
#   istallion sweep missions/competition.yaml -n 100 --faults missions/faults/sensor_delay.yaml
description: "every reading 0.2 s late for 2-5 s (a slow brick agent)"
faults:
  - {kind: sensor_delay, start: {at_s: [0, 100]}, duration_s: [2, 5], delay_s: 0.2}
