# expect: i05_corner.yaml:2:17 'start_corner' = 5 does not fit localize 'corner' at 05_start_corner.yaml:7:37: 'corner' must be ≤ 3, got 5
# args: --instructions i05_corner.yaml
blackboard:
  start_corner: 0
  field_size: [12, 12]
root:
  localize: {edge: falling, corner: "${start_corner}", field_size: "${field_size}"}
