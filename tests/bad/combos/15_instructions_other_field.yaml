# expect: i15_other_field.yaml:2:15 'field_size' = [12, 12] is not the simulated world's [6, 6] (from f06_small.yaml): these instructions are for another field
# args: --field f06_small.yaml --instructions i15_other_field.yaml
blackboard:
  field_size: [12, 12]
root:
  go_to: {target: [3, 3], field_tiles: "${field_size}"}
