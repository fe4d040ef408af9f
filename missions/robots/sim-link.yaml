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
description: "simulated EV3 (docs/conventions.md) with a MAVLink 2 link on udpin:0.0.0.0:14550"
include: sim.yaml
modules:
  link:
    use: mavlink
    url: "udpin:0.0.0.0:14550"     # --link URL overrides; udpin:127.0.0.1:0 picks a free port
    system_id: 1
    key_env: ISTALLION_MAVLINK_KEY # the signing key's source; unset: an unsigned link
    link_loss: continue            # or hold: stand still until the ground station is back
    hold_until_start: true
