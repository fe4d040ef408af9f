# expect: i14_field_size.yaml:2:15 field_size[0] must be within 1..64 tiles, got 100
# args: --instructions i14_field_size.yaml
blackboard:
  field_size: [12, 12]
root:
  go_to: {target: [3, 3]}
