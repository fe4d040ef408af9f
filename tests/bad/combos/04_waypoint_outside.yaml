# expect: i04_waypoints.yaml:4:15 waypoint [13, 2] is outside the 12 x 12 tile field ('field_size', from missions/fields/default.yaml)
# args: --instructions i04_waypoints.yaml
blackboard:
  field_size: [6, 6]       # the simulated world's field (12 x 12) says otherwise
  mission_items: []
root: success
