# ultrasonic spikes: 30 % of readings random for 2-5 s
# Strikes every run once, at a random time in the first 100 s.
#
#   istallion sweep missions/competition.yaml -n 100 --faults missions/faults/ultrasonic_spike.yaml
description: "ultrasonic spikes: 30 % of readings random for 2-5 s"
faults:
  - {kind: ultrasonic_spike, start: {at_s: [0, 100]}, duration_s: [2, 5], chance: 0.3}
