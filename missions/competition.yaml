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
  # bottom row and the target's column; the default field has a cylinder on the
  # bottom row, which the robot goes round (missions/fields/clear.yaml has none)
  launch_point: [9.5, 4.58]
  target: [9.5, 9.5]
  balls: 3                 # balls to fire (the simulator puts its magazine count here)
# What a run must achieve besides its tree's SUCCESS (docs/missions.md, "Objectives"),
# judged from the simulator's ground truth: every ball it was given hits, the robot ends back
# on its start corner's crossing, no collision, and it knows where it is
objectives:
  hits: {at_least: "${balls}"}
  back_home: {within_cm: 10}
  collisions: {at_most: 0}
  pose_error: {within_cm: 5}
# The competition's time limit (executive-clock seconds; a normal run takes about 120 s).
# When it runs out, whatever runs is stopped and the robot drives back to its start corner;
# a run that needed this does not meet its `time` objective.
time_limit_s: 300
on_timeout:
  return_to_start: {name: back to start (time is up), field_tiles: "${field_size}"}
root:
  sequence:
    name: competition
    children:
      # with a ground-station link: wait until it has sent the instructions and
      # said start; without one the instructions are already on the blackboard
      # (defaults, then the world, then --instructions) and this succeeds at once
      - wait_for_start: {name: wait for the instructions}
      # the instructions' launch point, or (launch_point: null) a gridline crossing at the
      # crossbow's range from the target, free and reachable
      - choose_launch_point: {name: launch point, target: "${target}", field_tiles: "${field_size}"}
      - localize: {name: localize, corner: "${start_corner}", field_size: "${field_size}"}
      - go_to: {name: to the launch point, target: "${launch_point}", field_tiles: "${field_size}"}
      - face: {name: face the target, target: "${target}"}
      - fire: {name: fire, count: -1, target: "${target}"}   # refuses a target beyond the range
      - return_to_start: {name: return to start, field_tiles: "${field_size}"}
