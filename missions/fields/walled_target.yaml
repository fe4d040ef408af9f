# A target walled in on all four sides by boxes (a closed square ring of
# 5 cm thick walls, inner faces 22.5 cm from the target centre): no path
# reaches it and (with launcher_blocked: true, the default) no ball gets in.
# For the unreachable-target tests.
description: "target at [8.5, 8.5] enclosed by four boxes"
field:
  size_tiles: [12, 12]
  tile_cm: 30.48
  gridline_width_cm: 1.0
  start_corner: 0
  start: {random: true, error_cm: 2.0}
  obstacles:
    # 25 cm from the centre = 0.8202 tiles
    - box: {center: [8.5, 9.3202], size_cm: [60, 5]}    # north
    - box: {center: [8.5, 7.6798], size_cm: [60, 5]}    # south
    - box: {center: [9.3202, 8.5], size_cm: [5, 60]}    # east
    - box: {center: [7.6798, 8.5], size_cm: [5, 60]}    # west
  targets:
    - {center: [8.5, 8.5], radius_cm: 15}
