# The competition, end to end (seed design: Purpose of the Software):
# instructions -> localize in the start corner -> launch point, round any
# obstacle -> face the target -> fire every ball -> back to the start corner.
#
# The map information is the blackboard below. `istallion sim` first fills
# the keys the simulated field knows (start_corner, field_size, balls), then
# `--instructions FILE` overrides any of them (missions/instructions/default.yaml
# is the competition's; a ground station sends the same over MAVLink).
# Points are [x, y] in tiles (T = 30.48 cm).
mission: competition
description: "localize, go to the launch point avoiding obstacles, fire at the target, return"
blackboard:
  start_corner: 0          # 0 lower-left, 1 lower-right, 2 upper-right, 3 upper-left
  field_size: [12, 12]     # tiles
  # 150 cm (the crossbow's range) due south of the target, reached along the
  # bottom row and the target's column: clear of the default field's obstacles
  launch_point: [9.5, 4.58]
  target: [9.5, 9.5]
  balls: 3                 # balls to fire (the simulator puts its magazine count here)
root:
  sequence:
    name: competition
    children:
      # with a ground-station link: wait until it has sent the instructions and
      # said start; without one the instructions are already on the blackboard
      # (defaults, then the world, then --instructions) and this succeeds at once
      - wait_for_start: {name: wait for the instructions}
      - check: {name: instructions, key: launch_point, op: exists}
      - localize: {name: localize, corner: "${start_corner}", field_size: "${field_size}"}
      - go_to: {name: to the launch point, target: "${launch_point}", field_tiles: "${field_size}"}
      - face: {name: face the target, target: "${target}"}
      - fire: {name: fire, count: -1}
      - return_to_start: {name: return to start, field_tiles: "${field_size}"}
