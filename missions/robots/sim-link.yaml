# The default simulated robot (sim.yaml) with its vehicle-side MAVLink link
# (plugins/mavlink/README.md): it listens on UDP 14550 for a ground station,
# holds still until MISSION_START, and carries on alone if the ground station
# falls silent (link_loss: continue, as in a competition).
#
#   istallion sim missions/competition.yaml --robot missions/robots/sim-link.yaml
#   istallion gcs run missions/instructions/default.yaml       # in another terminal
#
# With --instructions FILE the file goes through this link from an in-process
# ground station on loopback. The signing key comes from ISTALLION_MAVLINK_KEY
# (64 hex digits or a passphrase) or key_file; never from this file.
robot: ev3-sim-link
description: "simulated EV3 (SPEC §4) with a MAVLink 2 link on udpin:0.0.0.0:14550"
geometry:
  wheel_diameter_cm: 5.6
  wheelbase_cm: 15.0
  ultrasonic_offset_cm: 8.0
  colour_behind_cm: 5.0
  colour_separation_cm: 12.0
control:
  period_s: 0.02
  tick_hz: 25
modules:
  driver: {use: sim}
  odometer: {use: midpoint}
  ultrasonic_filter: {use: median, mode: moving, size: 5}
  colour_filter: {use: mean, mode: moving, size: 3, line_below: 27, floor_above: 38}
  ultrasonic_localizer: {use: wall_edges, turn_rate_dps: 60, wall_threshold_cm: 45}
  light_localizer: {use: crossing, turn_rate_dps: 40}
  odometry_corrector: {use: two_sensor, enabled: true}
  navigator: {use: heading_hold, cruise_dps: 300}
  pathfinder: {use: segmented, order: xy}
  pilot: {use: watchful, obstacle_cm: 25}
  obstacle_avoider: {use: astar}
  ball_launcher: {use: crossbow}
  link:
    use: mavlink
    url: "udpin:0.0.0.0:14550"     # --link URL overrides; udpin:127.0.0.1:0 picks a free port
    system_id: 1
    key_env: ISTALLION_MAVLINK_KEY # the signing key's source; unset: an unsigned link
    link_loss: continue            # or hold: stand still until the ground station is back
    hold_until_start: true
