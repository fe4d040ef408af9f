# Every fault kind the simulator can inject, each in about a third of the runs,
# at a random time of the mission: a sweep with this file says which ones the
# competition survives (sweep.json "by_fault", the last panel of sweep.png).
#
#   istallion sweep missions/competition.yaml -n 200 --faults missions/faults/mixed.yaml
description: "one of each fault kind, each in a third of the runs"
faults:
  - {kind: ultrasonic_dropout, start: {at_s: [0, 100]}, duration_s: [1, 3], probability: 0.33}
  - {kind: ultrasonic_stuck, start: {at_s: [0, 100]}, duration_s: [1, 3], probability: 0.33}
  - {kind: ultrasonic_spike, start: {at_s: [0, 100]}, duration_s: [2, 5], probability: 0.33, chance: 0.3}
  - {kind: colour_miss, start: {at_s: [0, 100]}, duration_s: [1, 3], probability: 0.33, sensor: both}
  - {kind: wheel_slip, start: {at_s: [0, 100]}, duration_s: [0.5, 1.5], probability: 0.33, wheel: left, fraction: 0.3}
  - {kind: motor_weak, start: {at_s: [0, 100]}, duration_s: [2, 5], probability: 0.33, motor: right, factor: 0.6}
  - {kind: motor_stall, start: {at_s: [0, 100]}, duration_s: [0.5, 2], probability: 0.33, motor: left}
  - {kind: launcher_jam, start: {node: fire, after_s: 0.5}, duration_s: [1, 4], probability: 0.33}
  - {kind: sensor_delay, start: {at_s: [0, 100]}, duration_s: [2, 5], probability: 0.33, delay_s: 0.2}
