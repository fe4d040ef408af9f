# The ultrasonic gets no echo (reads 255 cm) for 1 to 3 s, once, somewhere in
# the first minute: while localizing, on the way, or in front of an obstacle.
#
#   istallion sim missions/competition.yaml --faults missions/faults/ultrasonic_dropout.yaml --seed 4
#   istallion sweep missions/competition.yaml -n 100 --faults missions/faults/ultrasonic_dropout.yaml
description: "ultrasonic dropout: no echo for 1-3 s, once in the first minute"
faults:
  - kind: ultrasonic_dropout
    start: {at_s: [0, 60]}
    duration_s: [1, 3]
