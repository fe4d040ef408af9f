# expect: i16_other_corner.yaml:2:17 'start_corner' = 0 is not the simulated world's 2 (from f16_corner2.yaml): these instructions are for another field
# args: --field f16_corner2.yaml --instructions i16_other_corner.yaml
blackboard:
  start_corner: 0
  field_size: [6, 6]
root:
  localize: {edge: falling, corner: "${start_corner}", field_size: "${field_size}"}
