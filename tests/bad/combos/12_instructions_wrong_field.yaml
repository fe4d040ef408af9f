# expect: i12_launch.yaml:3:17 'launch_point' [7, 3] is outside the 6 x 6 tile field ('field_size', from f06_small.yaml) for go_to 'target' at 12_instructions_wrong_field.yaml:8:33
# args: --field f06_small.yaml --instructions i12_launch.yaml
blackboard:
  field_size: [12, 12]
  launch_point: [2, 2]
root:
  sequence:
    children: [{go_to: {target: "${launch_point}"}}]
