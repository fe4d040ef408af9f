# UMBmark (Borenstein & Feng 1996): drive a 4 x 4 tile square 5 times clockwise
# and 5 times counter-clockwise; after each run `umbmark_return` records the
# return-position error (true − odometry, relative to the run's start) as an
# `umbmark_return` event. The moves are `drive` / `rotate` on the wheel
# tachometers, so the robot believes it drives a perfect square: the error is
# the odometry's. With the odometry corrector on, the estimate follows the
# gridlines and the error shrinks.
#
# The robot must start where set_pose says, heading north, on a tile centre:
# use a field whose start is `start: {pose: [5.5, 3.5, 0], error_cm: 0}` (as
# benchmarks/umbmark.py writes), or change umbmark_x / umbmark_y.
#
#   istallion sim missions/umbmark.yaml --field FIELD --set driver.wheelbase_factor=1.02
mission: umbmark
description: "UMBmark: 4 x 4 tile square, 5 runs clockwise, 5 counter-clockwise"
blackboard:
  umbmark_x: 5.5        # start, tiles (a tile centre)
  umbmark_y: 3.5
subtrees:
  side_cw:
    sequence: {children: [drive: {distance_cm: 121.92}, rotate: {angle_deg: 90}]}
  side_ccw:
    sequence: {children: [drive: {distance_cm: 121.92}, rotate: {angle_deg: -90}]}
  run_cw:
    sequence:
      children:
        - umbmark_start
        - repeat: {count: 4, child: {subtree: side_cw}}
        - umbmark_return: {direction: cw}
  run_ccw:
    sequence:
      children:
        - umbmark_start
        - repeat: {count: 4, child: {subtree: side_ccw}}
        - umbmark_return: {direction: ccw}
root:
  sequence:
    name: umbmark
    children:
      - set_pose: {x: "${umbmark_x}", y: "${umbmark_y}", theta: 0}
      - repeat: {count: 5, child: {subtree: run_cw}}
      - repeat: {count: 5, child: {subtree: run_ccw}}
