# Waypoints from a ground station (plugins/mavlink/README.md): localize in the start corner, then
# carry out the uploaded mission items in order -- go to each waypoint round
# any obstacle, fire at the target at each fire item, MISSION_ITEM_REACHED for
# each -- then return to the start corner.
#
#   istallion sim missions/waypoints.yaml --robot missions/robots/sim-link.yaml \
#       --instructions missions/instructions/waypoints.yaml      # in-process ground station
#   istallion sim missions/waypoints.yaml --link udpin:0.0.0.0:14550
#       # then: istallion gcs run missions/instructions/waypoints.yaml
#       #   or: MAVProxy, `wp load missions/instructions/waypoints.waypoints` (plugins/mavlink/README.md)
#
# The map information below is what a ground station's parameters override
# (START_CORNER, FIELD_X/FIELD_Y, TARGET_X/TARGET_Y, BALLS); the items arrive
# on `mission_items` (a link's upload, or an instructions file's `items`).
mission: waypoints
description: "localize, then the ground station's waypoints and fire items in order, then back to the start"
blackboard:
  start_corner: 0          # 0 lower-left, 1 lower-right, 2 upper-right, 3 upper-left
  field_size: [12, 12]     # tiles
  target: [9.5, 9.5]       # fire items aim here
  balls: 3                 # balls in the magazine (the simulator puts its count here)
  mission_items: []        # [{kind: waypoint, point: [x, y]} | {kind: fire, count: n}, ...]
root:
  sequence:
    name: waypoints
    children:
      - wait_for_start: {name: wait for start}
      - localize: {name: localize, corner: "${start_corner}", field_size: "${field_size}"}
      - parallel:
          name: mission items
          policy: one            # ends when all_items_done does; any failure fails it
          children:
            - all_items_done: {name: all items done}
            - repeat:
                name: each item
                child:
                  sequence:
                    name: one item
                    children:
                      - next_item: {name: next item}
                      - selector:
                          name: waypoint
                          children:
                            - check: {name: not a waypoint, key: item_kind, op: "!=", value: waypoint}
                            - go_to: {name: go to the waypoint, target: "${item_point}", field_tiles: "${field_size}"}
                      - selector:
                          name: fire item
                          children:
                            - check: {name: not a fire item, key: item_kind, op: "!=", value: fire}
                            - fire: {name: fire at the target, count: "${item_count}", target: "${target}"}
                      - item_reached: {name: item reached}
      - return_to_start: {name: return to start, field_tiles: "${field_size}"}
