# The launcher jams for 1-4 s, half a second after the fire node starts.
#
#   istallion sweep missions/competition.yaml -n 100 --faults missions/faults/launcher_jam.yaml
description: "launcher jam: 1-4 s, as firing starts"
faults:
  - {kind: launcher_jam, start: {node: fire, after_s: 0.5}, duration_s: [1, 4]}
