# both colour sensors miss the lines for 1-3 s
# Strikes every run once, at a random time in the first 100 s.
#
#   istallion sweep missions/competition.yaml -n 100 --faults missions/faults/colour_miss.yaml
description: "both colour sensors miss the lines for 1-3 s"
faults:
  - {kind: colour_miss, start: {at_s: [0, 100]}, duration_s: [1, 3], sensor: both}
