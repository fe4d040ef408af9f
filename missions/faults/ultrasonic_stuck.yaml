# ultrasonic stuck: repeats one reading for 1-3 s
# Strikes every run once, at a random time in the first 100 s.
#
#   istallion sweep missions/competition.yaml -n 100 --faults missions/faults/ultrasonic_stuck.yaml
description: "ultrasonic stuck: repeats one reading for 1-3 s"
faults:
  - {kind: ultrasonic_stuck, start: {at_s: [0, 100]}, duration_s: [1, 3]}
