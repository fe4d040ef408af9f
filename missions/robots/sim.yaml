# The default robot: the simulated EV3 of docs/conventions.md with every module the
# localization and odometry correction need. `istallion sim` uses it unless
# --robot names another config. Settings not written here take their
# defaults (`istallion plugins` lists them all).
robot: ev3-sim
description: "simulated EV3 (docs/conventions.md): ultrasonic + two colour sensors, midpoint odometry"
geometry:                     # what the software believes (nominal)
  wheel_diameter_cm: 5.6
  wheelbase_cm: 15.0
  ultrasonic_offset_cm: 8.0   # ahead of the axle
  colour_behind_cm: 5.0       # behind the axle
  colour_separation_cm: 12.0  # between the two colour sensors
control:
  period_s: 0.02              # 50 Hz control cycle: sensors, services, motors
  tick_hz: 25                 # the behaviour tree ticks every other cycle
modules:
  driver: {use: sim}          # --field/--seed choose the world; systematic errors are sim settings
  odometer: {use: midpoint}
  # median over a moving window: robust to the 1/3 of readings at 255 cm
  ultrasonic_filter: {use: median, mode: moving, size: 5}
  # mean over a short moving window: little delay, and line times are taken at
  # the level midway between line_below and floor_above (floor ≈ 50, line ≈ 15)
  colour_filter: {use: mean, mode: moving, size: 3, line_below: 27, floor_above: 38}
  ultrasonic_localizer: {use: wall_edges, turn_rate_dps: 60, wall_threshold_cm: 45}
  light_localizer: {use: crossing, turn_rate_dps: 40}
  # corrects heading and position at gridlines while driving along an axis
  odometry_corrector: {use: two_sensor, enabled: true}
  # navigation and the crossbow (plugins/navigation, plugins/launcher). The path is
  # axis by axis with a waypoint per tile (the odometry corrector works on axis legs);
  # obstacles seen on the way are marked on a tile map and planned round with A*.
  # Variants that include this file: sim-astar.yaml (A* paths too), sim-wallfollow.yaml (wall following).
  navigator: {use: heading_hold, cruise_dps: 300}
  pathfinder: {use: segmented, order: xy}
  pilot: {use: watchful}
  obstacle_avoider: {use: astar}
  ball_launcher: {use: crossbow}
