# UMBmark (Borenstein & Feng 1996): drive a 4 x 4 tile square 5 times clockwise
# and 5 times counter-clockwise, and measure the odometry's return-position
# error (true − odometry, relative to the run's start) of each run.
#
#   istallion sim missions/umbmark.yaml --field missions/fields/empty.yaml \
#       --set driver.left_diameter_factor=1.005 --set driver.right_diameter_factor=0.995 \
#       --set driver.wheelbase_factor=1.02
#
# summary.json `results.umbmark` then has both figures of benchmarks/umbmark.py
# from this one run: `corrector_on.emax_syst_cm` (the estimate, with the
# odometry corrector's gridline corrections), `corrector_off.emax_syst_cm` (the
# odometer alone: the same estimate with every correction undone) and
# `improvement` (off / on; the benchmark's target is ≥ 10), with each run's
# errors in `errors_cm`; the trace has each run's `umbmark_start` and
# `umbmark_return` events.
#
# Why one pass gives both: the square's sides and turns are `drive` / `rotate`
# on the wheel tachometers, so the robot drives the same square whether or not
# the corrections are applied, and the odometer alone holds exactly what it
# would hold with the corrector switched off (plugins/corrector/tests/
# test_umbmark_mission.py checks this against a run with
# `--set odometry_corrector.enabled=false`). A pass with the corrector switched
# off could not do what this one does between runs: without the corrections
# the robot does not know where it is after a square (40 cm off), so it cannot
# come back to the start (this mission then fails at `fix the pose`).
#
# Every run starts from the same known pose, so the drift of one run (the
# truth a few cm and up to 10° off after a square) does not spoil the next: the
# robot localizes in its start corner once; before each run it drives, on the
# corrected estimate, to the crossing two tiles south of the start, fixes its
# pose there from the four lines (`localize_light`), faces north, drives north
# until its colour sensors have just crossed the start's gridline (the
# corrector takes out the 2° the turn on the spot left, and the unequal wheels
# have no tile left to turn the robot by another degree) and backs the 7.6 cm
# onto the start crossing. At each start the truth is within about 1 cm and
# 0.7° of the start pose and the estimate within 1 cm of the truth; the figures
# are then the benchmark's (E_max,syst off 41.5–42.2 cm, on 2.2–2.6 cm,
# 16–19× over seeds 1–3). The field must leave the square's tiles (x 2..10,
# y 1..7) and the way from the corner free: missions/fields/empty.yaml does.
mission: umbmark
description: "UMBmark: 4 x 4 tile square, 5 runs clockwise, 5 counter-clockwise, each from the known start"
blackboard:
  start_corner: 0
  field_size: [12, 12]  # tiles; the simulated field's own replaces it
  umbmark_start_at: [6, 3]          # each run's start, tiles: a gridline crossing, facing north
  umbmark_past_start: [6, 3.25]     # the sensors just past y = 3 (then back to the start)
  umbmark_south_of_start: [6, 1]    # the way in: the pose is fixed here, then two tiles north
  umbmark_north_of_start: [6, 7]    # a point to face: north
subtrees:
  side_cw:
    sequence: {children: [drive: {distance_cm: 121.92}, rotate: {angle_deg: 90}]}
  side_ccw:
    sequence: {children: [drive: {distance_cm: 121.92}, rotate: {angle_deg: -90}]}
  # back to the known start pose (above): the crossing two tiles south of the start,
  # the pose fixed there from the four lines, face north, north just past the start, back
  to_start:
    sequence:
      children:
        - go_to: {name: below the start, target: "${umbmark_south_of_start}", field_tiles: "${field_size}"}
        - localize_light: {name: fix the pose, crossing: "${umbmark_south_of_start}", move: false,
                           field_size: "${field_size}"}
        - face: {name: face north, target: "${umbmark_north_of_start}"}
        - go_to: {name: past the start, target: "${umbmark_past_start}", field_tiles: "${field_size}"}
        - drive: {name: back to the start, distance_cm: -7.62}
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
      - localize: {name: localize, corner: "${start_corner}", field_size: "${field_size}"}
      - repeat: {count: 5, child: {sequence: {children: [subtree: to_start, subtree: run_cw]}}}
      - repeat: {count: 5, child: {sequence: {children: [subtree: to_start, subtree: run_ccw]}}}
