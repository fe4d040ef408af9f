# The simulated robot with its MAVLink link (sim-link.yaml) placed on the Earth, for ground
# stations that plan on a map (QGroundControl, MAVSDK's Mission plugin; plugins/mavlink/README.md):
# the field's (0, 0) at the origin below, its +y axis along the bearing (degrees clockwise from
# true north; 0: field y is north, x east). The vehicle then sends GPS_GLOBAL_ORIGIN,
# HOME_POSITION (the origin) and GLOBAL_POSITION_INT, and takes waypoints in global frames.
# Integer parameters go as INT32 (bytewise), the way MAVSDK and QGroundControl read a generic
# autopilot; MAVProxy shows them as tiny floats, so give it sim-link.yaml.
#
#   istallion sim missions/waypoints.yaml --robot missions/robots/sim-link-geo.yaml
#   # then QGroundControl on udp 14550 or a MAVSDK script on udpout://ROBOT:14550
robot: ev3-sim-link-geo
description: "simulated EV3 with a MAVLink 2 link on udpin:0.0.0.0:14550 and a geographic origin"
include: sim-link.yaml
modules:
  link:
    use: mavlink
    url: "udpin:0.0.0.0:14550"
    origin: [47.397742, 8.545594, 0.0, 488.0]   # lat, lon (deg) of field (0, 0); bearing of +y (deg); alt (m)
    param_types: declared
